#pragma once
// The skeleton every sampled controller shares, written once: a CRTP base that owns the
// sample time h, whether the controller is configured, the last command, the fault status
// and the step guard (core/step_guard.hpp), and offers the public interface
//     reset(), set_sample_checks(), sample_checks(), step(y, r), step(y, r, dt),
//     last_command(), faults(), sample_time().
// A law derives from it as
//     class MyLaw : public DiscreteController<MyLaw, Scalar, NY, NR, NU> {
//       friend DiscreteController<MyLaw, Scalar, NY, NR, NU>;
//       Command do_step(const Measurement& y, const Reference& r, Scalar dt) noexcept;
//     };
// and is constructed with (sample_time, configured), configured being its parameters'
// validate().ok && valid_sample_time(h); its constructor then calls reset().
//
// step(y, r, dt) runs the guard (invalid configuration, dt <= 0 / NaN / Inf, a non-finite
// input, the sample-stream checks); a step that holds returns the last command and leaves
// the law untouched. Otherwise it calls the law's private do_step(y, r, dt), which returns
// the new command (the base stores it as last_command()); a law that holds on its own
// (e.g. a solver failure) raises the fault through fault_status() and returns
// last_command(). step(y, r) is step(y, r, sample_time()).
//
// Hooks a law may define (privately; the base is its friend), each with a default here:
//   - bool inputs_finite(y, r) const: the finite-input test of the guard, over the entries
//     the law reads (default y.allFinite() && r.allFinite());
//   - Command do_reset(): resets the law's own state and returns the command reset()
//     leaves (default: nothing to reset, command zero);
//   - void on_hold(dt): called when the guard holds a step (default: nothing).
// All of it is noexcept, never allocates, throws or prints.
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/sample_monitor.hpp"
#include "rtmanip/core/step_guard.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip {

/// Measurement y (NY), reference r (NR), command u (NU), all Vector<Scalar, N>.
template <class Derived, class ScalarT, int NY, int NR, int NU>
class DiscreteController {
 public:
  using Scalar = ScalarT;
  using Measurement = Vector<Scalar, NY>;
  using Reference = Vector<Scalar, NR>;
  using Command = Vector<Scalar, NU>;

  /// Clears the faults and the sample checks' history, resets the law (its do_reset())
  /// and sets the command to the one do_reset() returns.
  void reset() noexcept { reset_to(derived().do_reset()); }

  /// Dropout and jitter checks (rtmanip/core/sample_monitor.hpp); both off by default.
  void set_sample_checks(const SampleChecks<Scalar>& checks) noexcept { guard_.configure(checks); }
  [[nodiscard]] const SampleChecks<Scalar>& sample_checks() const noexcept {
    return guard_.checks();
  }

  /// One update at the nominal sample time.
  [[nodiscard]] Command step(const Measurement& y, const Reference& r) noexcept {
    return step(y, r, h_);
  }

  /// One update with a measured sample time dt. Invalid parameters, dt <= 0 or NaN, or a
  /// non-finite input hold the last command and raise a fault (core/step_guard.hpp).
  [[nodiscard]] Command step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    Derived& law = derived();
    if (guard_.holds(faults_, configured_, dt, h_, law.inputs_finite(y, r), y)) {
      law.on_hold(dt);
      return u_;
    }
    u_ = law.do_step(y, r, dt);
    return u_;
  }

  [[nodiscard]] const Command& last_command() const noexcept { return u_; }
  [[nodiscard]] const FaultStatus& faults() const noexcept { return faults_; }
  [[nodiscard]] Scalar sample_time() const noexcept { return h_; }

 protected:
  /// configured: the law's parameters passed validate() and the sample time is valid;
  /// when false, every step holds and raises Fault::invalid_parameters.
  DiscreteController(Scalar sample_time, bool configured) noexcept
      : h_(sample_time), configured_(configured) {
    u_.setZero();
  }

  /// The fault status, for the law to raise or hold on faults of its own.
  [[nodiscard]] FaultStatus& fault_status() noexcept { return faults_; }
  [[nodiscard]] bool configured() const noexcept { return configured_; }

  /// The end of a law with command limits: a non-finite u holds the last command and
  /// raises `fault` (Fault::solver for the law's own arithmetic, Fault::non_finite_input
  /// where the model failed at the state); otherwise u is clipped to +-u_max (0: no limit,
  /// Fault::saturated where it clips).
  [[nodiscard]] Command finite_and_limited(Command u, const Command& u_max, Fault fault) noexcept {
    if (!u.allFinite()) {
      faults_.hold(fault);
      return u_;
    }
    clip_command(u, u_max, faults_);
    return u;
  }

  /// The skeleton's part of reset() with the command set to u; the law's state is the
  /// caller's (for a law with a reset of its own, e.g. ModifiedPid::reset(u0)).
  void reset_to(const Command& u) noexcept {
    u_ = u;
    faults_.clear();
    guard_.reset();
  }

  // Default hooks (see the top of this file); a law hides them with its own.
  [[nodiscard]] bool inputs_finite(const Measurement& y, const Reference& r) const noexcept {
    return y.allFinite() && r.allFinite();
  }
  [[nodiscard]] Command do_reset() noexcept { return Command::Zero(); }
  void on_hold(Scalar /*dt*/) noexcept {}

 private:
  [[nodiscard]] Derived& derived() noexcept { return static_cast<Derived&>(*this); }

  Scalar h_;
  bool configured_;
  Command u_;
  FaultStatus faults_;
  StepGuard<Scalar, NY> guard_;
};

}  // namespace rtmanip
