#pragma once
// Resolved-rate control (differential inverse kinematics) of an N-joint arm's task frame,
// for position-controlled robots: the joint position and velocity commands [q_c; q_c'] that
// a joint servo tracks (the joint PD/PID of pid.hpp, in series through Cascade,
// control/cascade.hpp). The kinematic loop closes on the command, as closed-loop inverse
// kinematics does (Siciliano, "A closed-loop inverse kinematic scheme for on-line
// joint-based robot control", Robotica 8, 1990):
//     e    = pose_error(x(q_c), x_d) = [p_d - p; log(R_d R^T)]        (core/pose.hpp)
//     A    = G(e) J(q_c),   G(e) = pose_error_rate_map(e) = diag(I, J_r^-1(e_R))
//     v    = G(-e) [v_d; w_d] + K e
//     q_c' = A^+ v + (I - A^+ A) K_n (q_n - q_c),   A^+ = A^T (A A^T + lambda^2 I)^-1
//     q_c <- q_c + dt q_c'
// (for N < 6, A^+ = (A^T A + lambda^2 I)^-1 A^T: the same matrix through the smaller solve).
// The error moves as e' = G(-e) [v_d; w_d] - G(e) J q' (the target's rotation enters
// through the left factor of R_d R^T, the frame's through the right; pose.hpp), so where A
// has full row rank and lambda = 0 the loop gives e' = -K e exactly: each axis of the pose
// error decays as exp(-k_i t), the rotation's as well as the position's, and the posture
// term moves only what the task leaves free. Sampled, it is explicit Euler on that, which
// converges for k_i h < 2 (validated) and without overshoot for k_i h <= 1.
//
// lambda is the damping of damped least squares (Nakamura and Hanafusa 1986, Wampler
// 1986): it bounds |q_c'| near a singularity, at the price of a tracking error in the
// directions it damps. singular() reports a sample where the smallest pivot of the LDLT of
// the Gram matrix (A A^T, or A^T A for N < 6) is below lambda^2: the pivot bounds the Gram
// matrix's smallest eigenvalue sigma_min^2 from above, so the arm has lost at least that
// much of its motion in some direction, and the damping is as large as what is left. A joint velocity limit scales q_c' as a whole, so that its direction
// (and the tool's path) is kept, and raises Fault::saturated.
//
// The first step after reset() starts q_c at the measured q; the measured q' is not read.
// Measurement [q, q'] (2N); reference [p_d; w_R; v_d; w_d] (12, as cartesian_impedance.hpp:
// cartesian_impedance_reference packs a CartesianSample); command [q_c; q_c'] (2N), the
// reference of the joint PD/PID. Invalid gains, a bad dt or a non-finite input hold the last
// command and raise a fault; a non-finite result holds with Fault::solver. noexcept,
// allocation-free; the skeleton is DiscreteController's (control/discrete_controller.hpp).
#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/step_guard.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class Scalar, int N>
struct ResolvedRateGains {
  Vector<Scalar, 6> gain = Vector<Scalar, 6>::Zero();            ///< K per task axis (1/s)
  Scalar dls_damping = Scalar(0.01);                             ///< lambda (m, rad), >= 0
  Vector<Scalar, N> nullspace_gain = Vector<Scalar, N>::Zero();  ///< K_n (1/s)
  Vector<Scalar, N> posture = Vector<Scalar, N>::Zero();         ///< q_n
  Vector<Scalar, N> velocity_limit = Vector<Scalar, N>::Zero();  ///< |q_c'| (rad/s); 0: none

  [[nodiscard]] Validation validate() const noexcept {
    auto non_negative = [](const auto& v) {
      return v.allFinite() && (v.array() >= Scalar(0)).all();
    };
    return first_failure(
        require(non_negative(gain), "gain", "must be finite and >= 0 (1/s)"),
        require(std::isfinite(dls_damping) && dls_damping >= Scalar(0), "dls_damping",
                "must be finite and >= 0"),
        require(non_negative(nullspace_gain), "nullspace_gain", "must be finite and >= 0 (1/s)"),
        require(posture.allFinite(), "posture", "must be finite"),
        require(non_negative(velocity_limit), "velocity_limit",
                "must be finite and >= 0 (0 = no limit)"));
  }
  /// The sampled loop e <- (1 - k h) e converges only for k h < 2, on every axis.
  [[nodiscard]] Validation validate(Scalar sample_time) const noexcept {
    return first_failure(
        validate(),
        require(!(gain.maxCoeff() * sample_time >= Scalar(2)), "gain",
                "gain x sample time must be < 2 for the sampled loop to converge"),
        require(!(nullspace_gain.maxCoeff() * sample_time >= Scalar(2)), "nullspace_gain",
                "nullspace_gain x sample time must be < 2 for the sampled loop "
                "to converge"));
  }
};

template <class ScalarT, int N, class Model>
requires TaskSpacePlant<Model> &&(Model::kInputs == N) class ResolvedRate
    : public DiscreteController<ResolvedRate<ScalarT, N, Model>, ScalarT, 2 * N, 12, 2 * N> {
  using Base = DiscreteController<ResolvedRate, ScalarT, 2 * N, 12, 2 * N>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Measurement = Vector<Scalar, 2 * N>;
  using Reference = Vector<Scalar, 12>;
  using Command = Vector<Scalar, 2 * N>;
  using Vec = Vector<Scalar, N>;
  using Vec6 = Vector<Scalar, 6>;

  ResolvedRate(const ResolvedRateGains<Scalar, N>& gains, Scalar sample_time,
               const Model& model) noexcept
      : Base(sample_time, gains.validate(sample_time).ok && valid_sample_time(sample_time)),
        gains_(gains),
        model_(model) {
    this->reset();
  }

  [[nodiscard]] const ResolvedRateGains<Scalar, N>& gains() const noexcept { return gains_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  /// The damping dominated some direction at the last accepted step (the header's comment).
  [[nodiscard]] bool singular() const noexcept { return singular_; }
  /// q_c, the commanded joint positions after the last accepted step.
  [[nodiscard]] const Vec& commanded_position() const noexcept { return q_c_; }

 private:
  [[nodiscard]] Command do_reset() noexcept {
    started_ = false;
    singular_ = false;
    q_c_.setZero();
    return Command::Zero();
  }

  /// The smallest pivot of the LDLT of a positive semi-definite Gram matrix; it bounds its
  /// smallest eigenvalue (sigma_min^2 of A) from above, and is 0 where A loses rank.
  template <int M>
  [[nodiscard]] static Scalar weakest_pivot(const SquareMatrix<Scalar, M>& gram) noexcept {
    return Eigen::LDLT<SquareMatrix<Scalar, M>>(gram).vectorD().minCoeff();
  }

  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    const Vec q_c = started_ ? q_c_ : Vec(y.template head<N>());
    const Placement<Scalar> target{rotation_exp(Vector<Scalar, 3>(r.template segment<3>(3))),
                                   r.template head<3>()};
    const TaskFrame<Scalar, N> frame = model_.task_frame(q_c);
    const Vec6 e = pose_error(frame.pose, target);
    const Matrix<Scalar, 6, N> A = pose_error_rate_map(e) * frame.jacobian;
    const Vec6 v =
        pose_error_rate_map(Vec6(-e)) * r.template segment<6>(6) + gains_.gain.cwiseProduct(e);
    const Scalar l2 = gains_.dls_damping * gains_.dls_damping;
    const bool posture = (gains_.nullspace_gain.array() > Scalar(0)).any();
    const Vec r0 = gains_.nullspace_gain.cwiseProduct(gains_.posture - q_c);
    Vec qd;
    bool singular = false;
    if constexpr (N >= 6) {
      SquareMatrix<Scalar, 6> gram = A * A.transpose();
      singular = weakest_pivot(gram) < l2;
      gram.diagonal().array() += l2;
      const Eigen::LDLT<SquareMatrix<Scalar, 6>> ldlt(gram);
      qd = A.transpose() * ldlt.solve(v);
      if (posture) qd += r0 - A.transpose() * ldlt.solve(Vec6(A * r0));
    } else {
      SquareMatrix<Scalar, N> gram = A.transpose() * A;
      singular = weakest_pivot(gram) < l2;
      gram.diagonal().array() += l2;
      const Eigen::LDLT<SquareMatrix<Scalar, N>> ldlt(gram);
      qd = ldlt.solve(Vec(A.transpose() * v));
      if (posture) qd += r0 - ldlt.solve(Vec(A.transpose() * (A * r0)));
    }
    Scalar scale = Scalar(1);
    for (int j = 0; j < N; ++j) {
      const Scalar limit = gains_.velocity_limit(j);
      if (limit > Scalar(0) && std::abs(qd(j)) > limit)
        scale = std::min(scale, limit / std::abs(qd(j)));
    }
    if (!qd.allFinite()) {
      this->fault_status().hold(Fault::solver);
      return this->last_command();
    }
    if (scale < Scalar(1)) {
      qd *= scale;
      this->fault_status().raise(Fault::saturated);
    }
    started_ = true;
    singular_ = singular;
    q_c_ = q_c + dt * qd;
    Command u;
    u << q_c_, qd;
    return u;
  }

  ResolvedRateGains<Scalar, N> gains_;
  Model model_;
  Vec q_c_ = Vec::Zero();
  bool started_ = false;
  bool singular_ = false;
};

}  // namespace rtmanip
