# UR5-class arm (ur5.urdf, with the armature of ur5_pid_gravity.yaml), computed torque
# tracking a minimum-jerk move from the home pose to a pose in 2 s. Kp = w^2, Kd = 2 w with
# w = 20 rad/s: on the exact model the error obeys e'' + 40 e' + 400 e = 0 per joint, so
# what remains is the zero-order hold's O(h) error. The commands stay within the URDF
# effort limits (u_max).
name: ur5_computed_torque
description: "UR5-class arm, computed torque tracking a 2 s minimum-jerk move"
sample_time_s: 0.001
duration_s: 3.0
integrator: rk4
substeps: 2
model:
  type: serial_arm
  urdf: ur5.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  armature: [0.714, 0.714, 0.714, 0.153, 0.153, 0.153]
  initial_q: [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]
reference:
  type: minimum_jerk
  to: [0.6, -1.0, 1.2, -1.8, -1.2, 0.5]
  duration_s: 2.0
controller:
  type: computed_torque
  kp: 400.0
  kd: 40.0
  u_max: [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
