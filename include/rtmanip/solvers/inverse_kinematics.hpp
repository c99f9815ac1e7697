#pragma once
// Inverse kinematics of the serial arm by NLopt's SLSQP, for design time (compiled in
// src/solvers/inverse_kinematics.cpp; the NLopt headers stay there). The real-time solver
// is the header-only Levenberg-Marquardt of models/serial_arm_inverse_kinematics.hpp; this
// one solves the same problem with a general constrained optimiser, as a cross-check and
// where the joint limits are to be honoured as bounds rather than by projection:
//
//   minimise E(q) = e(q)^T W e(q) / 2   subject to   q_lower <= q <= q_upper,
//
// e(q) = pose_error(frame(q), target), with the analytic gradient dE/dq = -(G J)^T W e
// (G = pose_error_rate_map(e), J the frame's Jacobian). The options are the
// Levenberg-Marquardt's (InverseKinematicsOptions): the frame, the weights, the tolerance
// on sqrt(e^T W e), max_iterations (here the budget of NLopt's evaluations of E and its
// gradient) and joint_limits (off, or a joint unbounded in the model: the box is
// q0 +- 2 pi on it). The posture terms are not used: a redundant arm ends where SLSQP's
// path takes it. The status is converged when the residual is within tolerance, otherwise
// max_iterations (NLopt's budget spent) or stalled (NLopt stopped short of the tolerance,
// e.g. on its step tolerance or at the round-off limit); invalid options or a non-finite
// target or q0 give invalid_input and q0 (clamped) as the inverse_kinematics() does.
#include <type_traits>

#include "rtmanip/models/serial_arm_inverse_kinematics.hpp"

namespace rtmanip::solvers {

/// The joint angles that put options.frame at `target`, from q0, by SLSQP (see above).
/// Instantiated for N = 1 to 7.
template <int N>
[[nodiscard]] InverseKinematicsResult<N, double> inverse_kinematics_slsqp(
    const SerialArmModel<N, double>& model, const Placement<double>& target,
    const std::type_identity_t<Vector<double, N>>& q0,
    const InverseKinematicsOptions<N, double>& options = {});

}  // namespace rtmanip::solvers
