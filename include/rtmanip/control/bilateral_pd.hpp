#pragma once
// Bilateral PD with force reflection for the tendon-driven master-slave pair, eq. (4):
//     tau_mc =  a { K_p (th_s - th_m) + K_d (th_s' - th_m') }
//     tau_sc = -{ K_p (th_s - th_m) + K_d (th_s' - th_m') }
// It uses only the master and slave drive angles and rates (sec. 3.1), reflects the ratio
// a of the slave's effort to the master, and runs at a fixed sample time h (1 ms in the
// paper's setting).
//
// Measurement y = [th_m, th_s, th_m', th_s'] (rad, rad/s): the output of TendonMasterSlave.
// Reference: none (an empty vector): the slave follows the master, both are measured.
// Command u = [tau_mc, tau_sc] (N m).
//
// Rates are `measured` (y's last two entries) or `differenced`: the backward difference of
// e = th_s - th_m over the time since the last accepted sample. The first update after
// reset() has no history and uses a zero rate. In differenced mode y's rate entries are not
// read (they may be NaN).
//
// Faults: invalid parameters, dt <= 0 or non-finite, or a NaN/Inf among the entries used,
// hold the last command and raise a fault (core/step_guard.hpp); the controller state is
// untouched (the time of a rejected sample with a valid dt is carried over to the next
// difference: the on_hold hook). Optional torque limits clip each command and raise
// Fault::saturated. The skeleton (faults, holds, sample checks, reset()) is
// DiscreteController's (control/discrete_controller.hpp).
#include <cmath>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

enum class RateSource { measured, differenced };

template <class Scalar = double>
struct BilateralPdParams {
  Scalar kp = Scalar(0);                   ///< N m/rad
  Scalar kd = Scalar(0);                   ///< N m s/rad
  Scalar alpha = Scalar(0);                ///< force-reflection ratio a >= 0
  Scalar master_torque_limit = Scalar(0);  ///< |tau_mc| limit (N m), 0 = none
  Scalar slave_torque_limit = Scalar(0);   ///< |tau_sc| limit (N m), 0 = none
  RateSource rates = RateSource::measured;

  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(require(non_negative_finite(kp), "kp", "kp must be finite and >= 0"),
                         require(non_negative_finite(kd), "kd", "kd must be finite and >= 0"),
                         require(non_negative_finite(alpha), "alpha",
                                 "alpha (force-reflection ratio) must be finite and >= 0"),
                         require(non_negative_finite(master_torque_limit), "master_torque_limit",
                                 "master_torque_limit must be finite and >= 0"),
                         require(non_negative_finite(slave_torque_limit), "slave_torque_limit",
                                 "slave_torque_limit must be finite and >= 0"));
  }
};

template <class ScalarT = double>
class BilateralPd : public DiscreteController<BilateralPd<ScalarT>, ScalarT, 4, 0, 2> {
  using Base = DiscreteController<BilateralPd, ScalarT, 4, 0, 2>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Measurement = Vector<Scalar, 4>;
  using Reference = Vector<Scalar, 0>;
  using Command = Vector<Scalar, 2>;

  BilateralPd(const BilateralPdParams<Scalar>& params, Scalar sample_time) noexcept
      : Base(sample_time, params.validate().ok && valid_sample_time(sample_time)), p_(params) {
    this->reset();
  }

  [[nodiscard]] const BilateralPdParams<Scalar>& params() const noexcept { return p_; }

 private:
  /// The entries the law reads: both angles, and the rates unless they are differenced.
  [[nodiscard]] bool inputs_finite(const Measurement& y, const Reference& /*r*/) const noexcept {
    const bool differenced = p_.rates == RateSource::differenced;
    return std::isfinite(y(0)) && std::isfinite(y(1)) &&
           (differenced || (std::isfinite(y(2)) && std::isfinite(y(3))));
  }

  /// reset(): no difference history, command zero.
  [[nodiscard]] Command do_reset() noexcept {
    e_prev_ = Scalar(0);
    pending_dt_ = Scalar(0);
    have_prev_ = false;
    return Command::Zero();
  }

  /// A rejected sample with a valid dt still counts toward the next difference.
  void on_hold(Scalar dt) noexcept {
    if (this->configured() && valid_sample_time(dt)) pending_dt_ += dt;
  }

  [[nodiscard]] Command do_step(const Measurement& y, const Reference& /*r*/, Scalar dt) noexcept {
    const Scalar e = y(1) - y(0);  // th_s - th_m
    Scalar e_rate;
    if (p_.rates == RateSource::differenced) {
      const Scalar span = pending_dt_ + dt;
      e_rate = have_prev_ ? (e - e_prev_) / span : Scalar(0);
    } else {
      e_rate = y(3) - y(2);
    }
    const Scalar effort = p_.kp * e + p_.kd * e_rate;  // eq. (4)
    Command u(p_.alpha * effort, -effort);
    clip(u(0), p_.master_torque_limit);
    clip(u(1), p_.slave_torque_limit);
    e_prev_ = e;
    pending_dt_ = Scalar(0);
    have_prev_ = true;
    return u;
  }

  void clip(Scalar& v, Scalar limit) noexcept {
    if (limit > Scalar(0) && std::abs(v) > limit) {
      v = std::copysign(limit, v);
      this->fault_status().raise(Fault::saturated);
    }
  }

  BilateralPdParams<Scalar> p_;
  Scalar e_prev_ = Scalar(0);
  Scalar pending_dt_ = Scalar(0);
  bool have_prev_ = false;
};

}  // namespace rtmanip
