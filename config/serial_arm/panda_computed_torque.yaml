# Panda-class arm (panda.urdf, sources in its comment; no armature), computed torque
# tracking a cycloid from the ready pose to a pose in 2 s. Kp = w^2, Kd = 2 w with
# w = 20 rad/s: on the exact model the error obeys e'' + 40 e' + 400 e = 0 per joint, so
# what remains is the zero-order hold's O(h) error. The commands stay within the URDF
# effort limits (u_max).
name: panda_computed_torque
description: "Panda-class arm, computed torque tracking a 2 s cycloid"
sample_time_s: 0.001
duration_s: 3.0
integrator: rk4
substeps: 2
model:
  type: serial_arm
  urdf: panda.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
reference:
  type: cycloid
  to: [0.5, -0.3, 0.3, -1.8, 0.3, 1.8, 1.2]
  duration_s: 2.0
controller:
  type: computed_torque
  kp: 400.0
  kd: 40.0
  u_max: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
