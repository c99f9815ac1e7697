#pragma once
// The modified PID of seed paper 000 (eqs. 16-22), SISO, at a fixed sample time h:
//   P(t_i)     = Kp [b r(t_i) - y(t_i)]                                       eq. (20)
//   I(t_i+1)   = I(t_i) + Ki h e(t_i),   e = r - y (full error)               eq. (21)
//   D(t_i)     = (2Td - hN)/(2Td + hN) D(t_i-1)
//                - 2 Kp N Td/(2Td + hN) [y(t_i) - y(t_i-1)]   (Tustin)        eq. (22)
//   u(t_i)     = P + I + D
// with the derivative on the measurement only (eq. 19), Td = Kd / Kp (the printed
// "Kp / Ka" is a typo, see the errata) and the filter constant N. The backward-difference
// derivative D = Td/(Td + hN) D_prev - Kp Td N/(Td + hN) dy is an option.
//
// Beyond the paper, all off by default: output limits [u_min, u_max]; anti-windup by
// conditional integration (the integrator holds while the command is saturated and the
// error would push it further) or by back-calculation I += h/Tt (u_sat - u) with tracking
// time Tt; bumpless start (reset(u0)): no derivative kick on the first sample (y_prev =
// y_0) and the integrator initialised so that the first command equals u0 (also from
// reset() when params.bumpless is set, so a simulation loop that calls reset() keeps it).
//
// Without bumpless start, reset() zeroes the state as the paper's recursion starts:
// I(t_0) = 0, D(t_-1) = 0, y(t_-1) = 0.
//
// Invalid parameters, a bad dt (<= 0, NaN, Inf) or a NaN/Inf measurement or reference hold
// the last command, raise a fault and leave the state untouched (core/step_guard.hpp).
// step() is noexcept and never allocates. The skeleton (faults, holds, sample checks,
// reset()) is DiscreteController's (control/discrete_controller.hpp); last_command() is
// the scalar command and reset(u0) the bumpless start on top of it. On an N-joint arm,
// wrap one per joint with PerJoint (core/adapters.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

enum class PidDerivative : std::uint8_t { tustin, backward };
enum class AntiWindup : std::uint8_t { none, conditional, back_calculation };

template <class Scalar = double>
struct ModifiedPidParams {
  Scalar kp = Scalar(1);  ///< proportional gain
  Scalar ki = Scalar(0);  ///< integral gain
  Scalar kd = Scalar(0);  ///< derivative gain (Td = kd / kp)
  Scalar b = Scalar(1);   ///< setpoint weight of the proportional term, 0..1 (eq. 17)
  Scalar n = Scalar(10);  ///< derivative filter constant N (eq. 22)
  PidDerivative derivative = PidDerivative::tustin;
  Scalar u_min = -std::numeric_limits<Scalar>::infinity();  ///< output limits (off: +-inf)
  Scalar u_max = std::numeric_limits<Scalar>::infinity();
  AntiWindup anti_windup = AntiWindup::none;
  Scalar tracking_time = Scalar(0);   ///< Tt for back-calculation, s
  bool bumpless = false;              ///< reset() starts bumpless from initial_output
  Scalar initial_output = Scalar(0);  ///< the first command of a bumpless start, N m

  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(
        require(positive_finite(kp), "kp", "modified_pid: kp must be > 0"),
        require(non_negative_finite(ki), "ki", "modified_pid: ki must be >= 0"),
        require(non_negative_finite(kd), "kd", "modified_pid: kd must be >= 0"),
        require(std::isfinite(b) && b >= Scalar(0) && b <= Scalar(1), "b",
                "modified_pid: b must be in [0, 1]"),
        require(positive_finite(n), "n", "modified_pid: n must be > 0"),
        require(!std::isnan(u_min) && !std::isnan(u_max) && u_min < u_max, "u_max",
                "modified_pid: need u_min < u_max"),
        require(std::isfinite(initial_output), "initial_output",
                "modified_pid: initial_output must be finite"),
        require(anti_windup != AntiWindup::back_calculation || positive_finite(tracking_time),
                "tracking_time", "modified_pid: back-calculation needs tracking_time > 0"));
  }
};

template <class ScalarT = double>
class ModifiedPid : public DiscreteController<ModifiedPid<ScalarT>, ScalarT, 1, 1, 1> {
  using Base = DiscreteController<ModifiedPid, ScalarT, 1, 1, 1>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Measurement = Vector<Scalar, 1>;
  using Reference = Vector<Scalar, 1>;
  using Command = Vector<Scalar, 1>;
  using Params = ModifiedPidParams<Scalar>;

  /// The parameters must pass validate() (checked by the caller at set-up time); invalid
  /// ones make every step hold its command and raise Fault::invalid_parameters.
  ModifiedPid(const Params& params, Scalar sample_time) noexcept
      : Base(sample_time, params.validate().ok && valid_sample_time(sample_time)), p_(params) {
    this->reset();
  }

  /// reset(): the paper's start, I = 0, D = 0, y_prev = 0, command 0; or, with
  /// params.bumpless, the bumpless start from params.initial_output (see reset(u0)).
  using Base::reset;

  /// Bumpless start: the first step takes y_prev = y (no derivative kick) and sets the
  /// integrator so that its command equals u0.
  void reset(Scalar u0) noexcept {
    clear_state();
    bumpless_ = true;
    u_start_ = u0;
    this->reset_to(Command::Constant(u0));
  }

  /// The three terms of the last good step (integral before its update).
  struct Terms {
    Scalar p = Scalar(0), i = Scalar(0), d = Scalar(0);
  };
  [[nodiscard]] const Terms& terms() const noexcept { return last_; }
  [[nodiscard]] Scalar integral() const noexcept { return integral_; }
  /// The last command as a scalar (the base's Command has one entry).
  [[nodiscard]] Scalar last_command() const noexcept { return Base::last_command()(0); }
  [[nodiscard]] const Params& params() const noexcept { return p_; }

 private:
  /// reset() (the base's): the paper's start, or the bumpless one with params.bumpless.
  [[nodiscard]] Command do_reset() noexcept {
    clear_state();
    if (p_.bumpless) {
      bumpless_ = true;
      u_start_ = p_.initial_output;
    }
    return Command::Constant(u_start_);
  }

  /// One accepted update (the guard has passed; see DiscreteController::step).
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    const Scalar yk = y(0), rk = r(0);
    const Scalar y_prev = bumpless_ ? yk : y_prev_;
    const Scalar prop = p_.kp * (p_.b * rk - yk);  // eq. (20)
    Scalar deriv = Scalar(0);
    if (p_.kd > Scalar(0)) {
      const Scalar td = p_.kd / p_.kp;  // errata: Td = Kd / Kp
      const Scalar nh = p_.n * dt;
      Scalar ad, bd;
      if (p_.derivative == PidDerivative::tustin) {  // eq. (22)
        ad = (Scalar(2) * td - nh) / (Scalar(2) * td + nh);
        bd = Scalar(2) * p_.kp * p_.n * td / (Scalar(2) * td + nh);
      } else {
        ad = td / (td + nh);
        bd = p_.kp * p_.n * td / (td + nh);
      }
      deriv = ad * d_prev_ - bd * (yk - y_prev);
    }
    Scalar integral = integral_;
    if (bumpless_) integral = u_start_ - prop - deriv;
    const Scalar v = prop + integral + deriv;
    const Scalar u = std::clamp(v, p_.u_min, p_.u_max);
    const bool saturated = u != v;
    if (saturated) this->fault_status().raise(Fault::saturated);

    const Scalar e = rk - yk;  // eq. (18): the integral acts on the full error
    Scalar integral_next = integral + p_.ki * dt * e;  // eq. (21)
    if (p_.anti_windup == AntiWindup::conditional && saturated &&
        ((v > p_.u_max && e > Scalar(0)) || (v < p_.u_min && e < Scalar(0)))) {
      integral_next = integral;
    } else if (p_.anti_windup == AntiWindup::back_calculation) {
      integral_next += dt / p_.tracking_time * (u - v);
    }
    if (!std::isfinite(integral_next) || !std::isfinite(deriv) || !std::isfinite(u)) {
      this->fault_status().hold(Fault::solver);
      return Base::last_command();
    }
    integral_ = integral_next;
    d_prev_ = deriv;
    y_prev_ = yk;
    bumpless_ = false;
    last_ = {prop, integral, deriv};
    return Command::Constant(u);
  }

  /// The law's state at the paper's start (the skeleton's part is the base's reset_to).
  void clear_state() noexcept {
    integral_ = Scalar(0);
    d_prev_ = Scalar(0);
    y_prev_ = Scalar(0);
    bumpless_ = false;
    u_start_ = Scalar(0);
  }

  Params p_;
  Scalar integral_ = Scalar(0);
  Scalar d_prev_ = Scalar(0);
  Scalar y_prev_ = Scalar(0);
  bool bumpless_ = false;
  Scalar u_start_ = Scalar(0);
  Terms last_{};
};

}  // namespace rtmanip
