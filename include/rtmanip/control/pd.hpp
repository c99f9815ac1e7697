#pragma once
// Joint-space PD control with an optional constant feed-forward and output limits:
//     u = Kp (q_d - q) + Kd (q_d' - q') + u_ff,   clipped to [-u_max, u_max] when limits are set.
// Measurement [q, q'] (2N), reference [q_d, q_d'] (2N), command u (N). This is the law the
// command line and Python call `pd` (JointPid with ki = 0, pid.hpp): PD in rtmanip is one
// law. A set-point q_d is the reference [q_d, 0]. For per-joint PID with integral action,
// gravity compensation and anti-windup see pid.hpp.
//
// Invalid gains, dt <= 0 or NaN, or a non-finite input hold the last command and raise a
// fault (the step guard of DiscreteController, control/discrete_controller.hpp).
#include <cmath>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/step_guard.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class Scalar, int N>
struct PdGains {
  Vector<Scalar, N> kp = Vector<Scalar, N>::Zero();
  Vector<Scalar, N> kd = Vector<Scalar, N>::Zero();
  Vector<Scalar, N> feedforward = Vector<Scalar, N>::Zero();
  Vector<Scalar, N> u_max = Vector<Scalar, N>::Zero();  ///< 0 = no limit on that axis
  /// Gains must be finite and non-negative.
  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(
        require(kp.allFinite() && (kp.array() >= 0).all(), "kp", "kp must be finite and >= 0"),
        require(kd.allFinite() && (kd.array() >= 0).all(), "kd", "kd must be finite and >= 0"),
        require(feedforward.allFinite(), "feedforward", "feedforward must be finite"),
        require(u_max.allFinite() && (u_max.array() >= 0).all(), "u_max",
                "must be finite and >= 0 (0 = no limit)"));
  }
};

/// The law on the skeleton of DiscreteController (control/discrete_controller.hpp): faults,
/// holds, sample checks and reset() are the base's.
template <class ScalarT, int N = 1>
class PdController : public DiscreteController<PdController<ScalarT, N>, ScalarT, 2 * N, 2 * N, N> {
  using Base = DiscreteController<PdController, ScalarT, 2 * N, 2 * N, N>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Measurement = Vector<Scalar, 2 * N>;
  using Reference = Vector<Scalar, 2 * N>;
  using Command = Vector<Scalar, N>;

  PdController(const PdGains<Scalar, N>& gains, Scalar sample_time) noexcept
      : Base(sample_time, gains.validate().ok && valid_sample_time(sample_time)), gains_(gains) {
    this->reset();
  }

  [[nodiscard]] const PdGains<Scalar, N>& gains() const noexcept { return gains_; }

 private:
  /// One accepted update (the guard has passed; see DiscreteController::step).
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar /*dt*/) noexcept {
    Command u = gains_.kp.cwiseProduct(r.template head<N>() - y.template head<N>()) +
                gains_.kd.cwiseProduct(r.template tail<N>() - y.template tail<N>()) +
                gains_.feedforward;
    clip_command(u, gains_.u_max, this->fault_status());
    return u;
  }

  PdGains<Scalar, N> gains_;
};

}  // namespace rtmanip
