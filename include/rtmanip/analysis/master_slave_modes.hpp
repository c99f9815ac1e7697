#pragma once
// Modal analysis and design tools for the tendon-driven master-slave pair (seed 002):
// open-loop frequencies (sec. 3.2), the closed loop of eq. (5), the PBH test for the
// uncontrollable mode, the K_p sweep with its limits (eqs. 6-9), the reduced-model gain
// design (eqs. 13-18), the link frequency response (eqs. 10-11) and tendon selection.
//
// Departures from the printed equations (see docs/papers/seed-002-master-slave.md):
//  - eq. (5): the controller (4) adds +K_p b c to the stiffness side,
//      M x'' + (K + K_p b c) x + K_d b c x' = tau_d,  b = [0, a, -1, 0]^T, c = [0, 1, -1, 0];
//    the printed right-hand side "+ b c (K_p x + K_d x')" has the wrong sign.
//  - eq. (13): the printed master mode {u_m2} = b_m [sqrt(J1/Jm), -sqrt(Jm/J1)] does not
//    conserve momentum (J1 u1 + Jm um != 0 unless J1 = Jm). The mode with U^T M U = I is
//    b_m [sqrt(Jm/J1), -sqrt(J1/Jm)] (the slave mode is printed correctly).
//  - eqs. (6)-(9) treat both drives as one rigid body. That is the K_p -> infinity limit only
//    for a = 1. For any a > 0 the true limit keeps th_m = th_s with the constraint torque
//    acting along b: the drives merge into J_eq = Jm + a Js with springs Km and a Ks and the
//    slave link scaled to a J2 (kp_infinity_limit_hz).
//
// Everything here is offline design code (not the real-time path): the fixed-size parts
// do not allocate, and select_tendons() returns std::vectors.
#include <algorithm>
#include <array>
#include <complex>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "rtmanip/core/discretization.hpp"
#include "rtmanip/models/tendon_master_slave.hpp"

namespace rtmanip::master_slave {

template <class S>
using Mat4 = SquareMatrix<S, 4>;
template <class S>
using Vec4 = Vector<S, 4>;

template <class S>
inline constexpr S kTwoPi = S(6.283185307179586476925286766559);

template <class S>
[[nodiscard]] constexpr S to_hz(S omega) noexcept {
  return omega / kTwoPi<S>;
}

// ------------------------------------------------------------------------------------------
// Matrices of eq. (5), x = [th1, thm, ths, th2].

template <class S>
[[nodiscard]] Mat4<S> mass_matrix(const MasterSlaveParams<S>& p) noexcept {
  return Vec4<S>(p.j1, p.jm, p.js, p.j2).asDiagonal();
}

template <class S>
[[nodiscard]] Mat4<S> stiffness_matrix(const MasterSlaveParams<S>& p) noexcept {
  Mat4<S> k = Mat4<S>::Zero();
  k.template block<2, 2>(0, 0) << p.km, -p.km, -p.km, p.km;
  k.template block<2, 2>(2, 2) << p.ks, -p.ks, -p.ks, p.ks;
  return k;
}

template <class S>
[[nodiscard]] Mat4<S> damping_matrix(const MasterSlaveParams<S>& p) noexcept {
  Mat4<S> d = Mat4<S>::Zero();
  d.template block<2, 2>(0, 0) << p.cm, -p.cm, -p.cm, p.cm;
  d.template block<2, 2>(2, 2) << p.cs, -p.cs, -p.cs, p.cs;
  return d;
}

/// b of eq. (5): where the control torque acts (a on the master drive, -1 on the slave).
template <class S>
[[nodiscard]] Vec4<S> control_direction(S alpha) noexcept {
  return Vec4<S>(S(0), alpha, S(-1), S(0));
}
/// c of eq. (5) (as a column): the measured drive difference th_m - th_s.
template <class S>
[[nodiscard]] Vec4<S> measurement_direction() noexcept {
  return Vec4<S>(S(0), S(1), S(-1), S(0));
}

/// K + K_p b c: eq. (5) with the errata's sign.
template <class S>
[[nodiscard]] Mat4<S> closed_loop_stiffness(const MasterSlaveParams<S>& p, S kp, S alpha) noexcept {
  return stiffness_matrix(p) +
         kp * control_direction(alpha) * measurement_direction<S>().transpose();
}
/// D + K_d b c: eq. (5) with the errata's sign.
template <class S>
[[nodiscard]] Mat4<S> closed_loop_damping(const MasterSlaveParams<S>& p, S kd, S alpha) noexcept {
  return damping_matrix(p) + kd * control_direction(alpha) * measurement_direction<S>().transpose();
}

/// The first-order closed-loop matrix of eq. (5): x' = A x for state [x, x'].
template <class S>
[[nodiscard]] SquareMatrix<S, 8> closed_loop_matrix(const MasterSlaveParams<S>& p, S kp, S kd,
                                                    S alpha) noexcept {
  const Vec4<S> minv(S(1) / p.j1, S(1) / p.jm, S(1) / p.js, S(1) / p.j2);
  SquareMatrix<S, 8> a = SquareMatrix<S, 8>::Zero();
  a.template block<4, 4>(0, 4).setIdentity();
  a.template block<4, 4>(4, 0) = -(minv.asDiagonal() * closed_loop_stiffness(p, kp, alpha));
  a.template block<4, 4>(4, 4) = -(minv.asDiagonal() * closed_loop_damping(p, kd, alpha));
  return a;
}

// ------------------------------------------------------------------------------------------
// Open loop (sec. 3.2): lambda_m1 = lambda_s1 = 0 and the two anti-phase modes.

template <class S>
struct OpenLoopModes {
  S lambda_m2;  ///< Km (1/Jm + 1/J1) (rad/s)^2
  S lambda_s2;  ///< Ks (1/Js + 1/J2) (rad/s)^2
  S master_hz;
  S slave_hz;
};

template <class S>
[[nodiscard]] OpenLoopModes<S> open_loop_modes(const MasterSlaveParams<S>& p) noexcept {
  const S lm = p.km * (S(1) / p.jm + S(1) / p.j1);
  const S ls = p.ks * (S(1) / p.js + S(1) / p.j2);
  return {lm, ls, to_hz(std::sqrt(lm)), to_hz(std::sqrt(ls))};
}

namespace detail {
template <class S, int N>
void sort_ascending(Vector<S, N>& v) noexcept {
  std::sort(v.data(), v.data() + N);
}
}  // namespace detail

/// Undamped closed-loop natural frequencies (Hz, ascending) for K_d = 0: the eigenvalues of
/// M^-1 (K + K_p b c). For a > 0 the pencil is symmetrised by T = diag(1, 1, a, a):
/// T (K + K_p b c) is symmetric and T M positive definite, so the eigenvalues are real and
/// non-negative (the closed loop is a chain J1 -Km- Jm -aK_p- aJs -aKs- aJ2).
template <class S>
[[nodiscard]] Vec4<S> undamped_closed_loop_hz(const MasterSlaveParams<S>& p, S kp,
                                              S alpha) noexcept {
  const Mat4<S> kcl = closed_loop_stiffness(p, kp, alpha);
  Vec4<S> lambda;
  if (alpha > S(0)) {
    const Vec4<S> t(S(1), S(1), alpha, alpha);
    const Vec4<S> w = (t.cwiseProduct(Vec4<S>(p.j1, p.jm, p.js, p.j2))).cwiseSqrt().cwiseInverse();
    Mat4<S> sym = w.asDiagonal() * (t.asDiagonal() * kcl) * w.asDiagonal();
    sym = S(0.5) * (sym + sym.transpose()).eval();
    Eigen::SelfAdjointEigenSolver<Mat4<S>> es(sym, Eigen::EigenvaluesOnly);
    lambda = es.eigenvalues();
  } else {
    const Vec4<S> minv(S(1) / p.j1, S(1) / p.jm, S(1) / p.js, S(1) / p.j2);
    const Mat4<S> a = minv.asDiagonal() * kcl;
    Eigen::EigenSolver<Mat4<S>> es(a, false);
    lambda = es.eigenvalues().real();
  }
  Vec4<S> hz;
  for (int i = 0; i < 4; ++i) hz(i) = to_hz(std::sqrt(std::max(lambda(i), S(0))));
  detail::sort_ascending(hz);
  return hz;
}

/// The three roots of lambda [(lambda - g1)(lambda - g2) - g3] = 0 as frequencies (Hz).
template <class S>
[[nodiscard]] Vector<S, 3> three_mass_chain_hz(S g1, S g2, S g3) noexcept {
  const S mean = S(0.5) * (g1 + g2);
  const S half = std::sqrt(S(0.25) * (g1 - g2) * (g1 - g2) + g3);
  return Vector<S, 3>(S(0), to_hz(std::sqrt(std::max(mean - half, S(0)))),
                      to_hz(std::sqrt(mean + half)));
}

/// eq. (6)-(7): both drives joined rigidly (J_ms = Jm + Js): {0, w2', w3'} (Hz). This is the
/// K_p -> infinity limit only for a = 1.
template <class S>
[[nodiscard]] Vector<S, 3> rigid_drives_limit_hz(const MasterSlaveParams<S>& p) noexcept {
  const S jms = p.jm + p.js;
  const S g1 = p.km * (S(1) / jms + S(1) / p.j1);  // eq. (7)
  const S g2 = p.ks * (S(1) / jms + S(1) / p.j2);
  const S g3 = p.km * p.ks / (jms * jms);
  return three_mass_chain_hz(g1, g2, g3);
}

/// eq. (8) p(lambda) for the rigid-drive limit (used to check eq. (9)).
template <class S>
[[nodiscard]] S rigid_drives_characteristic(const MasterSlaveParams<S>& p, S lambda) noexcept {
  const S jms = p.jm + p.js;
  const S g1 = p.km * (S(1) / jms + S(1) / p.j1);
  const S g2 = p.ks * (S(1) / jms + S(1) / p.j2);
  const S g3 = p.km * p.ks / (jms * jms);
  return (lambda - g1) * (lambda - g2) - g3;
}

/// The true K_p -> infinity limit for force-reflection ratio a (derived, not printed): the
/// finite modes keep th_m = th_s, and the constraint torque mu acts along b, so
///   J1 th1'' + Km (th1 - th) = 0,
///   (Jm + a Js) th'' + Km (th - th1) + a Ks (th - th2) = 0,
///   J2 th2'' + Ks (th2 - th) = 0,
/// whose characteristic equation has the form of eq. (7) with J_eq = Jm + a Js,
///   g1 = Km (1/J_eq + 1/J1), g2 = Ks (a/J_eq + 1/J2), g3 = a Km Ks / J_eq^2.
/// For a = 1 it is eq. (7). The fourth frequency goes to infinity.
template <class S>
[[nodiscard]] Vector<S, 3> kp_infinity_limit_hz(const MasterSlaveParams<S>& p, S alpha) noexcept {
  const S jeq = p.jm + alpha * p.js;
  const S g1 = p.km * (S(1) / jeq + S(1) / p.j1);
  const S g2 = p.ks * (alpha / jeq + S(1) / p.j2);
  const S g3 = alpha * p.km * p.ks / (jeq * jeq);
  return three_mass_chain_hz(g1, g2, g3);
}

/// The paper's ordering claim (sec. 3.2 (2)) for a limit {0, w2', w3'}: with f_m2 < f_s2,
/// 0 < w2' < f_m2 < w3' < f_s2.
struct OrderingCheck {
  bool master_below_slave = false;   ///< f_m2 < f_s2 (the design condition)
  bool second_below_master = false;  ///< 0 < w2' < f_m2
  bool third_between = false;        ///< f_m2 < w3' < f_s2
  [[nodiscard]] bool all() const noexcept {
    return master_below_slave && second_below_master && third_between;
  }
};
template <class S>
[[nodiscard]] OrderingCheck check_ordering(const OpenLoopModes<S>& open,
                                           const Vector<S, 3>& limit_hz) noexcept {
  OrderingCheck c;
  c.master_below_slave = open.master_hz < open.slave_hz;
  c.second_below_master = limit_hz(1) > S(0) && limit_hz(1) < open.master_hz;
  c.third_between = limit_hz(2) > open.master_hz && limit_hz(2) < open.slave_hz;
  return c;
}

// ------------------------------------------------------------------------------------------
// Closed-loop modes and the PBH test for the uncontrollable mode of sec. 3.2.

template <class S>
struct ClosedLoopPole {
  std::complex<S> pole;
  S hz = S(0);             ///< |s| / 2 pi
  S damping_ratio = S(0);  ///< -Re(s) / |s| (1 for a real pole)
};

/// The closed-loop poles of eq. (5), one per conjugate pair (Im >= 0), sorted by |s|.
template <class S>
struct ClosedLoopPoles {
  std::array<ClosedLoopPole<S>, 8> pole{};
  int count = 0;
};

template <class S>
[[nodiscard]] ClosedLoopPoles<S> closed_loop_poles(const MasterSlaveParams<S>& p, S kp, S kd,
                                                   S alpha) noexcept {
  Eigen::EigenSolver<SquareMatrix<S, 8>> es(closed_loop_matrix(p, kp, kd, alpha), false);
  const auto ev = es.eigenvalues();
  ClosedLoopPoles<S> out;
  for (int i = 0; i < 8; ++i) {
    const std::complex<S> s = ev(i);
    if (s.imag() < S(0)) continue;
    ClosedLoopPole<S> cp;
    cp.pole = s;
    cp.hz = to_hz(std::abs(s));
    cp.damping_ratio = std::abs(s) > S(0) ? -s.real() / std::abs(s) : S(1);
    out.pole[static_cast<std::size_t>(out.count++)] = cp;
  }
  std::sort(out.pole.begin(), out.pole.begin() + out.count,
            [](const ClosedLoopPole<S>& a, const ClosedLoopPole<S>& b) { return a.hz < b.hz; });
  return out;
}

/// PBH rank test at a pole s of the closed loop. With P(s) = s^2 M + s (D + K_d b c) +
/// (K + K_p b c), the mode is
///   unobservable by the controller when rank [P(s); c] < 4 (its drives move together, so
///     the controller (4), which sees only th_m - th_s and its rate, cannot act on it), and
///   unreachable by the control torque when rank [P(s), b] < 4.
/// Either way no choice of K_p, K_d can move it. Each block is scaled to unit norm and the
/// rank is numerical: sigma_min / sigma_max < rel_tol.
struct PbhResult {
  bool unobservable = false;
  bool unreachable = false;
  double observability_ratio = 1.0;  ///< sigma_min / sigma_max of [P(s); c]
  double reachability_ratio = 1.0;   ///< sigma_min / sigma_max of [P(s), b]
  [[nodiscard]] bool uncontrollable() const noexcept { return unobservable || unreachable; }
};

template <class S>
[[nodiscard]] PbhResult pbh_test(const MasterSlaveParams<S>& p, S kp, S kd, S alpha,
                                 std::complex<S> s, S rel_tol) noexcept {
  using C = std::complex<S>;
  const Mat4<S> m = mass_matrix(p), d = closed_loop_damping(p, kd, alpha),
                k = closed_loop_stiffness(p, kp, alpha);
  const S scale = k.norm() + std::abs(s) * d.norm() + std::norm(s) * m.norm();
  const SquareMatrix<C, 4> ps =
      (s * s * m.template cast<C>() + s * d.template cast<C>() + k.template cast<C>()) / C(scale);
  const Vec4<S> b = control_direction(alpha), c = measurement_direction<S>();
  Matrix<C, 5, 4> obs;
  obs.template topRows<4>() = ps;
  obs.row(4) = (c / c.norm()).template cast<C>().transpose();
  Matrix<C, 4, 5> rea;
  rea.template leftCols<4>() = ps;
  rea.col(4) = (b / b.norm()).template cast<C>();
  const auto so = Eigen::JacobiSVD<Matrix<C, 5, 4>>(obs).singularValues();
  const auto sr = Eigen::JacobiSVD<Matrix<C, 4, 5>>(rea).singularValues();
  PbhResult r;
  r.observability_ratio = static_cast<double>(so(3) / so(0));
  r.reachability_ratio = static_cast<double>(sr(3) / sr(0));
  r.unobservable = so(3) < rel_tol * so(0);
  r.unreachable = sr(3) < rel_tol * sr(0);
  return r;
}

/// The modes of the closed loop that no gain can move (PBH on every distinct pole).
/// Oscillatory ones are listed; the rigid-body mode (s = 0, all bodies together) is always
/// unobservable through c and is reported separately.
template <class S>
struct UncontrollableModes {
  std::array<std::complex<S>, 8> pole{};
  std::array<S, 8> hz{};
  int count = 0;
  bool rigid_body = false;
};

template <class S>
[[nodiscard]] UncontrollableModes<S> uncontrollable_modes(const MasterSlaveParams<S>& p, S kp, S kd,
                                                          S alpha, S rel_tol = S(1e-6)) noexcept {
  const ClosedLoopPoles<S> poles = closed_loop_poles(p, kp, kd, alpha);
  const OpenLoopModes<S> open = open_loop_modes(p);
  // A frequency scale for "zero" and for merging repeated poles.
  const S w_ref = std::sqrt(std::max(open.lambda_m2, open.lambda_s2));
  UncontrollableModes<S> out;
  std::array<std::complex<S>, 8> seen{};
  int n_seen = 0;
  for (int i = 0; i < poles.count; ++i) {
    const std::complex<S> s = poles.pole[static_cast<std::size_t>(i)].pole;
    bool repeated = false;
    for (int j = 0; j < n_seen; ++j)
      if (std::abs(s - seen[static_cast<std::size_t>(j)]) < S(1e-6) * w_ref) repeated = true;
    if (repeated) continue;
    seen[static_cast<std::size_t>(n_seen++)] = s;
    // a rigid-body (Jordan) pair is computed only to ~sqrt(eps) of the frequency scale
    const bool rigid = std::abs(s) < S(10) * std::sqrt(std::numeric_limits<S>::epsilon()) * w_ref;
    // so test it at s = 0 exactly
    const PbhResult r = pbh_test(p, kp, kd, alpha, rigid ? std::complex<S>(S(0)) : s, rel_tol);
    if (!r.uncontrollable()) continue;
    if (rigid) {
      out.rigid_body = true;
    } else if (s.imag() > S(1e-6) * w_ref) {
      out.pole[static_cast<std::size_t>(out.count)] = s;
      out.hz[static_cast<std::size_t>(out.count)] = to_hz(std::abs(s));
      ++out.count;
    }
  }
  return out;
}

// ------------------------------------------------------------------------------------------
// Reduced-model gain design, eqs. (13)-(18).

template <class S>
struct ReducedModel {
  Mat4<S> u = Mat4<S>::Zero();  ///< modal matrix [u1 u2 u3 u4] with U^T M U = I, eq. (13)
  S beta1 = S(0), beta21 = S(0), beta22 = S(0), e = S(0), beta_m = S(0), beta_s = S(0);
  S g = S(0);  ///< modal gain of eq. (17)
};

template <class S>
[[nodiscard]] ReducedModel<S> reduced_model(const MasterSlaveParams<S>& p, S alpha) noexcept {
  ReducedModel<S> r;
  r.beta1 = S(1) / std::sqrt(p.j1 + p.jm + p.js + p.j2);
  r.e = std::sqrt((p.js + p.j2) / (p.j1 + p.jm));
  r.beta21 = r.beta1 * r.e;
  r.beta22 = r.beta1 / r.e;
  r.beta_m = S(1) / std::sqrt(p.jm + p.j1);
  r.beta_s = S(1) / std::sqrt(p.js + p.j2);
  r.u.col(0).setConstant(r.beta1);
  r.u.col(1) << -r.beta21, -r.beta21, r.beta22, r.beta22;
  // {u_m2}: corrected from the printed [sqrt(J1/Jm), -sqrt(Jm/J1)] (see the header comment)
  r.u.col(2) << r.beta_m * std::sqrt(p.jm / p.j1), -r.beta_m * std::sqrt(p.j1 / p.jm), S(0), S(0);
  r.u.col(3) << S(0), S(0), r.beta_s * std::sqrt(p.j2 / p.js), -r.beta_s * std::sqrt(p.js / p.j2);
  // eq. (17): g = (u2^T b)(c u2) with the errata's sign, = a/(J1 + Jm) + 1/(J2 + Js)
  r.g = (alpha * r.beta21 + r.beta22) * (r.beta21 + r.beta22);
  return r;
}

template <class S>
struct PdGainPair {
  S kp = S(0);
  S kd = S(0);
};

/// eq. (18): K_d = 2 zeta_d omega_d / g, K_p = omega_d^2 / g (omega_d in rad/s).
template <class S>
[[nodiscard]] PdGainPair<S> gains_from_modal_gain(S g, S zeta_d, S omega_d) noexcept {
  return {omega_d * omega_d / g, S(2) * zeta_d * omega_d / g};
}

/// Which modal gain eq. (18) uses: eq. (17), or g = 1/(J2 + Js), the reading that
/// reproduces the paper's printed gains of simulation 3 (errata).
enum class GainRule { eq17, slave_only };

template <class S>
[[nodiscard]] S modal_gain(const MasterSlaveParams<S>& p, S alpha, GainRule rule) noexcept {
  return rule == GainRule::eq17 ? reduced_model(p, alpha).g : S(1) / (p.j2 + p.js);
}

template <class S>
[[nodiscard]] PdGainPair<S> design_gains(const MasterSlaveParams<S>& p, S alpha, S zeta_d,
                                         S omega_d, GainRule rule = GainRule::eq17) noexcept {
  return gains_from_modal_gain(modal_gain(p, alpha, rule), zeta_d, omega_d);
}

// ------------------------------------------------------------------------------------------
// Link frequency response, eqs. (10)-(11): th2/th1 with the master link motion as input.

/// eq. (10). The optional tendon damping enters as Km -> Km + cm s, Ks -> Ks + cs s.
template <class S>
[[nodiscard]] std::complex<S> link_transfer(const MasterSlaveParams<S>& p, S kp, S kd, S alpha,
                                            std::complex<S> s) noexcept {
  using C = std::complex<S>;
  const C km = C(p.km) + C(p.cm) * s, ks = C(p.ks) + C(p.cs) * s;
  const C b = C(kd) * s + C(kp);
  const C am = C(p.jm) * s * s + km + C(alpha) * b;
  const C as = C(p.js) * s * s + ks + b;
  const C a2 = C(p.j2) * s * s + ks;
  return km * ks * b / (am * (as * a2 - ks * ks) - C(alpha) * a2 * b * b);
}

/// One pole pair D_i of eq. (11): natural frequency (Hz) and damping ratio.
template <class S>
struct ModePair {
  S hz = S(0);
  S zeta = S(0);
};

/// The three pole pairs D2, D3, D4 of eq. (11), ascending in frequency. Real poles are
/// paired in order of magnitude (an over-damped pair has zeta > 1).
template <class S>
[[nodiscard]] std::array<ModePair<S>, 3> link_tracking_modes(const MasterSlaveParams<S>& p, S kp,
                                                             S kd, S alpha) noexcept {
  // th1 fixed: coordinates [thm, ths, th2]
  SquareMatrix<S, 3> k, d;
  k << p.km + alpha * kp, -alpha * kp, S(0), -kp, p.ks + kp, -p.ks, S(0), -p.ks, p.ks;
  d << p.cm + alpha * kd, -alpha * kd, S(0), -kd, p.cs + kd, -p.cs, S(0), -p.cs, p.cs;
  const Vector<S, 3> minv(S(1) / p.jm, S(1) / p.js, S(1) / p.j2);
  SquareMatrix<S, 6> a = SquareMatrix<S, 6>::Zero();
  a.template block<3, 3>(0, 3).setIdentity();
  a.template block<3, 3>(3, 0) = -(minv.asDiagonal() * k);
  a.template block<3, 3>(3, 3) = -(minv.asDiagonal() * d);
  Eigen::EigenSolver<SquareMatrix<S, 6>> es(a, false);
  const auto ev = es.eigenvalues();
  std::array<ModePair<S>, 3> out{};
  std::array<S, 6> reals{};
  int n_out = 0, n_real = 0;
  const S tiny = S(1e-9) * std::sqrt(a.norm());
  for (int i = 0; i < 6; ++i) {
    const std::complex<S> s = ev(i);
    if (std::abs(s.imag()) <= tiny) {
      reals[static_cast<std::size_t>(n_real++)] = -s.real();
    } else if (s.imag() > S(0) && n_out < 3) {
      out[static_cast<std::size_t>(n_out++)] = {to_hz(std::abs(s)), -s.real() / std::abs(s)};
    }
  }
  std::sort(reals.begin(), reals.begin() + n_real);
  for (int i = 0; i + 1 < n_real && n_out < 3; i += 2) {
    const S r1 = reals[static_cast<std::size_t>(i)], r2 = reals[static_cast<std::size_t>(i + 1)];
    const S w = std::sqrt(std::max(r1 * r2, S(0)));
    out[static_cast<std::size_t>(n_out++)] = {to_hz(w), w > S(0) ? (r1 + r2) / (S(2) * w) : S(1)};
  }
  std::sort(out.begin(), out.begin() + n_out,
            [](const ModePair<S>& x, const ModePair<S>& y) { return x.hz < y.hz; });
  return out;
}

template <class S>
struct FrfSummary {
  S peak_gain = S(0);      ///< max |G(j w)| on the grid
  S peak_hz = S(0);        ///< where it occurs
  S bandwidth_hz = S(0);   ///< first frequency where |20 log10 |G|| reaches 3 dB
  bool left_band = false;  ///< false: the gain stayed within +-3 dB up to f_max
};

/// Scans |G(j 2 pi f)| on a log grid of n points in [f_min, f_max]; the band edge is
/// interpolated linearly in log f between the two grid points around the crossing.
template <class S, class Visitor>
FrfSummary<S> scan_link_frf(const MasterSlaveParams<S>& p, S kp, S kd, S alpha, S f_min, S f_max,
                            int n, Visitor&& visit) {
  FrfSummary<S> out;
  S prev_f = S(0), prev_db = S(0);
  bool have_prev = false;
  for (int i = 0; i < n; ++i) {
    const S f = f_min * std::pow(f_max / f_min, static_cast<S>(i) / static_cast<S>(n - 1));
    const S mag = std::abs(link_transfer(p, kp, kd, alpha, std::complex<S>(S(0), kTwoPi<S> * f)));
    const S db = S(20) * std::log10(mag);
    visit(f, mag, db);
    if (mag > out.peak_gain) {
      out.peak_gain = mag;
      out.peak_hz = f;
    }
    if (!out.left_band && std::abs(db) >= S(3)) {
      out.left_band = true;
      if (have_prev) {
        const S edge = db >= S(3) ? S(3) : S(-3);
        const S w = (edge - prev_db) / (db - prev_db);
        out.bandwidth_hz = std::exp(std::log(prev_f) + w * (std::log(f) - std::log(prev_f)));
      } else {
        out.bandwidth_hz = f;
      }
    }
    prev_f = f;
    prev_db = db;
    have_prev = true;
  }
  if (!out.left_band) out.bandwidth_hz = f_max;
  return out;
}

template <class S>
[[nodiscard]] FrfSummary<S> link_frf_summary(const MasterSlaveParams<S>& p, S kp, S kd, S alpha,
                                             S f_min = S(0.01), S f_max = S(1000), int n = 4000) {
  return scan_link_frf(p, kp, kd, alpha, f_min, f_max, n, [](S, S, S) {});
}

// ------------------------------------------------------------------------------------------
// Tendon selection (sec. 3.2 (1), sec. 4, sec. 5.3).

template <class S>
struct TendonSelectionOptions {
  S alpha = S(0.1);
  S zeta_d = S(1.8);
  S omega_d = S(2) * kTwoPi<S>;  ///< rad/s
  GainRule rule = GainRule::eq17;
  /// Feasible when f_s2 >= (1 + margin) f_m2 for every load case.
  S margin = S(0.1);
};

template <class S>
struct TendonCandidate {
  S km = S(0), ks = S(0);
  S min_frequency_ratio = S(0);  ///< min over load cases of f_s2 / f_m2
  bool feasible = false;
  S kp = S(0), kd = S(0);  ///< eq. (18) gains, designed at the heaviest load case
  /// Dominant-mode separation (sec. 4): min over load cases of w3 / w2 of eq. (11).
  S separation = S(0);
};

template <class S>
struct TendonSelection {
  bool ok = false;
  const char* error = nullptr;
  std::vector<TendonCandidate<S>> candidates;  ///< every pair, catalog order
  std::vector<TendonCandidate<S>> feasible;    ///< feasible pairs, best separation first
};

/// Chooses master and slave tendons from `catalog` (N m/rad) for the slave link inertias
/// `loads` (kg m^2); `base` supplies J1, Jm, Js (its km, ks, j2 are replaced).
template <class S>
[[nodiscard]] TendonSelection<S> select_tendons(const MasterSlaveParams<S>& base,
                                                std::span<const S> catalog,
                                                std::span<const S> loads,
                                                const TendonSelectionOptions<S>& opt) {
  TendonSelection<S> out;
  if (catalog.empty()) {
    out.error = "the tendon catalog is empty";
    return out;
  }
  if (loads.empty()) {
    out.error = "the list of load cases (slave link inertias) is empty";
    return out;
  }
  for (S k : catalog)
    if (!(std::isfinite(k) && k > S(0))) {
      out.error = "every catalog stiffness must be finite and > 0";
      return out;
    }
  for (S j : loads)
    if (!(std::isfinite(j) && j > S(0))) {
      out.error = "every load-case inertia must be finite and > 0";
      return out;
    }
  if (!(std::isfinite(opt.margin) && opt.margin >= S(0))) {
    out.error = "the frequency margin must be finite and >= 0";
    return out;
  }
  if (!(std::isfinite(opt.alpha) && opt.alpha >= S(0))) {
    out.error = "alpha must be finite and >= 0";
    return out;
  }
  if (!(opt.zeta_d > S(0) && opt.omega_d > S(0))) {
    out.error = "zeta_d and omega_d must be > 0";
    return out;
  }
  const S heaviest = *std::max_element(loads.begin(), loads.end());
  for (S km : catalog) {
    for (S ks : catalog) {
      TendonCandidate<S> c;
      c.km = km;
      c.ks = ks;
      MasterSlaveParams<S> p = base;
      p.km = km;
      p.ks = ks;
      p.j2 = heaviest;
      const PdGainPair<S> g = design_gains(p, opt.alpha, opt.zeta_d, opt.omega_d, opt.rule);
      c.kp = g.kp;
      c.kd = g.kd;
      c.min_frequency_ratio = std::numeric_limits<S>::infinity();
      c.separation = std::numeric_limits<S>::infinity();
      for (S j2 : loads) {
        p.j2 = j2;
        const OpenLoopModes<S> ol = open_loop_modes(p);
        c.min_frequency_ratio = std::min(c.min_frequency_ratio, ol.slave_hz / ol.master_hz);
        const auto modes = link_tracking_modes(p, c.kp, c.kd, opt.alpha);
        c.separation = std::min(c.separation, modes[1].hz / modes[0].hz);
      }
      c.feasible = c.min_frequency_ratio >= S(1) + opt.margin;
      out.candidates.push_back(c);
      if (c.feasible) out.feasible.push_back(c);
    }
  }
  std::stable_sort(out.feasible.begin(), out.feasible.end(),
                   [](const TendonCandidate<S>& a, const TendonCandidate<S>& b) {
                     return a.separation > b.separation;
                   });
  out.ok = true;
  if (out.feasible.empty()) out.error = "no catalog pair satisfies f_s2 >= (1 + margin) f_m2";
  return out;
}

// ------------------------------------------------------------------------------------------
// The sampled loop: eq. (4) at sample time h with a zero-order hold (measured rates).

/// A linear wall in contact, for the sampled-loop analysis (stiffness, damping on th2).
template <class S>
struct LinearContact {
  S stiffness = S(0);
  S damping = S(0);
};

/// Spectral radius of x[k+1] = (Phi + Gamma F) x[k]: the plant of eq. (3) discretised
/// exactly (ZOH, c2d_zoh) with u_k = [a, -1]^T (K_p e_k + K_d e_k'), e = th_s - th_m. A value
/// above 1 means the sampled loop diverges; the rigid-body mode (and the fixed mode of
/// sec. 3.2) sit at exactly 1.
template <class S>
[[nodiscard]] S sampled_loop_spectral_radius(const MasterSlaveParams<S>& p, S kp, S kd, S alpha,
                                             S h, const LinearContact<S>& contact = {}) noexcept {
  SquareMatrix<S, 8> a = closed_loop_matrix(p, S(0), S(0), alpha);
  a(7, 3) -= contact.stiffness / p.j2;
  a(7, 7) -= contact.damping / p.j2;
  Matrix<S, 8, 2> b = Matrix<S, 8, 2>::Zero();
  b(5, 0) = S(1) / p.jm;
  b(6, 1) = S(1) / p.js;
  const DiscretePair<S, 8, 2> d = c2d_zoh(a, b, h);
  if (!d.ok) return std::numeric_limits<S>::infinity();
  Matrix<S, 1, 8> e = Matrix<S, 1, 8>::Zero();
  e(1) = -kp;
  e(2) = kp;
  e(5) = -kd;
  e(6) = kd;
  Matrix<S, 2, 8> f;
  f.row(0) = alpha * e;
  f.row(1) = -e;
  Eigen::EigenSolver<SquareMatrix<S, 8>> es(d.Phi + d.Gamma * f, false);
  S r = S(0);
  for (int i = 0; i < 8; ++i) r = std::max(r, std::abs(es.eigenvalues()(i)));
  return r;
}

/// The largest sample time (s) for which the sampled loop does not diverge, by bisection
/// on [h_lo, h_hi] (spectral radius <= 1 + tol at h_lo is assumed). Returns h_hi when the
/// loop is still stable there. tol = 1e-6 because the rigid-body mode is a Jordan pair at
/// z = 1, whose computed modulus is only good to ~sqrt(eps).
template <class S>
[[nodiscard]] S max_stable_sample_time(const MasterSlaveParams<S>& p, S kp, S kd, S alpha,
                                       S h_lo = S(1e-6), S h_hi = S(1e-2),
                                       const LinearContact<S>& contact = {},
                                       S tol = S(1e-6)) noexcept {
  auto stable = [&](S h) {
    return sampled_loop_spectral_radius(p, kp, kd, alpha, h, contact) <= S(1) + tol;
  };
  if (stable(h_hi)) return h_hi;
  for (int i = 0; i < 60; ++i) {
    const S mid = std::sqrt(h_lo * h_hi);
    (stable(mid) ? h_lo : h_hi) = mid;
  }
  return h_lo;
}

// ------------------------------------------------------------------------------------------
// Measuring a residual oscillation from a simulated signal.

struct MeasuredOscillation {
  bool ok = false;
  double hz = 0.0;         ///< (crossings - 1) / (2 (t_last - t_first))
  double amplitude = 0.0;  ///< half the peak-to-peak of the detrended signal
  int crossings = 0;
};

/// Frequency of the oscillation in y(t) for t >= t_from: the least-squares line is removed,
/// then the zero crossings are located by linear interpolation.
[[nodiscard]] inline MeasuredOscillation measure_oscillation(std::span<const double> t,
                                                             std::span<const double> y,
                                                             double t_from) {
  MeasuredOscillation m;
  if (t.size() != y.size() || t.size() < 4) return m;
  std::size_t i0 = 0;
  while (i0 < t.size() && t[i0] < t_from) ++i0;
  const std::size_t n = t.size() - i0;
  if (n < 4) return m;
  double st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t i = i0; i < t.size(); ++i) {
    st += t[i];
    sy += y[i];
    stt += t[i] * t[i];
    sty += t[i] * y[i];
  }
  const double dn = static_cast<double>(n);
  const double slope = (dn * sty - st * sy) / (dn * stt - st * st);
  const double icpt = (sy - slope * st) / dn;
  double lo = 0, hi = 0, first = 0, last = 0, prev = 0;
  for (std::size_t i = i0; i < t.size(); ++i) {
    const double r = y[i] - (icpt + slope * t[i]);
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    if (i > i0 && ((prev < 0.0 && r >= 0.0) || (prev > 0.0 && r <= 0.0))) {
      const double tc = t[i - 1] + (t[i] - t[i - 1]) * prev / (prev - r);
      if (m.crossings == 0) first = tc;
      last = tc;
      ++m.crossings;
    }
    prev = r;
  }
  m.amplitude = 0.5 * (hi - lo);
  if (m.crossings >= 3 && last > first) {
    m.hz = static_cast<double>(m.crossings - 1) / (2.0 * (last - first));
    m.ok = true;
  }
  return m;
}

}  // namespace rtmanip::master_slave
