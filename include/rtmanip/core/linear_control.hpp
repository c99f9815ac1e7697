#pragma once
// Linear-control design tools (design time, not the real-time path; nothing throws):
//
//   linearize(plant, t, x0, u0)      central-difference Jacobians about any point, keeping
//                                    the affine term f0 = f(t, x0, u0)
//   rest_linearization(plant, q, M, dg_dq, damping)
//                                    the exact Jacobians of an arm at rest under its
//                                    holding torque, from M, dg/dq and the damping
//   controllability_matrix(A, B)     [B, AB, ..., A^(N-1) B]  (N x N*M, fixed size)
//   controllability_rank(A, B, tol)  numerical rank from its singular values
//   ackermann(A, B, poles)           SISO pole placement u = -K x (refuses MIMO)
//   lyapunov_continuous(A, Q)        A^T P + P A + Q = 0 for small dense systems
//
// All but lyapunov_continuous are fixed-size and allocation-free.
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <type_traits>

#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip {

// ---------------------------------------------------------------------------------------
// Linearization

/// The affine model x' ~ f0 + A (x - x0) + B (u - u0) of a plant about (x0, u0) at time t.
/// (x0, u0) need not be an equilibrium: f0 = f(t, x0, u0) is kept.
template <Plant P>
struct Linearization {
  using Scalar = typename P::Scalar;
  using State = typename P::State;
  using Input = typename P::Input;
  Matrix<Scalar, P::kStates, P::kStates> A;
  Matrix<Scalar, P::kStates, P::kInputs> B;
  State f0;
  State x0;
  Input u0;
  bool ok = true;
  const char* error = nullptr;

  /// The affine approximation of the derivative at (x, u).
  [[nodiscard]] State derivative(const State& x, const Input& u) const noexcept {
    return f0 + A * (x - x0) + B * (u - u0);
  }
};

/// Default relative step for central differences: 1e-6 for double (near the optimum
/// eps^(1/3) ~ 6e-6, error ~1e-10 relative); for float 1e-6 would be below the rounding
/// level, so float uses eps^(1/3) ~ 4.9e-3.
template <class S>
[[nodiscard]] constexpr S default_rel_step() noexcept {
  if constexpr (std::is_same_v<S, float>) {
    return 4.9e-3f;
  } else {
    return S(1e-6);
  }
}

/// Jacobians A = df/dx and B = df/du of plant.derivative(t, x, u) at (x0, u0) by central
/// differences, column j from (f(z + h_j e_j) - f(z - h_j e_j)) / (2 h_j) with
/// h_j = rel_step * max(1, |z_j|) (rounded so that z_j +- h_j is exact). Works for any
/// Plant. ok = false if the point, the step or a derivative value is not finite.
template <Plant P>
[[nodiscard]] Linearization<P> linearize(
    const P& plant, typename P::Scalar t, const typename P::State& x0, const typename P::Input& u0,
    typename P::Scalar rel_step = default_rel_step<typename P::Scalar>()) noexcept {
  using S = typename P::Scalar;
  using State = typename P::State;
  using Input = typename P::Input;
  Linearization<P> lin;
  lin.x0 = x0;
  lin.u0 = u0;
  lin.A.setZero();
  lin.B.setZero();
  lin.f0.setZero();
  if (!x0.allFinite() || !u0.allFinite() || !is_finite(t) || !is_finite(rel_step) ||
      !(rel_step > S(0))) {
    lin.ok = false;
    lin.error = "linearize: x0, u0, t must be finite and rel_step finite and positive";
    return lin;
  }
  lin.f0 = plant.derivative(t, x0, u0);
  for (int j = 0; j < P::kStates; ++j) {
    State xp = x0, xm = x0;
    const S h = rel_step * std::max(S(1), std::abs(x0(j)));
    xp(j) = x0(j) + h;
    xm(j) = x0(j) - h;
    const S span = xp(j) - xm(j);  // the exactly representable 2 h
    lin.A.col(j) = (plant.derivative(t, xp, u0) - plant.derivative(t, xm, u0)) / span;
  }
  for (int j = 0; j < P::kInputs; ++j) {
    Input up = u0, um = u0;
    const S h = rel_step * std::max(S(1), std::abs(u0(j)));
    up(j) = u0(j) + h;
    um(j) = u0(j) - h;
    const S span = up(j) - um(j);
    lin.B.col(j) = (plant.derivative(t, x0, up) - plant.derivative(t, x0, um)) / span;
  }
  if (!lin.f0.allFinite() || !lin.A.allFinite() || !lin.B.allFinite()) {
    lin.ok = false;
    lin.error = "linearize: the plant derivative is not finite near the operating point";
  }
  return lin;
}

/// The exact linearization of a mechanical plant x = [q, q'], x' = [q', M(q)^-1 (u - h)] with
/// h(q, q') = C(q, q') q' + g(q) + tau_f(q'), at the rest state [q, 0] under its holding input
/// u = g(q) (tau_f(0) = 0): the Coriolis terms are quadratic in q' and the derivative of
/// M^-1 multiplies u - h = 0, so
///     A = [0, I; -M^-1 dg/dq, -M^-1 D],   B = [0; M^-1],   D = d tau_f/dq' at q' = 0.
/// The plant supplies M(q), dg/dq (e.g. by dual numbers) and D; f0 is its own derivative at
/// the point (zero up to round-off at an equilibrium).
template <Plant P, class Joint, class JointMatrix>
[[nodiscard]] Linearization<P> rest_linearization(const P& plant, const Joint& q,
                                                  const JointMatrix& M, const JointMatrix& dg_dq,
                                                  const Joint& damping,
                                                  const typename P::Input& u_hold) noexcept {
  constexpr int N = P::kInputs;
  static_assert(P::kStates == 2 * N, "a mechanical state [q, q']");
  using S = typename P::Scalar;
  Linearization<P> lin;
  lin.x0 << q, Joint::Zero();
  lin.u0 = u_hold;
  lin.A.setZero();
  lin.B.setZero();
  const Eigen::LDLT<JointMatrix> ldlt(M);
  lin.A.template topRightCorner<N, N>().setIdentity();
  lin.A.template bottomLeftCorner<N, N>() = -ldlt.solve(dg_dq);
  lin.A.template bottomRightCorner<N, N>() = -ldlt.solve(JointMatrix(damping.asDiagonal()));
  lin.B.template bottomRows<N>() = ldlt.solve(JointMatrix::Identity());
  lin.f0 = plant.derivative(S(0), lin.x0, lin.u0);
  if (ldlt.info() != Eigen::Success || !lin.A.allFinite() || !lin.B.allFinite() ||
      !lin.f0.allFinite()) {
    lin.ok = false;
    lin.error = "rest_linearization: the mass matrix is singular or a term is not finite at q";
  }
  return lin;
}
// ---------------------------------------------------------------------------------------
// Controllability

/// Kalman controllability matrix [B, AB, A^2 B, ..., A^(N-1) B] (N x N*M).
template <class S, int N, int M>
[[nodiscard]] Matrix<S, N, N * M> controllability_matrix(const Matrix<S, N, N>& a,
                                                         const Matrix<S, N, M>& b) noexcept {
  Matrix<S, N, N * M> wc;
  Matrix<S, N, M> blk = b;
  for (int k = 0; k < N; ++k) {
    wc.template middleCols<M>(k * M) = blk;
    if (k + 1 < N) blk = a * blk;
  }
  return wc;
}

/// Numerical rank of the controllability matrix: the number of its singular values above
/// tol * sigma_max (tol is relative). The default tol = max(N, N*M) * eps is the usual
/// numerical-rank threshold. The pair is controllable when the rank is N.
template <class S, int N, int M>
[[nodiscard]] int controllability_rank(const Matrix<S, N, N>& a, const Matrix<S, N, M>& b,
                                       S tol = static_cast<S>(std::max(N, N* M)) *
                                               std::numeric_limits<S>::epsilon()) noexcept {
  if (!a.allFinite() || !b.allFinite()) return 0;
  const Matrix<S, N, N* M> wc = controllability_matrix(a, b);
  const Eigen::JacobiSVD<Matrix<S, N, N * M>> svd(wc);
  const auto& sv = svd.singularValues();  // sorted decreasingly
  if (!(sv(0) > S(0))) return 0;
  int rank = 0;
  for (int i = 0; i < sv.size(); ++i) {
    if (sv(i) > tol * sv(0)) ++rank;
  }
  return rank;
}

// ---------------------------------------------------------------------------------------
// Pole placement

/// State feedback u = -K x. K is M x N, i.e. 1 x N for the single-input case.
template <class S, int N, int M = 1>
struct AckermannResult {
  Matrix<S, M, N> K = Matrix<S, M, N>::Zero();
  bool ok = false;
  const char* error = nullptr;
};

/// Ackermann's formula for a single-input pair (A, B):
///   K = [0 ... 0 1] Wc^-1 phi(A),   phi(s) = prod_i (s - p_i),
/// so that eig(A - B K) = {p_i}. The poles must be real or come in complex-conjugate pairs
/// (phi then has real coefficients). Refuses M != 1 (use an LQR or a MIMO placement
/// method), an uncontrollable pair, non-finite data and poles that are not closed under
/// conjugation; on refusal K = 0, ok = false and error says why. The formula is
/// ill-conditioned for large N; it is meant for the small SISO designs of the models.
template <class S, int N, int M>
[[nodiscard]] AckermannResult<S, N, M> ackermann(
    const Matrix<S, N, N>& a, const Matrix<S, N, M>& b,
    const std::array<std::complex<S>, static_cast<std::size_t>(N)>& poles) noexcept {
  AckermannResult<S, N, M> res;
  if constexpr (M != 1) {
    (void)a;
    (void)b;
    (void)poles;
    res.error =
        "Ackermann's formula is single-input; this pair has more than one input (M != 1): "
        "use a MIMO design (e.g. LQR) or place the poles through one input column";
    return res;
  } else {
    using Mat = Matrix<S, N, N>;
    using Cx = std::complex<S>;
    if (!a.allFinite() || !b.allFinite()) {
      res.error = "ackermann: A and B must be finite";
      return res;
    }
    S scale = S(1);
    for (const Cx& p : poles) {
      if (!is_finite(p.real()) || !is_finite(p.imag())) {
        res.error = "ackermann: the requested poles must be finite";
        return res;
      }
      scale *= S(1) + std::abs(p);
    }
    if (controllability_rank(a, b) < N) {
      res.error = "ackermann: the pair (A, B) is not controllable; its poles cannot all be placed";
      return res;
    }
    // phi(s) = s^N + c[N-1] s^(N-1) + ... + c[0], expanded in complex arithmetic.
    std::array<Cx, static_cast<std::size_t>(N) + 1> c{};
    c[0] = Cx(1);  // the polynomial "1", degree 0; c[k] is the coefficient of s^k
    for (int i = 0; i < N; ++i) {
      const Cx p = poles[static_cast<std::size_t>(i)];
      for (int k = i + 1; k >= 1; --k) {
        c[static_cast<std::size_t>(k)] =
            c[static_cast<std::size_t>(k - 1)] - p * c[static_cast<std::size_t>(k)];
      }
      c[0] = -p * c[0];
    }
    const S imag_tol = S(100) * static_cast<S>(N) * std::numeric_limits<S>::epsilon() * scale;
    for (const Cx& ck : c) {
      if (std::abs(ck.imag()) > imag_tol) {
        res.error = "ackermann: complex poles must come in conjugate pairs";
        return res;
      }
    }
    // phi(A) by Horner's rule.
    Mat phi = Mat::Identity();
    for (int k = N - 1; k >= 0; --k) {
      phi = phi * a;
      phi.diagonal().array() += c[static_cast<std::size_t>(k)].real();
    }
    // e_N^T Wc^-1 = v^T with Wc^T v = e_N.
    const Mat wc = controllability_matrix(a, b);
    Vector<S, N> e_last = Vector<S, N>::Zero();
    e_last(N - 1) = S(1);
    const Vector<S, N> v = Eigen::FullPivLU<Mat>(wc.transpose()).solve(e_last);
    res.K = v.transpose() * phi;
    if (!res.K.allFinite()) {
      res.K.setZero();
      res.error = "ackermann: the gain is not finite (ill-conditioned controllability matrix)";
      return res;
    }
    res.ok = true;
    return res;
  }
}

// ---------------------------------------------------------------------------------------
// Lyapunov equation

template <class S, int N>
struct LyapunovResult {
  Matrix<S, N, N> P = Matrix<S, N, N>::Zero();
  /// Absolute residual max_ij |(A^T P + P A + Q)_ij| of the returned P.
  S residual = std::numeric_limits<S>::quiet_NaN();
  bool ok = false;
  const char* error = nullptr;
};

/// Solves the continuous Lyapunov equation A^T P + P A + Q = 0 for small dense systems
/// (N up to a few tens) by vectorisation: (I (x) A^T + A^T (x) I) vec(P) = -vec(Q), solved
/// with a full-pivot LU of the N^2 x N^2 Kronecker sum. Design-time only: it uses
/// dynamic-size Eigen matrices internally and therefore allocates. The system is singular
/// when two eigenvalues of A sum to zero (ok = false). For a symmetric Q the solution is
/// symmetrised; for a Hurwitz A and Q > 0, P is symmetric positive definite.
template <class S, int N>
[[nodiscard]] LyapunovResult<S, N> lyapunov_continuous(const Matrix<S, N, N>& a,
                                                       const Matrix<S, N, N>& q) {
  using Dyn = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using DynVec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  LyapunovResult<S, N> res;
  if (!a.allFinite() || !q.allFinite()) {
    res.error = "lyapunov_continuous: A and Q must be finite";
    return res;
  }
  constexpr int n2 = N * N;
  Dyn kron = Dyn::Zero(n2, n2);
  // Row (i, j) of vec (column-major index i + j N) of A^T P + P A:
  //   (A^T P)_ij = sum_k A_ki P_kj,   (P A)_ij = sum_k P_ik A_kj.
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < N; ++i) {
      const int row = i + j * N;
      for (int k = 0; k < N; ++k) {
        kron(row, k + j * N) += a(k, i);
        kron(row, i + k * N) += a(k, j);
      }
    }
  }
  DynVec rhs(n2);
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < N; ++i) rhs(i + j * N) = -q(i, j);
  }
  const Eigen::FullPivLU<Dyn> lu(kron);
  if (!lu.isInvertible()) {
    res.error = "lyapunov_continuous: A^T (+) A is singular (two eigenvalues of A sum to zero)";
    return res;
  }
  const DynVec p = lu.solve(rhs);
  for (int j = 0; j < N; ++j) {
    for (int i = 0; i < N; ++i) res.P(i, j) = p(i + j * N);
  }
  if (q == q.transpose()) {
    const Matrix<S, N, N> sym = S(0.5) * (res.P + res.P.transpose());
    res.P = sym;
  }
  const Matrix<S, N, N> r = a.transpose() * res.P + res.P * a + q;
  res.residual = r.cwiseAbs().maxCoeff();
  if (!res.P.allFinite() || !is_finite(res.residual)) {
    res.error = "lyapunov_continuous: the solution is not finite";
    return res;
  }
  res.ok = true;
  return res;
}

}  // namespace rtmanip
