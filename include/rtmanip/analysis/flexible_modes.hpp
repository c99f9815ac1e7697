#pragma once
// Modal analysis and gain design for the flexible one-link arm (seed paper 000). Design
// time only; header-only, fixed-size, nothing throws.
//
//   natural_frequencies(M, K)         K v = omega^2 M v (generalised symmetric eigenproblem)
//   clamped_frequencies(link, q*)     the elastic coordinates with the hub held (the
//                                     paper's experiment, Tables 2-5)
//   free_frequencies(link, q*)        hub free with its inertia J_h (includes the pendulum
//                                     mode, or a rigid-body mode when g = 0)
//   dominant_pole_pid(xi1, xi2, ...)  PID gains that give the rigid link of eq. (23) the
//                                     closed-loop poles of eqs. (24)-(26)
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "rtmanip/models/flexible_link.hpp"

namespace rtmanip {

template <class Scalar, int N>
struct NaturalFrequencies {
  Vector<Scalar, N> omega = Vector<Scalar, N>::Zero();         ///< rad/s, ascending
  Matrix<Scalar, N, N> shapes = Matrix<Scalar, N, N>::Zero();  ///< columns: M-normalised v
  bool ok = false;
  const char* error = nullptr;
  [[nodiscard]] Vector<Scalar, N> hertz() const noexcept {
    return omega / (Scalar(2) * Scalar(3.14159265358979323846));
  }
};

/// Solves K v = omega^2 M v for symmetric K and symmetric positive definite M. Eigenvalues
/// omega^2 slightly below zero from rounding (|omega^2| <= 1e-9 max omega^2) are reported as
/// omega = 0; clearly negative ones (an unstable equilibrium) make ok = false.
template <class Scalar, int N>
[[nodiscard]] NaturalFrequencies<Scalar, N> natural_frequencies(
    const Matrix<Scalar, N, N>& m, const Matrix<Scalar, N, N>& k) noexcept {
  NaturalFrequencies<Scalar, N> out;
  const Matrix<Scalar, N, N> ms = Scalar(0.5) * (m + m.transpose());
  const Matrix<Scalar, N, N> ks = Scalar(0.5) * (k + k.transpose());
  Eigen::GeneralizedSelfAdjointEigenSolver<Matrix<Scalar, N, N>> es(ks, ms);
  if (es.info() != Eigen::Success) {
    out.error = "natural_frequencies: eigen solver failed (M not positive definite?)";
    return out;
  }
  const Vector<Scalar, N> w2 = es.eigenvalues();  // ascending
  const Scalar top = std::max(std::abs(w2.maxCoeff()), std::abs(w2.minCoeff()));
  for (int i = 0; i < N; ++i) {
    if (w2(i) < -Scalar(1e-9) * top) {
      out.error = "natural_frequencies: negative omega^2 (unstable equilibrium)";
      return out;
    }
    out.omega(i) = w2(i) > Scalar(0) ? std::sqrt(w2(i)) : Scalar(0);
  }
  out.shapes = es.eigenvectors();
  out.ok = true;
  return out;
}

/// Natural frequencies with the hub clamped at the configuration q* (elastic coordinates
/// only): K_aa v = omega^2 M_aa v. At theta* = 0 without shortening these are the
/// cantilever-with-end-mass frequencies alpha_i^2 sqrt(EI / rho A).
template <int N, class Scalar>
[[nodiscard]] NaturalFrequencies<Scalar, N> clamped_frequencies(
    const FlexibleLink<N, Scalar>& link,
    const typename FlexibleLink<N, Scalar>::Coordinates& q_star) noexcept {
  const SquareMatrix<Scalar, N> m = link.mass_matrix(q_star).template bottomRightCorner<N, N>();
  const SquareMatrix<Scalar, N> k =
      link.stiffness_matrix(q_star).template bottomRightCorner<N, N>();
  return natural_frequencies<Scalar, N>(m, k);
}

/// Natural frequencies of eq. (13) with the hub free (inertia J_h, no torque feedback).
template <int N, class Scalar>
[[nodiscard]] NaturalFrequencies<Scalar, N + 1> free_frequencies(
    const FlexibleLink<N, Scalar>& link,
    const typename FlexibleLink<N, Scalar>::Coordinates& q_star) noexcept {
  return natural_frequencies<Scalar, N + 1>(link.mass_matrix(q_star),
                                            link.stiffness_matrix(q_star));
}

/// PID gains for the rigid link 1 / (xi1 s^2 + xi2) (eq. 23) with the ideal PID
/// u = Kp e + Ki int e - Kd theta'. The closed loop xi1 s^3 + Kd s^2 + (xi2 + Kp) s + Ki
/// then equals xi1 (s + omega0)(s^2 + 2 zeta omega0 s + omega0^2), the poles of
/// eqs. (24)-(26):
///   Kd = xi1 (2 zeta + 1) omega0,  Kp = xi1 (2 zeta + 1) omega0^2 - xi2,  Ki = xi1 omega0^3.
/// The setpoint weight b and the derivative filter do not move these poles.
template <class Scalar>
struct DominantPoleGains {
  Scalar kp = Scalar(0);
  Scalar ki = Scalar(0);
  Scalar kd = Scalar(0);
  bool ok = false;
  const char* error = nullptr;
};

template <class Scalar>
[[nodiscard]] DominantPoleGains<Scalar> dominant_pole_pid(Scalar xi1, Scalar xi2, Scalar zeta,
                                                          Scalar omega0) noexcept {
  DominantPoleGains<Scalar> g;
  if (!(std::isfinite(xi1) && xi1 > Scalar(0)) || !std::isfinite(xi2)) {
    g.error = "dominant_pole_pid: xi1 must be > 0 and xi2 finite";
    return g;
  }
  if (!(std::isfinite(zeta) && zeta > Scalar(0) && zeta < Scalar(1))) {
    g.error = "dominant_pole_pid: zeta must be in (0, 1)";
    return g;
  }
  if (!(std::isfinite(omega0) && omega0 > Scalar(0))) {
    g.error = "dominant_pole_pid: omega0 must be > 0";
    return g;
  }
  const Scalar c = Scalar(2) * zeta + Scalar(1);
  g.kd = xi1 * c * omega0;
  g.kp = xi1 * c * omega0 * omega0 - xi2;
  g.ki = xi1 * omega0 * omega0 * omega0;
  if (!(g.kp > Scalar(0))) {
    g.error = "dominant_pole_pid: Kp would be <= 0 (omega0 too small for this xi2)";
    return g;
  }
  g.ok = true;
  return g;
}

}  // namespace rtmanip
