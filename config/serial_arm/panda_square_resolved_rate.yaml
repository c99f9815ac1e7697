# Panda-class arm (panda.urdf) as a position-controlled robot: its tool drawing a 15 cm
# square in the air under resolved-rate control, the commanded joint positions and rates
# tracked by a joint PD servo with gravity compensation. The kinematic loop (gain 20 1/s
# per task axis) carries the path's twist as feed-forward, so the commanded tool is on the
# path to first order in the sample time; the tool itself lags it by the servo's tracking
# error (max_position_error_m). Servo: a double pole of each joint at -20 rad/s for the
# joint's diagonal inertia near the ready pose (M_ii ~ 0.79, 2.08, 1.19, 0.81, 0.025, 0.033,
# 0.0049 kg m^2, as in panda_pid_gravity.yaml): Kp = M w^2, Kd = 2 M w. The commanded rates
# stay within the URDF's velocity limits (the default) and the torques within its effort
# limits (u_max).
# The square is panda_square_impedance.yaml's moved 10 cm towards the base (x from 0.30 to
# 0.45 m): on that one the shoulder passes q2 = 0, where joints 1 and 3 align and turning
# them against each other moves little but link 2 (0.037 kg m^2 per rad/s against M_11 =
# 1.21 and M_33 = 1.16); the diagonal servo's damping of that motion is then
# h (Kd_1 + Kd_3) / 0.037 = 2.1 per sample, beyond the 2 a sampled derivative term allows, so
# the two joints chatter at half the sample rate and saturate. Joint-space gains sized by
# M_ii cannot see such a mode; the impedance law damps it in the task's null space.
name: panda_square_resolved_rate
description: "Panda-class arm, resolved-rate control and a joint servo drawing a square in the air"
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
    - {xyz_m: [0.30, -0.075, 0.55], duration_s: 1.5}
    - {xyz_m: [0.30, 0.075, 0.55], duration_s: 1.5}
    - {xyz_m: [0.45, 0.075, 0.55], duration_s: 1.5}
    - {xyz_m: [0.45, -0.075, 0.55], duration_s: 1.5}
    - {xyz_m: [0.30, -0.075, 0.55], duration_s: 1.5}
controller:
  type: resolved_rate
  gain: 20.0
  kp: [316.0, 832.0, 476.0, 324.0, 10.0, 13.2, 1.96]
  kd: [31.6, 83.2, 47.6, 32.4, 1.0, 1.32, 0.196]
  u_max: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
