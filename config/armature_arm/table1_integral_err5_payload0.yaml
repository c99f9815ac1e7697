# Seed 001 (Lee & Lee) with integral action: the run of table1_err5_payload0.yaml (every
# parameter group of the estimate 5 % low, no payload, the analog law) with the law
# augmented by e0 = int e1 dt (controller.integral, docs/scenarios.md). The plain law
# settles at its static error k1 e1 = D_c^-1 (P - P_c) (18.2 and 10.8 deg on joints 2 and
# 3); with integral action the error goes to zero. The fourth eigenvalue of each joint is
# the real one the paper's gains place (-3.611 1/s), so it is doubled. The run lasts 10 s
# (the move takes T = 2 s) to show the decay; error_at_T_deg is the error at 2 s.
# The paper's data and their reading: table1.yaml.
name: table1_integral_err5_payload0
description: "Table 1 of seed 001 (5 % parameter error, no payload) with integral action, run to 10 s"
sample_time_s: 0.01
duration_s: 10.0
integrator: cvode
cvode:
  method: bdf
  rtol: 1.0e-10
  atol: 1.0e-12
model:
  type: armature_arm
  link2_length_m: 0.5
  link3_length_m: 0.5
  mass2_kg: 10.0
  mass3_kg: 8.0
  payload_kg: 0.0
  gravity_m_s2: 9.81
  resistance_ohm: [1.6, 1.6, 1.6]
  inductance_h: [0.0048, 0.0048, 0.0048]
  back_emf_v_s_rad: [0.19, 0.19, 0.19]
  torque_constant_n_m_a: [0.19, 0.19, 0.19]
  rotor_inertia_kg_m2: [2.0e-4, 2.0e-4, 2.0e-4]
  gear_ratio: [62.55, 107.81, 53.65]
  joint_damping_n_m_s_rad: [0.0, 0.0, 0.0]
  q0_rad: [0.0, 1.0, 0.1]
  initial_current: hold
controller:
  type: feedback_linearization
  implementation: analog
  k1: [1000.0, 1000.0, 1000.0]   # 1/s^3
  k2: [300.0, 300.0, 300.0]      # 1/s^2
  k3: [10.0, 10.0, 10.0]         # 1/s
  voltage_limit_v: [0.0, 0.0, 0.0]
  acceleration_source: measured
  integral: true                 # fourth order per joint: s^4 + k3 s^3 + k2 s^2 + k1 s + k0
  parameter_error: 0.05
  error_signs: {masses: -1, lengths: -1, resistance: -1, inductance: -1, back_emf: -1,
                torque_constant: -1, rotor_inertia: -1}
reference:                       # section V: q_i + (q_f - q_i) t/T - (q_f - q_i) sin(2 pi t/T)/(2 pi)
  type: cycloid
  from: [0.0, 1.0, 0.1]          # q_i (rad), the model's q0_rad
  to: [1.2, -0.5, 1.6]           # q_f (rad)
  duration_s: 2.0                # T (s)
