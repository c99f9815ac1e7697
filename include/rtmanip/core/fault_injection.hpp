#pragma once
// Fault injection in the simulation loop: the loop of simulate.hpp with a plan of sensor,
// timing and actuator faults applied between the plant and the controller.
//
// Kinds of fault, each active over a window of sample indices [first, last]:
//   - nan_measurement: every entry of the measurement is NaN;
//   - dropout: the controller receives the previous delivered measurement again (the
//     sample is repeated, as a driver that holds its last value does);
//   - jitter: the interval to the next sample is h (1 + j w_k), w_k uniform in [-1, 1]
//     from a fixed-seed generator, j = plan.jitter_fraction (0.2 for +-20 %); the
//     controller is called with step(y, r, dt) and dt the interval just elapsed;
//   - actuator_saturation: the plant receives the command clipped to +-plan.actuator_limit
//     (a weaker actuator than the controller assumes, e.g. a current limit).
// Outside every window the loop is the fault-free loop with dt = h.
// Nothing here allocates: the plan is a fixed array, the loop holds its buffers.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/simulate.hpp"

namespace rtmanip {

enum class InjectedFault : std::uint8_t { nan_measurement, dropout, jitter, actuator_saturation };

struct FaultWindow {
  InjectedFault kind = InjectedFault::nan_measurement;
  long first = 0;  ///< first sample index affected
  long last = -1;  ///< last sample index affected (inclusive)
};

template <class Scalar, int NInput, int MaxWindows = 8>
struct FaultPlan {
  std::array<FaultWindow, MaxWindows> windows{};
  int count = 0;
  Scalar jitter_fraction = Scalar(0.2);
  std::uint32_t jitter_seed = 12345u;
  Vector<Scalar, NInput> actuator_limit =
      Vector<Scalar, NInput>::Constant(std::numeric_limits<Scalar>::infinity());

  /// Adds a window; false when the plan is full.
  bool add(InjectedFault kind, long first, long last) noexcept {
    if (count >= MaxWindows) return false;
    windows[static_cast<std::size_t>(count++)] = FaultWindow{kind, first, last};
    return true;
  }
  [[nodiscard]] bool active(InjectedFault kind, long k) const noexcept {
    for (int i = 0; i < count; ++i) {
      const FaultWindow& w = windows[static_cast<std::size_t>(i)];
      if (w.kind == kind && k >= w.first && k <= w.last) return true;
    }
    return false;
  }
};

/// One sample of the faulty loop, as the sink sees it.
template <Plant P, class Reference>
struct InjectedSample {
  long k;
  typename P::Scalar t;   ///< actual sample instant
  typename P::Scalar dt;  ///< interval given to the controller
  const typename P::State& x;
  const typename P::Output& y;  ///< the measurement the controller received
  const Reference& r;
  const typename P::Input& u;        ///< the controller's command
  const typename P::Input& applied;  ///< what the actuator delivered
};

template <Plant P, class C, class RefFn, class Advancer>
requires DiscreteControllerFor<C, typename P::Output, typename P::Input> && AdvancerFor<Advancer, P>
class FaultInjectingLoop {
 public:
  using Scalar = typename P::Scalar;
  using State = typename P::State;
  using Input = typename P::Input;
  using Output = typename P::Output;
  using Reference = typename C::Reference;
  using Plan = FaultPlan<Scalar, P::kInputs>;

  FaultInjectingLoop(const P& plant, C& controller, RefFn reference, Advancer advancer,
                     Scalar sample_time, const State& x0, const Plan& plan)
      : plant_(plant),
        controller_(controller),
        reference_(std::move(reference)),
        advancer_(std::move(advancer)),
        h_(sample_time),
        plan_(plan),
        rng_(plan.jitter_seed == 0u ? 1u : plan.jitter_seed),
        x_(x0) {
    u_.setZero();
    applied_.setZero();
    y_.setZero();
    delivered_.setZero();
  }

  /// Measure (with faults), control, record, then advance over the next interval.
  template <class Sink>
  void step(Sink&& sink) {
    sample(sink);
    const Scalar interval = next_interval();
    advancer_.advance(plant_, t_, x_, applied_, interval);
    t_ += interval;
    dt_ = interval;
    ++k_;
  }

  /// Measure, control and record at the current instant without advancing.
  template <class Sink>
  void sample(Sink&& sink) {
    y_ = plant_.output(t_, x_);
    if (plan_.active(InjectedFault::dropout, k_) && k_ > 0) {
      y_ = delivered_;
    } else if (plan_.active(InjectedFault::nan_measurement, k_)) {
      y_.setConstant(std::numeric_limits<Scalar>::quiet_NaN());
    }
    delivered_ = y_;
    r_ = reference_(t_);
    u_ = controller_.step(y_, r_, dt_);
    applied_ = u_;
    if (plan_.active(InjectedFault::actuator_saturation, k_)) {
      applied_ = u_.cwiseMax(-plan_.actuator_limit).cwiseMin(plan_.actuator_limit);
    }
    sink(InjectedSample<P, Reference>{k_, t_, dt_, x_, y_, r_, u_, applied_});
  }

  [[nodiscard]] Scalar time() const noexcept { return t_; }
  [[nodiscard]] long sample_index() const noexcept { return k_; }
  [[nodiscard]] const State& state() const noexcept { return x_; }

 private:
  // xorshift32: a fixed, portable sequence for the jitter.
  [[nodiscard]] Scalar uniform_pm1() noexcept {
    rng_ ^= rng_ << 13;
    rng_ ^= rng_ >> 17;
    rng_ ^= rng_ << 5;
    return Scalar(2) * static_cast<Scalar>(static_cast<double>(rng_) / 4294967295.0) - Scalar(1);
  }
  [[nodiscard]] Scalar next_interval() noexcept {
    if (!plan_.active(InjectedFault::jitter, k_)) return h_;
    return h_ * (Scalar(1) + plan_.jitter_fraction * uniform_pm1());
  }

  const P& plant_;
  C& controller_;
  RefFn reference_;
  Advancer advancer_;
  Scalar h_;
  Plan plan_;
  std::uint32_t rng_;
  long k_ = 0;
  Scalar t_ = Scalar(0);
  Scalar dt_ = h_;
  State x_;
  Output y_;
  Output delivered_;
  Reference r_{};
  Input u_;
  Input applied_;
};

}  // namespace rtmanip
