#pragma once
// Operational-space control of an N-joint arm's task frame (Khatib, IEEE J. Robot. Autom.
// 3(1), 1987), with a null-space posture:
//     e  = pose_error(x(q), x_d) = [p_d - p; log(R_d R^T)]       (core/pose.hpp)
//     e' = [v_d; w_d] - J q'
//     a* = [a_d; alpha_d] + K_d e' + K_p e                         (the commanded task acceleration)
//     F  = Lambda (a* - J' q'),   Lambda = (J M^-1 J^T)^-1         (the task inertia)
//     tau = J^T F + b(q, q') + N^T tau_0,   tau_0 = K_n (q_n - q) - D_n q',
//     N^T = I - J^T Lambda J M^-1                                   (dynamically consistent)
// with b = C q' + g the model's bias. On the exact model J q'' + J' q' = a*: the frame's
// acceleration is the commanded one, so the position error obeys e'' + K_d e' + K_p e = 0
// per axis (J M^-1 N^T = 0: the posture term gives the frame no acceleration). Of the
// orientation, the twist error obeys the same equation; the rotation vector log(R_d R^T)
// follows it for small errors (its rate is the twist error only to first order).
//
// Singularities: A = J M^-1 J^T (two LDLT solves of M, M^-1 never formed) mixes units: its
// position block is 1/kg, its rotation block 1/(kg m^2). It is balanced by the length
// s = sqrt(tr A_vv / tr A_ww) (the task's radius of gyration at this q, taken per sample):
// A_s = D A D, D = diag(1, 1, 1, s, s, s), decomposed A_s = V diag(mu) V^T. Then
// Lambda = D V diag(mu / (mu^2 + lambda^2)) V^T D, the damped inverse, with lambda = 0 while
// mu_min >= eps^2 mu_max (the ratio of the smallest to the largest singular value of A_s^(1/2),
// kappa = sqrt(mu_min / mu_max), at least eps), and below it
// lambda^2 = (eps^2 mu_max)^2 (1 - (mu_min / (eps^2 mu_max))^2) (Chiaverini's variable
// damping of the singular directions: continuous in q, full where mu_min = 0). eps is
// singular_threshold (default 0.01; the UR5 reaches it 0.13 rad from its wrist singularity,
// and is at 0.07 in regular poses, the Panda at 0.3); singular() reports where the damping
// engaged. Lambda then stays bounded in the singular directions instead of blowing up.
//
// Measurement [q, q'] (2N); reference [p_d; w_R; v_d; w_d; a_d; alpha_d] (18): the target
// position, its rotation as a rotation vector (R_d = exp([w_R]x)), twist and acceleration
// (base coordinates); operational_space_reference() packs a CartesianSample
// (core/cartesian_reference.hpp). Command tau (N), clipped to +-u_max where set. The model is
// any TaskAccelerationPlant (core/concepts.hpp), e.g. SerialArmPlant<N, S> (its task frame).
// Joint friction is not compensated. Invalid gains, a bad dt or a non-finite input hold the
// last command and raise a fault; a non-finite result holds with Fault::solver. noexcept,
// allocation-free; the skeleton is DiscreteController's (control/discrete_controller.hpp).
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/control/task_space.hpp"
#include "rtmanip/core/cartesian_reference.hpp"
#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class Scalar, int N>
struct OperationalSpaceGains : NullSpacePostureGains<Scalar, N> {
  Vector<Scalar, 6> kp = Vector<Scalar, 6>::Zero();  ///< K_p per task axis (1/s^2)
  Vector<Scalar, 6> kd = Vector<Scalar, 6>::Zero();  ///< K_d per task axis (1/s)
  Scalar singular_threshold = Scalar(0.01);          ///< eps: kappa below it damps (header comment)
  Vector<Scalar, N> u_max = Vector<Scalar, N>::Zero();  ///< 0 = no limit on that joint

  [[nodiscard]] Validation validate() const noexcept {
    auto non_negative = [](const auto& v) {
      return v.allFinite() && (v.array() >= Scalar(0)).all();
    };
    return first_failure(
        require(non_negative(kp), "kp", "must be finite and >= 0"),
        require(non_negative(kd), "kd", "must be finite and >= 0"), this->validate_posture(),
        require(std::isfinite(singular_threshold) && singular_threshold > Scalar(0) &&
                    singular_threshold < Scalar(1),
                "singular_threshold", "must be in (0, 1)"),
        require(non_negative(u_max), "u_max", "must be finite and >= 0"));
  }
};

/// The reference vector [p_d; w_R; v_d; w_d; a_d; alpha_d] of a Cartesian sample.
template <class S>
[[nodiscard]] Vector<S, 18> operational_space_reference(const CartesianSample<S>& s) noexcept {
  Vector<S, 18> r;
  r << s.pose.p, rotation_log(s.pose.R), s.velocity, s.acceleration;
  return r;
}

template <class ScalarT, int N, class Model>
requires TaskAccelerationPlant<Model> &&(Model::kInputs == N) class OperationalSpace
    : public DiscreteController<OperationalSpace<ScalarT, N, Model>, ScalarT, 2 * N, 18, N> {
  using Base = DiscreteController<OperationalSpace, ScalarT, 2 * N, 18, N>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Vec = Vector<Scalar, N>;
  using Vec6 = Vector<Scalar, 6>;
  using Mat6 = SquareMatrix<Scalar, 6>;
  using Measurement = Vector<Scalar, 2 * N>;  ///< [q, q']
  using Reference = Vector<Scalar, 18>;       ///< [p_d; w_R; v_d; w_d; a_d; alpha_d]
  using Command = Vec;
  using Gains = OperationalSpaceGains<Scalar, N>;

  OperationalSpace(const Gains& gains, Scalar sample_time, const Model& model) noexcept
      : Base(sample_time, gains.validate().ok && valid_sample_time(sample_time)),
        gains_(gains),
        model_(model) {
    this->reset();
  }

  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  /// The task inertia of the last step (damped near singularities).
  [[nodiscard]] const Mat6& task_inertia() const noexcept { return lambda_; }
  /// The last step found J M^-1 J^T near singular and damped its inverse.
  [[nodiscard]] bool singular() const noexcept { return singular_; }

 private:
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar /*dt*/) noexcept {
    const Vec q = y.template head<N>(), qd = y.template tail<N>();
    const TaskError<Scalar, N> te = task_error(model_, q, qd, r);
    const Matrix<Scalar, 6, N>& J = te.frame.jacobian;
    const Vec6 a_star =
        r.template tail<6>() + gains_.kd.cwiseProduct(te.e_dot) + gains_.kp.cwiseProduct(te.e);

    // A = J M^-1 J^T and its damped inverse Lambda.
    const Eigen::LDLT<SquareMatrix<Scalar, N>> m_ldlt(model_.mass_matrix(q));
    const Matrix<Scalar, N, 6> m_inv_jt = m_ldlt.solve(J.transpose());
    Mat6 a = J * m_inv_jt;
    const Scalar tv = a.template topLeftCorner<3, 3>().trace();
    const Scalar tw = a.template bottomRightCorner<3, 3>().trace();
    const Scalar s = tv > Scalar(0) && tw > Scalar(0) ? std::sqrt(tv / tw) : Scalar(1);
    Vec6 d;
    d << Scalar(1), Scalar(1), Scalar(1), s, s, s;
    a = d.asDiagonal() * a * d.asDiagonal();
    a = Scalar(0.5) * (a + a.transpose()).eval();
    const Eigen::SelfAdjointEigenSolver<Mat6> es(a);
    const Vec6 mu = es.eigenvalues().cwiseMax(Scalar(0));
    const Scalar eps = gains_.singular_threshold;
    const Scalar floor = eps * eps * mu.maxCoeff();
    Scalar damping2 = Scalar(0);
    singular_ = !(mu.minCoeff() >= floor);
    if (singular_) {
      const Scalar ratio = floor > Scalar(0) ? mu.minCoeff() / floor : Scalar(0);
      damping2 = floor * floor * (Scalar(1) - ratio * ratio);
    }
    const Vec6 inv = mu.unaryExpr([damping2](Scalar m) {
      const Scalar d = m * m + damping2;
      return d > Scalar(0) ? m / d : Scalar(0);
    });
    lambda_ = d.asDiagonal() *
              (es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose()) *
              d.asDiagonal();

    const Vec6 F = lambda_ * (a_star - model_.task_bias_acceleration(q, qd));
    Command u = J.transpose() * F + model_.bias(q, qd);
    u += null_space_projection(J, m_inv_jt, gains_.posture_torque(q, qd),
                               [&](const Vec6& v) { return Vec6(lambda_ * v); });
    return this->finite_and_limited(u, gains_.u_max, Fault::solver);
  }

  Gains gains_;
  Model model_;
  Mat6 lambda_ = Mat6::Zero();
  bool singular_ = false;
};

}  // namespace rtmanip
