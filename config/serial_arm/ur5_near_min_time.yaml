# UR5-class arm (ur5.urdf, with the armature of ur5_pid_gravity.yaml), near-minimum-time
# point-to-point control (seed 003's shifted deadbeat law) from the home pose to a pose at
# rest, at T = 10 ms. The torque limits are the URDF's effort limits (150 N m for the base,
# shoulder and elbow, 28 N m for the wrists); no u_max is given.
name: ur5_near_min_time
description: "UR5-class arm, near-minimum-time point-to-point within the URDF effort limits, T = 10 ms"
sample_time_s: 0.010
duration_s: 2.0
integrator: rk4
substeps: 10
model:
  type: serial_arm
  urdf: ur5.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  armature: [0.714, 0.714, 0.714, 0.153, 0.153, 0.153]
  initial_q: [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]
reference:
  type: constant
  value: [0.6, -1.0, 1.2, -1.8, -1.2, 0.5]
controller:
  type: near_min_time
