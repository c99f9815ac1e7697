#pragma once
// The periodic real-time loop: read, update, write, sleep to an absolute deadline.
//
// Sample k has the absolute deadline  d_k = d_0 + round(k h)  on the loop clock (computed
// from k, never accumulated, so nothing drifts) and the nominal instant t_k = t0 + k h,
// computed exactly as ClosedLoop does (rtmanip/core/simulate.hpp). One cycle:
//     sleep_until(d_k); wake = now()            wake-up latency = wake - d_k
//     y_k = hw.read(tick_k); r_k = r(t_k)
//     u_k = controller.step(y_k, r_k)           step time (the controller only)
//     hw.write(tick_k, u_k); end = now()        cycle time = end - wake
//     push telemetry (a full ring drops the sample, counted, never waits)
// The cycle missed its deadline when end > d_{k+1}. The next sample then follows the
// overrun policy:
//   - skip: the first sample whose deadline is still ahead, j = min{ j > k : d_j > end }.
//     Samples k+1 .. j-1 are skipped (counted); the hardware keeps the last command
//     through them (a simulated plant advances over them holding u_k). The command of
//     sample j goes out at its own deadline, not later.
//   - catch_up: sample k+1 at once (its deadline has passed), then the next ones back to
//     back until the schedule is met again; no sample is lost, each late one is counted.
// Nothing in a cycle allocates, locks, blocks (other than the sleep) or throws: the
// histograms and the telemetry ring are allocated by the constructor.
//
// The controller is stepped with its nominal sample time (step(y, r)), so with a simulated
// plant and no deadline miss it sees exactly the samples rtmanip::simulate gives it.
// DtSource::measured steps it with the wake-to-wake interval, DtSource::scheduled with
// (k - k_prev) h (h, or a multiple of h after skipped samples).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/rt/clock.hpp"
#include "rtmanip/rt/hardware.hpp"
#include "rtmanip/rt/histogram.hpp"
#include "rtmanip/rt/spsc_ring.hpp"

namespace rtmanip::rt {

enum class OverrunPolicy : std::uint8_t { skip, catch_up };
enum class DtSource : std::uint8_t { nominal, scheduled, measured };

[[nodiscard]] constexpr const char* to_string(OverrunPolicy p) noexcept {
  return p == OverrunPolicy::skip ? "skip" : "catch_up";
}

struct LoopOptions {
  OverrunPolicy overrun = OverrunPolicy::skip;
  DtSource dt = DtSource::nominal;
  std::size_t telemetry_capacity = std::size_t{1} << 16;  ///< samples; 0 = no telemetry
  Nanoseconds latency_bin_ns = 1000;                      ///< wake-up latency histogram: 1 us bins
  std::size_t latency_bins = 20000;    ///< ... up to 20 ms, then one overflow bin
  Nanoseconds duration_bin_ns = 100;   ///< step and cycle time histograms: 0.1 us bins
  std::size_t duration_bins = 100000;  ///< ... up to 10 ms
};

/// What the loop records per sample, for the telemetry ring.
template <class Scalar, class Measurement, class Reference, class Command>
struct TelemetrySample {
  long k = 0;                  ///< sample index
  Scalar t = Scalar(0);        ///< nominal instant t0 + k h
  Measurement y{};             ///< what read() returned
  Reference r{};               ///< r(t_k)
  Command u{};                 ///< the command written
  Fault faults = Fault::none;  ///< the controller's faults of this step (if it reports any)
  bool fresh = true;           ///< read() delivered a new measurement (false: a dropout)
  Nanoseconds latency_ns = 0;  ///< wake-up time minus deadline
  Nanoseconds step_ns = 0;     ///< controller step
  Nanoseconds cycle_ns = 0;    ///< wake-up to the end of write()
};

/// Counts of a run (read them after the loop has stopped).
struct LoopCounters {
  long requested = 0;          ///< sample instants asked for (k = 0 .. requested-1)
  long samples = 0;            ///< cycles executed
  long deadline_misses = 0;    ///< cycles that ended after the next deadline
  long skipped = 0;            ///< sample instants skipped by the skip policy
  long telemetry_dropped = 0;  ///< samples not recorded because the ring was full
  bool stopped = false;        ///< ended by request_stop() before all samples
  Nanoseconds first_deadline = 0;
  Nanoseconds end_ns = 0;  ///< end of the last cycle
};

/// The sample instants of a run of the given duration: k = 0 .. round(duration / h), the
/// instants rtmanip::simulate records (n samples and the final record at n h).
template <class Scalar>
[[nodiscard]] long samples_for_duration(Scalar duration, Scalar h) noexcept {
  return rtmanip::sample_count(duration, h) + 1;
}

// The controller concept is the simulation loop's, DiscreteControllerFor (core/simulate.hpp).
template <HardwareInterface Hw, class Controller, class RefFn, LoopClock Clock = MonotonicClock,
          LoopSleeper Sleeper = AbsoluteSleeper>
requires DiscreteControllerFor<Controller, typename Hw::Measurement, typename Hw::Command> &&
    requires(RefFn& f, typename Hw::Scalar t) {
  { f(t) } -> std::convertible_to<typename Controller::Reference>;
}
class PeriodicLoop {
 public:
  using Hardware = Hw;
  using Scalar = typename Hw::Scalar;
  using Measurement = typename Hw::Measurement;
  using Command = typename Hw::Command;
  using Reference = typename Controller::Reference;
  using Telemetry = TelemetrySample<Scalar, Measurement, Reference, Command>;

  /// The hardware and the controller are held by reference (they must outlive the loop).
  /// sample_time h is the controller's period (the one it was constructed with).
  PeriodicLoop(Hw& hardware, Controller& controller, RefFn reference, Scalar sample_time,
               const LoopOptions& options = {}, Clock clock = {}, Sleeper sleeper = {})
      : hw_(hardware),
        controller_(controller),
        reference_(std::move(reference)),
        h_(sample_time),
        period_ns_(static_cast<long double>(sample_time) * 1e9L),
        options_(options),
        clock_(std::move(clock)),
        sleeper_(std::move(sleeper)),
        latency_(options.latency_bin_ns, options.latency_bins),
        step_(options.duration_bin_ns, options.duration_bins),
        cycle_(options.duration_bin_ns, options.duration_bins),
        telemetry_(options.telemetry_capacity) {}

  PeriodicLoop(const PeriodicLoop&) = delete;
  PeriodicLoop& operator=(const PeriodicLoop&) = delete;

  /// Prepares a run of sample instants k = 0 .. count-1 whose first deadline is one period
  /// from now; clears the counters and histograms (not the telemetry ring).
  void start(long count) noexcept { start_at(count, clock_.now() + deadline_offset(1)); }
  void start_at(long count, Nanoseconds first_deadline) noexcept {
    counters_ = LoopCounters{};
    counters_.requested = count < 0 ? 0 : count;
    counters_.first_deadline = first_deadline;
    first_deadline_ = first_deadline;
    k_ = 0;
    prev_k_ = -1;
    prev_wake_ = 0;
    latency_.reset();
    step_.reset();
    cycle_.reset();
  }

  /// One cycle (sleep, read, step, write, schedule). False, doing nothing, when the run is
  /// over (all samples done or a stop requested).
  bool cycle() noexcept {
    if (k_ >= counters_.requested) return false;
    if (stop_.load(std::memory_order_relaxed)) {
      counters_.stopped = true;
      return false;
    }
    const Nanoseconds deadline = deadline_at(k_);
    sleeper_.sleep_until(deadline);
    const Nanoseconds wake = clock_.now();

    Tick<Scalar> tick;
    tick.k = k_;
    tick.t = t0_ + static_cast<Scalar>(k_) * h_;  // as ClosedLoop::time()
    tick.h = h_;
    tick.deadline_ns = deadline;

    Telemetry& s = scratch_;
    s.y = hw_.read(tick);
    s.r = reference_(tick.t);
    const Nanoseconds step_begin = clock_.now();
    s.u = step_controller(s.y, s.r, wake);
    const Nanoseconds step_end = clock_.now();
    hw_.write(tick, s.u);
    const Nanoseconds end = clock_.now();

    s.k = k_;
    s.t = tick.t;
    s.faults = Fault::none;
    if constexpr (requires { controller_.faults().last; }) s.faults = controller_.faults().last;
    if constexpr (HasFreshFlag<Hw>) {
      s.fresh = hw_.fresh();
    } else {
      s.fresh = true;
    }
    s.latency_ns = wake - deadline;
    s.step_ns = step_end - step_begin;
    s.cycle_ns = end - wake;
    latency_.record(s.latency_ns);
    step_.record(s.step_ns);
    cycle_.record(s.cycle_ns);
    if (options_.telemetry_capacity > 0 && !telemetry_.try_push(s)) ++counters_.telemetry_dropped;
    ++counters_.samples;
    counters_.end_ns = end;

    long next = k_ + 1;
    if (end > deadline_at(next)) {
      ++counters_.deadline_misses;
      if (options_.overrun == OverrunPolicy::skip) {
        next = first_sample_after(end);
        // Instants past the last requested one are not the run's: not counted as skipped.
        counters_.skipped += std::min(next, counters_.requested) - k_ - 1;
      }
    }
    prev_k_ = k_;
    prev_wake_ = wake;
    k_ = next;
    return true;
  }

  /// Runs start(count), then cycles until done or stopped, on the calling thread.
  void run(long count) noexcept {
    start(count);
    while (cycle()) {
    }
  }

  /// From any thread: the loop ends before its next cycle.
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool stop_requested() const noexcept {
    return stop_.load(std::memory_order_relaxed);
  }

  /// The absolute deadline of sample k: first deadline + round(k h) (no accumulation).
  [[nodiscard]] Nanoseconds deadline_at(long k) const noexcept {
    return first_deadline_ + deadline_offset(k);
  }
  [[nodiscard]] long next_sample() const noexcept { return k_; }
  [[nodiscard]] Scalar sample_time() const noexcept { return h_; }
  [[nodiscard]] const LoopOptions& options() const noexcept { return options_; }
  [[nodiscard]] const LoopCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const Histogram& latency_histogram() const noexcept { return latency_; }
  [[nodiscard]] const Histogram& step_histogram() const noexcept { return step_; }
  [[nodiscard]] const Histogram& cycle_histogram() const noexcept { return cycle_; }
  /// Filled by the loop (the producer); drain it from one other thread (the consumer).
  [[nodiscard]] SpscRing<Telemetry>& telemetry() noexcept { return telemetry_; }
  [[nodiscard]] Hw& hardware() noexcept { return hw_; }
  [[nodiscard]] Controller& controller() noexcept { return controller_; }
  [[nodiscard]] Clock& clock() noexcept { return clock_; }
  [[nodiscard]] Sleeper& sleeper() noexcept { return sleeper_; }

 private:
  [[nodiscard]] Nanoseconds deadline_offset(long k) const noexcept {
    return static_cast<Nanoseconds>(std::llround(static_cast<long double>(k) * period_ns_));
  }

  /// The first sample index whose deadline lies after t.
  [[nodiscard]] long first_sample_after(Nanoseconds t) const noexcept {
    long j = k_ + 2;
    if (period_ns_ > 0.0L) {
      const long double periods = static_cast<long double>(t - first_deadline_) / period_ns_;
      j = std::max(j, static_cast<long>(std::floor(periods)) + 1);
    }
    while (deadline_at(j) <= t) ++j;
    while (j - 1 > k_ + 1 && deadline_at(j - 1) > t) --j;
    return j;
  }

  [[nodiscard]] Command step_controller(const Measurement& y, const Reference& r,
                                        Nanoseconds wake) noexcept {
    if constexpr (requires { controller_.step(y, r, h_); }) {
      if (options_.dt == DtSource::measured && prev_k_ >= 0) {
        const Scalar dt = static_cast<Scalar>(static_cast<double>(wake - prev_wake_) * 1e-9);
        return controller_.step(y, r, dt);
      }
      if (options_.dt == DtSource::scheduled && prev_k_ >= 0) {
        return controller_.step(y, r, static_cast<Scalar>(k_ - prev_k_) * h_);
      }
    }
    return controller_.step(y, r);
  }

  Hw& hw_;
  Controller& controller_;
  RefFn reference_;
  Scalar h_;
  Scalar t0_ = Scalar(0);
  long double period_ns_;
  LoopOptions options_;
  Clock clock_;
  Sleeper sleeper_;
  Histogram latency_;
  Histogram step_;
  Histogram cycle_;
  SpscRing<Telemetry> telemetry_;
  Telemetry scratch_{};
  LoopCounters counters_{};
  Nanoseconds first_deadline_ = 0;
  long k_ = 0;
  long prev_k_ = -1;
  Nanoseconds prev_wake_ = 0;
  std::atomic<bool> stop_{false};
};

}  // namespace rtmanip::rt
