#pragma once
// Runs a PeriodicLoop on a real-time thread (rtmanip/rt/realtime_thread.hpp) while a
// non-real-time thread drains its telemetry ring into a caller's sink, and sums the run up
// in a report: sample counts, deadline misses, wake-up latency and step-time percentiles
// from the loop's histograms, and the privileges the process was granted.
//
//     rtmanip::rt::PeriodicLoop loop(hw, controller, r, h, loop_options);
//     rtmanip::rt::RtRunner runner(loop);
//     runner.start(rtmanip::rt::samples_for_duration(duration, h), thread_options,
//                  [&](const auto& s) { csv(s); });   // called on the drain thread
//     ...                                              // runner.request_stop() to end early
//     const rtmanip::rt::RtReport report = runner.wait();
//     rtmanip::rt::write_report_json(std::cout, report);
//
// The sink runs on the drain thread and may allocate, format and write; if it cannot keep
// up, the ring fills and the loop drops (and counts) samples instead of waiting.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <iosfwd>
#include <string>
#include <thread>
#include <utility>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/rt/hardware.hpp"
#include "rtmanip/rt/histogram.hpp"
#include "rtmanip/rt/periodic_loop.hpp"
#include "rtmanip/rt/realtime_thread.hpp"

namespace rtmanip::rt {

/// Percentiles of a duration histogram, in microseconds (upper bin edges, see Histogram).
struct DurationStats {
  std::uint64_t count = 0;
  double min_us = 0, p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0;
};

[[nodiscard]] DurationStats summarize(const Histogram& h) noexcept;

struct RtReport {
  double sample_time_s = 0;
  OverrunPolicy overrun = OverrunPolicy::skip;
  long requested = 0;  ///< sample instants asked for
  long samples = 0;    ///< cycles executed
  long deadline_misses = 0;
  long skipped = 0;  ///< sample instants skipped (skip policy)
  long telemetry_dropped = 0;
  bool stopped = false;    ///< ended early by request_stop()
  double wall_time_s = 0;  ///< first deadline to the end of the last cycle
  DurationStats wakeup_latency, step_time, cycle_time;
  bool realtime_thread = false;  ///< run by RtRunner (privileges below are meaningful)
  Privileges privileges{};
  bool has_hardware_stats = false;
  HardwareStats hardware{};
  Fault faults_latched = Fault::none;  ///< the controller's latched faults at the end
  std::uint32_t fault_holds = 0;       ///< steps in which the controller held its command
};

/// The report of a loop that has stopped.
template <class Loop>
[[nodiscard]] RtReport make_report(Loop& loop, const Privileges* privileges = nullptr) {
  RtReport r;
  const LoopCounters& c = loop.counters();
  r.sample_time_s = static_cast<double>(loop.sample_time());
  r.overrun = loop.options().overrun;
  r.requested = c.requested;
  r.samples = c.samples;
  r.deadline_misses = c.deadline_misses;
  r.skipped = c.skipped;
  r.telemetry_dropped = c.telemetry_dropped;
  r.stopped = c.stopped;
  r.wall_time_s = c.samples > 0 ? static_cast<double>(c.end_ns - c.first_deadline) * 1e-9 : 0.0;
  r.wakeup_latency = summarize(loop.latency_histogram());
  r.step_time = summarize(loop.step_histogram());
  r.cycle_time = summarize(loop.cycle_histogram());
  if (privileges != nullptr) {
    r.realtime_thread = true;
    r.privileges = *privileges;
  }
  using Hw = typename Loop::Hardware;
  if constexpr (HasHardwareStats<Hw>) {
    r.has_hardware_stats = true;
    r.hardware = loop.hardware().stats();
  }
  if constexpr (requires { loop.controller().faults().latched; }) {
    r.faults_latched = loop.controller().faults().latched;
    r.fault_holds = loop.controller().faults().count;
  }
  return r;
}

/// "stale_measurement|saturated", or "none".
[[nodiscard]] std::string fault_names(Fault f);
/// The report as one JSON object (keys as in RtReport; durations in microseconds).
void write_report_json(std::ostream& os, const RtReport& r);
/// The report as a few human-readable lines.
void write_report_text(std::ostream& os, const RtReport& r);
/// The histogram as CSV rows "<column>_us,count" from 0 to the bin of the largest value
/// (then one row for the overflow bin when it is not empty, at its lower edge), merging
/// merge_bins adjacent bins per row.
void write_histogram_csv(std::ostream& os, const Histogram& h, std::size_t merge_bins = 1,
                         const char* column = "latency");

/// A telemetry sink that writes CSV rows: k,t_s,y0..,r0..,u0..,faults,fresh,latency_us,
/// step_us,cycle_us (the header first). Runs on the drain thread.
class TelemetryCsv {
 public:
  explicit TelemetryCsv(std::ostream& os) : os_(&os) {}
  template <class Telemetry>
  void operator()(const Telemetry& s) {
    if (!header_done_) {
      begin_row();
      text("k,t_s");
      for (int i = 0; i < static_cast<int>(s.y.size()); ++i) name("y", i);
      for (int i = 0; i < static_cast<int>(s.r.size()); ++i) name("r", i);
      for (int i = 0; i < static_cast<int>(s.u.size()); ++i) name("u", i);
      text(",faults,fresh,latency_us,step_us,cycle_us");
      end_row();
      header_done_ = true;
    }
    begin_row();
    integer(s.k);
    number(static_cast<double>(s.t));
    for (int i = 0; i < static_cast<int>(s.y.size()); ++i) number(static_cast<double>(s.y(i)));
    for (int i = 0; i < static_cast<int>(s.r.size()); ++i) number(static_cast<double>(s.r(i)));
    for (int i = 0; i < static_cast<int>(s.u.size()); ++i) number(static_cast<double>(s.u(i)));
    integer(static_cast<long>(s.faults));
    integer(s.fresh ? 1 : 0);
    number(static_cast<double>(s.latency_ns) * 1e-3);
    number(static_cast<double>(s.step_ns) * 1e-3);
    number(static_cast<double>(s.cycle_ns) * 1e-3);
    end_row();
  }

 private:
  void begin_row() { first_ = true; }
  void text(const char* t);
  void name(const char* prefix, int i);
  void integer(long v);
  void number(double v);
  void end_row();
  std::ostream* os_;
  bool header_done_ = false;
  bool first_ = true;
};

template <class Loop>
class RtRunner {
 public:
  using Telemetry = typename Loop::Telemetry;
  using Sink = std::function<void(const Telemetry&)>;

  explicit RtRunner(Loop& loop) : loop_(loop) {}
  ~RtRunner() {
    if (started_) {
      loop_.request_stop();
      (void)wait();
    }
  }
  RtRunner(const RtRunner&) = delete;
  RtRunner& operator=(const RtRunner&) = delete;

  /// Starts `count` sample instants on a real-time thread and the drain thread that hands
  /// each telemetry sample to sink (may be empty) every drain_period. Prints the one line
  /// about privileges to options.log. False (error()) when no thread could be started.
  bool start(long count, const RtThreadOptions& options = {}, Sink sink = {},
             std::chrono::milliseconds drain_period = std::chrono::milliseconds(10)) {
    if (started_) return false;
    count_ = count;
    sink_ = std::move(sink);
    finished_.store(false, std::memory_order_relaxed);
    if (!thread_.start(options, &RtRunner::body, this)) return false;
    started_ = true;
    if (options.log != nullptr) {
      std::fprintf(options.log, "rtmanip rt: %s\n", describe(thread_.privileges()).c_str());
    }
    drainer_ = std::thread([this, drain_period] {
      while (!finished_.load(std::memory_order_acquire)) {
        drain();
        std::this_thread::sleep_for(drain_period);
      }
      drain();
    });
    return true;
  }

  /// From any thread: the loop ends before its next cycle.
  void request_stop() noexcept { loop_.request_stop(); }
  /// True once the loop has returned (all samples done or stopped).
  [[nodiscard]] bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }

  /// Waits for the loop, drains what is left into the sink and returns the report.
  RtReport wait() {
    if (!started_) return make_report(loop_, nullptr);
    thread_.join();
    if (drainer_.joinable()) drainer_.join();
    started_ = false;
    return make_report(loop_, &thread_.privileges());
  }

  [[nodiscard]] const Privileges& privileges() const noexcept { return thread_.privileges(); }
  [[nodiscard]] const std::string& error() const noexcept { return thread_.error(); }

 private:
  static void body(void* self) {
    auto* r = static_cast<RtRunner*>(self);
    r->loop_.run(r->count_);
    r->finished_.store(true, std::memory_order_release);
  }
  void drain() {
    Telemetry s;
    while (loop_.telemetry().try_pop(s)) {
      if (sink_) sink_(s);
    }
  }

  Loop& loop_;
  long count_ = 0;
  Sink sink_;
  RealtimeThread thread_;
  std::thread drainer_;
  std::atomic<bool> finished_{false};
  bool started_ = false;
};

/// start(), then wait(): one run of `count` samples on a real-time thread.
template <class Loop>
RtReport run_realtime(Loop& loop, long count, const RtThreadOptions& options = {},
                      typename RtRunner<Loop>::Sink sink = {}) {
  RtRunner<Loop> runner(loop);
  if (!runner.start(count, options, std::move(sink))) return make_report(loop, nullptr);
  return runner.wait();
}

}  // namespace rtmanip::rt
