#pragma once
// Joint-space PD control with an optional constant feed-forward and output limits:
//     u = Kp (q_d - q) + Kd (q_d' - q') + u_ff,   clipped to [-u_max, u_max] when limits are set.
// Measurement [q, q'] (2N), reference [q_d, q_d'] (2N), command u (N). This is the law the
// command line and Python call `pd` (JointPid with ki = 0, pid.hpp): PD in rtmanip is one
// law. A set-point q_d is the reference [q_d, 0]. For per-joint PID with integral action,
// gravity compensation and anti-windup see pid.hpp.
#include <cmath>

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

template <class ScalarT, int N = 1>
class PdController {
 public:
  using Scalar = ScalarT;
  using Measurement = Vector<Scalar, 2 * N>;
  using Reference = Vector<Scalar, 2 * N>;
  using Command = Vector<Scalar, N>;

  PdController(const PdGains<Scalar, N>& gains, Scalar sample_time) noexcept
      : gains_(gains),
        h_(sample_time),
        configured_(gains.validate().ok && valid_sample_time(sample_time)) {
    reset();
  }

  void reset() noexcept {
    u_.setZero();
    faults_.clear();
    guard_.reset();
  }

  /// Dropout and jitter checks (rtmanip/core/sample_monitor.hpp); both off by default.
  void set_sample_checks(const SampleChecks<Scalar>& checks) noexcept { guard_.configure(checks); }
  [[nodiscard]] const SampleChecks<Scalar>& sample_checks() const noexcept {
    return guard_.checks();
  }

  /// One update at the nominal sample time.
  [[nodiscard]] Command step(const Measurement& y, const Reference& r) noexcept {
    return step(y, r, h_);
  }

  /// One update with a measured sample time dt. Invalid gains, dt <= 0 or NaN, or a
  /// non-finite input hold the last command and raise a fault (core/step_guard.hpp).
  [[nodiscard]] Command step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    if (guard_.holds(faults_, configured_, dt, h_, y.allFinite() && r.allFinite(), y)) return u_;
    Command u = gains_.kp.cwiseProduct(r.template head<N>() - y.template head<N>()) +
                gains_.kd.cwiseProduct(r.template tail<N>() - y.template tail<N>()) +
                gains_.feedforward;
    clip_command(u, gains_.u_max, faults_);
    u_ = u;
    return u_;
  }

  [[nodiscard]] const Command& last_command() const noexcept { return u_; }
  [[nodiscard]] const FaultStatus& faults() const noexcept { return faults_; }
  [[nodiscard]] Scalar sample_time() const noexcept { return h_; }
  [[nodiscard]] const PdGains<Scalar, N>& gains() const noexcept { return gains_; }

 private:
  PdGains<Scalar, N> gains_;
  Scalar h_;
  bool configured_;
  Command u_;
  FaultStatus faults_;
  StepGuard<Scalar, 2 * N> guard_;
};

}  // namespace rtmanip
