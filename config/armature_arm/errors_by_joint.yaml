# Seed 001 (Lee & Lee): the section V run of table1_err5_payload0.yaml (same arm, motors,
# gains and trajectory), with the controller's model wrong parameter by parameter instead of
# by one signed error per group: every entry below is within +-5 %, of either sign, unlike
# the paper's pattern (all -5 %). The estimate's back-EMF constants are below the true ones:
# the same pattern with K_e +5 % on joint 2 drives the analog loop unstable (errors of
# thousands of degrees). Computed (CVODE): max |e| 9.6, 33.1, 80.9 deg. The base of the
# Monte Carlo study examples/monte_carlo_seed001.py.
name: errors_by_joint
description: "Seed 001, Table 1 run with the estimate off parameter by parameter (parameter_errors)"
sample_time_s: 0.01
duration_s: 2.0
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
  # The estimate's relative error of each parameter of each joint (the Monte Carlo study
  # examples/monte_carlo_seed001.py draws them). Joint 2's link is m2 at l2, joint 3's
  # m3 (+ payload) at l3; joint 1's link is massless and has no length, so its masses and
  # lengths entries act on nothing.
  parameter_errors:
    masses: [0.0, -0.03, 0.02]
    lengths: [0.0, 0.02, -0.04]
    resistance: [-0.05, -0.04, -0.03]
    inductance: [0.02, -0.05, 0.0]
    back_emf: [-0.03, -0.05, -0.02]
    torque_constant: [0.04, 0.0, 0.03]
    rotor_inertia: [0.05, -0.01, -0.05]
reference:                       # section V: q_i + (q_f - q_i) t/T - (q_f - q_i) sin(2 pi t/T)/(2 pi)
  type: cycloid
  from: [0.0, 1.0, 0.1]          # q_i (rad), the model's q0_rad
  to: [1.2, -0.5, 1.6]           # q_f (rad)
  duration_s: 2.0                # T (s)
