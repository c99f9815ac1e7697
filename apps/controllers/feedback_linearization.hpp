#pragma once
// The feedback_linearization controller: block, shared by the controller entry and the
// seed 001 experiments (Table 1, the Lyapunov analysis).
#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/reference/scenario.hpp"

namespace rtmanip::cli {

template <int N>
struct FeedbackLinearizationSetup {
  FeedbackLinearizationGains<double, N> gains;
  AccelerationSource source = AccelerationSource::measured;
  bool analog = true;  ///< implementation: analog | sampled
  double delta = 0.0;  ///< parameter_error
  ParameterErrorSigns signs;
};

/// k1, k2, k3 (per joint; a number broadcasts) or poles_real / poles_imag (Theorem 4.1, one
/// triple for every joint), voltage_limit_v, acceleration_source, implementation,
/// parameter_error, error_signs.
template <int N>
FeedbackLinearizationSetup<N> read_feedback_linearization(const io::Params& controller);

}  // namespace rtmanip::cli
