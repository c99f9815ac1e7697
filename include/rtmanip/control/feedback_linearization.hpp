#pragma once
// Feedback linearisation of a third-order (voltage-driven) manipulator model
//     D(q) q''' + P(q, q', q'') = u                                   eq. (2-4)
// with the computed-torque-like law of seed paper 001, section IV:
//     u_c = D_c (q_d''' + k1 e1 + k2 e2 + k3 e3) + P_c                 eq. (4-7)
// where D_c, P_c come from the controller's (estimated) model and
//     e1 = q_d - q, e2 = q_d' - q', e3 = q_d'' - q''                  eq. (3-6), errata
// With an exact model the error obeys e' = A_c e with the block companion matrix
//     A_c = [[0, I, 0], [0, 0, I], [-k1, -k2, -k3]]                   eq. (4-2), errata
// Departures from the printed law: the feed-forward term is the third derivative q_d'''
// (printed q_d'' in (3-9), (4-5)-(4-7)), since v enters e3' = q_d''' - q'''.
//
// Measurement [q, q', q'', i] (rad, rad/s, rad/s^2, A). By default the controller uses the
// measured q''; with AccelerationSource::from_current it reconstructs q'' from the motor
// current with its own model, M_c q'' = N K_T,c i - h_c (then the measured q'' is unused).
// Reference [q_d, q_d', q_d'', q_d'''] (see BlendedRampTrajectory). Command u (V).
//
// The law is static, so the sample time only gates the update: dt <= 0 or NaN, or NaN/Inf
// in the measurement or the reference, holds the last command and raises a fault.
// The skeleton (faults, holds, sample checks, reset()) is DiscreteController's
// (control/discrete_controller.hpp).
#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <concepts>
#include <cstddef>
#include <limits>
#include <numbers>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

/// q_d(t) = q_i + (q_f - q_i) t/T - (q_f - q_i) sin(2 pi t/T) / (2 pi), section V.
/// For t <= 0 it holds q_i, for t > T it holds q_f (all derivatives zero). The jerk q_d''' jumps at
/// t = 0 and t = T (at T the value is the left limit); a variable-step integrator should be
/// restarted there (see TimeShiftedReference).
template <class Scalar, int N>
struct BlendedRampTrajectory {
  using Vec = Vector<Scalar, N>;
  using Reference = Vector<Scalar, 4 * N>;  ///< [q_d, q_d', q_d'', q_d''']
  Vec q_initial = Vec::Zero();
  Vec q_final = Vec::Zero();
  Scalar duration = Scalar(2);  ///< T (s)

  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(require(q_initial.allFinite(), "from", "must be finite"),
                         require(q_final.allFinite(), "to", "must be finite"),
                         require(positive_finite(duration), "duration_s", "must be > 0"));
  }

  [[nodiscard]] Reference operator()(Scalar t) const noexcept { return at(t); }

  [[nodiscard]] Reference at(Scalar t) const noexcept {
    Reference r = Reference::Zero();
    const Vec dq = q_final - q_initial;
    if (!(t > Scalar(0))) {
      r.template segment<N>(0) = q_initial;
      return r;
    }
    if (t > duration) {
      r.template segment<N>(0) = q_final;
      return r;
    }
    const Scalar two_pi = Scalar(2) * std::numbers::pi_v<Scalar>;
    const Scalar w = two_pi / duration;
    const Scalar s = std::sin(w * t), c = std::cos(w * t);
    r.template segment<N>(0) = q_initial + dq * (t / duration - s / two_pi);
    r.template segment<N>(N) = dq * ((Scalar(1) - c) / duration);
    r.template segment<N>(2 * N) = dq * (w * s / duration);
    r.template segment<N>(3 * N) = dq * (w * w * c / duration);
    return r;
  }
};

/// Diagonal gains k1, k2, k3 of v = -k e (eq. 4-2), one value per joint, and the optional
/// voltage limits.
template <class Scalar, int N>
struct FeedbackLinearizationGains {
  using Vec = Vector<Scalar, N>;
  Vec k1 = Vec::Constant(Scalar(1000));  ///< 1/s^3 (the paper's K_1)
  Vec k2 = Vec::Constant(Scalar(300));   ///< 1/s^2 (K_2)
  Vec k3 = Vec::Constant(Scalar(10));    ///< 1/s   (K_3)
  Vec voltage_limit = Vec::Zero();       ///< V; 0 = no limit on that joint

  /// Finite, positive, and each joint's s^3 + k3 s^2 + k2 s + k1 Hurwitz (k3 k2 > k1).
  [[nodiscard]] Validation validate() const noexcept {
    if (!k1.allFinite() || !k2.allFinite() || !k3.allFinite())
      return Validation::failure("k1", "gains must be finite");
    if (!voltage_limit.allFinite()) return Validation::failure("voltage_limit", "must be finite");
    for (int j = 0; j < N; ++j) {
      if (!(k1(j) > 0 && k2(j) > 0 && k3(j) > 0 && k3(j) * k2(j) > k1(j)))
        return Validation::failure(
            "k1", "gains must be positive with k3 k2 > k1 per joint (A_c Hurwitz)");
      if (voltage_limit(j) < 0)
        return Validation::failure("voltage_limit", "must be >= 0 (0 = none)");
    }
    return {};
  }
};

template <class Scalar, int N>
struct GainsFromPolesResult {
  FeedbackLinearizationGains<Scalar, N> gains;
  bool ok = false;
  const char* error = nullptr;
};

/// Theorem 4.1, eq. (4-4): with E, F, G the diagonal matrices of the desired eigenvalues
/// (one triple mu_j1, mu_j2, mu_j3 per joint j),
///     k1 = -EFG,  k2 = EF + EG + FG,  k3 = -(E + F + G).
/// Complex eigenvalues must come in conjugate pairs; all must have negative real parts.
template <class Scalar, int N>
[[nodiscard]] GainsFromPolesResult<Scalar, N> gains_from_poles(
    const std::array<std::array<std::complex<Scalar>, 3>, N>& poles) noexcept {
  GainsFromPolesResult<Scalar, N> res;
  for (int j = 0; j < N; ++j) {
    const auto& mu = poles[static_cast<std::size_t>(j)];
    Scalar scale = Scalar(0);
    for (const auto& m : mu) {
      if (!std::isfinite(m.real()) || !std::isfinite(m.imag())) {
        res.error = "gains_from_poles: eigenvalues must be finite";
        return res;
      }
      if (!(m.real() < Scalar(0))) {
        res.error = "gains_from_poles: every eigenvalue needs a negative real part";
        return res;
      }
      scale = std::max(scale, std::abs(m));
    }
    const std::complex<Scalar> e = mu[0], f = mu[1], g = mu[2];
    const std::complex<Scalar> k1 = -(e * f * g);
    const std::complex<Scalar> k2 = e * f + e * g + f * g;
    const std::complex<Scalar> k3 = -(e + f + g);
    const Scalar tol = Scalar(1e3) * std::numeric_limits<Scalar>::epsilon();
    if (std::abs(k1.imag()) > tol * scale * scale * scale ||
        std::abs(k2.imag()) > tol * scale * scale || std::abs(k3.imag()) > tol * scale) {
      res.error = "gains_from_poles: complex eigenvalues must come in conjugate pairs";
      return res;
    }
    res.gains.k1(j) = k1.real();
    res.gains.k2(j) = k2.real();
    res.gains.k3(j) = k3.real();
  }
  res.ok = true;
  return res;
}

/// The closed-loop error matrix A_c = A - B k (eq. 4-2 as corrected in the errata), in the
/// coordinates e = [e1, e2, e3] (each N).
template <class Scalar, int N>
[[nodiscard]] SquareMatrix<Scalar, 3 * N> closed_loop_matrix(
    const FeedbackLinearizationGains<Scalar, N>& g) noexcept {
  SquareMatrix<Scalar, 3 * N> a = SquareMatrix<Scalar, 3 * N>::Zero();
  a.template block<N, N>(0, N).setIdentity();
  a.template block<N, N>(N, 2 * N).setIdentity();
  a.template block<N, N>(2 * N, 0) = -g.k1.asDiagonal().toDenseMatrix();
  a.template block<N, N>(2 * N, N) = -g.k2.asDiagonal().toDenseMatrix();
  a.template block<N, N>(2 * N, 2 * N) = -g.k3.asDiagonal().toDenseMatrix();
  return a;
}

/// The Brunovsky pair (A, B) of eq. (3-8).
template <class Scalar, int N>
[[nodiscard]] SquareMatrix<Scalar, 3 * N> brunovsky_a() noexcept {
  SquareMatrix<Scalar, 3 * N> a = SquareMatrix<Scalar, 3 * N>::Zero();
  a.template block<N, N>(0, N).setIdentity();
  a.template block<N, N>(N, 2 * N).setIdentity();
  return a;
}
template <class Scalar, int N>
[[nodiscard]] Matrix<Scalar, 3 * N, N> brunovsky_b() noexcept {
  Matrix<Scalar, 3 * N, N> b = Matrix<Scalar, 3 * N, N>::Zero();
  b.template block<N, N>(2 * N, 0).setIdentity();
  return b;
}

/// Error coordinates e = [e1, e2, e3] of eq. (3-6) (errata: e_k = x_dk - x_k) from the
/// measured [q, q', q''] and the reference [q_d, q_d', q_d''].
template <class Scalar, int N>
[[nodiscard]] Vector<Scalar, 3 * N> error_coordinates(
    const Vector<Scalar, 3 * N>& x, const Vector<Scalar, 4 * N>& reference) noexcept {
  return reference.template head<3 * N>() - x;
}

enum class AccelerationSource { measured, from_current };

/// A model usable by the controller: the third-order terms of eq. (2-4) and q'' from the
/// motor current.
template <class M>
concept ThirdOrderManipulatorModel = requires(const M& m,
                                              const Vector<typename M::Scalar, M::kDof>& v) {
  typename M::Scalar;
  { M::kDof } -> std::convertible_to<int>;
  {
    m.third_order_terms(v, v, v).d
    } -> std::convertible_to<SquareMatrix<typename M::Scalar, M::kDof>>;
  { m.third_order_terms(v, v, v).p } -> std::convertible_to<Vector<typename M::Scalar, M::kDof>>;
  { m.joint_acceleration(v, v, v) } -> std::convertible_to<Vector<typename M::Scalar, M::kDof>>;
};

/// The controller of eq. (4-7), evaluated with an estimated model (D_c, P_c).
template <ThirdOrderManipulatorModel Model>
class FeedbackLinearizationController
    : public DiscreteController<FeedbackLinearizationController<Model>, typename Model::Scalar,
                                4 * Model::kDof, 4 * Model::kDof, Model::kDof> {
  using Base = DiscreteController<FeedbackLinearizationController, typename Model::Scalar,
                                  4 * Model::kDof, 4 * Model::kDof, Model::kDof>;
  friend Base;

 public:
  using Scalar = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  using Gains = FeedbackLinearizationGains<Scalar, N>;
  using Measurement = Vector<Scalar, 4 * N>;  ///< [q, q', q'', i]
  using Reference = Vector<Scalar, 4 * N>;    ///< [q_d, q_d', q_d'', q_d''']
  using Command = Vector<Scalar, N>;          ///< armature voltages u (V)
  using ErrorState = Vector<Scalar, 3 * N>;

  FeedbackLinearizationController(const Model& estimated_model, const Gains& gains,
                                  Scalar sample_time,
                                  AccelerationSource source = AccelerationSource::measured) noexcept
      : Base(sample_time, gains.validate().ok && valid_sample_time(sample_time)),
        model_(estimated_model),
        gains_(gains),
        source_(source) {
    this->reset();
  }

  /// The result of the law for one measurement, without touching the controller state.
  struct LawResult {
    Command u = Command::Zero();
    ErrorState e = ErrorState::Zero();
    Fault fault = Fault::none;  ///< non_finite_input or solver: u is not usable
    bool saturated = false;
  };

  /// Evaluates eq. (4-7) at (y, r). Pure: usable inside an ODE right-hand side
  /// (see AnalogFeedbackLoop).
  [[nodiscard]] LawResult evaluate(const Measurement& y, const Reference& r) const noexcept {
    LawResult res;
    if (!y.allFinite() || !r.allFinite()) {
      res.fault = Fault::non_finite_input;
      return res;
    }
    Vector<Scalar, 3 * N> x = y.template head<3 * N>();
    if (source_ == AccelerationSource::from_current) {
      x.template segment<N>(2 * N) = model_.joint_acceleration(
          y.template segment<N>(0), y.template segment<N>(N), y.template segment<N>(3 * N));
    }
    res.e = error_coordinates<Scalar, N>(x, r);  // eq. (3-6)
    const auto terms = model_.third_order_terms(x.template segment<N>(0), x.template segment<N>(N),
                                                x.template segment<N>(2 * N));
    const Vector<Scalar, N> v = r.template segment<N>(3 * N) +
                                gains_.k1.cwiseProduct(res.e.template segment<N>(0)) +
                                gains_.k2.cwiseProduct(res.e.template segment<N>(N)) +
                                gains_.k3.cwiseProduct(res.e.template segment<N>(2 * N));
    res.u = terms.d * v + terms.p;  // eq. (4-7): u_c = D_c (q_d''' + k e) + P_c
    if (!res.u.allFinite()) {
      res.fault = Fault::solver;
      return res;
    }
    for (int j = 0; j < N; ++j) {
      const Scalar lim = gains_.voltage_limit(j);
      if (lim > Scalar(0) && std::abs(res.u(j)) > lim) {
        res.u(j) = std::copysign(lim, res.u(j));
        res.saturated = true;
      }
    }
    return res;
  }

  /// The error coordinates of the last accepted step.
  [[nodiscard]] const ErrorState& last_error() const noexcept { return e_; }
  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  [[nodiscard]] AccelerationSource acceleration_source() const noexcept { return source_; }

 private:
  /// reset(): error coordinates and command zero.
  [[nodiscard]] Command do_reset() noexcept {
    e_.setZero();
    return Command::Zero();
  }

  /// One accepted update: the guard (a stale sample included) has passed before the law
  /// is evaluated (DiscreteController::step).
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar /*dt*/) noexcept {
    const LawResult res = evaluate(y, r);
    if (any(res.fault)) {
      this->fault_status().hold(res.fault);
      return this->last_command();
    }
    if (res.saturated) this->fault_status().raise(Fault::saturated);
    e_ = res.e;
    return res.u;
  }

  Model model_;
  Gains gains_;
  AccelerationSource source_;
  ErrorState e_;
};

/// r(t + t0): lets a run be split at a discontinuity of the reference (each piece then
/// starts at its own t = 0).
template <class RefFn>
struct TimeShiftedReference {
  RefFn reference;
  double offset = 0.0;
  template <class Scalar>
  [[nodiscard]] auto operator()(Scalar t) const noexcept {
    return reference(t + static_cast<Scalar>(offset));
  }
};

/// The law applied continuously: a plant whose right-hand side evaluates the controller at
/// every call, u = law(y(t, x), r(t)) + w, with w the plant input (an additive voltage
/// disturbance, zero in normal use). This is the analogue (h -> 0) limit of the sampled
/// controller; the sample time of the loop is then only the recording interval.
template <class PlantT, class ControllerT, class RefFn>
class AnalogFeedbackLoop : public PlantTypes<typename PlantT::Scalar, PlantT::kStates,
                                             PlantT::kInputs, PlantT::kOutputs> {
 public:
  using Base =
      PlantTypes<typename PlantT::Scalar, PlantT::kStates, PlantT::kInputs, PlantT::kOutputs>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;

  AnalogFeedbackLoop(const PlantT& plant, const ControllerT& controller, RefFn reference)
      : plant_(plant), controller_(controller), reference_(reference) {}

  /// The voltage the law applies at (t, x).
  [[nodiscard]] Input command(Scalar t, const State& x) const noexcept {
    return controller_.evaluate(plant_.output(t, x), reference_(t)).u;
  }
  [[nodiscard]] State derivative(Scalar t, const State& x, const Input& w) const noexcept {
    return plant_.derivative(t, x, Input(command(t, x) + w));
  }
  [[nodiscard]] Output output(Scalar t, const State& x) const noexcept {
    return plant_.output(t, x);
  }
  [[nodiscard]] const PlantT& plant() const noexcept { return plant_; }
  [[nodiscard]] const ControllerT& controller() const noexcept { return controller_; }
  [[nodiscard]] const RefFn& reference() const noexcept { return reference_; }

 private:
  PlantT plant_;
  ControllerT controller_;
  RefFn reference_;
};

/// A controller that always commands zero, for running an AnalogFeedbackLoop through the
/// sampled simulation loop (the loop then only records).
template <class Scalar, int NInputs, class ReferenceT>
struct ZeroCommand {
  using Reference = ReferenceT;
  using Command = Vector<Scalar, NInputs>;
  void reset() noexcept {}
  template <class Y>
  [[nodiscard]] Command step(const Y&, const Reference&) noexcept {
    return Command::Zero();
  }
};

}  // namespace rtmanip
