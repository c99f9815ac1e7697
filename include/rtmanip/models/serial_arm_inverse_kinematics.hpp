#pragma once
// Inverse kinematics of the serial arm: the joint angles that put a frame (ArmFrame,
// serial_arm_kinematics.hpp) at a target pose, by Levenberg-Marquardt on the pose error.
// noexcept, allocation-free and bounded (at most max_iterations forward-kinematics passes
// and N x N factorisations), so that it runs in a 1 ms loop from a warm start; double and
// float.
//
//   InverseKinematicsOptions<N, S>   the frame, per-axis weights, limits, posture, budget
//   InverseKinematicsResult<N, S>    q, the status, the residual, the iterations
//   inverse_kinematics(model, data, target, q0, options)
//
// The error is e(q) = pose_error(frame(q), target) = [p_t - p; log(R_t R^T)] (core/pose.hpp)
// and its Jacobian de/dq = -G(e) J(q), with J the frame's Jacobian and G(e) =
// diag(I, J_r^-1(e_R)) (pose_error_rate_map). With A = G J, the weights W = diag(w) (w >= 0:
// position only is w = [1 1 1 0 0 0]) and the cost E = e^T W e / 2, each iteration solves
//     (A^T W A + lambda I) dq = A^T W e,   lambda = E + damping
// (Sugihara's damping, "Solvability-unconcerned inverse kinematics by the Levenberg-
// Marquardt method", IEEE T-RO 27(5), 2011: it is large far from the target and where the
// target cannot be reached, and tends to `damping` as the error vanishes), by LDLT. A step
// that does not lower E is refused and the damping raised tenfold; an accepted one lowers it
// tenfold again, never below `damping`. With limits the new q is clamped into
// [position_lower, position_upper] of the model (a projection onto the box), and a joint on
// a limit whose descent direction A^T W e points out of the box is held there for the
// iteration (its column of A dropped: the active set), so that the other joints solve what
// is left.
//
// Posture (a redundant arm or a partial task): with posture_gain k > 0 each step adds
// k P (q_posture - q), P = I - A_w^T (A_w A_w^T + mu I)^-1 A_w, A_w = W^(1/2) A: the
// projection onto the task's null space (mu = 1e-12 (1 + trace A_w A_w^T) regularises it at
// singular configurations), so the posture moves only what the task leaves free. To first
// order it leaves the task alone; to second order it disturbs it, so a step with the
// posture is accepted while the cost stays below max(E, posture_task_slack^2 / 2), and the
// next task steps take the disturbance out as the posture steps shrink (by 1 - k each).
//
// Status: converged when sqrt(2 E) <= tolerance and, with a posture, its projected step is
// at most posture_tolerance; stalled when the error is orthogonal to every direction the
// free joints can move the frame in (|A^T W e| <= stationarity_tolerance |A| sqrt(2 E)),
// when a step no longer moves q (a relative step below step_tolerance) or when the damping
// has grown past 1e12 without a better q: the target is out of reach, behind a limit, or a
// local minimum holds q, and q is the closest pose found; max_iterations when the budget
// ran out first. Non-finite input is refused (invalid_input) and returns q0 clamped, or the
// limits' midpoint (zero where unbounded) if q0 is not finite. q is never NaN.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Cholesky>

#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/validation.hpp"
#include "rtmanip/models/serial_arm_kinematics.hpp"

namespace rtmanip {

enum class InverseKinematicsStatus : std::uint8_t {
  converged,  ///< the weighted pose error is within tolerance
  stalled,    ///< no further progress: the closest pose found (out of reach, or a local minimum)
  max_iterations,  ///< the iteration budget ran out first
  invalid_input,   ///< non-finite target or q0, or invalid options: q0 returned (clamped)
};

template <int N, class S = double>
struct InverseKinematicsOptions {
  /// The frame to place; by default (link < 0) the model's tip.
  ArmFrame<S> frame{-1, Placement<S>::identity()};
  /// Per-axis weights of [position; rotation] (>= 0, not all 0), e.g. [1 1 1 0 0 0] for a
  /// position-only target. They also set the units' balance (m against rad).
  Vector<S, 6> weights = Vector<S, 6>::Ones();
  int max_iterations = 100;
  S tolerance = S(1e-10);       ///< on sqrt(e^T W e)
  S step_tolerance = S(1e-14);  ///< relative step below which q no longer moves
  S damping = S(1e-6);          ///< Sugihara's w_bar (> 0)
  bool joint_limits = true;     ///< clamp into the model's position limits
  /// |A^T W e| / (|A| |e|_W) below which the error is taken as orthogonal to every motion
  /// of the frame (stalled).
  S stationarity_tolerance = S(1e-10);
  Vector<S, N> posture = Vector<S, N>::Zero();
  S posture_gain = S(0);           ///< k in [0, 1]: 0 leaves the null space alone
  S posture_tolerance = S(1e-8);   ///< the projected posture step at convergence (rad, m)
  S posture_task_slack = S(1e-3);  ///< how far a posture step may leave the task (|e|_W)

  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(
        require(frame.link < N, "frame", "the frame's link must be below the arm's joint count"),
        require(weights.allFinite() && (weights.array() >= S(0)).all() && weights.maxCoeff() > S(0),
                "weights", "must be finite, >= 0 and not all 0"),
        require(max_iterations >= 1, "max_iterations", "must be >= 1"),
        require(positive_finite(tolerance), "tolerance", "must be > 0"),
        require(non_negative_finite(step_tolerance), "step_tolerance", "must be >= 0"),
        require(positive_finite(damping), "damping", "must be > 0"),
        require(positive_finite(stationarity_tolerance), "stationarity_tolerance", "must be > 0"),
        require(posture.allFinite(), "posture", "must be finite"),
        require(positive_finite(posture_tolerance), "posture_tolerance", "must be > 0"),
        require(non_negative_finite(posture_task_slack), "posture_task_slack", "must be >= 0"),
        require(std::isfinite(posture_gain) && posture_gain >= S(0) && posture_gain <= S(1),
                "posture_gain", "must be in [0, 1]"));
  }
};

template <int N, class S = double>
struct InverseKinematicsResult {
  Vector<S, N> q = Vector<S, N>::Zero();
  InverseKinematicsStatus status = InverseKinematicsStatus::invalid_input;
  S residual = S(0);        ///< sqrt(e^T W e) at q
  S position_error = S(0);  ///< |p_t - p| at q (m)
  S rotation_error = S(0);  ///< the angle between the orientations at q (rad)
  int iterations = 0;       ///< steps tried (accepted or refused)
  bool at_limit = false;    ///< a joint of q lies on a position limit
  [[nodiscard]] bool converged() const noexcept {
    return status == InverseKinematicsStatus::converged;
  }
};

namespace detail {

template <int N, class S>
Vector<S, N> clamp_to_limits(const SerialArmModel<N, S>& model, const Vector<S, N>& q,
                             bool limits) noexcept {
  if (!limits) return q;
  return q.cwiseMax(model.position_lower()).cwiseMin(model.position_upper());
}

}  // namespace detail

/// The joint angles that put options.frame at `target`, from q0 (see the header comment).
/// `data` is the model's workspace (overwritten).
template <int N, class S>
[[nodiscard]] InverseKinematicsResult<N, S> inverse_kinematics(
    const SerialArmModel<N, S>& model, SerialArmData<N, S>& data, const Placement<S>& target,
    const JointVector<N, S>& q0, const InverseKinematicsOptions<N, S>& options = {}) noexcept {
  using Vec = Vector<S, N>;
  using Vec6 = Vector<S, 6>;
  using Status = InverseKinematicsStatus;
  InverseKinematicsResult<N, S> res;
  const bool limits = options.joint_limits;
  const Vec lo = model.position_lower(), hi = model.position_upper();

  // The frame: the tip unless given.
  forward_kinematics(model, data, Vec::Zero().eval());
  const ArmFrame<S> frame = options.frame.link < 0 ? tip_frame(model, data) : options.frame;

  const bool valid = options.validate().ok && target.R.allFinite() && target.p.allFinite();
  if (!q0.allFinite()) {
    // The limits' midpoint, zero where a limit is unbounded.
    for (int j = 0; j < N; ++j)
      res.q(j) = std::isfinite(lo(j)) && std::isfinite(hi(j)) ? S(0.5) * (lo(j) + hi(j))
                 : std::isfinite(lo(j))                       ? std::max(lo(j), S(0))
                 : std::isfinite(hi(j))                       ? std::min(hi(j), S(0))
                                                              : S(0);
  } else {
    res.q = detail::clamp_to_limits(model, Vec(q0), limits);
  }
  const Vec6 w = options.weights;
  auto error_at = [&](const Vec& q) -> Vec6 {
    forward_kinematics(model, data, q);
    return pose_error(frame_placement(data, frame), target);
  };
  auto finish = [&](const Vec6& e, Status status) {
    res.status = status;
    res.residual = std::sqrt(e.dot(w.cwiseProduct(e)));
    res.position_error = e.template head<3>().norm();
    res.rotation_error = e.template tail<3>().norm();
    res.at_limit = limits && ((res.q.array() <= lo.array()) || (res.q.array() >= hi.array())).any();
    return res;
  };
  Vec6 e = error_at(res.q);
  if (!valid || !q0.allFinite() || !e.allFinite())
    return finish(e.allFinite() ? e : Vec6::Zero(), Status::invalid_input);

  S cost = S(0.5) * e.dot(w.cwiseProduct(e));
  S extra = options.damping;  // the damping beyond E (raised after a refused step)
  const bool posture = options.posture_gain > S(0);
  const Vector<S, 6> sqrt_w = w.cwiseSqrt();
  for (int it = 1; it <= options.max_iterations; ++it) {
    res.iterations = it;
    Matrix<S, 6, N> A = pose_error_rate_map(e) * frame_jacobian(model, data, frame);
    // The active set: a joint on a limit whose descent direction A^T W e points out of the
    // box is held there (its column dropped), so the others solve the problem that is left.
    const Vec descent = A.transpose() * w.cwiseProduct(e);
    if (limits)
      for (int j = 0; j < N; ++j)
        if ((res.q(j) <= lo(j) && descent(j) < S(0)) || (res.q(j) >= hi(j) && descent(j) > S(0)))
          A.col(j).setZero();
    const Vec g = A.transpose() * w.cwiseProduct(e);  // the descent direction left
    SquareMatrix<S, N> H = A.transpose() * (w.asDiagonal() * A);
    H.diagonal().array() += cost + extra;
    const Vec dq_task = H.ldlt().solve(g);
    Vec dq_posture = Vec::Zero();
    if (posture) {
      const Matrix<S, 6, N> Aw = sqrt_w.asDiagonal() * A;
      SquareMatrix<S, 6> AAt = Aw * Aw.transpose();
      AAt.diagonal().array() += S(1e-12) * (S(1) + AAt.trace());
      const Vec r = options.posture_gain * (options.posture - res.q);
      dq_posture = r - Aw.transpose() * AAt.ldlt().solve(Aw * r);
    }
    const S residual = std::sqrt(S(2) * cost);
    const bool task_done = residual <= options.tolerance;
    if (task_done && (!posture || dq_posture.norm() <= options.posture_tolerance))
      return finish(e, Status::converged);
    // Stationary away from the target: the error is orthogonal (to within
    // stationarity_tolerance) to every direction the free joints can move the frame in.
    if (!task_done && g.norm() <= options.stationarity_tolerance * A.norm() * residual)
      return finish(e, Status::stalled);
    if (!dq_task.allFinite() || !dq_posture.allFinite()) return finish(e, Status::stalled);

    // Try the step with the posture term, then without it. A task step must lower E; a
    // step with the posture may leave E up to posture_task_slack^2 / 2 (the task is
    // corrected as the posture converges).
    const S step_scale = options.step_tolerance * (S(1) + res.q.norm());
    bool accepted = false;
    for (int attempt = 0; attempt < (posture ? 2 : 1) && !accepted; ++attempt) {
      const bool with_posture = posture && attempt == 0;
      const Vec step = with_posture ? Vec(dq_task + dq_posture) : dq_task;
      const S accept_below =
          with_posture
              ? std::max(cost, S(0.5) * options.posture_task_slack * options.posture_task_slack)
              : cost;
      const Vec q_new = detail::clamp_to_limits(model, Vec(res.q + step), limits);
      const Vec6 e_new = error_at(q_new);
      const S cost_new = S(0.5) * e_new.dot(w.cwiseProduct(e_new));
      if (!e_new.allFinite() ||
          !(cost_new < accept_below || (with_posture && cost_new <= accept_below)))
        continue;
      const S moved = (q_new - res.q).norm();
      res.q = q_new;
      e = e_new;
      cost = cost_new;
      accepted = true;
      extra = std::max(options.damping, extra / S(10));
      if (moved <= step_scale && !(std::sqrt(S(2) * cost) <= options.tolerance))
        return finish(e, Status::stalled);
    }
    if (!accepted) {
      forward_kinematics(model, data, res.q);  // the Jacobian of the next iteration at q
      extra *= S(10);
      if (extra > S(1e12)) return finish(e, Status::stalled);
    }
  }
  forward_kinematics(model, data, res.q);
  const bool done = std::sqrt(S(2) * cost) <= options.tolerance;
  return finish(e, done && !posture ? Status::converged : Status::max_iterations);
}

}  // namespace rtmanip
