#pragma once
// Per-joint PID with reference rates, a constant and a model-based feed-forward, command
// limits and explicit anti-windup, for N joints at a fixed sample time h:
//     e = q_d - q,   u = Kp e + I + Kd (q_d' - q') + u_ff + c(q, q'),   clipped to +-u_max
//     I <- I + Ki dt e                              (forward Euler, as eq. (21) of seed 000)
// with per-joint gains (diagonal), c(q, q') a compensation term supplied by the model
// (GravityCompensation: the model's holding torque g(q), plus its joint friction tau_f(q')
// at the measured q' where the model offers one, core/concepts.hpp FrictionPlant, unless
// friction_compensation is cleared; NoCompensation: 0), and, on a
// saturated joint, anti-windup by conditional integration (the integrator holds while the
// error would push the command further into the limit) or back-calculation
// I <- I + dt/Tt (u_sat - u). With Ki = 0 (and no compensation) this is the same law as
// PdController of pd.hpp: PD in rtmanip is one law. Measurement [q, q'] (2N), reference
// [q_d, q_d'] (2N), command u (N).
//
// Invalid gains, a bad dt or a NaN/Inf input hold the last command and raise a fault
// (core/step_guard.hpp); step() is noexcept and never allocates. The skeleton (faults,
// holds, sample checks, reset()) is DiscreteController's (control/discrete_controller.hpp).
#include <cmath>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/step_guard.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

enum class PidAntiWindup : unsigned char { none, conditional, back_calculation };

template <class Scalar, int N>
struct PidGains {
  using Vec = Vector<Scalar, N>;
  Vec kp = Vec::Zero();           ///< N m/rad (per joint)
  Vec ki = Vec::Zero();           ///< N m/(rad s)
  Vec kd = Vec::Zero();           ///< N m s/rad
  Vec feedforward = Vec::Zero();  ///< constant command offset (N m)
  Vec u_max = Vec::Zero();        ///< |u_i| limit (N m); 0 = none on that joint
  PidAntiWindup anti_windup = PidAntiWindup::conditional;
  Vec tracking_time = Vec::Ones();  ///< Tt of back-calculation (s)

  [[nodiscard]] Validation validate() const noexcept {
    const auto nonneg = [](const Vec& v) {
      return v.allFinite() && (v.array() >= Scalar(0)).all();
    };
    return first_failure(
        require(nonneg(kp), "kp", "kp must be finite and >= 0"),
        require(nonneg(ki), "ki", "ki must be finite and >= 0"),
        require(nonneg(kd), "kd", "kd must be finite and >= 0"),
        require(feedforward.allFinite(), "feedforward", "feedforward must be finite"),
        require(nonneg(u_max), "u_max", "u_max must be finite and >= 0 (0 = no limit)"),
        require(anti_windup != PidAntiWindup::back_calculation ||
                    (tracking_time.allFinite() && (tracking_time.array() > Scalar(0)).all()),
                "tracking_time", "back-calculation needs tracking_time > 0"));
  }
};

/// No model-based term.
template <class Scalar, int N>
struct NoCompensation {
  [[nodiscard]] Vector<Scalar, N> operator()(const Vector<Scalar, N>&,
                                             const Vector<Scalar, N>&) const noexcept {
    return Vector<Scalar, N>::Zero();
  }
};

/// The model's holding torque g(q) at the measured q (any GravityPlant, core/concepts.hpp),
/// plus its joint friction tau_f(q') at the measured q' for a FrictionPlant model with
/// friction_compensation set: at a set point the reference rate is 0, so only the measured
/// q' compensates anything (computed_torque.hpp says more on measured against desired).
template <class Model>
struct GravityCompensation {
  Model model;
  bool friction_compensation = true;
  template <class Vec>
  [[nodiscard]] Vec operator()(const Vec& q, const Vec& qd) const noexcept {
    if constexpr (FrictionPlant<Model>) {
      if (friction_compensation) return Vec(model.gravity(q) + model.friction(qd));
    } else {
      (void)qd;
    }
    return model.gravity(q);
  }
};

template <class ScalarT, int N, class Compensation = NoCompensation<ScalarT, N>>
class JointPid
    : public DiscreteController<JointPid<ScalarT, N, Compensation>, ScalarT, 2 * N, 2 * N, N> {
  using Base = DiscreteController<JointPid, ScalarT, 2 * N, 2 * N, N>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Vec = Vector<Scalar, N>;
  using Measurement = Vector<Scalar, 2 * N>;
  using Reference = Vector<Scalar, 2 * N>;
  using Command = Vec;
  using Gains = PidGains<Scalar, N>;

  JointPid(const Gains& gains, Scalar sample_time, const Compensation& compensation = {}) noexcept
      : Base(sample_time, gains.validate().ok && valid_sample_time(sample_time)),
        gains_(gains),
        compensation_(compensation) {
    this->reset();
  }

  [[nodiscard]] const Vec& integral() const noexcept { return integral_; }
  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }

 private:
  /// reset(): the integrator starts at zero, as does the command.
  [[nodiscard]] Command do_reset() noexcept {
    integral_.setZero();
    return Command::Zero();
  }

  /// One accepted update (the guard has passed; see DiscreteController::step).
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    FaultStatus& faults = this->fault_status();
    const Vec q = y.template head<N>(), qd = y.template tail<N>();
    const Vec e = r.template head<N>() - q;
    const Vec c = compensation_(q, qd);
    const Vec v = gains_.kp.cwiseProduct(e) + integral_ +
                  gains_.kd.cwiseProduct(r.template tail<N>() - qd) + gains_.feedforward + c;
    Vec u = v;
    Vec next = integral_ + dt * gains_.ki.cwiseProduct(e);
    for (int i = 0; i < N; ++i) {
      const Scalar lim = gains_.u_max(i);
      if (!(lim > Scalar(0)) || std::abs(v(i)) <= lim) continue;
      u(i) = std::copysign(lim, v(i));
      faults.raise(Fault::saturated);
      switch (gains_.anti_windup) {
        case PidAntiWindup::conditional:
          if (e(i) * v(i) > Scalar(0)) next(i) = integral_(i);  // the error pushes outward
          break;
        case PidAntiWindup::back_calculation:
          next(i) += dt / gains_.tracking_time(i) * (u(i) - v(i));
          break;
        case PidAntiWindup::none: break;
      }
    }
    if (!u.allFinite() || !next.allFinite()) {
      faults.hold(Fault::solver);
      return this->last_command();
    }
    integral_ = next;
    return u;
  }

  Gains gains_;
  Compensation compensation_;
  Vec integral_;
};

}  // namespace rtmanip
