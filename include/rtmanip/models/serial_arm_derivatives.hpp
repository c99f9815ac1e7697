#pragma once
// Analytical derivatives of the serial arm's inverse and forward dynamics:
//
//   rnea_derivatives(model, data, q, qd, qdd)   tau = RNEA(q, qd, qdd) (data.tau) and
//                                               dtau/dq, dtau/dqd (data.dtau_dq, dtau_dv)
//   aba_derivatives(model, data, q, qd, tau)    qdd = FD(q, qd, tau) (data.ddq) and
//                                               dqdd/dq, dqdd/dqd, dqdd/dtau = M^-1
//                                               (data.ddq_dq, ddq_dv, Minv), M (data.M)
//   joint_friction_slope(model, qd)        the diagonal of dtau_f/dqd
//
// Both are the rigid-body and armature terms without friction, as rnea() and aba(). With the
// joint friction tau_f(qd) of the model (viscous qd + coulomb tanh(qd / width), whose
// derivative is diagonal):
//   * inverse dynamics tau = RNEA + tau_f: add joint_friction_slope(model, qd) to the
//     diagonal of dtau_dv;
//   * forward dynamics qdd = FD(q, qd, u - tau_f(qd)) (SerialArmPlant): call
//     aba_derivatives with tau = u - tau_f(qd) and subtract Minv diag(tau_f') from ddq_dv
//     (column j scaled by tau_f'_j), as SerialArmPlant::linearization does.
// Every function is noexcept, allocation-free and templated on N and the scalar (double,
// float). The workspace SerialArmDerivativeData<N, S> extends SerialArmData<N, S> (so the
// other algorithms accept it too).
//
// Method (base coordinates, spatial vectors [linear; angular] at the base origin, as aba()
// and coriolis_matrix() use). Carpentier and Mansard, "Analytical Derivatives of Rigid Body
// Dynamics Algorithms", RSS 2018, differentiate RNEA through the motion of the joint
// subspaces; the closed forms below are those of Singh, Russell and Wensing, "Efficient
// Analytical Derivatives of Rigid-Body Dynamics Using Spatial Vector Algebra", IEEE RA-L
// 7(2), 2022, derived here in this library's notation. With S_j the base-frame motion
// subspace of joint j (it depends on q_1..q_(j-1) only), v_j, a_j the body velocity and
// acceleration (the base accelerates at a_0 = (-g, 0)), x the motion and x* the force cross
// product:
//   v_j = v_(j-1) + S_j qd_j,   Psi'_j = v_(j-1) x S_j  (= dS_j/dt),
//   a_j = a_(j-1) + S_j qdd_j + Psi'_j qd_j,   Psi''_j = a_(j-1) x S_j + v_(j-1) x Psi'_j,
//   f_i = I_i a_i + v_i x* I_i v_i,   F_k = sum_(i >= k) f_i,   tau_k = S_k . F_k.
// Turning joint j moves every body i >= j by the twist S_j: dS_k/dq_j = S_j x S_k (k > j),
// dI_i/dq_j = S_j x* I_i - I_i S_j x, and, from the sums above (Jacobi identity),
//   dv_i/dq_j = S_j x v_i + Psi'_j,   da_i/dq_j = S_j x a_i + Psi''_j - v_i x Psi'_j,
//   dv_i/dqd_j = S_j,                 da_i/dqd_j = 2 Psi'_j - v_i x S_j        (i >= j).
// Hence, with B(I, v) x = 1/2 (v x* I x - I (v x x) + x x* (I v)) the Coriolis factor of
// coriolis_matrix() (Echeandia and Wensing 2021),
//   df_i/dq_j  = S_j x* f_i + I_i Psi''_j + 2 B(I_i, v_i) Psi'_j,
//   df_i/dqd_j = 2 I_i Psi'_j + 2 B(I_i, v_i) S_j,
// and with the composites I^C_k = sum_(i >= k) I_i, B^C_k = sum_(i >= k) B(I_i, v_i) (the
// S_j x* F and S_k x terms cancel in S_k . F_k when k >= j):
//   dtau_k/dq_j  = S_k . (I^C_k Psi''_j + 2 B^C_k Psi'_j)              k >= j,
//                = S_k . (I^C_j Psi''_j + 2 B^C_j Psi'_j + S_j x* F_j)  k < j,
//   dtau_k/dqd_j = 2 S_k . (I^C_k Psi'_j + B^C_k S_j)                  k >= j,
//                = 2 S_k . (I^C_j Psi'_j + B^C_j S_j)                  k < j.
// Rows k >= j are evaluated as (I^C_k S_k) . Psi''_j + 2 (B^C_k^T S_k) . Psi'_j: one pass for
// the body terms, one for the composites, then two 6-vector products per entry (O(N^2)).
//
// Forward dynamics (Carpentier and Mansard, section IV): qdd = FD(q, qd, tau) solves
// RNEA(q, qd, qdd) = tau, so dqdd/dq = -M^-1 dtau/dq, dqdd/dqd = -M^-1 dtau/dqd at that qdd
// and dqdd/dtau = M^-1. aba_derivatives needs M anyway, so it takes qdd from M rather than
// from aba(): the composites of the first pass give M_kj = S_k . I^C_j S_j (k <= j, the
// base-frame CRBA) and the bias tau^0_k = S_k . F^0_k (the forces at qdd = 0); qdd comes
// from a Cholesky factorisation of M + diag(armature) (detail::cholesky_solve). The forces
// at qdd follow without a second pass over the bodies: with da_i = sum_(l <= i) S_l qdd_l,
//   F_k = F^0_k + I^C_k da_(k-1) + sum_(l >= k) (I^C_l S_l) qdd_l,   Psi''_j += da_(j-1) x S_j.
// M^-1 = L^-T L^-1 from the Cholesky factor L (no inverse()), and the two products with M^-1
// are N^3 each. Pinocchio's computeMinverse is an ABA-like O(N^2) pass; at N <= 7 the
// triangular inverse costs N^3/6 and the product N^3/3, less than a second recursion.
// If M is not positive definite every result is NaN.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

#include <cmath>
#include <limits>

#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/models/serial_arm.hpp"

namespace rtmanip {

/// Workspace of the derivative algorithms: SerialArmData (joint transforms, poses, motion
/// subspaces S6, velocities ov, composites Ym/Yh/YI and Bf/BZ, M, tau, ddq) plus the terms
/// and results below. Fixed-size; one per thread of use.
template <int N, class S = double>
struct SerialArmDerivativeData : SerialArmData<N, S> {
  using Vec6 = Vector<S, 6>;
  using JointMatrix = SquareMatrix<S, N>;
  // Base coordinates, per joint: accelerations (gravity included), Psi', Psi'', the forces
  // (composite F_k after the backward pass) and I^C_k S_k.
  std::array<Vec6, N> oa, dS, ddS, of, ICS;
  /// Angular part of B^C_k^T S_k (its linear part is zero).
  std::array<Vector<S, 3>, N> BCtS;
  // Results.
  JointMatrix dtau_dq, dtau_dv;      ///< rnea_derivatives (also filled by aba_derivatives)
  JointMatrix ddq_dq, ddq_dv, Minv;  ///< aba_derivatives
  JointMatrix L;                     ///< Cholesky factor of M + diag(armature) (lower)
};

namespace detail {

/// First pass of the derivative algorithms: kinematics, S_j, v_j, Psi'_j, a_j, Psi''_j, the
/// body forces f_j and the body Coriolis factors, then the composites (leaf to root) of the
/// inertias (Ym, Yh, YI), the Coriolis factors (Bf, BZ) and the forces (of), and I^C_k S_k,
/// B^C_k^T S_k. kAcceleration = false takes qdd = 0.
template <bool kAcceleration, int N, class S>
inline void derivative_pass(const SerialArmTree<N, S>& t, SerialArmDerivativeData<N, S>& d,
                            const Vector<S, N>& q, const Vector<S, N>& qd,
                            const Vector<S, N>& qdd) noexcept {
  using Vec3 = Vector<S, 3>;
  using Mat3 = SquareMatrix<S, 3>;
  using Vec6 = Vector<S, 6>;
  joint_transforms(t, d, q);
  body_poses(t, d);
  motion_subspaces(t, d);
  Vec6 a0;
  a0.template head<3>() = -t.gravity;
  a0.template tail<3>().setZero();
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const auto ei = static_cast<Eigen::Index>(i);
    const Vec6& Si = d.S6[i];
    if (i == 0) {
      d.dS[0].setZero();
      d.ov[0] = Si * qd(ei);
      d.ddS[0] = motion_cross(a0, Si);
      d.oa[0] = a0;
    } else {
      d.dS[i] = motion_cross(d.ov[i - 1], Si);
      d.ddS[i] = motion_cross(d.oa[i - 1], Si) + motion_cross(d.ov[i - 1], d.dS[i]);
      d.ov[i] = d.ov[i - 1] + Si * qd(ei);
      d.oa[i] = d.oa[i - 1] + d.dS[i] * qd(ei);
    }
    if constexpr (kAcceleration) d.oa[i] += Si * qdd(ei);
    S m;
    Vec3 h;
    Mat3 I;
    world_inertia(t, d, i, m, h, I);
    Vec6 mom;
    Vec3 fl, n;
    coriolis_body_term(m, h, I, d.ov[i], fl, n, d.BZ[i]);
    d.Bf[i] = fl;
    mom << fl, n;
    d.of[i] = inertia_times(m, h, I, d.oa[i]) + force_cross(d.ov[i], mom);
    d.Ym[i] = m;
    d.Yh[i] = h;
    d.YI[i] = I;
  }
  for (std::size_t i = static_cast<std::size_t>(N); i-- > 0;) {
    if (i + 1 < static_cast<std::size_t>(N)) {
      d.Ym[i] += d.Ym[i + 1];
      d.Yh[i] += d.Yh[i + 1];
      d.YI[i] += d.YI[i + 1];
      d.Bf[i] += d.Bf[i + 1];
      d.BZ[i] += d.BZ[i + 1];
      d.of[i] += d.of[i + 1];
    }
    const Vec6& Si = d.S6[i];
    d.ICS[i] = inertia_times(d.Ym[i], d.Yh[i], d.YI[i], Si);
    // B^T x = (0, f x x_l + Z^T x_w) for B x = (-f x x_w, Z x_w).
    d.BCtS[i] = d.Bf[i].cross(Vec3(Si.template head<3>())) +
                d.BZ[i].transpose() * Vec3(Si.template tail<3>());
  }
}

/// B^C_k x = (-Bf_k x x_w, BZ_k x_w).
template <int N, class S>
inline Vector<S, 6> composite_coriolis_times(const SerialArmDerivativeData<N, S>& d, std::size_t k,
                                             const Vector<S, 6>& x) noexcept {
  const Vector<S, 3> xw = x.template tail<3>();
  Vector<S, 6> r;
  r.template head<3>() = xw.cross(d.Bf[k]);
  r.template tail<3>() = d.BZ[k] * xw;
  return r;
}

/// dtau/dq and dtau/dqd from the terms of derivative_pass (the closed forms of the header).
template <int N, class S>
inline void assemble_rnea_derivatives(SerialArmDerivativeData<N, S>& d) noexcept {
  using Vec3 = Vector<S, 3>;
  using Vec6 = Vector<S, 6>;
  for (std::size_t j = 0; j < static_cast<std::size_t>(N); ++j) {
    const auto ej = static_cast<Eigen::Index>(j);
    const Vec6& Sj = d.S6[j];
    const Vec6& dSj = d.dS[j];
    const Vec6& ddSj = d.ddS[j];
    const Vec3 dSj_w = dSj.template tail<3>(), Sj_w = Sj.template tail<3>();
    // Rows k >= j.
    for (std::size_t k = j; k < static_cast<std::size_t>(N); ++k) {
      const auto ek = static_cast<Eigen::Index>(k);
      d.dtau_dq(ek, ej) = d.ICS[k].dot(ddSj) + S(2) * d.BCtS[k].dot(dSj_w);
      d.dtau_dv(ek, ej) = S(2) * (d.ICS[k].dot(dSj) + d.BCtS[k].dot(Sj_w));
    }
    if (j == 0) continue;
    // Rows k < j.
    const Vec6 phi = inertia_times(d.Ym[j], d.Yh[j], d.YI[j], ddSj) +
                     S(2) * composite_coriolis_times(d, j, dSj) + force_cross(Sj, d.of[j]);
    const Vec6 theta =
        S(2) * (inertia_times(d.Ym[j], d.Yh[j], d.YI[j], dSj) + composite_coriolis_times(d, j, Sj));
    for (std::size_t k = 0; k < j; ++k) {
      const auto ek = static_cast<Eigen::Index>(k);
      d.dtau_dq(ek, ej) = d.S6[k].dot(phi);
      d.dtau_dv(ek, ej) = d.S6[k].dot(theta);
    }
  }
}

}  // namespace detail

/// tau = RNEA(q, qd, qdd) (data.tau, as rnea()) and its partial derivatives dtau/dq
/// (data.dtau_dq) and dtau/dqd (data.dtau_dv); no friction (add
/// joint_friction_slope(model, qd) to the diagonal of dtau_dv for it). dtau/dqdd is
/// M + diag(armature) (crba()).
template <int N, class S>
void rnea_derivatives(const SerialArmModel<N, S>& model, SerialArmDerivativeData<N, S>& data,
                      const JointVector<N, S>& q, const JointVector<N, S>& qd,
                      const JointVector<N, S>& qdd) noexcept {
  const auto& t = model.tree();
  detail::derivative_pass<true>(t, data, q, qd, qdd);
  for (int k = 0; k < N; ++k)
    data.tau(k) = data.S6[static_cast<std::size_t>(k)].dot(data.of[static_cast<std::size_t>(k)]) +
                  t.armature(k) * qdd(k);
  detail::assemble_rnea_derivatives(data);
}

/// qdd = FD(q, qd, tau) (data.ddq, as aba()), its partial derivatives dqdd/dq (data.ddq_dq),
/// dqdd/dqd (data.ddq_dv) and dqdd/dtau = (M + diag(armature))^-1 (data.Minv), with
/// data.M = M + diag(armature), data.dtau_dq, dtau_dv the RNEA derivatives at (q, qd, qdd)
/// and data.tau = tau. No friction (see the header for including it). NaN everywhere if M is
/// not positive definite.
template <int N, class S>
void aba_derivatives(const SerialArmModel<N, S>& model, SerialArmDerivativeData<N, S>& data,
                     const JointVector<N, S>& q, const JointVector<N, S>& qd,
                     const JointVector<N, S>& tau) noexcept {
  using Vec6 = Vector<S, 6>;
  using JointMatrix = SquareMatrix<S, N>;
  constexpr auto n = static_cast<std::size_t>(N);
  const auto& t = model.tree();
  detail::derivative_pass<false>(t, data, q, qd, qd);
  // M (base-frame CRBA from the composites) and the bias tau^0.
  for (std::size_t j = 0; j < n; ++j) {
    const auto ej = static_cast<Eigen::Index>(j);
    for (std::size_t k = 0; k <= j; ++k) {
      const S mkj = data.S6[k].dot(data.ICS[j]);
      data.M(static_cast<Eigen::Index>(k), ej) = mkj;
      data.M(ej, static_cast<Eigen::Index>(k)) = mkj;
    }
    data.M(ej, ej) += t.armature(ej);
    data.ddq(ej) = tau(ej) - data.S6[j].dot(data.of[j]);
  }
  data.L = data.M;
  if (!detail::cholesky_solve(data.L, data.ddq)) {
    const S nan = std::numeric_limits<S>::quiet_NaN();
    data.ddq.setConstant(nan);
    data.ddq_dq.setConstant(nan);
    data.ddq_dv.setConstant(nan);
    data.Minv.setConstant(nan);
    data.dtau_dq.setConstant(nan);
    data.dtau_dv.setConstant(nan);
    return;
  }
  data.tau = tau;
  // The terms at qdd: a_i += da_i, Psi''_j += da_(j-1) x S_j, F_k as in the header.
  Vec6 da = Vec6::Zero(), suffix = Vec6::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) data.ddS[i] += detail::motion_cross(da, data.S6[i]);
    data.of[i] += detail::inertia_times(data.Ym[i], data.Yh[i], data.YI[i], da);
    da += data.S6[i] * data.ddq(static_cast<Eigen::Index>(i));
    data.oa[i] += da;
  }
  for (std::size_t i = n; i-- > 0;) {
    suffix += data.ICS[i] * data.ddq(static_cast<Eigen::Index>(i));
    data.of[i] += suffix;
  }
  detail::assemble_rnea_derivatives(data);
  // M^-1 = L^-T L^-1: Y = L^-1 by forward substitution (lower triangular), then Y^T Y.
  JointMatrix Y = JointMatrix::Zero();
  for (int j = 0; j < N; ++j) {
    Y(j, j) = S(1) / data.L(j, j);
    for (int i = j + 1; i < N; ++i) {
      S s = S(0);
      for (int k = j; k < i; ++k) s -= data.L(i, k) * Y(k, j);
      Y(i, j) = s / data.L(i, i);
    }
  }
  for (int j = 0; j < N; ++j)
    for (int i = j; i < N; ++i) {
      S s = S(0);
      for (int k = i; k < N; ++k) s += Y(k, i) * Y(k, j);
      data.Minv(i, j) = s;
      data.Minv(j, i) = s;
    }
  data.ddq_dq.noalias() = -data.Minv * data.dtau_dq;
  data.ddq_dv.noalias() = -data.Minv * data.dtau_dv;
}

/// The exact linearization of plant.derivative() about any (x, u), friction included
/// (SerialArmPlant::linearization):
///   A = [0, I; dqdd/dq, dqdd/dqd - M^-1 diag(tau_f'(qd))],  B = [0; M^-1],
/// from aba_derivatives at tau = u - tau_f(qd); f0 = derivative(x, u).
template <int N, class S>
[[nodiscard]] Linearization<SerialArmPlant<N, S>> serial_arm_linearization(
    const SerialArmPlant<N, S>& plant, const Vector<S, 2 * N>& x, const Vector<S, N>& u) noexcept {
  using Joint = Vector<S, N>;
  const SerialArmModel<N, S>& model = plant.model();
  Linearization<SerialArmPlant<N, S>> lin;
  lin.x0 = x;
  lin.u0 = u;
  const Joint q = x.template head<N>();
  const Joint qd = x.template tail<N>();
  SerialArmDerivativeData<N, S> d;
  aba_derivatives(model, d, q, qd, Joint(u - joint_friction(model, qd)));
  const Joint df = joint_friction_slope(model, qd);
  lin.A.template topLeftCorner<N, N>().setZero();
  lin.A.template topRightCorner<N, N>().setIdentity();
  lin.A.template bottomLeftCorner<N, N>() = d.ddq_dq;
  lin.A.template bottomRightCorner<N, N>() = d.ddq_dv - d.Minv * df.asDiagonal();
  lin.B.template topRows<N>().setZero();
  lin.B.template bottomRows<N>() = d.Minv;
  lin.f0.template head<N>() = qd;
  lin.f0.template tail<N>() = d.ddq;
  lin.ok = x.allFinite() && u.allFinite() && lin.A.allFinite() && lin.B.allFinite() &&
           lin.f0.allFinite();
  lin.error = lin.ok ? nullptr
                     : "SerialArmPlant::linearization: the mass matrix is singular or a term is "
                       "not finite at (x, u)";
  return lin;
}

}  // namespace rtmanip
