# UR5-class arm (ur5.urdf), the tool moved 59 cm along a straight line in 2 s under
# operational-space control (Khatib), past the base's axis: near x = 0, 1.6 s in, the arm
# passes close to a singular pose, where J M^-1 J^T is nearly singular and the task
# inertia is damped (controller.singular_threshold; the run marks those samples in
# task_singular and counts them in singular_samples). Kp = w^2, Kd = 2 w with w = 20 rad/s:
# away from there the tool's error obeys e'' + 40 e' + 400 e = 0.
# singular_threshold 0.05, not the default 0.01: at 0.01 the damping engages for 21 samples
# only and the torques peak at 395 N m on the shoulder pan joint and 44 N m on wrist 3,
# beyond the UR5's 150 and 28 N m; at 0.05 they stay at 11 and 1.2 N m, the tool within
# 0.7 mm of the line. At 1e-3 the run diverges (--set controller.singular_threshold=1e-3).
name: ur5_line_operational_space
description: "UR5-class arm, operational-space control along a line past a near-singular pose"
sample_time_s: 0.001
duration_s: 3.0
integrator: rk4
model:
  type: serial_arm
  urdf: ur5.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  armature: [0.714, 0.714, 0.714, 0.153, 0.153, 0.153]
  initial_q: [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]
reference:
  type: cartesian_path
  at_s: 0.2
  waypoints:
    - {xyz_m: [0.1, -0.109, 0.514159], duration_s: 2.0}
controller:
  type: operational_space
  kp: 400.0
  kd: 40.0
  singular_threshold: 0.05
