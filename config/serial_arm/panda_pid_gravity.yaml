# Panda-class arm (panda.urdf, sources in its comment; no armature), per-joint PID with
# gravity compensation from the ready pose to a pose, each command limited to the joint's
# URDF effort limit (87 / 12 N m) with conditional anti-windup.
# Gains: a triple pole of each joint at -w = -10 rad/s for the joint's diagonal inertia at
# the target (M_ii ~ 0.79, 2.08, 1.19, 0.81, 0.025, 0.033, 0.0049 kg m^2, from
# `rtmanip dynamics`): Kd = 3 M w, Kp = 3 M w^2, Ki = M w^3.
name: panda_pid_gravity
description: "Panda-class arm, per-joint PID with gravity compensation, ready pose to a pose, effort-limited"
sample_time_s: 0.001
duration_s: 4.0
integrator: rk4
substeps: 2
model:
  type: serial_arm
  urdf: panda.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
reference:
  type: constant
  value: [0.5, -0.3, 0.3, -1.8, 0.3, 1.8, 1.2]
controller:
  type: pid
  kp: [237.0, 624.0, 357.0, 243.0, 7.5, 9.9, 1.47]
  ki: [790.0, 2080.0, 1190.0, 810.0, 25.0, 33.0, 4.9]
  kd: [23.7, 62.4, 35.7, 24.3, 0.75, 0.99, 0.147]
  gravity_compensation: true
  u_max: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
  anti_windup: conditional
