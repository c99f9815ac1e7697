#pragma once
// Discrete-time tools: the matrix exponential, exact zero-order-hold (ZOH) and Tustin
// (bilinear) discretization of a continuous LTI system, and a discrete LTI system type.
//
//   expm(A)                        scaling and squaring with a diagonal Pade approximant
//   c2d_zoh(A, B, h)               (Phi, Gamma) from expm([[A, B], [0, 0]] h)
//   c2d_zoh_second_order(A21, A22, B2, h)
//                                  the same for A = [0, I; A21, A22], B = [0; B2] by its
//                                  Taylor series, truncated below the unit roundoff
//   c2d_zoh(A, B, C, D, h)         the same with C, D carried over unchanged
//   c2d_tustin(A, B, C, D, h)      bilinear transform s = (2/h)(z-1)/(z+1)
//   DiscreteLti<S, N, M, P>        x[k+1] = Phi x[k] + Gamma u[k], y[k] = C x[k] + D u[k]
//
// Everything is fixed-size and allocation-free; nothing throws. A design function that
// cannot produce a result (invalid h, non-finite matrices, singular I - (h/2) A) returns
// ok = false, a static error message, and NaN-filled matrices.
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip {

namespace detail {

/// Induced 1-norm (largest absolute column sum).
template <class S, int N>
[[nodiscard]] S norm1(const Matrix<S, N, N>& a) noexcept {
  return a.cwiseAbs().colwise().sum().maxCoeff();
}

/// Pade numerator/denominator parts U (odd) and V (even) of degree m in {3, 5, 7, 9}:
///   U = A sum_k b[2k+1] A^(2k),  V = sum_k b[2k] A^(2k)   (Higham 2005, eq. 2.1-2.3).
template <class S, int N, std::size_t L>
void pade_uv_low(const Matrix<S, N, N>& a, const std::array<double, L>& b, Matrix<S, N, N>& u,
                 Matrix<S, N, N>& v) noexcept {
  using Mat = Matrix<S, N, N>;
  const Mat a2 = a * a;
  Mat pow = Mat::Identity();
  Mat odd = static_cast<S>(b[1]) * Mat::Identity();
  v = static_cast<S>(b[0]) * Mat::Identity();
  static_assert(L % 2 == 0, "an odd degree m has m + 1 (even) coefficients");
  for (std::size_t k = 2; k < L; k += 2) {  // even powers A^k, k = 2 .. m - 1
    pow = pow * a2;
    v += static_cast<S>(b[k]) * pow;
    odd += static_cast<S>(b[k + 1]) * pow;
  }
  u.noalias() = a * odd;
}

/// Degree-13 Pade parts with the six-product evaluation of Higham (2005), eq. (2.4)-(2.5).
template <class S, int N>
void pade_uv_13(const Matrix<S, N, N>& a, Matrix<S, N, N>& u, Matrix<S, N, N>& v) noexcept {
  using Mat = Matrix<S, N, N>;
  constexpr std::array<double, 14> b = {64764752532480000.0,
                                        32382376266240000.0,
                                        7771770303897600.0,
                                        1187353796428800.0,
                                        129060195264000.0,
                                        10559470521600.0,
                                        670442572800.0,
                                        33522128640.0,
                                        1323241920.0,
                                        40840800.0,
                                        960960.0,
                                        16380.0,
                                        182.0,
                                        1.0};
  const auto c = [&](int i) { return static_cast<S>(b[static_cast<std::size_t>(i)]); };
  const Mat id = Mat::Identity();
  const Mat a2 = a * a;
  const Mat a4 = a2 * a2;
  const Mat a6 = a4 * a2;
  Mat tmp = c(13) * a6 + c(11) * a4 + c(9) * a2;
  Mat odd = a6 * tmp;
  odd += c(7) * a6 + c(5) * a4 + c(3) * a2 + c(1) * id;
  u.noalias() = a * odd;
  tmp = c(12) * a6 + c(10) * a4 + c(8) * a2;
  v.noalias() = a6 * tmp;
  v += c(6) * a6 + c(4) * a4 + c(2) * a2 + c(0) * id;
}

}  // namespace detail

/// Matrix exponential e^A by scaling and squaring with a diagonal Pade approximant
/// (Higham, "The scaling and squaring method for the matrix exponential revisited",
/// SIAM J. Matrix Anal. Appl. 26(4), 2005, Algorithm 2.3). The degree m and the scaling
/// 2^-s are chosen from the 1-norm so that the backward error is below the unit roundoff:
/// double uses m in {3, 5, 7, 9, 13} with Higham's theta_m; float uses m in {3, 5, 7} with
/// the single-precision theta_m (the same choice as Eigen's MatrixFunctions module).
/// Fixed-size, allocation-free. A non-finite A gives a NaN-filled result.
template <class S, int N>
[[nodiscard]] Matrix<S, N, N> expm(const Matrix<S, N, N>& a) noexcept {
  static_assert(std::is_floating_point_v<S>, "expm needs a floating-point scalar");
  static_assert(N > 0, "expm is for fixed-size square matrices");
  using Mat = Matrix<S, N, N>;
  if (!a.allFinite()) return Mat::Constant(std::numeric_limits<S>::quiet_NaN());
  const S norm = detail::norm1(a);
  Mat u, v;
  int squarings = 0;
  if constexpr (std::is_same_v<S, float>) {
    constexpr std::array<double, 4> b3 = {120.0, 60.0, 12.0, 1.0};
    constexpr std::array<double, 6> b5 = {30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0};
    constexpr std::array<double, 8> b7 = {17297280.0, 8648640.0, 1995840.0, 277200.0,
                                          25200.0,    1512.0,    56.0,      1.0};
    if (norm < 4.258730016922831e-1f) {
      detail::pade_uv_low(a, b3, u, v);
    } else if (norm < 1.880152677804762f) {
      detail::pade_uv_low(a, b5, u, v);
    } else {
      constexpr float theta7 = 3.925724783138660f;
      const float ratio = norm / theta7;
      squarings = ratio > 1.0f ? static_cast<int>(std::ceil(std::log2(ratio))) : 0;
      const Mat as = a * std::ldexp(1.0f, -squarings);
      detail::pade_uv_low(as, b7, u, v);
    }
  } else {
    constexpr std::array<double, 4> b3 = {120.0, 60.0, 12.0, 1.0};
    constexpr std::array<double, 6> b5 = {30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0};
    constexpr std::array<double, 8> b7 = {17297280.0, 8648640.0, 1995840.0, 277200.0,
                                          25200.0,    1512.0,    56.0,      1.0};
    constexpr std::array<double, 10> b9 = {17643225600.0, 8821612800.0, 2075673600.0, 302702400.0,
                                           30270240.0,    2162160.0,    110880.0,     3960.0,
                                           90.0,          1.0};
    const double nd = static_cast<double>(norm);
    if (nd < 1.495585217958292e-2) {
      detail::pade_uv_low(a, b3, u, v);
    } else if (nd < 2.539398330063230e-1) {
      detail::pade_uv_low(a, b5, u, v);
    } else if (nd < 9.504178996162932e-1) {
      detail::pade_uv_low(a, b7, u, v);
    } else if (nd < 2.097847961257068) {
      detail::pade_uv_low(a, b9, u, v);
    } else {
      constexpr double theta13 = 5.371920351148152;
      const double ratio = nd / theta13;
      squarings = ratio > 1.0 ? static_cast<int>(std::ceil(std::log2(ratio))) : 0;
      const Mat as = a * static_cast<S>(std::ldexp(1.0, -squarings));
      detail::pade_uv_13(as, u, v);
    }
  }
  // r_m = (V - U)^-1 (V + U), then square s times.
  const Mat num = v + u;
  const Mat den = v - u;
  Mat e = Eigen::PartialPivLU<Mat>(den).solve(num);
  for (int i = 0; i < squarings; ++i) e = e * e;
  return e;
}

/// A discretized pair x[k+1] = Phi x[k] + Gamma u[k].
template <class S, int N, int M>
struct DiscretePair {
  Matrix<S, N, N> Phi;
  Matrix<S, N, M> Gamma;
  bool ok = true;
  const char* error = nullptr;
};

/// A full discrete state-space model x[k+1] = Phi x[k] + Gamma u[k], y[k] = C x[k] + D u[k].
template <class S, int N, int M, int P>
struct DiscreteStateSpace {
  Matrix<S, N, N> Phi;
  Matrix<S, N, M> Gamma;
  Matrix<S, P, N> C;
  Matrix<S, P, M> D;
  bool ok = true;
  const char* error = nullptr;
};

/// Exact zero-order-hold discretization of x' = A x + B u with sample time h:
///   expm([[A, B], [0, 0]] h) = [[Phi, Gamma], [0, I]],
///   Phi = e^(A h),  Gamma = int_0^h e^(A s) ds B.
/// h must be finite and positive and A, B finite; otherwise ok = false and NaN matrices.
template <class S, int N, int M>
[[nodiscard]] DiscretePair<S, N, M> c2d_zoh(const Matrix<S, N, N>& a, const Matrix<S, N, M>& b,
                                            S h) noexcept {
  DiscretePair<S, N, M> out;
  if (!valid_sample_time(h) || !a.allFinite() || !b.allFinite()) {
    out.Phi.setConstant(std::numeric_limits<S>::quiet_NaN());
    out.Gamma.setConstant(std::numeric_limits<S>::quiet_NaN());
    out.ok = false;
    out.error = "c2d_zoh: the sample time must be finite and positive and A, B finite";
    return out;
  }
  Matrix<S, N + M, N + M> aug = Matrix<S, N + M, N + M>::Zero();
  aug.template topLeftCorner<N, N>() = a * h;
  aug.template topRightCorner<N, M>() = b * h;
  const Matrix<S, N + M, N + M> e = expm(aug);
  out.Phi = e.template topLeftCorner<N, N>();
  out.Gamma = e.template topRightCorner<N, M>();
  if (!out.Phi.allFinite() || !out.Gamma.allFinite()) {
    out.ok = false;
    out.error = "c2d_zoh: the matrix exponential overflowed";
  }
  return out;
}

/// The exact zero-order hold of a second-order (mechanical) system x = [q, q'],
///   x' = A x + B u,  A = [0, I; A21, A22],  B = [0; B2]   (N positions, M inputs),
/// by its Taylor series instead of the (2N + M)-square exponential of c2d_zoh:
///   Psi = sum_(k=0..K) (A h)^k / (k+1)!,  Phi = I + A h Psi,  Gamma = h Psi B,
/// evaluated by Horner's rule with the block structure of A (A X costs 4 N^3 instead of
/// 8 N^3; A is never formed). The truncation leaves the remainder
///   |Psi - Psi_K| <= sum_(k>K) theta^k / (k+1)! <= theta^(K+1) / (K+2)! / (1 - theta/(K+3)),
/// theta = |A h|_1, so |Phi - e^(Ah)| <= theta |Psi - Psi_K| and |Gamma - Gamma_exact| <=
/// h |B| |Psi - Psi_K|; K is the smallest order (at most 30) that makes this bound at most
/// eps |Psi|, using |Psi| >= 2 - (e^theta - 1) / theta (for double, K = 6 at theta = 0.026,
/// 11 at 0.26, 17 at 1), so the result is the exact ZOH to rounding. For theta > 1 the interval
/// is halved s times until theta 2^-s <= 1 and the pair doubled back:
/// Phi(2h) = Phi(h)^2, Gamma(2h) = Gamma(h) + Phi(h) Gamma(h) (exact identities of the
/// ZOH). ok = false with NaN matrices when h is invalid or a block is not finite.
template <class S, int N, int M>
[[nodiscard]] DiscretePair<S, 2 * N, M> c2d_zoh_second_order(const Matrix<S, N, N>& a21,
                                                             const Matrix<S, N, N>& a22,
                                                             const Matrix<S, N, M>& b2,
                                                             S h) noexcept {
  constexpr int NX = 2 * N;
  using Mat = Matrix<S, NX, NX>;
  DiscretePair<S, NX, M> out;
  if (!valid_sample_time(h) || !a21.allFinite() || !a22.allFinite() || !b2.allFinite()) {
    out.Phi.setConstant(std::numeric_limits<S>::quiet_NaN());
    out.Gamma.setConstant(std::numeric_limits<S>::quiet_NaN());
    out.ok = false;
    out.error = "c2d_zoh_second_order: the sample time must be finite and positive and A, B finite";
    return out;
  }
  // theta = |A h|_1: the columns of [A21; 0] ... [I; A22] (h scaled below).
  S col_max = S(0);
  for (int j = 0; j < N; ++j) {
    col_max = std::max(col_max, a21.col(j).cwiseAbs().sum());
    col_max = std::max(col_max, S(1) + a22.col(j).cwiseAbs().sum());
  }
  int halvings = 0;
  S hs = h;
  while (col_max * hs > S(1) && halvings < 60) {
    hs *= S(0.5);
    ++halvings;
  }
  const S theta = col_max * hs;
  // Smallest K with theta^(K+1) / (K+2)! / (1 - theta / (K+3)) <= eps |Psi|.
  const S psi_lower = theta > S(0) ? S(2) - std::expm1(theta) / theta : S(1);
  const S target = std::numeric_limits<S>::epsilon() * psi_lower;
  int order = 1;
  S term = theta * theta / S(6);  // theta^(K+1) / (K+2)! at K = 1
  while (order < 30 && term / (S(1) - theta / static_cast<S>(order + 3)) > target) {
    ++order;
    term *= theta / static_cast<S>(order + 2);
  }
  // Horner: X_K = I, X_k = I + (A h) X_(k+1) / (k + 2), Psi = X_0.
  const Matrix<S, N, N> a21h = a21 * hs, a22h = a22 * hs;
  Mat X = Mat::Identity();
  for (int k = order - 1; k >= 0; --k) {
    const S c = S(1) / static_cast<S>(k + 2);
    Mat Y;
    // (A h) X = [h X_bottom; A21 h X_top + A22 h X_bottom].
    Y.template topRows<N>() = (hs * c) * X.template bottomRows<N>();
    Y.template bottomRows<N>().noalias() = c * (a21h * X.template topRows<N>());
    Y.template bottomRows<N>().noalias() += c * (a22h * X.template bottomRows<N>());
    Y.diagonal().array() += S(1);
    X = Y;
  }
  // Phi = I + (A h) Psi, Gamma = h Psi B = h Psi_(:, N..) B2.
  out.Phi.template topRows<N>() = hs * X.template bottomRows<N>();
  out.Phi.template bottomRows<N>().noalias() = a21h * X.template topRows<N>();
  out.Phi.template bottomRows<N>().noalias() += a22h * X.template bottomRows<N>();
  out.Phi.diagonal().array() += S(1);
  out.Gamma.noalias() = hs * (X.template rightCols<N>() * b2);
  for (int i = 0; i < halvings; ++i) {
    const Matrix<S, NX, M> g = out.Gamma + out.Phi * out.Gamma;
    out.Gamma = g;
    const Mat p = out.Phi * out.Phi;
    out.Phi = p;
  }
  if (!out.Phi.allFinite() || !out.Gamma.allFinite()) {
    out.ok = false;
    out.error = "c2d_zoh_second_order: the series overflowed";
  }
  return out;
}

/// ZOH discretization of the full model; C and D are unchanged by a zero-order hold.
template <class S, int N, int M, int P>
[[nodiscard]] DiscreteStateSpace<S, N, M, P> c2d_zoh(const Matrix<S, N, N>& a,
                                                     const Matrix<S, N, M>& b,
                                                     const Matrix<S, P, N>& c,
                                                     const Matrix<S, P, M>& d, S h) noexcept {
  const DiscretePair<S, N, M> pair = c2d_zoh(a, b, h);
  DiscreteStateSpace<S, N, M, P> out;
  out.Phi = pair.Phi;
  out.Gamma = pair.Gamma;
  out.C = c;
  out.D = d;
  out.ok = pair.ok;
  out.error = pair.error;
  return out;
}

/// Tustin (bilinear, trapezoidal) discretization. With alpha = h/2 and W = I - alpha A:
///   Phi   = W^-1 (I + alpha A)
///   Gamma = h W^-1 B
///   Cd    = C W^-1
///   Dd    = D + alpha C W^-1 B
/// so that Cd (zI - Phi)^-1 Gamma + Dd equals H(s) = C (sI - A)^-1 B + D exactly at
/// s = (2/h)(z - 1)/(z + 1) (the generalized-bilinear form with alpha = 1/2).
/// The discrete state is not the sampled continuous state: with x[k] the trapezoidal-rule
/// state, w[k] = W x[k] - alpha B u[k] (so x[k] = W^-1 (w[k] + alpha B u[k])).
/// ok = false if h is invalid, a matrix is non-finite, or W is singular (an eigenvalue of
/// A at 2/h).
template <class S, int N, int M, int P>
[[nodiscard]] DiscreteStateSpace<S, N, M, P> c2d_tustin(const Matrix<S, N, N>& a,
                                                        const Matrix<S, N, M>& b,
                                                        const Matrix<S, P, N>& c,
                                                        const Matrix<S, P, M>& d, S h) noexcept {
  using Mat = Matrix<S, N, N>;
  DiscreteStateSpace<S, N, M, P> out;
  const auto fail = [&](const char* msg) {
    const S nan = std::numeric_limits<S>::quiet_NaN();
    out.Phi.setConstant(nan);
    out.Gamma.setConstant(nan);
    out.C.setConstant(nan);
    out.D.setConstant(nan);
    out.ok = false;
    out.error = msg;
    return out;
  };
  if (!valid_sample_time(h) || !a.allFinite() || !b.allFinite() || !c.allFinite() ||
      !d.allFinite()) {
    return fail("c2d_tustin: the sample time must be finite and positive and A, B, C, D finite");
  }
  const S alpha = h / S(2);
  const Mat w = Mat::Identity() - alpha * a;
  const Eigen::FullPivLU<Mat> lu(w);
  if (!lu.isInvertible()) {
    return fail("c2d_tustin: I - (h/2) A is singular (A has an eigenvalue at 2/h)");
  }
  out.Phi = lu.solve(Mat(Mat::Identity() + alpha * a));
  out.Gamma = lu.solve(Matrix<S, N, M>(h * b));
  // C W^-1 = (W^-T C^T)^T
  out.C = Eigen::FullPivLU<Mat>(w.transpose()).solve(Matrix<S, N, P>(c.transpose())).transpose();
  const Matrix<S, N, M> winv_b = lu.solve(b);
  out.D = d + alpha * (c * winv_b);
  return out;
}

/// A discrete LTI system x[k+1] = Phi x[k] + Gamma u[k], y[k] = C x[k] + D u[k].
/// step(u) returns y[k] (computed from the current state and u) and then advances the
/// state. Fixed-size, allocation-free, noexcept. A non-finite input holds the last output,
/// leaves the state untouched and raises Fault::non_finite_input.
template <class ScalarT, int N, int M, int P = N>
class DiscreteLti {
 public:
  using Scalar = ScalarT;
  static constexpr int kStates = N;
  static constexpr int kInputs = M;
  static constexpr int kOutputs = P;
  using State = Vector<Scalar, N>;
  using Input = Vector<Scalar, M>;
  using Output = Vector<Scalar, P>;
  using MatPhi = Matrix<Scalar, N, N>;
  using MatGamma = Matrix<Scalar, N, M>;
  using MatC = Matrix<Scalar, P, N>;
  using MatD = Matrix<Scalar, P, M>;

  DiscreteLti(const MatPhi& phi, const MatGamma& gamma, const MatC& c, const MatD& d) noexcept
      : phi_(phi), gamma_(gamma), c_(c), d_(d) {
    reset();
  }
  DiscreteLti(const DiscretePair<Scalar, N, M>& pair, const MatC& c, const MatD& d) noexcept
      : DiscreteLti(pair.Phi, pair.Gamma, c, d) {}
  explicit DiscreteLti(const DiscreteStateSpace<Scalar, N, M, P>& ss) noexcept
      : DiscreteLti(ss.Phi, ss.Gamma, ss.C, ss.D) {}

  /// Zero state, zero last output, faults cleared.
  void reset() noexcept { reset(State::Zero()); }
  /// State x0; the held output is C x0 (the response to a zero input).
  void reset(const State& x0) noexcept {
    x_ = x0;
    y_.noalias() = c_ * x_;
    faults_.clear();
  }

  /// y = C x + D u, then x <- Phi x + Gamma u.
  [[nodiscard]] Output step(const Input& u) noexcept {
    faults_.begin_step();
    if (!u.allFinite()) {
      faults_.hold(Fault::non_finite_input);
      return y_;
    }
    y_.noalias() = c_ * x_;
    y_.noalias() += d_ * u;
    State next;
    next.noalias() = phi_ * x_;
    next.noalias() += gamma_ * u;
    x_ = next;
    return y_;
  }

  [[nodiscard]] const State& state() const noexcept { return x_; }
  [[nodiscard]] const Output& last_output() const noexcept { return y_; }
  [[nodiscard]] const FaultStatus& faults() const noexcept { return faults_; }
  [[nodiscard]] const MatPhi& Phi() const noexcept { return phi_; }
  [[nodiscard]] const MatGamma& Gamma() const noexcept { return gamma_; }
  [[nodiscard]] const MatC& C() const noexcept { return c_; }
  [[nodiscard]] const MatD& D() const noexcept { return d_; }

 private:
  MatPhi phi_;
  MatGamma gamma_;
  MatC c_;
  MatD d_;
  State x_;
  Output y_;
  FaultStatus faults_;
};

}  // namespace rtmanip
