# Panda-class arm (panda.urdf, sources in its comment; no armature), near-minimum-time
# point-to-point control (seed 003's shifted deadbeat law) from the ready pose to a pose at
# rest, at T = 10 ms. The torque limits are the URDF's effort limits (87 N m for joints 1-4,
# 12 N m for joints 5-7); no u_max is given.
name: panda_near_min_time
description: "Panda-class arm, near-minimum-time point-to-point within the URDF effort limits, T = 10 ms"
sample_time_s: 0.010
duration_s: 2.0
integrator: rk4
substeps: 10
model:
  type: serial_arm
  urdf: panda.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
reference:
  type: constant
  value: [0.5, -0.3, 0.3, -1.8, 0.3, 1.8, 1.2]
controller:
  type: near_min_time
