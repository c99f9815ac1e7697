#pragma once
// The feedback_linearization controller: block, shared by the controller entry and the
// seed 001 experiments (Table 1, the Lyapunov analysis).
#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/control/feedback_linearization_integral.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/models/serial_arm_drive.hpp"
#include "rtmanip/io/scenario.hpp"

namespace rtmanip::cli {

template <int N>
struct FeedbackLinearizationSetup {
  FeedbackLinearizationGains<double, N> gains;
  AccelerationSource source = AccelerationSource::measured;
  bool analog = true;  ///< implementation: analog | sampled
  double delta = 0.0;  ///< parameter_error
  ParameterErrorSigns signs;
  /// The estimate's relative error of every parameter of every joint: from parameter_error
  /// and error_signs, or given one by one in parameter_errors.
  DriveArmErrors<N, double> errors;
  bool per_parameter = false;  ///< parameter_errors: was given
  /// integral: true augments each joint's error with e0 = int e1 (fourth order); its gains
  /// k0..k3 (with the voltage limit) are then `integral_gains`.
  bool integral = false;
  IntegralFeedbackLinearizationGains<double, N> integral_gains;
};

/// k1, k2, k3 (per joint; a number broadcasts) or poles_real / poles_imag (Theorem 4.1, one
/// triple for every joint), voltage_limit_v, acceleration_source, implementation,
/// parameter_error, error_signs, or instead parameter_errors: {masses, lengths, resistance,
/// inductance, back_emf, torque_constant, rotor_inertia}, each a number or one per joint.
/// integral: true adds integral action: poles_real / poles_imag then give four eigenvalues,
/// or k1..k3 (or their defaults) with integral_pole p (1/s, per joint; by default the
/// magnitude of the real eigenvalue k1..k3 place), the fourth eigenvalue -p.
template <int N>
FeedbackLinearizationSetup<N> read_feedback_linearization(const io::Params& controller);

}  // namespace rtmanip::cli
