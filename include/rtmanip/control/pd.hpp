#pragma once
// Joint-space PD control with an optional constant feed-forward and output limits:
//     u = Kp (q_d - q) - Kd q_dot + u_ff,   clipped to [-u_max, u_max] when limits are set.
// Measurement [q, q_dot] (2N), reference q_d (N), command u (N).
//
// Scenario keys (controller:): type: pd, kp, kd, feedforward (N m), u_max (N m, 0 = none),
// setpoint (rad).
#include <cmath>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/sample_monitor.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip {

template <class Scalar, int N>
struct PdGains {
  Vector<Scalar, N> kp = Vector<Scalar, N>::Zero();
  Vector<Scalar, N> kd = Vector<Scalar, N>::Zero();
  Vector<Scalar, N> feedforward = Vector<Scalar, N>::Zero();
  Vector<Scalar, N> u_max = Vector<Scalar, N>::Zero();  ///< 0 = no limit on that axis
  /// Gains must be finite and non-negative.
  [[nodiscard]] bool validate() const noexcept {
    return kp.allFinite() && kd.allFinite() && feedforward.allFinite() && u_max.allFinite() &&
           (kp.array() >= 0).all() && (kd.array() >= 0).all() && (u_max.array() >= 0).all();
  }
};

template <class ScalarT, int N = 1>
class PdController {
 public:
  using Scalar = ScalarT;
  using Measurement = Vector<Scalar, 2 * N>;
  using Reference = Vector<Scalar, N>;
  using Command = Vector<Scalar, N>;

  PdController(const PdGains<Scalar, N>& gains, Scalar sample_time) noexcept
      : gains_(gains), h_(sample_time) {
    reset();
  }

  void reset() noexcept {
    u_.setZero();
    faults_.clear();
    monitor_.reset();
  }

  /// Dropout and jitter checks (rtmanip/core/sample_monitor.hpp); both off by default.
  void set_sample_checks(const SampleChecks<Scalar>& checks) noexcept { monitor_.configure(checks); }
  [[nodiscard]] const SampleChecks<Scalar>& sample_checks() const noexcept {
    return monitor_.checks();
  }

  /// One update at the nominal sample time.
  [[nodiscard]] Command step(const Measurement& y, const Reference& r) noexcept {
    return step(y, r, h_);
  }

  /// One update with a measured sample time dt. dt <= 0 or NaN, or a non-finite input,
  /// holds the last command and raises a fault; the controller state is untouched.
  [[nodiscard]] Command step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    faults_.begin_step();
    if (!valid_sample_time(dt)) {
      faults_.hold(Fault::bad_sample_time);
      return u_;
    }
    if (!y.allFinite() || !r.allFinite()) {
      faults_.hold(Fault::non_finite_input);
      return u_;
    }
    if (monitor_.holds(faults_, y, dt, h_)) return u_;
    Command u = gains_.kp.cwiseProduct(r - y.template head<N>()) -
                gains_.kd.cwiseProduct(y.template tail<N>()) + gains_.feedforward;
    for (int i = 0; i < N; ++i) {
      const Scalar lim = gains_.u_max(i);
      if (lim > Scalar(0) && std::abs(u(i)) > lim) {
        u(i) = std::copysign(lim, u(i));
        faults_.raise(Fault::saturated);
      }
    }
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
  Command u_;
  FaultStatus faults_;
  SampleMonitor<Scalar, 2 * N> monitor_;
};

}  // namespace rtmanip
