# The Panda's excitation for identification (docs/identification.md): `rtmanip excite`
# designs a five-harmonic Fourier series of 0.1 Hz from the ready pose whose base regressor
# is best conditioned within the joints' limits (the URDF's position limits less
# 0.1 rad, 1 rad/s, 3 rad/s^2), and writes this scenario with it as a fourier reference,
# 20 s (two periods), for computed torque to track at 1 ms.
name: panda_excitation
description: "Panda-class arm, excitation trajectory for identification (computed torque)"
sample_time_s: 0.001
duration_s: 20.0
integrator: rk4
substeps: 2
model:
  type: serial_arm
  urdf: panda.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
controller:
  type: computed_torque
  kp: 400.0
  kd: 40.0
  u_max: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
excitation:
  base_frequency_hz: 0.1
  harmonics: 5
  periods: 2
  position_margin: 0.1
  velocity_limit: 1.0
  acceleration_limit: 3.0
  max_evaluations: 1500
