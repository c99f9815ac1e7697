// The report and CSV formatting of the real-time loop (non-real-time side).
#include <cinttypes>
#include <cstdio>
#include <ostream>
#include <string>

#include "rtmanip/rt/runner.hpp"

namespace rtmanip::rt {

namespace {
double us(Nanoseconds ns) { return static_cast<double>(ns) * 1e-3; }

void put(std::ostream& os, const char* fmt, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), fmt, v);
  os << b;
}

void json_duration(std::ostream& os, const char* key, const DurationStats& d, bool p999) {
  os << '"' << key << "\":{\"count\":" << d.count;
  os << ",\"min\":";
  put(os, "%.3f", d.min_us);
  os << ",\"p50\":";
  put(os, "%.3f", d.p50_us);
  os << ",\"p99\":";
  put(os, "%.3f", d.p99_us);
  if (p999) {
    os << ",\"p99_9\":";
    put(os, "%.3f", d.p999_us);
  }
  os << ",\"max\":";
  put(os, "%.3f", d.max_us);
  os << '}';
}

const char* yes(bool b) { return b ? "true" : "false"; }
}  // namespace

DurationStats summarize(const Histogram& h) noexcept {
  DurationStats d;
  d.count = h.count();
  d.min_us = us(h.min());
  d.p50_us = us(h.percentile(0.50));
  d.p99_us = us(h.percentile(0.99));
  d.p999_us = us(h.percentile(0.999));
  d.max_us = us(h.max());
  return d;
}

std::string fault_names(Fault f) {
  static constexpr struct {
    Fault flag;
    const char* name;
  } kNames[] = {{Fault::bad_sample_time, "bad_sample_time"},
                {Fault::non_finite_input, "non_finite_input"},
                {Fault::saturated, "saturated"},
                {Fault::solver, "solver"},
                {Fault::stale_measurement, "stale_measurement"},
                {Fault::sample_time_jitter, "sample_time_jitter"}};
  std::string s;
  for (const auto& n : kNames) {
    if (has(f, n.flag)) {
      if (!s.empty()) s += '|';
      s += n.name;
    }
  }
  return s.empty() ? "none" : s;
}

void write_report_json(std::ostream& os, const RtReport& r) {
  os << "{\"sample_time_s\":";
  put(os, "%.9g", r.sample_time_s);
  os << ",\"overrun_policy\":\"" << to_string(r.overrun) << '"';
  os << ",\"requested\":" << r.requested << ",\"samples\":" << r.samples
     << ",\"deadline_misses\":" << r.deadline_misses << ",\"skipped\":" << r.skipped
     << ",\"telemetry_dropped\":" << r.telemetry_dropped << ",\"stopped\":" << yes(r.stopped);
  os << ",\"wall_time_s\":";
  put(os, "%.6f", r.wall_time_s);
  os << ",\"units\":\"us\",";
  json_duration(os, "wakeup_latency_us", r.wakeup_latency, true);
  os << ',';
  json_duration(os, "step_time_us", r.step_time, false);
  os << ',';
  json_duration(os, "cycle_time_us", r.cycle_time, false);
  const Privileges& p = r.privileges;
  os << ",\"realtime_thread\":" << yes(r.realtime_thread);
  os << ",\"privileges\":{\"sched_fifo\":" << yes(p.sched_fifo) << ",\"priority\":" << p.priority
     << ",\"mlockall\":" << yes(p.mlockall) << ",\"affinity\":" << yes(p.affinity)
     << ",\"cpu\":" << p.cpu << ",\"sched_fifo_errno\":" << p.sched_fifo_error
     << ",\"mlockall_errno\":" << p.mlockall_error << ",\"affinity_errno\":" << p.affinity_error
     << ",\"stack_prefaulted_bytes\":" << p.stack_prefaulted_bytes
     << ",\"timer_slack_ns\":" << p.timer_slack_ns << ",\"summary\":\"" << describe(p) << "\"}";
  if (r.has_hardware_stats) {
    const HardwareStats& h = r.hardware;
    os << ",\"hardware\":{\"received\":" << h.received << ",\"fresh\":" << h.fresh
       << ",\"dropouts\":" << h.dropouts << ",\"late\":" << h.late
       << ",\"duplicates\":" << h.duplicates << ",\"malformed\":" << h.malformed
       << ",\"sent\":" << h.sent << ",\"send_errors\":" << h.send_errors
       << ",\"held_periods\":" << h.held_periods << '}';
  }
  os << ",\"faults_latched\":\"" << fault_names(r.faults_latched)
     << "\",\"fault_holds\":" << r.fault_holds << "}\n";
}

void write_report_text(std::ostream& os, const RtReport& r) {
  char b[512];
  std::snprintf(b, sizeof(b),
                "samples %ld of %ld at h = %.6g s (%s), deadline misses %ld, skipped %ld, "
                "telemetry dropped %ld\n",
                r.samples, r.requested, r.sample_time_s, to_string(r.overrun), r.deadline_misses,
                r.skipped, r.telemetry_dropped);
  os << b;
  const DurationStats& l = r.wakeup_latency;
  std::snprintf(b, sizeof(b), "wake-up latency us: p50 %.1f  p99 %.1f  p99.9 %.1f  max %.1f\n",
                l.p50_us, l.p99_us, l.p999_us, l.max_us);
  os << b;
  const DurationStats& s = r.step_time;
  std::snprintf(b, sizeof(b), "step time us:       p50 %.1f  p99 %.1f  max %.1f\n", s.p50_us,
                s.p99_us, s.max_us);
  os << b;
  const DurationStats& c = r.cycle_time;
  std::snprintf(b, sizeof(b), "cycle time us:      p50 %.1f  p99 %.1f  max %.1f\n", c.p50_us,
                c.p99_us, c.max_us);
  os << b;
  if (r.realtime_thread) os << "privileges: " << describe(r.privileges) << '\n';
  if (r.has_hardware_stats) {
    const HardwareStats& h = r.hardware;
    std::snprintf(b, sizeof(b),
                  "hardware: received %" PRIu64 ", fresh %" PRIu64 ", dropouts %" PRIu64
                  ", late %" PRIu64 ", duplicates %" PRIu64 ", malformed %" PRIu64 ", sent %" PRIu64
                  ", send errors %" PRIu64 ", held periods %" PRIu64 "\n",
                  h.received, h.fresh, h.dropouts, h.late, h.duplicates, h.malformed, h.sent,
                  h.send_errors, h.held_periods);
    os << b;
  }
  os << "faults: " << fault_names(r.faults_latched) << " (holds " << r.fault_holds << ")\n";
}

void write_histogram_csv(std::ostream& os, const Histogram& h, std::size_t merge_bins,
                         const char* column) {
  const std::size_t m = merge_bins == 0 ? 1 : merge_bins;
  os << column << "_us,count\n";
  std::size_t last = 0;
  for (std::size_t i = 0; i < h.bins(); ++i) {
    if (h.bin_count(i) > 0) last = i;
  }
  char b[96];
  for (std::size_t i = 0; i <= last; i += m) {
    std::uint64_t c = 0;
    for (std::size_t j = i; j < i + m && j < h.bins(); ++j) c += h.bin_count(j);
    std::snprintf(b, sizeof(b), "%.3f,%" PRIu64 "\n",
                  us(static_cast<Nanoseconds>(i) * h.bin_width()), c);
    os << b;
  }
  if (h.overflow() > 0) {
    std::snprintf(b, sizeof(b), "%.3f,%" PRIu64 "\n",
                  us(static_cast<Nanoseconds>(h.bins()) * h.bin_width()), h.overflow());
    os << b;
  }
}

void TelemetryCsv::text(const char* t) {
  *os_ << t;
  first_ = false;
}

void TelemetryCsv::name(const char* prefix, int i) { *os_ << ',' << prefix << i; }

void TelemetryCsv::integer(long v) {
  if (!first_) *os_ << ',';
  *os_ << v;
  first_ = false;
}

void TelemetryCsv::number(double v) {
  char b[40];
  std::snprintf(b, sizeof(b), "%.17g", v);
  if (!first_) *os_ << ',';
  *os_ << b;
  first_ = false;
}

void TelemetryCsv::end_row() { *os_ << '\n'; }

}  // namespace rtmanip::rt
