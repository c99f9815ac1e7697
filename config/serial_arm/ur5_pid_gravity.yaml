# UR5-class arm (ur5.urdf, sources in its comment), per-joint PID with gravity
# compensation from the home pose to a pose, each command limited to the joint's URDF
# effort limit (150 / 28 N m) with conditional anti-windup.
# Armature: the reflected rotor inertia N^2 J of UR5-class drives (gear ratio N = 101;
# rotor inertia J = 7e-5 kg m^2 for the base, shoulder and elbow motors, 1.5e-5 kg m^2 for
# the wrists; the drive data of ur5_drives_feedback_linearization.yaml, cited there):
# 101^2 * 7e-5 = 0.714 and 101^2 * 1.5e-5 = 0.153 kg m^2.
# Gains: a triple pole of each joint at -w = -10 rad/s for the joint's diagonal inertia at
# the target (M_ii + armature ~ 2.8, 3.4, 1.4, 0.17, 0.16, 0.15 kg m^2, from
# `rtmanip dynamics`): Kd = 3 M w, Kp = 3 M w^2, Ki = M w^3.
name: ur5_pid_gravity
description: "UR5-class arm, per-joint PID with gravity compensation, home pose to a pose, effort-limited"
sample_time_s: 0.001
duration_s: 4.0
integrator: rk4
substeps: 2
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
  type: pid
  kp: [840.0, 1020.0, 420.0, 51.0, 48.0, 45.0]
  ki: [2800.0, 3400.0, 1400.0, 170.0, 160.0, 150.0]
  kd: [84.0, 102.0, 42.0, 5.1, 4.8, 4.5]
  gravity_compensation: true
  u_max: [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
  anti_windup: conditional
