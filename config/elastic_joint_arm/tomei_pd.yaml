# A planar two-link arm with elastic joints (Spong's model, a motor driving each link
# through a torsional spring) moved from q = (-0.3, 0.4) rad to (0.8, -0.6) rad by Tomei's
# PD on the motors with gravity compensation at the set-point. The motors start where their
# springs carry the links' weight (initial_motors: hold). For these links g0 sqrt((a + b)^2
# + 3 b^2) = 12.1 N m/rad bounds the gravity torque's gradient (a = m1 lc1 + m2 l1,
# b = m2 lc2), and the smallest eigenvalue of [[K, -K], [-K, K + Kp]] is 13.2: the gains
# meet Tomei's condition for global convergence (tests/elastic_joint/test_elastic_joint_pd.cpp
# checks it for the same numbers).
name: elastic_joint_tomei_pd
description: Two-link elastic-joint arm, Tomei PD with gravity compensation, 1 ms sample time
sample_time_s: 0.001
duration_s: 15.0
integrator: rk4
substeps: 4
model:
  type: elastic_joint_arm
  mass: [1.7, 0.9]             # kg
  length: [0.6, 0.45]          # m
  com: [0.27, 0.21]            # m, along each link
  inertia: [0.051, 0.017]      # kg m^2, about each centre of mass
  rotor_inertia: [0.35, 0.12]  # kg m^2, at the link side of the gear
  stiffness: [150.0, 60.0]     # N m/rad
  motor_damping: [0.4, 0.2]    # N m s/rad
  g: 9.81                      # m/s^2
  initial_q: [-0.3, 0.4]       # rad
  initial_motors: hold
controller:
  type: elastic_joint_pd
  kp: [60.0, 30.0]             # N m/rad, on the motor angles
  kd: [8.0, 4.0]               # N m s/rad, on the motor rates
reference:
  type: constant
  value: [0.8, -0.6]           # rad, the links' set-point
