#pragma once
// Cartesian impedance control of an N-joint arm's task frame (as franka_ros's
// cartesian_impedance_example_controller, with its null-space posture):
//     e  = pose_error(x(q), x_d) = [p_d - p; log(R_d R^T)]        (core/pose.hpp)
//     e' = [v_d; w_d] - J(q) q'                                     (twist error)
//     F  = K e + D e'
//     tau = J^T F + N^T tau_0 + g(q) [+ C(q, q') q'],
//     tau_0 = K_n (q_n - q) - D_n q',   N^T = I - J^T Lambda J M^-1,
// with Lambda = (J M^-1 J^T)^-1 the task inertia, so that N^T is the dynamically
// consistent null-space projector: N^T tau_0 gives the task frame no acceleration
// (J M^-1 N^T = 0), it only moves the arm's self-motion (a 7-joint arm's elbow) towards
// the posture q_n. K is per axis of [position (N/m); rotation (N m/rad)]. D is per axis
// (N s/m, N m s/rad) where any entry is given; with every entry 0 (the default) it is the
// damping that makes each mode of Lambda e'' + D e' + K e = 0 critically damped for
// zeta = 1 (double diagonalization, Albu-Schaeffer et al., ICRA 2003):
//     D = 2 zeta Lambda^(1/2) (Lambda^(-1/2) K Lambda^(-1/2))^(1/2) Lambda^(1/2),
// from the task inertia at each sample (two symmetric 6 x 6 eigendecompositions). A damping
// from Lambda's diagonal alone would over-damp the light coupled modes of a wrist beyond
// what a 1 ms sample can integrate.
//
// Singular configurations: where the LDLT pivots of J M^-1 J^T fall below 1e-10 of the
// largest, mu I is added to it, mu = 1e-9 (1 + trace / 6), and singular() reports it:
// Lambda stays finite (the damping derived from it too) and the projector degrades
// gracefully instead of blowing up. The law itself (J^T F) needs no inverse.
//
// Measurement [q, q'] (2N); reference [p_d; w_R; v_d; w_d] (12): the target position,
// its rotation as a rotation vector (R_d = exp([w_R]x), rotation_exp), and the target
// twist (base coordinates); cartesian_impedance_reference() packs a CartesianSample
// (core/cartesian_reference.hpp). Command tau (N), clipped to +-u_max where set.
// The model is any TaskSpacePlant (core/concepts.hpp), e.g. SerialArmPlant<N, S> (its tip).
// Invalid gains, a bad dt or a non-finite input hold the last command and raise a fault;
// a non-finite result (the model's solve) holds with Fault::solver. noexcept,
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
#include "rtmanip/core/step_guard.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class Scalar, int N>
struct CartesianImpedanceGains : NullSpacePostureGains<Scalar, N> {
  Vector<Scalar, 6> stiffness = Vector<Scalar, 6>::Zero();  ///< K: N/m (3), N m/rad (3)
  Vector<Scalar, 6> damping = Vector<Scalar, 6>::Zero();    ///< D; all 0: from damping_ratio
  Scalar damping_ratio = Scalar(1);                         ///< zeta, when every damping entry is 0
  bool coriolis = false;  ///< add C(q, q') q' (the model's bias less its gravity)
  Vector<Scalar, N> u_max = Vector<Scalar, N>::Zero();  ///< 0 = no limit on that joint

  [[nodiscard]] Validation validate() const noexcept {
    auto non_negative = [](const auto& v) {
      return v.allFinite() && (v.array() >= Scalar(0)).all();
    };
    return first_failure(
        require(non_negative(stiffness), "stiffness", "must be finite and >= 0"),
        require(non_negative(damping), "damping", "must be finite and >= 0"),
        require(non_negative_finite(damping_ratio), "damping_ratio", "must be finite and >= 0"),
        this->validate_posture(), require(non_negative(u_max), "u_max", "must be finite and >= 0"));
  }
};

/// The reference vector [p_d; w_R; v_d; w_d] of a Cartesian sample (its acceleration is
/// not used by the impedance law).
template <class S>
[[nodiscard]] Vector<S, 12> cartesian_impedance_reference(const CartesianSample<S>& s) noexcept {
  Vector<S, 12> r;
  r << s.pose.p, rotation_log(s.pose.R), s.velocity;
  return r;
}

/// What one step of the impedance law computes before its torque: the task frame and its
/// errors, M^-1 J^T, the task inertia's factorisation (regularised where singular), the
/// damping used and the wrench F = K e + D e'. Shared with the laws built on it
/// (hybrid_force_motion.hpp), which change the wrench before impedance_torque().
template <class S, int N>
struct ImpedanceTerms {
  TaskError<S, N> task;
  Matrix<S, N, 6> m_inv_jt;
  Eigen::LDLT<SquareMatrix<S, 6>> lambda_inv;  ///< of J M^-1 J^T (+ mu I where singular)
  bool singular = false;
  SquareMatrix<S, 6> damping;
  Vector<S, 6> wrench;  ///< F = K e + D e'
};

template <class S, int N, TaskSpacePlant Model>
[[nodiscard]] ImpedanceTerms<S, N> impedance_terms(const Model& model,
                                                   const CartesianImpedanceGains<S, N>& gains,
                                                   const Vector<S, N>& q, const Vector<S, N>& qd,
                                                   const Vector<S, 12>& r) noexcept {
  using Mat6 = SquareMatrix<S, 6>;
  using Vec6 = Vector<S, 6>;
  ImpedanceTerms<S, N> t{task_error(model, q, qd, r), {}, {}, false, {}, {}};
  const Matrix<S, 6, N>& J = t.task.frame.jacobian;

  // The task inertia Lambda = (J M^-1 J^T)^-1, regularised near singularities.
  const Eigen::LDLT<SquareMatrix<S, N>> m_ldlt(model.mass_matrix(q));
  t.m_inv_jt = m_ldlt.solve(J.transpose());
  Mat6 lambda_inv = J * t.m_inv_jt;
  t.lambda_inv.compute(lambda_inv);
  const Vec6 pivots = t.lambda_inv.vectorD();
  t.singular = !(pivots.minCoeff() > S(1e-10) * pivots.cwiseAbs().maxCoeff());
  if (t.singular) {
    lambda_inv.diagonal().array() += S(1e-9) * (S(1) + lambda_inv.trace() / S(6));
    t.lambda_inv.compute(lambda_inv);
  }

  if ((gains.damping.array() > S(0)).any()) {
    t.damping = gains.damping.asDiagonal();
  } else {
    // D = 2 zeta Lambda^(1/2) (Lambda^(-1/2) K Lambda^(-1/2))^(1/2) Lambda^(1/2).
    Mat6 lambda = t.lambda_inv.solve(Mat6::Identity());
    lambda = S(0.5) * (lambda + lambda.transpose()).eval();
    const Eigen::SelfAdjointEigenSolver<Mat6> es(lambda);
    const Vec6 ev = es.eigenvalues().cwiseMax(S(0));
    const Mat6 root =
        es.eigenvectors() * ev.cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
    const Vec6 inv_sqrt = ev.unaryExpr([](S v) { return v > S(0) ? S(1) / std::sqrt(v) : S(0); });
    const Mat6 inv_root = es.eigenvectors() * inv_sqrt.asDiagonal() * es.eigenvectors().transpose();
    Mat6 c = inv_root * gains.stiffness.asDiagonal() * inv_root;
    c = S(0.5) * (c + c.transpose()).eval();
    const Eigen::SelfAdjointEigenSolver<Mat6> ec(c);
    const Mat6 c_root = ec.eigenvectors() *
                        ec.eigenvalues().cwiseMax(S(0)).cwiseSqrt().asDiagonal() *
                        ec.eigenvectors().transpose();
    t.damping = S(2) * gains.damping_ratio * root * c_root * root;
  }
  t.wrench = gains.stiffness.cwiseProduct(t.task.e) + t.damping * t.task.e_dot;
  return t;
}

/// tau = J^T F + g(q) [+ C(q, q') q'] + N^T tau_0 for a wrench F at the task frame.
template <class S, int N, TaskSpacePlant Model>
[[nodiscard]] Vector<S, N> impedance_torque(const Model& model,
                                            const CartesianImpedanceGains<S, N>& gains,
                                            const ImpedanceTerms<S, N>& t, const Vector<S, 6>& F,
                                            const Vector<S, N>& q,
                                            const Vector<S, N>& qd) noexcept {
  using Vec6 = Vector<S, 6>;
  const Matrix<S, 6, N>& J = t.task.frame.jacobian;
  Vector<S, N> u = J.transpose() * F;
  const Vector<S, N> g = model.gravity(q);
  u += g;
  if (gains.coriolis) u += model.bias(q, qd) - g;
  u += null_space_projection(J, t.m_inv_jt, gains.posture_torque(q, qd),
                             [&](const Vec6& v) { return Vec6(t.lambda_inv.solve(v)); });
  return u;
}

template <class ScalarT, int N, class Model>
requires TaskSpacePlant<Model> &&(Model::kInputs == N) class CartesianImpedance
    : public DiscreteController<CartesianImpedance<ScalarT, N, Model>, ScalarT, 2 * N, 12, N> {
  using Base = DiscreteController<CartesianImpedance, ScalarT, 2 * N, 12, N>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Vec = Vector<Scalar, N>;
  using Vec6 = Vector<Scalar, 6>;
  using Measurement = Vector<Scalar, 2 * N>;  ///< [q, q']
  using Reference = Vector<Scalar, 12>;       ///< [p_d; w_R; v_d; w_d]
  using Command = Vec;
  using Gains = CartesianImpedanceGains<Scalar, N>;

  CartesianImpedance(const Gains& gains, Scalar sample_time, const Model& model) noexcept
      : Base(sample_time, gains.validate().ok && valid_sample_time(sample_time)),
        gains_(gains),
        model_(model) {
    this->reset();
  }

  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  /// The task-space damping of the last step (6 x 6).
  [[nodiscard]] const SquareMatrix<Scalar, 6>& damping_used() const noexcept {
    return damping_used_;
  }
  /// The last step found J M^-1 J^T singular and regularised it.
  [[nodiscard]] bool singular() const noexcept { return singular_; }

 private:
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar /*dt*/) noexcept {
    const Vec q = y.template head<N>(), qd = y.template tail<N>();
    const ImpedanceTerms<Scalar, N> t = impedance_terms(model_, gains_, q, qd, r);
    singular_ = t.singular;
    damping_used_ = t.damping;
    return this->finite_and_limited(impedance_torque(model_, gains_, t, t.wrench, q, qd),
                                    gains_.u_max, Fault::solver);
  }

  Gains gains_;
  Model model_;
  SquareMatrix<Scalar, 6> damping_used_ = SquareMatrix<Scalar, 6>::Zero();
  bool singular_ = false;
};

}  // namespace rtmanip
