#pragma once
// The checks every controller runs at the top of step(), in one place:
//   1. an invalid configuration (parameters that failed validate()) holds the last
//      command and raises Fault::invalid_parameters, at every step;
//   2. a sample time dt <= 0, NaN or Inf holds and raises Fault::bad_sample_time;
//   3. a NaN or Inf among the inputs the law reads holds and raises Fault::non_finite_input;
//   4. the sample-stream checks of SampleMonitor (dropout, jitter; off by default).
// A step that holds leaves the controller state untouched.
#include <cmath>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/sample_monitor.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip {

/// Clips each command u_i to [-u_max_i, u_max_i] where u_max_i > 0 (0: no limit), raising
/// Fault::saturated when one was clipped.
template <class Scalar, int N>
void clip_command(Vector<Scalar, N>& u, const Vector<Scalar, N>& u_max,
                  FaultStatus& faults) noexcept {
  for (int i = 0; i < N; ++i) {
    const Scalar lim = u_max(i);
    if (lim > Scalar(0) && std::abs(u(i)) > lim) {
      u(i) = std::copysign(lim, u(i));
      faults.raise(Fault::saturated);
    }
  }
}

template <class Scalar, int M>
class StepGuard {
 public:
  using Measurement = Vector<Scalar, M>;

  void configure(const SampleChecks<Scalar>& checks) noexcept { monitor_.configure(checks); }
  [[nodiscard]] const SampleChecks<Scalar>& checks() const noexcept { return monitor_.checks(); }
  void reset() noexcept { monitor_.reset(); }

  /// Starts the step (clears faults.last) and runs the checks. Returns true when the
  /// controller must hold its last command. `inputs_finite` is the controller's own test
  /// of the entries it reads (usually y.allFinite() && r.allFinite()).
  [[nodiscard]] bool holds(FaultStatus& faults, bool configured, Scalar dt, Scalar h,
                           bool inputs_finite, const Measurement& y) noexcept {
    faults.begin_step();
    if (!configured) {
      faults.hold(Fault::invalid_parameters);
      return true;
    }
    if (!valid_sample_time(dt)) {
      faults.hold(Fault::bad_sample_time);
      return true;
    }
    if (!inputs_finite) {
      faults.hold(Fault::non_finite_input);
      return true;
    }
    return monitor_.holds(faults, y, dt, h);
  }

 private:
  SampleMonitor<Scalar, M> monitor_;
};

}  // namespace rtmanip
