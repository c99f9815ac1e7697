#pragma once
// Feedback linearisation of seed 001 with integral action. The paper's law (eq. 4-7) has
// none, so a constant model error leaves the static error k1 e1 = D_c^-1 (P - P_c)
// (docs/papers/seed-001-armature-arm.md). Augmenting each joint's error with its integral
//     e0 = ∫ e1 dt,   v = q_d''' + k0 e0 + k1 e1 + k2 e2 + k3 e3,   u = D_c v + P_c
// gives, with an exact model, e1'''' + k3 e1''' + k2 e1'' + k1 e1' + k0 e1 = 0: the fourth-
// order block companion matrix
//     A_c = [[0, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [-k0, -k1, -k2, -k3]]
// in e = [e0, e1, e2, e3], with det(sI - A_c) = prod_j (s^4 + k3 s^3 + k2 s^2 + k1 s + k0).
// Under a constant model error a rest point needs e0' = e1 = 0, so the static error is
// zero (the integral takes up k0 e0 = D_c^-1 (P - P_c)).
//
// Gains by pole placement, as Theorem 4.1 places the third-order ones (eq. 4-4): with the
// four eigenvalues mu_1..mu_4 of each joint,
//     k3 = -sum mu_i,  k2 = sum_{i<j} mu_i mu_j,  k1 = -sum_{i<j<k} mu_i mu_j mu_k,
//     k0 = mu_1 mu_2 mu_3 mu_4.
//
// Anti-windup under the voltage limit (conditional integration): joint j's integral is
// frozen while u_j is clipped and e1_j would drive u_j further into the limit. Since
// du_j/de0_j = (D_c)_jj k0_j > 0 (D_c = L M_c / (N K_T) is positive definite), that is when
// e1_j u_j > 0.
//
// The law itself is the plain controller's (FeedbackLinearizationController::evaluate) with
// the feed-forward jerk q_d''' replaced by q_d''' + k0 e0, so both share one implementation.
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/control/feedback_linearization.hpp"

namespace rtmanip {

/// k0..k3 of the augmented error dynamics, per joint, and the voltage limits.
template <class Scalar, int N>
struct IntegralFeedbackLinearizationGains {
  using Vec = Vector<Scalar, N>;
  // No defaults: integral_gains_from_poles() or integral_gains_with_pole() set them.
  Vec k0 = Vec::Zero();             ///< 1/s^4
  Vec k1 = Vec::Zero();             ///< 1/s^3
  Vec k2 = Vec::Zero();             ///< 1/s^2
  Vec k3 = Vec::Zero();             ///< 1/s
  Vec voltage_limit = Vec::Zero();  ///< V; 0 = no limit on that joint

  /// Finite, and each joint's s^4 + k3 s^3 + k2 s^2 + k1 s + k0 Hurwitz (Routh: all > 0,
  /// k3 k2 > k1, k3 k2 k1 > k1^2 + k3^2 k0).
  [[nodiscard]] Validation validate() const noexcept {
    if (!k0.allFinite() || !k1.allFinite() || !k2.allFinite() || !k3.allFinite())
      return Validation::failure("k0", "gains must be finite");
    if (!voltage_limit.allFinite()) return Validation::failure("voltage_limit", "must be finite");
    for (int j = 0; j < N; ++j) {
      const Scalar a0 = k0(j), a1 = k1(j), a2 = k2(j), a3 = k3(j);
      if (!(a0 > 0 && a1 > 0 && a2 > 0 && a3 > 0 && a3 * a2 > a1 &&
            a3 * a2 * a1 > a1 * a1 + a3 * a3 * a0))
        return Validation::failure(
            "k0", "s^4 + k3 s^3 + k2 s^2 + k1 s + k0 must be Hurwitz per joint (Routh)");
      if (voltage_limit(j) < 0)
        return Validation::failure("voltage_limit", "must be >= 0 (0 = none)");
    }
    return {};
  }
};

template <class Scalar, int N>
struct IntegralGainsFromPolesResult {
  IntegralFeedbackLinearizationGains<Scalar, N> gains;
  bool ok = false;
  const char* error = nullptr;
};

/// The fourth-order counterpart of gains_from_poles (Theorem 4.1): the coefficients of
/// prod_i (s - mu_i). Complex eigenvalues in conjugate pairs, every real part negative.
template <class Scalar, int N>
[[nodiscard]] IntegralGainsFromPolesResult<Scalar, N> integral_gains_from_poles(
    const std::array<std::array<std::complex<Scalar>, 4>, N>& poles) noexcept {
  using C = std::complex<Scalar>;
  IntegralGainsFromPolesResult<Scalar, N> res;
  for (int j = 0; j < N; ++j) {
    const auto& mu = poles[static_cast<std::size_t>(j)];
    Scalar scale = Scalar(0);
    for (const auto& m : mu) {
      if (!std::isfinite(m.real()) || !std::isfinite(m.imag())) {
        res.error = "integral_gains_from_poles: eigenvalues must be finite";
        return res;
      }
      if (!(m.real() < Scalar(0))) {
        res.error = "integral_gains_from_poles: every eigenvalue needs a negative real part";
        return res;
      }
      scale = std::max(scale, std::abs(m));
    }
    // prod (s - mu_i) = s^4 + c[3] s^3 + c[2] s^2 + c[1] s + c[0], built one factor at a time.
    std::array<C, 5> c{C(1), C(0), C(0), C(0), C(0)};  // c[k]: coefficient of s^k, degree 0 so far
    int degree = 0;
    for (const auto& m : mu) {
      for (int k = degree + 1; k >= 1; --k)
        c[static_cast<std::size_t>(k)] =
            c[static_cast<std::size_t>(k - 1)] - m * c[static_cast<std::size_t>(k)];
      c[0] = -m * c[0];
      ++degree;
    }
    // Now c[4] = 1; c[3] .. c[0] are k3 .. k0.
    const Scalar tol = Scalar(1e3) * std::numeric_limits<Scalar>::epsilon();
    for (int k = 0; k < 4; ++k) {
      const Scalar mag = std::pow(scale, Scalar(4 - k));
      if (std::abs(c[static_cast<std::size_t>(k)].imag()) > tol * mag) {
        res.error = "integral_gains_from_poles: complex eigenvalues must come in conjugate pairs";
        return res;
      }
    }
    res.gains.k0(j) = c[0].real();
    res.gains.k1(j) = c[1].real();
    res.gains.k2(j) = c[2].real();
    res.gains.k3(j) = c[3].real();
  }
  res.ok = true;
  return res;
}

/// The third-order gains with one more eigenvalue -p (p > 0) per joint: the coefficients of
/// (s^3 + k3 s^2 + k2 s + k1)(s + p), i.e. k3' = k3 + p, k2' = k2 + p k3, k1' = k1 + p k2,
/// k0 = p k1; the other three eigenvalues stay where the plain gains put them.
template <class Scalar, int N>
[[nodiscard]] IntegralFeedbackLinearizationGains<Scalar, N> integral_gains_with_pole(
    const FeedbackLinearizationGains<Scalar, N>& g, const Vector<Scalar, N>& p) noexcept {
  IntegralFeedbackLinearizationGains<Scalar, N> r;
  r.k3 = g.k3 + p;
  r.k2 = g.k2 + p.cwiseProduct(g.k3);
  r.k1 = g.k1 + p.cwiseProduct(g.k2);
  r.k0 = p.cwiseProduct(g.k1);
  r.voltage_limit = g.voltage_limit;
  return r;
}

/// A real eigenvalue of s^3 + k3 s^2 + k2 s + k1 (k's > 0; a cubic has at least one real
/// root, negative here), by Newton from s = 0. Returns its magnitude p > 0, or NaN when
/// the iteration does not end on a root (residual above 1e3 eps k1).
template <class Scalar>
[[nodiscard]] Scalar real_pole_magnitude(Scalar k1, Scalar k2, Scalar k3) noexcept {
  Scalar s = Scalar(0);
  for (int it = 0; it < 100; ++it) {
    const Scalar f = ((s + k3) * s + k2) * s + k1;
    const Scalar df = (Scalar(3) * s + Scalar(2) * k3) * s + k2;
    if (!(df > Scalar(0))) break;
    const Scalar next = s - f / df;
    if (next == s) return -s;
    s = next;
  }
  return std::abs(((s + k3) * s + k2) * s + k1) <=
                 Scalar(1e3) * std::numeric_limits<Scalar>::epsilon() * k1
             ? -s
             : std::numeric_limits<Scalar>::quiet_NaN();
}

/// A_c of the augmented error e = [e0, e1, e2, e3] (each N).
template <class Scalar, int N>
[[nodiscard]] SquareMatrix<Scalar, 4 * N> integral_closed_loop_matrix(
    const IntegralFeedbackLinearizationGains<Scalar, N>& g) noexcept {
  SquareMatrix<Scalar, 4 * N> a = SquareMatrix<Scalar, 4 * N>::Zero();
  a.template block<N, N>(0, N).setIdentity();
  a.template block<N, N>(N, 2 * N).setIdentity();
  a.template block<N, N>(2 * N, 3 * N).setIdentity();
  a.template block<N, N>(3 * N, 0) = -g.k0.asDiagonal().toDenseMatrix();
  a.template block<N, N>(3 * N, N) = -g.k1.asDiagonal().toDenseMatrix();
  a.template block<N, N>(3 * N, 2 * N) = -g.k2.asDiagonal().toDenseMatrix();
  a.template block<N, N>(3 * N, 3 * N) = -g.k3.asDiagonal().toDenseMatrix();
  return a;
}

/// The law with integral action. Sampled use: step() updates e0 by the trapezoidal rule
/// over the measured dt after each accepted sample; analog use: AnalogIntegralFeedbackLoop
/// carries e0 in its state and calls evaluate()/integrand().
/// The sampled skeleton (faults, holds, sample checks, reset()) is DiscreteController's
/// (control/discrete_controller.hpp).
template <ThirdOrderManipulatorModel Model>
class IntegralFeedbackLinearizationController
    : public DiscreteController<IntegralFeedbackLinearizationController<Model>,
                                typename Model::Scalar, 4 * Model::kDof, 4 * Model::kDof,
                                Model::kDof> {
  using Base = DiscreteController<IntegralFeedbackLinearizationController, typename Model::Scalar,
                                  4 * Model::kDof, 4 * Model::kDof, Model::kDof>;
  friend Base;

 public:
  using Scalar = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  using Gains = IntegralFeedbackLinearizationGains<Scalar, N>;
  using Plain = FeedbackLinearizationController<Model>;
  using Measurement = typename Plain::Measurement;
  using Reference = typename Plain::Reference;
  using Command = typename Plain::Command;
  using Integral = Vector<Scalar, N>;
  using LawResult = typename Plain::LawResult;

  IntegralFeedbackLinearizationController(
      const Model& estimated_model, const Gains& gains, Scalar sample_time,
      AccelerationSource source = AccelerationSource::measured) noexcept
      : Base(sample_time, gains.validate().ok && valid_sample_time(sample_time)),
        plain_(estimated_model, plain_gains(gains), sample_time, source),
        gains_(gains) {
    this->reset();
  }

  /// The law at (y, r) with the integral z (pure: usable in an ODE right-hand side).
  [[nodiscard]] LawResult evaluate(const Measurement& y, const Reference& r,
                                   const Integral& z) const noexcept {
    Reference shifted = r;
    shifted.template segment<N>(3 * N) += gains_.k0.cwiseProduct(z);
    return plain_.evaluate(y, shifted);
  }

  /// de0/dt at a law result: e1, with each joint that is clipped and would be driven
  /// further into its limit frozen (conditional integration).
  [[nodiscard]] Integral integrand(const LawResult& law) const noexcept {
    Integral d = law.e.template head<N>();
    for (int j = 0; j < N; ++j) {
      const Scalar lim = gains_.voltage_limit(j);
      if (lim > Scalar(0) && std::abs(law.u(j)) >= lim && d(j) * law.u(j) > Scalar(0))
        d(j) = Scalar(0);
    }
    return d;
  }

  [[nodiscard]] const Integral& integral() const noexcept { return z_; }
  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  [[nodiscard]] const Model& model() const noexcept { return plain_.model(); }

 private:
  /// reset(): integral and history cleared, command zero.
  [[nodiscard]] Command do_reset() noexcept {
    plain_.reset();
    z_.setZero();
    e1_prev_.setZero();
    have_prev_ = false;
    return Command::Zero();
  }

  /// One accepted update (the guard has passed; see DiscreteController::step).
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    FaultStatus& faults = this->fault_status();
    // e0 over the last interval (trapezoid of e1), then the law with the updated integral.
    LawResult law = evaluate(y, r, z_);
    if (any(law.fault)) {
      faults.hold(law.fault);
      return this->last_command();
    }
    if (have_prev_) {
      const Integral d = integrand(law);
      for (int j = 0; j < N; ++j)
        if (d(j) != Scalar(0)) z_(j) += Scalar(0.5) * dt * (e1_prev_(j) + d(j));
      law = evaluate(y, r, z_);
      if (any(law.fault)) {
        faults.hold(law.fault);
        return this->last_command();
      }
    }
    if (law.saturated) faults.raise(Fault::saturated);
    e1_prev_ = integrand(law);
    have_prev_ = true;
    return law.u;
  }

  static FeedbackLinearizationGains<Scalar, N> plain_gains(const Gains& g) noexcept {
    FeedbackLinearizationGains<Scalar, N> p;
    p.k1 = g.k1;
    p.k2 = g.k2;
    p.k3 = g.k3;
    p.voltage_limit = g.voltage_limit;
    return p;
  }

  Plain plain_;  // evaluate() only: its own gains check (third order) does not apply here
  Gains gains_;
  Integral z_;
  Integral e1_prev_;
  bool have_prev_ = false;
};

/// The integral law applied continuously: the plant's state followed by e0 (N), with
/// e0' = integrand(law). The analogue of AnalogFeedbackLoop; w is an additive voltage.
template <class PlantT, class ControllerT, class RefFn>
class AnalogIntegralFeedbackLoop
    : public PlantTypes<typename PlantT::Scalar, PlantT::kStates + ControllerT::N, PlantT::kInputs,
                        PlantT::kOutputs> {
 public:
  using Base = PlantTypes<typename PlantT::Scalar, PlantT::kStates + ControllerT::N,
                          PlantT::kInputs, PlantT::kOutputs>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  static constexpr int kPlantStates = PlantT::kStates;
  static constexpr int kJoints = ControllerT::N;

  AnalogIntegralFeedbackLoop(const PlantT& plant, const ControllerT& controller, RefFn reference)
      : plant_(plant), controller_(controller), reference_(reference) {}

  [[nodiscard]] auto law(Scalar t, const State& x) const noexcept {
    return controller_.evaluate(plant_.output(t, x.template head<kPlantStates>()), reference_(t),
                                x.template tail<kJoints>());
  }
  [[nodiscard]] Input command(Scalar t, const State& x) const noexcept { return law(t, x).u; }
  [[nodiscard]] State derivative(Scalar t, const State& x, const Input& w) const noexcept {
    const auto l = law(t, x);
    State d;
    d.template head<kPlantStates>() =
        plant_.derivative(t, x.template head<kPlantStates>(), Input(l.u + w));
    d.template tail<kJoints>() = controller_.integrand(l);
    return d;
  }
  [[nodiscard]] Output output(Scalar t, const State& x) const noexcept {
    return plant_.output(t, x.template head<kPlantStates>());
  }

 private:
  PlantT plant_;
  ControllerT controller_;
  RefFn reference_;
};

}  // namespace rtmanip
