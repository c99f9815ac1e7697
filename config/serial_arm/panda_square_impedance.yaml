# Panda-class arm (panda.urdf), its tool drawing a 15 cm square in the air under Cartesian
# impedance: from the ready pose to the first corner, then round the square, 1.5 s a side,
# each side a minimum-jerk line with the tool's orientation kept. K = 2000 N/m and
# 100 N m/rad, D from critical damping of the task inertia at every sample; a posture
# damper in the null space keeps the elbow's self-motion quiet. The impedance law has no
# feed-forward of the path's acceleration, so the tool lags it by about Lambda a_d / K
# (under 2 mm here); the run reports it (max_position_error_m). The commands stay
# within the URDF effort limits (u_max).
name: panda_square_impedance
description: "Panda-class arm, Cartesian impedance drawing a square in the air"
sample_time_s: 0.001
duration_s: 8.5
integrator: rk4
model:
  type: serial_arm
  urdf: panda.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
reference:
  type: cartesian_path
  at_s: 0.25
  waypoints:
    - {xyz_m: [0.40, -0.075, 0.55], duration_s: 1.5}
    - {xyz_m: [0.40, 0.075, 0.55], duration_s: 1.5}
    - {xyz_m: [0.55, 0.075, 0.55], duration_s: 1.5}
    - {xyz_m: [0.55, -0.075, 0.55], duration_s: 1.5}
    - {xyz_m: [0.40, -0.075, 0.55], duration_s: 1.5}
controller:
  type: cartesian_impedance
  stiffness: [2000.0, 2000.0, 2000.0, 100.0, 100.0, 100.0]
  nullspace_damping: 2.0
  u_max: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
