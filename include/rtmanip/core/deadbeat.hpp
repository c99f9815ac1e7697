#pragma once
// Multi-input deadbeat state feedback for a discrete pair x[k+1] = Phi x[k] + Gamma u[k]
// (seed 003, eqs. (5), (6), (11)-(13)).
//
// Deadbeat: u = -K x with every eigenvalue of Phi - Gamma K at the origin, i.e. Phi - Gamma K
// nilpotent. For M inputs the construction goes through the controllability indices
// mu_1..mu_M (Luenberger's canonical form):
//   1. Scan the columns of [Gamma, Phi Gamma, Phi^2 Gamma, ...] in that ("crate") order and
//      keep each column that is linearly independent of those kept before. Input j keeps
//      b_j, Phi b_j, ..., Phi^(mu_j - 1) b_j; sum mu_j = N when the pair is controllable.
//   2. Q = [b_1 ... Phi^(mu_1-1) b_1, b_2 ...] (N x N, invertible); q_j^T is the row of Q^-1
//      that belongs to the last vector of chain j. Then q_j^T Phi^k Gamma = 0 for
//      k < mu_j - 1, and the rows q_j^T Phi^k (k < mu_j) form Luenberger's transformation.
//   3. With G_j = q_j^T Phi^(mu_j - 1) Gamma and H_j = q_j^T Phi^(mu_j), the gain
//      K = G^-1 H turns each chain into a pure shift, so (Phi - Gamma K)^(max mu) = 0: the
//      state reaches the origin in max mu samples (2 for an N-joint arm with 2N states).
//
// Shifted deadbeat (eqs. (11)-(13)): the same construction for Phi - eta I gives
// det(z I - Phi + Gamma K(eta)) = (z - eta)^N. Since (Phi - eta I)^k b_j is a combination of
// Phi^l b_j, l <= k (unit leading term), the chain basis changes by a unit upper-triangular
// factor, so q_j and G do not depend on eta and only H does:
//     H_j(eta) = q_j^T (Phi - eta I)^(mu_j) = sum_k binom(mu_j, k) (-eta)^(mu_j - k) q_j^T Phi^k.
// Hence K(eta) = sum_p eta^p K_p is a matrix polynomial of degree max mu whose coefficients
// are computed once; evaluating K(eta) costs a Horner sweep and no factorisation.
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/LU>

#include "rtmanip/core/types.hpp"

namespace rtmanip {

template <int M>
struct ControllabilityIndices {
  std::array<int, M> mu{};  ///< per input column; 0 if the column adds nothing
  int rank = 0;             ///< sum of mu (= N when controllable)
  int max_index = 0;        ///< max mu: the deadbeat settles in this many samples
  bool controllable = false;
};

/// Default relative tolerance for the independence test: sqrt(eps) (1.5e-8 for double).
template <class S>
[[nodiscard]] S default_independence_tol() noexcept {
  return std::sqrt(std::numeric_limits<S>::epsilon());
}

/// Controllability indices by the crate-order scan. A candidate column is dependent when its
/// component orthogonal to the kept columns (twice-orthogonalised Gram-Schmidt) is below
/// tol times its norm.
template <class S, int N, int M>
[[nodiscard]] ControllabilityIndices<M> controllability_indices(
    const Matrix<S, N, N>& Phi, const Matrix<S, N, M>& Gamma,
    S tol = default_independence_tol<S>()) noexcept {
  ControllabilityIndices<M> ci;
  if (!Phi.allFinite() || !Gamma.allFinite() || !(tol > S(0))) return ci;
  Matrix<S, N, N> basis = Matrix<S, N, N>::Zero();  // orthonormal columns kept so far
  int kept = 0;
  std::array<bool, M> active{};
  active.fill(true);
  Matrix<S, N, M> level = Gamma;  // Phi^k Gamma
  for (int k = 0; k < N && kept < N; ++k) {
    for (int j = 0; j < M; ++j) {
      if (!active[static_cast<std::size_t>(j)]) continue;
      const Vector<S, N> c = level.col(j);
      const S cn = c.norm();
      Vector<S, N> r = c;
      for (int pass = 0; pass < 2; ++pass) {
        for (int i = 0; i < kept; ++i) r -= basis.col(i).dot(r) * basis.col(i);
      }
      const S rn = r.norm();
      if (kept < N && cn > S(0) && rn > tol * cn) {
        basis.col(kept) = r / rn;
        ++kept;
        ++ci.mu[static_cast<std::size_t>(j)];
      } else {
        active[static_cast<std::size_t>(j)] = false;  // the chain of input j ends here
      }
    }
    level = Phi * level;
  }
  ci.rank = kept;
  for (int j = 0; j < M; ++j)
    ci.max_index = std::max(ci.max_index, ci.mu[static_cast<std::size_t>(j)]);
  ci.controllable = kept == N;
  return ci;
}

/// K(eta) = sum_{p=0}^{degree} eta^p coeff[p]: the shifted deadbeat gain for every eta.
template <class S, int N, int M>
struct DeadbeatDesign {
  std::array<Matrix<S, M, N>, N + 1> coeff = zero_coefficients();
  ControllabilityIndices<M> indices;
  int degree = 0;  ///< max controllability index
  bool ok = false;
  const char* error = nullptr;

  [[nodiscard]] static std::array<Matrix<S, M, N>, N + 1> zero_coefficients() noexcept {
    std::array<Matrix<S, M, N>, N + 1> c;
    for (auto& m : c) m.setZero();
    return c;
  }

  /// The gain that puts every eigenvalue of Phi - Gamma K at eta (eq. (11)).
  [[nodiscard]] Matrix<S, M, N> gain(S eta) const noexcept {
    Matrix<S, M, N> k = coeff[static_cast<std::size_t>(degree)];
    for (int p = degree - 1; p >= 0; --p) k = k * eta + coeff[static_cast<std::size_t>(p)];
    return k;
  }
};

namespace detail {
/// Luenberger deadbeat for one pair; coefficients of H(eta) in powers of eta when
/// polynomial = true, or the plain gain in coeff[0] otherwise.
template <class S, int N, int M>
DeadbeatDesign<S, N, M> deadbeat_luenberger(const Matrix<S, N, N>& Phi,
                                            const Matrix<S, N, M>& Gamma, S tol) noexcept {
  DeadbeatDesign<S, N, M> d;
  for (auto& c : d.coeff) c.setZero();
  if (!Phi.allFinite() || !Gamma.allFinite()) {
    d.error = "deadbeat: Phi and Gamma must be finite";
    return d;
  }
  d.indices = controllability_indices(Phi, Gamma, tol);
  if (!d.indices.controllable) {
    d.error = "deadbeat: the pair (Phi, Gamma) is not controllable";
    return d;
  }
  d.degree = d.indices.max_index;
  // Chain basis Q and the position of the last vector of each chain.
  Matrix<S, N, N> Q;
  std::array<int, M> last{};
  int col = 0;
  for (int j = 0; j < M; ++j) {
    Vector<S, N> v = Gamma.col(j);
    for (int k = 0; k < d.indices.mu[static_cast<std::size_t>(j)]; ++k) {
      Q.col(col++) = v;
      v = Phi * v;
    }
    last[static_cast<std::size_t>(j)] = col - 1;
  }
  const Eigen::FullPivLU<Matrix<S, N, N>> lu(Q.transpose());
  if (!lu.isInvertible()) {
    d.error = "deadbeat: the chain basis is singular (ill-conditioned pair)";
    return d;
  }
  // Inputs whose column adds nothing get a zero gain row; the rest form G K_used = H.
  std::array<int, M> used{};
  int m_used = 0;
  for (int j = 0; j < M; ++j)
    if (d.indices.mu[static_cast<std::size_t>(j)] > 0) used[static_cast<std::size_t>(m_used++)] = j;
  Matrix<S, M, M> G = Matrix<S, M, M>::Identity();  // padded with identity rows/cols
  std::array<Matrix<S, M, N>, N + 1> H{};
  for (auto& h : H) h.setZero();
  for (int r = 0; r < m_used; ++r) {
    const int j = used[static_cast<std::size_t>(r)];
    const int mu = d.indices.mu[static_cast<std::size_t>(j)];
    const Vector<S, N> e = Vector<S, N>::Unit(last[static_cast<std::size_t>(j)]);
    const Vector<S, N> q = lu.solve(e);         // row of Q^-1 (as a column)
    Eigen::Matrix<S, 1, N> qk = q.transpose();  // q^T Phi^k
    Eigen::Matrix<S, 1, N> q_mu_minus_1 = qk;
    S binom = S(1);  // binom(mu, k)
    for (int k = 0; k <= mu; ++k) {
      if (k == mu - 1) q_mu_minus_1 = qk;
      // H(eta) gets binom(mu, k) (-1)^(mu-k) eta^(mu-k) q^T Phi^k.
      const int p = mu - k;
      const S sign = (p % 2 == 0) ? S(1) : S(-1);
      H[static_cast<std::size_t>(p)].row(r) = sign * binom * qk;
      binom = binom * static_cast<S>(mu - k) / static_cast<S>(k + 1);
      qk = qk * Phi;
    }
    const Eigen::Matrix<S, 1, M> g = q_mu_minus_1 * Gamma;
    for (int c = 0; c < m_used; ++c) G(r, c) = g(used[static_cast<std::size_t>(c)]);
  }
  const Eigen::FullPivLU<Matrix<S, M, M>> glu(G);
  if (!glu.isInvertible()) {
    d.error = "deadbeat: the interactor matrix G is singular";
    return d;
  }
  for (int p = 0; p <= d.degree; ++p) {
    const Matrix<S, M, N> kc = glu.solve(H[static_cast<std::size_t>(p)]);
    // Row r of the solution belongs to input used[r]; unused inputs keep zero rows.
    for (int r = 0; r < m_used; ++r)
      d.coeff[static_cast<std::size_t>(p)].row(used[static_cast<std::size_t>(r)]) = kc.row(r);
  }
  for (int p = 0; p <= d.degree; ++p) {
    if (!d.coeff[static_cast<std::size_t>(p)].allFinite()) {
      d.error = "deadbeat: the gain is not finite";
      return d;
    }
  }
  d.ok = true;
  return d;
}
}  // namespace detail

/// The shifted deadbeat design K(eta) for all eta at once (eqs. (11)-(13)).
template <class S, int N, int M>
[[nodiscard]] DeadbeatDesign<S, N, M> deadbeat_design(
    const Matrix<S, N, N>& Phi, const Matrix<S, N, M>& Gamma,
    S tol = default_independence_tol<S>()) noexcept {
  return detail::deadbeat_luenberger(Phi, Gamma, tol);
}

template <class S, int N, int M>
struct DeadbeatGain {
  Matrix<S, M, N> K = Matrix<S, M, N>::Zero();
  int steps = 0;  ///< samples to reach the origin: the max controllability index
  bool ok = false;
  const char* error = nullptr;
};

/// Deadbeat gain for a given pole eta by the direct construction on (Phi - eta I, Gamma)
/// (eq. (13)); eta = 0 is the plain deadbeat gain of eq. (6).
template <class S, int N, int M>
[[nodiscard]] DeadbeatGain<S, N, M> deadbeat_gain(const Matrix<S, N, N>& Phi,
                                                  const Matrix<S, N, M>& Gamma, S eta = S(0),
                                                  S tol = default_independence_tol<S>()) noexcept {
  DeadbeatGain<S, N, M> g;
  if (!std::isfinite(eta)) {
    g.error = "deadbeat: eta must be finite";
    return g;
  }
  const Matrix<S, N, N> shifted = Phi - eta * Matrix<S, N, N>::Identity();
  const auto d = detail::deadbeat_luenberger(shifted, Gamma, tol);
  g.ok = d.ok;
  g.error = d.error;
  g.steps = d.degree;
  if (d.ok) g.K = d.gain(S(0));
  return g;
}

}  // namespace rtmanip
