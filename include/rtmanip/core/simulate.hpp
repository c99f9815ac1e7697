#pragma once
// The one simulation loop: any Plant with any discrete controller at sample time h.
//
// At each sample instant t_k = t0 + k h the loop reads y_k = h(t_k, x_k) and the
// reference r_k = r(t_k), asks the controller for u_k = step(y_k, r_k), records the
// sample, then advances the plant from t_k to t_{k+1} holding u_k (zero-order hold).
// The first controller update happens at t = t0. The advancer may be a fixed-step method
// (FixedStep<Rk4>{substeps}) or the CVODE advancer of rtmanip::solvers.
#include <cmath>
#include <concepts>
#include <cstddef>
#include <utility>
#include <vector>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/plant.hpp"

namespace rtmanip {

/// A discrete controller for measurements Y and commands U: a Reference type of its own
/// and step(y, r) -> U. The one controller concept of both loops: this file's (Y, U the
/// plant's Output and Input) and the real-time PeriodicLoop's (the hardware's Measurement
/// and Command, rt/periodic_loop.hpp). Neither loop calls reset(), so it is not required.
template <class C, class Y, class U>
concept DiscreteControllerFor = requires(C& c, const Y& y, const typename C::Reference& r) {
  typename C::Reference;
  { c.step(y, r) } -> std::convertible_to<U>;
};

template <class A, class P>
concept AdvancerFor = Plant<P> && requires(A& a, const P& p, typename P::Scalar t,
                                           typename P::State& x, const typename P::Input& u) {
  {a.advance(p, t, x, u, t)};
};

/// One recorded sample. References point into the loop; copy what you keep. `fault` is
/// what the controller raised at this step (its faults().last; none for a controller
/// without fault reporting), so a sink can count faulty samples without a wrapper.
template <Plant P, class Reference>
struct Sample {
  long k;
  typename P::Scalar t;
  const typename P::State& x;
  const typename P::Output& y;
  const Reference& r;
  const typename P::Input& u;
  Fault fault = Fault::none;
};

/// The faults a controller raised at its last step (Fault::none if it reports none).
template <class C>
[[nodiscard]] Fault last_faults(const C& c) noexcept {
  if constexpr (requires { c.faults().last; }) {
    return c.faults().last;
  } else {
    return Fault::none;
  }
}

/// A sink that ignores everything (for benchmarks and allocation tests).
struct NullSink {
  template <class S>
  void operator()(const S&) const noexcept {}
};

/// Stores every sample in storage reserved up front; recording never allocates.
/// Samples past the reserved capacity are counted in `dropped` and not stored.
template <Plant P, class Reference>
class RecordingSink {
 public:
  using Scalar = typename P::Scalar;
  explicit RecordingSink(std::size_t capacity) {
    t_.reserve(capacity);
    x_.reserve(capacity);
    y_.reserve(capacity);
    r_.reserve(capacity);
    u_.reserve(capacity);
  }
  void operator()(const Sample<P, Reference>& s) noexcept {
    if (t_.size() == t_.capacity()) {
      ++dropped_;
      return;
    }
    t_.push_back(s.t);
    x_.push_back(s.x);
    y_.push_back(s.y);
    r_.push_back(s.r);
    u_.push_back(s.u);
  }
  [[nodiscard]] std::size_t size() const noexcept { return t_.size(); }
  [[nodiscard]] std::size_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] const std::vector<Scalar>& t() const noexcept { return t_; }
  [[nodiscard]] const auto& x() const noexcept { return x_; }
  [[nodiscard]] const auto& y() const noexcept { return y_; }
  [[nodiscard]] const auto& r() const noexcept { return r_; }
  [[nodiscard]] const auto& u() const noexcept { return u_; }

 private:
  std::vector<Scalar> t_;
  std::vector<typename P::State> x_;
  std::vector<typename P::Output> y_;
  std::vector<Reference> r_;
  std::vector<typename P::Input> u_;
  std::size_t dropped_ = 0;
};

/// The closed loop as a value: plant (by reference), controller (by reference), reference
/// generator and advancer (by value). step() performs exactly one sample.
template <Plant P, class C, class RefFn, class Advancer>
requires DiscreteControllerFor<C, typename P::Output, typename P::Input> && AdvancerFor<Advancer, P>
class ClosedLoop {
 public:
  using Scalar = typename P::Scalar;
  using State = typename P::State;
  using Input = typename P::Input;
  using Output = typename P::Output;
  using Reference = typename C::Reference;

  ClosedLoop(const P& plant, C& controller, RefFn reference, Advancer advancer, Scalar sample_time,
             const State& x0, Scalar t0 = Scalar(0))
      : plant_(plant),
        controller_(controller),
        reference_(std::move(reference)),
        advancer_(std::move(advancer)),
        h_(sample_time),
        t0_(t0),
        x_(x0) {
    u_.setZero();
    y_.setZero();
  }

  /// Measure, control and record at the current sample instant, without advancing.
  template <class Sink>
  void sample(Sink&& sink) {
    const Scalar t = time();
    y_ = plant_.output(t, x_);
    r_ = reference_(t);
    u_ = controller_.step(y_, r_);
    sink(Sample<P, Reference>{k_, t, x_, y_, r_, u_, last_faults(controller_)});
  }

  /// One sample period: measure, control, record, then advance to the next instant
  /// holding the command (ZOH).
  template <class Sink>
  void step(Sink&& sink) {
    sample(sink);
    advancer_.advance(plant_, time(), x_, u_, h_);
    ++k_;
  }

  /// Sample instant k is t0 + k h (computed, not accumulated, so there is no drift).
  [[nodiscard]] Scalar time() const noexcept { return t0_ + static_cast<Scalar>(k_) * h_; }
  [[nodiscard]] long sample_index() const noexcept { return k_; }
  [[nodiscard]] const State& state() const noexcept { return x_; }
  [[nodiscard]] const Input& command() const noexcept { return u_; }
  [[nodiscard]] Scalar sample_time() const noexcept { return h_; }
  [[nodiscard]] Advancer& advancer() noexcept { return advancer_; }

 private:
  const P& plant_;
  C& controller_;
  RefFn reference_;
  Advancer advancer_;
  Scalar h_;
  Scalar t0_;
  long k_ = 0;
  State x_;
  Output y_;
  Reference r_{};
  Input u_;
};

/// Number of samples that cover [0, duration] at period h (rounded to the nearest).
template <class Scalar>
[[nodiscard]] long sample_count(Scalar duration, Scalar h) noexcept {
  return static_cast<long>(std::llround(static_cast<double>(duration) / static_cast<double>(h)));
}

/// Runs n samples (t0 .. t0 + (n-1) h), then records the final state at t0 + n h with
/// one more controller update so that the record spans [t0, t0 + n h]. Returns x(t0 + n h).
template <Plant P, class C, class RefFn, class Advancer, class Sink>
requires DiscreteControllerFor<C, typename P::Output, typename P::Input> && AdvancerFor<Advancer, P>
typename P::State simulate(const P& plant, C& controller, RefFn reference, Advancer advancer,
                           typename P::Scalar sample_time, const typename P::State& x0,
                           long n_samples, Sink&& sink) {
  ClosedLoop<P, C, RefFn, Advancer> loop(plant, controller, std::move(reference),
                                         std::move(advancer), sample_time, x0);
  for (long k = 0; k < n_samples; ++k) {
    loop.step(sink);
  }
  loop.sample(sink);  // final record at t0 + n h, without advancing
  return loop.state();
}

}  // namespace rtmanip
