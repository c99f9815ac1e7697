# UR5-class arm (ur5.urdf) with armature-controlled drives, under seed 001's feedback
# linearization (eq. 4-7, analog law) computed from an estimate with 5 % parameter error
# (every mass, length and motor constant 5 % low, as Table 1's signs), tracking a 2 s
# cycloid from the home pose to a pose.
#
# Drives: plausible UR5-class values, NOT identified ones (no primary data sheet was at hand
# when this file was written; replace them with measured values where known). UR5-class
# joints are frameless brushless motors behind strain-wave (Harmonic Drive) gears of ratio
# about 100 (101 is the figure usually reported for UR joints) on a 48 V bus, in two motor
# sizes (base/shoulder/elbow and the wrists); E. Clochiatti, L. Scalera, P. Boscariol and
# A. Gasparetto, "Electro-mechanical modeling and identification of the UR5 e-series robot",
# Robotica (2024), identify such motor and gearbox parameters from the controller's data and
# the manufacturers' data sheets. The winding values below are of the order of catalogue
# frameless motors of those sizes, chosen so that the URDF's effort limits (150 / 28 N m)
# take about 12 A / 3 A: K_T = K_b = 0.125 / 0.092 N m/A, R = 0.3 / 1.0 ohm,
# L = 0.3 / 0.6 mH, rotor inertia 7e-5 / 1.5e-5 kg m^2 (reflected N^2 J = 0.714 / 0.153 kg m^2).
name: ur5_drives_feedback_linearization
description: "UR5-class arm with drives, feedback linearization with 5 % parameter error, 2 s cycloid"
sample_time_s: 0.001
duration_s: 3.0
integrator: cvode
cvode:
  method: bdf
  rtol: 1.0e-10
  atol: 1.0e-12
model:
  type: serial_arm
  urdf: ur5.urdf
  gravity_m_s2: [0.0, 0.0, -9.81]
  initial_q: [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]
  initial_current: hold
  drives:
    resistance_ohm: [0.3, 0.3, 0.3, 1.0, 1.0, 1.0]
    inductance_h: [3.0e-4, 3.0e-4, 3.0e-4, 6.0e-4, 6.0e-4, 6.0e-4]
    back_emf_v_s_rad: [0.125, 0.125, 0.125, 0.092, 0.092, 0.092]
    torque_constant_n_m_a: [0.125, 0.125, 0.125, 0.092, 0.092, 0.092]
    gear_ratio: 101.0
    rotor_inertia_kg_m2: [7.0e-5, 7.0e-5, 7.0e-5, 1.5e-5, 1.5e-5, 1.5e-5]
reference:
  type: cycloid
  to: [0.6, -1.0, 1.2, -1.8, -1.2, 0.5]
  duration_s: 2.0
controller:
  type: feedback_linearization
  implementation: analog
  # (s + 100)^3: a triple pole at -100 rad/s (Theorem 4.1's placement, chosen for these
  # drives). Table 1's gains (k1 = 1000, k2 = 300, k3 = 10, slowest pole -3.6 rad/s) leave
  # this arm nearly stalled under the 5 % error (final error 0.53 rad at the base): the
  # error's forcing term scales with the drive's K_b N K_T N / (L M), of order 1e4 rad/s^3
  # here against k1 = 1000 (docs/serial_arm.md).
  k1: 1.0e6      # 1/s^3
  k2: 3.0e4      # 1/s^2
  k3: 300.0      # 1/s
  acceleration_source: measured
  parameter_error: 0.05
  error_signs: {masses: -1, lengths: -1, resistance: -1, inductance: -1, back_emf: -1,
                torque_constant: -1, rotor_inertia: -1}
