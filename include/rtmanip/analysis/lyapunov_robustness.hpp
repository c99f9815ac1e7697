#pragma once
// Robust stability of the feedback-linearised error dynamics (seed paper 001, Theorem 4.2
// and condition 1). With the estimated model D_c, P_c in the law (4-7), the error obeys
//     e' = (A_c + H) e + B w,   H = B Delta k,   Delta = I - D^-1 D_c        eq. (4-9), (4-10)
// Theorem 4.2: for a margin a with A_c + a I Hurwitz, P solves
//     (A_c + a I)^T P + P (A_c + a I) + 2 I = 0                              eq. (4-12), errata
// Condition 1 (eq. 4-14, Yedavalli's perturbation bound): write A' + b I = (A_c + a I) + E
// with E = H - (a - b) I. If
//     epsilon = max_ij |E_ij| < 1 / s_max(sym(P_m U))
// (P_m = |P| elementwise, U the 0/1 structure of E, sym(X) = (X + X^T)/2), then every
// eigenvalue of A' = A_c + H has a real part below -b.
// Departures from the printed (4-13)/(4-14): E carries -(a - b) on its diagonal (printed
// "+ (a - b)" on every entry), and U is the structure of E, which includes the diagonal
// when a != b (printed: the structure of H).
//
// The closed form of P: A_c is block-diagonal per joint after a permutation, so P's six
// blocks P1..P6 are diagonal and each joint's 3x3 Lyapunov equation with
//     A_j = [[a, 1, 0], [0, a, 1], [-k1, -k2, a - k3]]
// gives six linear equations (the printed ones are for A_c - a I; these are for A_c + a I):
//     a p1 - k1 p3 = -1,             p1 + 2a p2 - k2 p3 - k1 p5 = 0,
//     p2 + (2a - k3) p3 - k1 p6 = 0,  p2 + a p4 - k2 p5 = -1,
//     p3 + p4 + (2a - k3) p5 - k2 p6 = 0,   p5 + (a - k3) p6 = -1,
// solved symbolically (p_i = n_i / den); den = c0 (c1 c2 - c0) up to sign, with c_i the
// coefficients of the characteristic polynomial of A_j, so it vanishes exactly on the
// Hurwitz boundary.
//
// With integral action (control/feedback_linearization_integral.hpp) the error is
// e = [e0, e1, e2, e3] and the law's v gains k0 e0, so the same derivation gives
//     e' = (A_c + H) e + B w,   H = B Delta [k0 k1 k2 k3],   B = [0; 0; 0; I]
// with the fourth-order A_c; Theorem 4.2 and condition 1 apply unchanged to the 4N-square
// matrices (the integral_* functions below), P from the numerical Lyapunov solve (no
// closed form is derived for the fourth-order blocks).
//
// Design-time code: fixed-size, no exceptions; the numerical Lyapunov solve allocates.
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>

#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/control/feedback_linearization_integral.hpp"
#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip {

/// The closed-form solution of one joint's Lyapunov equation (4-12); P = [[p1 p2 p3],
/// [p2 p4 p5], [p3 p5 p6]]. Valid when A_j is Hurwitz (a below the stability margin).
template <class S>
[[nodiscard]] SquareMatrix<S, 3> lyapunov_joint_closed_form(S k1, S k2, S k3, S a) noexcept {
  const S den =
      (a * a * a - a * a * k3 + a * k2 - k1) *
      (S(8) * a * a * a - S(8) * a * a * k3 + S(2) * a * k2 + S(2) * a * k3 * k3 + k1 - k2 * k3);
  // Numerators generated symbolically and written in Horner form in a.
  const S n1 = a * (a * (a * (a * (-8 * a + 16 * k3) - 4 * (k1 * k1) - 10 * k2 - 10 * (k3 * k3)) +
                         k1 * (2 * k1 * k3 + 5) + 11 * k2 * k3 + 2 * (k3 * k3 * k3)) +
                    k1 * (k1 * (-k2 - 3) - 4 * k3) + k2 * (-2 * k2 - 3 * (k3 * k3))) +
               k1 * (k1 * (k1 + k3) - k2 + (k3 * k3)) + (k2 * k2) * k3;
  const S n2 =
      a * (a * (a * (4 * a + k1 * (2 - 4 * k2) - 8 * k3) + k1 * (3 * k1 + 2 * k2 * k3 - 3 * k3) +
                4 * k2 + 5 * (k3 * k3)) +
           k1 * (-k1 * k3 + k2 * (-k2 - 1) + (k3 * k3) - 1) - 4 * k2 * k3 - (k3 * k3 * k3)) +
      (k1 * k1) * (k2 + 1) + k2 * (k3 * k3);
  const S n3 = a * (a * (a * (-4 * a * k1 + 2 * k1 * k3 - 2) + k1 * (-k2 - 3) + 3 * k3) +
                    k1 * (k1 + k3) - 2 * k2 - (k3 * k3)) -
               k1 + k2 * k3;
  const S n4 =
      a * (a * (a * (a * (-8 * a + 16 * k3) + k2 * (-4 * k2 - 6) - 10 * (k3 * k3) - 4) +
                k1 * (6 * k2 + 5) + k2 * (2 * k2 * k3 + 5 * k3) + k3 * (2 * (k3 * k3) + 8)) +
           k1 * (-3 * k1 - 2 * k2 * k3 - 4 * k3) + k2 * (k2 * (-k2 - 1) - (k3 * k3) - 1) -
           5 * (k3 * k3)) +
      k1 * (k1 * k3 + k2 * (k2 + 1) + (k3 * k3) + 1) + (k3 * k3 * k3);
  const S n5 = a * (a * (a * (a * (4 - 4 * k2) + 2 * k1 + 2 * k2 * k3 - 6 * k3) + k2 * (1 - k2) +
                         2 * (k3 * k3) + 3) -
                    k1 - k2 * k3 - 4 * k3) +
               k1 * (k1 + k3) + (k3 * k3);
  const S n6 = a * (a * (a * (a * (-8 * a + 8 * k3) - 6 * k2 - 2 * (k3 * k3) - 4) + 5 * k1 +
                         3 * k2 * k3 + 2 * k3) -
                    2 * k1 * k3 + k2 * (-k2 - 1) - 3) +
               k1 * (k2 + 1) + k3;
  SquareMatrix<S, 3> p;
  p << n1, n2, n3, n2, n4, n5, n3, n5, n6;
  return p / den;
}

/// Theorem 4.2 in closed form: the (3N x 3N) P with diagonal blocks P1..P6 (eq. 4-12).
template <class S, int N>
[[nodiscard]] SquareMatrix<S, 3 * N> theorem_4_2_closed_form(
    const FeedbackLinearizationGains<S, N>& g, S a) noexcept {
  SquareMatrix<S, 3 * N> p = SquareMatrix<S, 3 * N>::Zero();
  for (int j = 0; j < N; ++j) {
    const SquareMatrix<S, 3> pj = lyapunov_joint_closed_form(g.k1(j), g.k2(j), g.k3(j), a);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p(r * N + j, c * N + j) = pj(r, c);
  }
  return p;
}

namespace detail {
/// P of eq. (4-12) for any error dynamics A_c: lyapunov_continuous(A_c + a I, 2 I).
template <class S, int M>
[[nodiscard]] LyapunovResult<S, M> shifted_lyapunov(const SquareMatrix<S, M>& a_c, S a) {
  const SquareMatrix<S, M> shifted = a_c + a * SquareMatrix<S, M>::Identity();
  return lyapunov_continuous<S, M>(shifted, S(2) * SquareMatrix<S, M>::Identity());
}
}  // namespace detail

/// Theorem 4.2 numerically: lyapunov_continuous(A_c + a I, 2 I) (eq. 4-12).
template <class S, int N>
[[nodiscard]] LyapunovResult<S, 3 * N> theorem_4_2_numeric(
    const FeedbackLinearizationGains<S, N>& g, S a) {
  return detail::shifted_lyapunov<S, 3 * N>(closed_loop_matrix(g), a);
}

/// Delta = I - D^-1 D_c (eq. 4-8), by an LU solve.
template <class S, int N>
[[nodiscard]] SquareMatrix<S, N> inertia_mismatch(const SquareMatrix<S, N>& d,
                                                  const SquareMatrix<S, N>& d_c) noexcept {
  return SquareMatrix<S, N>::Identity() - d.partialPivLu().solve(d_c);
}

/// Delta at configuration q for a true and an estimated model (D of eq. 2-4 depends on q).
template <ThirdOrderManipulatorModel Model>
[[nodiscard]] SquareMatrix<typename Model::Scalar, Model::kDof> inertia_mismatch_at(
    const Model& truth, const Model& estimate,
    const Vector<typename Model::Scalar, Model::kDof>& q) noexcept {
  using V = Vector<typename Model::Scalar, Model::kDof>;
  const V zero = V::Zero();
  return inertia_mismatch<typename Model::Scalar, Model::kDof>(
      truth.third_order_terms(q, zero, zero).d, estimate.third_order_terms(q, zero, zero).d);
}

namespace detail {
/// H = B Delta [k_1 ... k_K] for an error state of K blocks of N: zero except the last
/// block row, whose block c is Delta diag(gains[c]).
template <class S, int N, int K>
[[nodiscard]] SquareMatrix<S, K * N> last_row_perturbation(
    const SquareMatrix<S, N>& delta, const std::array<Vector<S, N>, K>& gains) noexcept {
  SquareMatrix<S, K* N> h = SquareMatrix<S, K * N>::Zero();
  for (int c = 0; c < K; ++c)
    h.template block<N, N>((K - 1) * N, c * N) =
        delta * gains[static_cast<std::size_t>(c)].asDiagonal();
  return h;
}
}  // namespace detail

/// H = B Delta k (eq. 4-10): zero except the last block row [Delta k1, Delta k2, Delta k3].
template <class S, int N>
[[nodiscard]] SquareMatrix<S, 3 * N> perturbation_matrix(
    const SquareMatrix<S, N>& delta, const FeedbackLinearizationGains<S, N>& g) noexcept {
  return detail::last_row_perturbation<S, N, 3>(delta, {g.k1, g.k2, g.k3});
}

namespace detail {
/// 1 / s_max(sym(P_m U)) for any size M of the error state.
template <class S, int M>
[[nodiscard]] S condition_1_bound_of(const SquareMatrix<S, M>& p,
                                     const SquareMatrix<S, M>& u) noexcept {
  const SquareMatrix<S, M> pm_u = p.cwiseAbs() * u;
  const SquareMatrix<S, M> sym = S(0.5) * (pm_u + pm_u.transpose());
  // For a symmetric matrix the largest singular value is the largest |eigenvalue|.
  const Eigen::SelfAdjointEigenSolver<SquareMatrix<S, M>> es(sym, Eigen::EigenvaluesOnly);
  const S s = es.eigenvalues().cwiseAbs().maxCoeff();
  return S(1) / s;
}

/// max_ij |H - (a - b) I| for any size M of the error state.
template <class S, int M>
[[nodiscard]] S condition_1_epsilon_of(const SquareMatrix<S, M>& h, S a, S b) noexcept {
  const SquareMatrix<S, M> e = h - (a - b) * SquareMatrix<S, M>::Identity();
  return e.cwiseAbs().maxCoeff();
}

/// The 0/1 structure of E for an error state of K blocks of N whose last block row is
/// Delta times gains: delta_pattern in every column block of the last row, and the
/// diagonal when a != b.
template <class S, int N, int K>
[[nodiscard]] SquareMatrix<S, K * N> last_row_structure(const SquareMatrix<S, N>& delta_pattern,
                                                        bool shifted_diagonal) noexcept {
  SquareMatrix<S, K* N> u = SquareMatrix<S, K * N>::Zero();
  for (int c = 0; c < K; ++c)
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j)
        u((K - 1) * N + i, c * N + j) = delta_pattern(i, j) != S(0) ? S(1) : S(0);
  if (shifted_diagonal) u.diagonal().setOnes();
  return u;
}
}  // namespace detail

/// The 0/1 structure U of E = H - (a - b) I for a Delta whose entries may be non-zero
/// where `delta_pattern` is non-zero (eq. 4-14).
template <class S, int N>
[[nodiscard]] SquareMatrix<S, 3 * N> perturbation_structure(const SquareMatrix<S, N>& delta_pattern,
                                                            bool shifted_diagonal) noexcept {
  return detail::last_row_structure<S, N, 3>(delta_pattern, shifted_diagonal);
}

/// s_max(sym(P_m U)) and the bound 1/s of condition 1 (eq. 4-14).
template <class S, int N>
[[nodiscard]] S condition_1_bound(const SquareMatrix<S, 3 * N>& p,
                                  const SquareMatrix<S, 3 * N>& u) noexcept {
  return detail::condition_1_bound_of<S, 3 * N>(p, u);
}

/// epsilon = max_ij |E_ij|, E = H - (a - b) I (eq. 4-13, corrected sign).
template <class S, int N>
[[nodiscard]] S condition_1_epsilon(const SquareMatrix<S, 3 * N>& h, S a, S b) noexcept {
  return detail::condition_1_epsilon_of<S, 3 * N>(h, a, b);
}

template <class S>
struct Condition1Result {
  S epsilon = S(0);  ///< max_ij |E_ij|
  S bound = S(0);    ///< 1 / s_max(sym(P_m U))
  S a = S(0);        ///< margin of A_c (eig(A_c) < -a)
  S b = S(0);        ///< certified margin of A_c + H (eig < -b) when `holds`
  bool holds = false;
  bool ok = false;  ///< false when A_c + a I is not Hurwitz or b > a
  const char* error = nullptr;
};

/// The largest real part of the eigenvalues of a square matrix.
template <class S, int M>
[[nodiscard]] S max_real_eigenvalue(const SquareMatrix<S, M>& a) noexcept {
  const Eigen::EigenSolver<SquareMatrix<S, M>> es(a, false);
  return es.eigenvalues().real().maxCoeff();
}

namespace detail {
/// Condition 1 for the error dynamics e' = (A_c + H) e of any size M: the margins, A_c + a I
/// Hurwitz, then epsilon against the bound with P = p_of() (called only when A_c passes).
template <class S, int M, class POf>
[[nodiscard]] Condition1Result<S> condition_1_of(const SquareMatrix<S, M>& ac, POf p_of,
                                                 const SquareMatrix<S, M>& h,
                                                 const SquareMatrix<S, M>& structure, S a,
                                                 S b) noexcept {
  Condition1Result<S> r;
  r.a = a;
  r.b = b;
  if (!(a > S(0)) || !(b >= S(0)) || b > a) {
    r.error = "condition_1: needs a > 0 and 0 <= b <= a";
    return r;
  }
  if (!(max_real_eigenvalue<S, M>(ac) < -a)) {
    r.error = "condition_1: A_c + a I is not Hurwitz (a exceeds the stability margin of A_c)";
    return r;
  }
  const SquareMatrix<S, M> p = p_of();
  r.bound = condition_1_bound_of<S, M>(p, structure);
  r.epsilon = condition_1_epsilon_of<S, M>(h, a, b);
  r.holds = r.epsilon < r.bound;
  r.ok = true;
  return r;
}
}  // namespace detail

/// Condition 1 for a given H (one configuration), with P from the closed form.
template <class S, int N>
[[nodiscard]] Condition1Result<S> condition_1(const FeedbackLinearizationGains<S, N>& g,
                                              const SquareMatrix<S, 3 * N>& h,
                                              const SquareMatrix<S, 3 * N>& structure, S a,
                                              S b) noexcept {
  const SquareMatrix<S, 3 * N> ac = closed_loop_matrix(g);
  return detail::condition_1_of<S, 3 * N>(
      ac, [&] { return theorem_4_2_closed_form(g, a); }, h, structure, a, b);
}

/// Largest x in [0, x_max] with holds(x) true, assuming holds is true below a threshold and
/// false above it: a scan with `scan_steps` points, then bisection to `tol`. Returns 0 if
/// holds(0) is false.
template <class S, class Pred>
[[nodiscard]] S largest_true(Pred holds, S x_max, int scan_steps = 200, S tol = S(1e-6)) {
  if (!holds(S(0))) return S(0);
  S lo = S(0);
  S hi = x_max;
  bool found_false = false;
  for (int i = 1; i <= scan_steps; ++i) {
    const S x = x_max * static_cast<S>(i) / static_cast<S>(scan_steps);
    if (holds(x)) {
      lo = x;
    } else {
      hi = x;
      found_false = true;
      break;
    }
  }
  if (!found_false) return x_max;
  while (hi - lo > tol) {
    const S mid = S(0.5) * (lo + hi);
    if (holds(mid))
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

// ----------------------------------------------------------------------------------------
// With integral action: the error e = [e0, e1, e2, e3] (each N), A_c of
// integral_closed_loop_matrix().

/// H = B Delta [k0 k1 k2 k3]: zero except the last block row.
template <class S, int N>
[[nodiscard]] SquareMatrix<S, 4 * N> integral_perturbation_matrix(
    const SquareMatrix<S, N>& delta, const IntegralFeedbackLinearizationGains<S, N>& g) noexcept {
  return detail::last_row_perturbation<S, N, 4>(delta, {g.k0, g.k1, g.k2, g.k3});
}

/// The 0/1 structure U of E = H - (a - b) I (eq. 4-14) for the augmented error.
template <class S, int N>
[[nodiscard]] SquareMatrix<S, 4 * N> integral_perturbation_structure(
    const SquareMatrix<S, N>& delta_pattern, bool shifted_diagonal) noexcept {
  return detail::last_row_structure<S, N, 4>(delta_pattern, shifted_diagonal);
}

/// Theorem 4.2 for the augmented A_c: lyapunov_continuous(A_c + a I, 2 I).
template <class S, int N>
[[nodiscard]] LyapunovResult<S, 4 * N> integral_theorem_4_2(
    const IntegralFeedbackLinearizationGains<S, N>& g, S a) {
  return detail::shifted_lyapunov<S, 4 * N>(integral_closed_loop_matrix(g), a);
}

/// Condition 1 for the augmented error dynamics, for a given H (one configuration) and
/// the P of integral_theorem_4_2 at margin a (solved once by the caller: it allocates).
template <class S, int N>
[[nodiscard]] Condition1Result<S> integral_condition_1(
    const IntegralFeedbackLinearizationGains<S, N>& g, const LyapunovResult<S, 4 * N>& lyapunov,
    const SquareMatrix<S, 4 * N>& h, const SquareMatrix<S, 4 * N>& structure, S a, S b) noexcept {
  if (!lyapunov.ok) {
    Condition1Result<S> r;
    r.a = a;
    r.b = b;
    r.error = lyapunov.error;
    return r;
  }
  const SquareMatrix<S, 4 * N> ac = integral_closed_loop_matrix(g);
  return detail::condition_1_of<S, 4 * N>(
      ac, [&] { return lyapunov.P; }, h, structure, a, b);
}

}  // namespace rtmanip
