#pragma once
// Forward-mode dual numbers a + b eps (eps^2 = 0) for exact first derivatives.
//
// A function written for a generic Scalar and evaluated at x + v eps returns
// f(x) + (df/dx v) eps: the directional derivative to round-off, with no step size to
// choose (unlike finite differences). The serial-arm drive layer runs one pass of RNEA on
// Dual<S> to get d/dt (M(q) q'' + h(q, q')) (include/rtmanip/models/serial_arm_drive.hpp).
//
// The functions the rigid-body algorithms need are defined (arithmetic, sin, cos, tanh,
// sqrt, exp, abs), found by argument-dependent lookup (call them unqualified after
// `using std::sin;` and so on). Eigen::NumTraits is specialised so that fixed-size Eigen
// matrices of duals work (products and sums; no decompositions are needed on duals).
#include <Eigen/Core>

#include <cmath>
#include <type_traits>

namespace rtmanip {

template <class T>
struct Dual {
  static_assert(std::is_floating_point_v<T>, "Dual<T> needs a floating-point T");
  using value_type = T;
  T a;  ///< value
  T b;  ///< derivative (coefficient of eps)

  // Uninitialised like a plain floating-point number (Dual<T>{} is zero), so that
  // fixed-size workspaces of duals cost nothing to construct.
  Dual() noexcept = default;
  // Implicit from a constant (derivative 0), as a literal Scalar(2) must compile.
  constexpr Dual(T value) noexcept : a(value), b(T(0)) {}  // NOLINT(google-explicit-constructor)
  constexpr Dual(T value, T derivative) noexcept : a(value), b(derivative) {}
  // Integer literals (Scalar(0), Scalar(2)) as for a floating-point Scalar.
  template <class I, std::enable_if_t<std::is_integral_v<I>, int> = 0>
  constexpr explicit Dual(I value) noexcept : a(static_cast<T>(value)), b(T(0)) {}
  // Other floating-point literals (Scalar(0.5) with T = float).
  template <class F,
            std::enable_if_t<std::is_floating_point_v<F> && !std::is_same_v<F, T>, int> = 0>
  constexpr explicit Dual(F value) noexcept : a(static_cast<T>(value)), b(T(0)) {}

  constexpr Dual& operator+=(const Dual& o) noexcept {
    a += o.a;
    b += o.b;
    return *this;
  }
  constexpr Dual& operator-=(const Dual& o) noexcept {
    a -= o.a;
    b -= o.b;
    return *this;
  }
  constexpr Dual& operator*=(const Dual& o) noexcept {
    b = b * o.a + a * o.b;
    a *= o.a;
    return *this;
  }
  constexpr Dual& operator/=(const Dual& o) noexcept {
    const T inv = T(1) / o.a;
    a *= inv;
    b = (b - a * o.b) * inv;
    return *this;
  }
};

template <class T>
constexpr Dual<T> operator+(Dual<T> x, const Dual<T>& y) noexcept {
  return x += y;
}
template <class T>
constexpr Dual<T> operator-(Dual<T> x, const Dual<T>& y) noexcept {
  return x -= y;
}
template <class T>
constexpr Dual<T> operator*(Dual<T> x, const Dual<T>& y) noexcept {
  return x *= y;
}
template <class T>
constexpr Dual<T> operator/(Dual<T> x, const Dual<T>& y) noexcept {
  return x /= y;
}
template <class T>
constexpr Dual<T> operator-(const Dual<T>& x) noexcept {
  return Dual<T>(-x.a, -x.b);
}
template <class T>
constexpr Dual<T> operator+(const Dual<T>& x) noexcept {
  return x;
}
// Mixed with the underlying floating-point type.
template <class T>
constexpr Dual<T> operator+(Dual<T> x, T y) noexcept {
  x.a += y;
  return x;
}
template <class T>
constexpr Dual<T> operator+(T y, Dual<T> x) noexcept {
  x.a += y;
  return x;
}
template <class T>
constexpr Dual<T> operator-(Dual<T> x, T y) noexcept {
  x.a -= y;
  return x;
}
template <class T>
constexpr Dual<T> operator-(T y, const Dual<T>& x) noexcept {
  return Dual<T>(y - x.a, -x.b);
}
template <class T>
constexpr Dual<T> operator*(const Dual<T>& x, T y) noexcept {
  return Dual<T>(x.a * y, x.b * y);
}
template <class T>
constexpr Dual<T> operator*(T y, const Dual<T>& x) noexcept {
  return Dual<T>(x.a * y, x.b * y);
}
template <class T>
constexpr Dual<T> operator/(const Dual<T>& x, T y) noexcept {
  return Dual<T>(x.a / y, x.b / y);
}

// Comparisons look at the value only.
template <class T>
constexpr bool operator==(const Dual<T>& x, const Dual<T>& y) noexcept {
  return x.a == y.a && x.b == y.b;
}
template <class T>
constexpr bool operator!=(const Dual<T>& x, const Dual<T>& y) noexcept {
  return !(x == y);
}
template <class T>
constexpr bool operator<(const Dual<T>& x, const Dual<T>& y) noexcept {
  return x.a < y.a;
}
template <class T>
constexpr bool operator>(const Dual<T>& x, const Dual<T>& y) noexcept {
  return x.a > y.a;
}
template <class T>
constexpr bool operator<=(const Dual<T>& x, const Dual<T>& y) noexcept {
  return x.a <= y.a;
}
template <class T>
constexpr bool operator>=(const Dual<T>& x, const Dual<T>& y) noexcept {
  return x.a >= y.a;
}

template <class T>
inline Dual<T> sin(const Dual<T>& x) noexcept {
  return Dual<T>(std::sin(x.a), std::cos(x.a) * x.b);
}
template <class T>
inline Dual<T> cos(const Dual<T>& x) noexcept {
  return Dual<T>(std::cos(x.a), -std::sin(x.a) * x.b);
}
template <class T>
inline Dual<T> tanh(const Dual<T>& x) noexcept {
  const T t = std::tanh(x.a);
  return Dual<T>(t, (T(1) - t * t) * x.b);
}
template <class T>
inline Dual<T> exp(const Dual<T>& x) noexcept {
  const T e = std::exp(x.a);
  return Dual<T>(e, e * x.b);
}
/// sqrt at 0 has an infinite derivative unless the direction is 0 as well.
template <class T>
inline Dual<T> sqrt(const Dual<T>& x) noexcept {
  const T s = std::sqrt(x.a);
  return Dual<T>(s, x.b / (T(2) * s));
}
/// |x| with the derivative sign(x) b (0 at x = 0).
template <class T>
inline Dual<T> abs(const Dual<T>& x) noexcept {
  return x.a < T(0) ? -x : x;
}
template <class T>
inline bool isfinite(const Dual<T>& x) noexcept {
  return std::isfinite(x.a) && std::isfinite(x.b);
}

/// The value part of a dual, or the argument itself for a plain floating-point number.
template <class T>
constexpr T value_of(const Dual<T>& x) noexcept {
  return x.a;
}
template <class T, std::enable_if_t<std::is_floating_point_v<T>, int> = 0>
constexpr T value_of(T x) noexcept {
  return x;
}

}  // namespace rtmanip

namespace Eigen {
template <class T>
struct NumTraits<rtmanip::Dual<T>>;
}  // namespace Eigen

namespace rtmanip {

/// The N x N Jacobian of f: R^N -> R^N at q, exact to round-off, by N forward-mode passes:
/// f takes and returns Eigen::Matrix<Dual<S>, N, 1> (column k: the passes' dual parts with
/// the seed e_k).
template <int N, class S, class F>
[[nodiscard]] Eigen::Matrix<S, N, N> dual_jacobian(F&& f,
                                                   const Eigen::Matrix<S, N, 1>& q) noexcept {
  Eigen::Matrix<S, N, N> J;
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix<Dual<S>, N, 1> qk;
    for (int i = 0; i < N; ++i) qk(i) = Dual<S>(q(i), i == k ? S(1) : S(0));
    const Eigen::Matrix<Dual<S>, N, 1> y = f(qk);
    for (int i = 0; i < N; ++i) J(i, k) = y(i).b;
  }
  return J;
}

}  // namespace rtmanip

namespace Eigen {
template <class T>
struct NumTraits<rtmanip::Dual<T>> : NumTraits<T> {
  using Real = rtmanip::Dual<T>;
  using NonInteger = rtmanip::Dual<T>;
  using Nested = rtmanip::Dual<T>;
  using Literal = rtmanip::Dual<T>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 2,
    AddCost = 2,
    MulCost = 4
  };
};
}  // namespace Eigen
