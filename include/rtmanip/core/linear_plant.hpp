#pragma once
// A continuous-time LTI plant x' = A x + B u, y = C x + D u, as a Plant. Used as a test
// plant with closed-form solutions and as the linearised form of the nonlinear models.
#include "rtmanip/core/plant.hpp"

namespace rtmanip {

template <class ScalarT, int N, int M, int P = N>
class LinearPlant : public PlantTypes<ScalarT, N, M, P> {
 public:
  using Base = PlantTypes<ScalarT, N, M, P>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  using MatA = Matrix<Scalar, N, N>;
  using MatB = Matrix<Scalar, N, M>;
  using MatC = Matrix<Scalar, P, N>;
  using MatD = Matrix<Scalar, P, M>;

  LinearPlant(const MatA& a, const MatB& b, const MatC& c, const MatD& d) noexcept
      : a_(a), b_(b), c_(c), d_(d) {}
  LinearPlant(const MatA& a, const MatB& b) noexcept requires(P == N)
      : a_(a), b_(b), c_(MatC::Identity()), d_(MatD::Zero()) {}

  [[nodiscard]] State derivative(Scalar, const State& x, const Input& u) const noexcept {
    return a_ * x + b_ * u;
  }
  /// The output uses no feed-through (the plant concept's output(t, x) has no input).
  [[nodiscard]] Output output(Scalar, const State& x) const noexcept { return c_ * x; }

  [[nodiscard]] const MatA& A() const noexcept { return a_; }
  [[nodiscard]] const MatB& B() const noexcept { return b_; }
  [[nodiscard]] const MatC& C() const noexcept { return c_; }
  [[nodiscard]] const MatD& D() const noexcept { return d_; }

 private:
  MatA a_;
  MatB b_;
  MatC c_;
  MatD d_;
};

}  // namespace rtmanip
