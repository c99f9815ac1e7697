# UFACTORY xArm 7 from its maker's URDF (xarm7.urdf, unmodified; README.md), computed torque
# tracking a 2 s minimum-jerk move at 1 ms with RK4 and no substeps. The URDF's joint friction
# (viscous 10, 10, 5, 5, 5, 2, 2 N m s/rad, 1 N m Coulomb smoothed over 0.01 rad/s) on the
# wrist's 1.4e-4 kg m^2 has h D / M = 730 at rest: RK4 integrates it implicitly (ARK4(3)6L[2]SA,
# include/rtmanip/core/integrators.hpp), and computed torque compensates it
# (friction_compensation, on by default with friction). Kp = w^2, Kd = 2 w with w = 20 rad/s.
# Figures (tests/cli/test_serial_arm.cpp, docs/serial_arm.md): max |error| 5.3e-4 rad (the
# wrist; 6.2e-5 with CVODE, where the frictionless arm reaches 7.1e-5), final 2e-10 rad;
# with friction_compensation: false the wrist does not move (final error 0.799 rad).
name: xarm7_computed_torque
description: "xArm 7 from its maker's URDF (joint friction), computed torque at 1 ms with RK4"
sample_time_s: 0.001
duration_s: 3.0
integrator: rk4
model:
  type: serial_arm
  urdf: xarm7.urdf
  initial_q: [0.0, -0.5, 0.0, 0.5, 0.0, 1.0, 0.0]
reference:
  type: minimum_jerk
  to: [0.8, -0.2, 0.5, 1.2, 0.6, 1.4, 0.8]
  duration_s: 2.0
controller:
  type: computed_torque
  kp: 400.0
  kd: 40.0
  u_max: [50.0, 50.0, 30.0, 30.0, 30.0, 20.0, 20.0]
