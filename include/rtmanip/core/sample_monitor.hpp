#pragma once
// Checks on the sample stream that every controller runs before its law: a sensor dropout
// (the same measurement delivered again) and sample-time jitter. Both are off by default.
//
// - stale_limit = n > 0: when a measurement is bit-for-bit equal to the one before it for
//   n samples in a row, it is stale: the controller raises Fault::stale_measurement and
//   holds its last command without touching its state, until a different measurement
//   arrives, but for at most stale_hold_max stale samples in a row. After that it computes
//   with the repeated measurement again (still raising the fault), because a reading that
//   never changes is as likely a plant at rest as a lost sensor: a plant at rest under a
//   held command stays at rest, and an unbounded hold would never let it start. A sensor
//   that is really lost must be handled by the application from the latched fault.
//   Only enable the check where an unchanged reading means a lost sample (a noisy or
//   high-resolution sensor); a quantized encoder on a resting joint repeats legitimately.
// - jitter_tolerance = j > 0: |dt - h| > j h returns Fault::sample_time_jitter. This is a
//   report, not a hold: the controller goes on with the measured dt.
// NaN entries compare equal to NaN here, so a channel a controller does not read (NaN by
// contract) does not hide a dropout.
#include <cmath>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip {

template <class Scalar>
struct SampleChecks {
  int stale_limit = 0;                  ///< repeated samples before one is stale; 0 = off
  Scalar jitter_tolerance = Scalar(0);  ///< allowed |dt - h| / h; 0 = off
  int stale_hold_max = 10;              ///< stale samples held in a row, at most

  [[nodiscard]] bool validate() const noexcept {
    return stale_limit >= 0 && stale_hold_max >= 0 && std::isfinite(jitter_tolerance) &&
           jitter_tolerance >= Scalar(0);
  }
};

template <class Scalar, int M>
class SampleMonitor {
 public:
  using Measurement = Vector<Scalar, M>;

  void configure(const SampleChecks<Scalar>& checks) noexcept {
    checks_ = checks.validate() ? checks : SampleChecks<Scalar>{};
    reset();
  }
  void reset() noexcept {
    have_prev_ = false;
    repeats_ = 0;
    held_ = 0;
    prev_.setZero();
  }

  struct Verdict {
    Fault report = Fault::none;  ///< stale_measurement and/or sample_time_jitter
    bool hold = false;           ///< hold the last command (a stale sample within the limit)
  };

  /// Call once per step with a finite-checked dt, after the measurement passed its own
  /// checks.
  [[nodiscard]] Verdict check(const Measurement& y, Scalar dt, Scalar h) noexcept {
    Verdict v;
    Fault& f = v.report;
    if (checks_.jitter_tolerance > Scalar(0) && h > Scalar(0) &&
        std::abs(dt - h) > checks_.jitter_tolerance * h) {
      f |= Fault::sample_time_jitter;
    }
    if (checks_.stale_limit > 0) {
      if (have_prev_ && same(y, prev_)) {
        if (repeats_ < checks_.stale_limit) ++repeats_;
      } else {
        repeats_ = 0;
        held_ = 0;
      }
      prev_ = y;
      have_prev_ = true;
      if (repeats_ >= checks_.stale_limit) {
        f |= Fault::stale_measurement;
        if (held_ < checks_.stale_hold_max) {
          ++held_;
          v.hold = true;
        }
      }
    }
    return v;
  }

  /// check(), with its verdict applied to a controller's faults: raises the reports and,
  /// for a stale sample within the hold limit, Fault::stale_measurement as a hold. Returns
  /// true when the controller must hold its last command.
  [[nodiscard]] bool holds(FaultStatus& faults, const Measurement& y, Scalar dt,
                           Scalar h) noexcept {
    const Verdict v = check(y, dt, h);
    if (any(v.report)) faults.raise(v.report);
    if (v.hold) faults.hold(Fault::stale_measurement);
    return v.hold;
  }

  [[nodiscard]] const SampleChecks<Scalar>& checks() const noexcept { return checks_; }

 private:
  [[nodiscard]] static bool same(const Measurement& a, const Measurement& b) noexcept {
    for (int i = 0; i < M; ++i) {
      const bool both_nan = std::isnan(a(i)) && std::isnan(b(i));
      if (!(a(i) == b(i) || both_nan)) return false;
    }
    return true;
  }

  SampleChecks<Scalar> checks_{};
  Measurement prev_ = Measurement::Zero();
  int repeats_ = 0;
  int held_ = 0;
  bool have_prev_ = false;
};

}  // namespace rtmanip
