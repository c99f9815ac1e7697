#pragma once
// rtmanip rt: a scenario's closed loop run live, on the periodic real-time thread of
// rtmanip::rt (SCHED_FIFO, mlockall, absolute deadlines), instead of as fast as possible.
//
//   - Simulated plant (the default): rt::SimulatedPlant advances the scenario's model with
//     its fixed-step integrator between deadlines, in the loop thread. The hardware hands
//     the loop the full state; the controller entry's EntryControl applies the controller's
//     measurement projection (the same Measure as rtmanip run), so that the telemetry the
//     drain thread receives carries the state and the RunRecorder computes the same metrics
//     and writes
//     the same time series as rtmanip run. With no skipped sample the trajectory is the one
//     rtmanip run computes, bit for bit (tests/cli/test_rt.cpp).
//   - UDP (--udp PORT): rt::UdpHardware on the loopback address; an external process plays
//     the plant (docs/realtime.md gives the wire format). The run writes the loop's
//     telemetry (measurement, command, freshness, timings) instead of the plant's state.
//
// Both write the wake-up latency histogram (rt_latency_histogram.csv) and put the loop's
// report (samples, deadline misses, latency and step-time percentiles, privileges) under
// "realtime" in the JSON.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "advance.hpp"
#include "loop_control.hpp"
#include "recorder.hpp"
#include "registry.hpp"
#include "rtmanip/core/adapters.hpp"
#include "rtmanip/rt/hardware.hpp"
#include "rtmanip/rt/periodic_loop.hpp"
#include "rtmanip/rt/runner.hpp"
#include "rtmanip/rt/udp.hpp"

namespace rtmanip::cli {

/// AnyAdvancer restricted to its fixed-step methods (loop_settings refuses cvode under
/// rtmanip rt), which neither allocate nor throw: what SimulatedPlant needs.
template <class P>
class FixedStepAdvancer {
 public:
  explicit FixedStepAdvancer(const LoopSettings& s) : any_(s) {}
  template <class Q>
  void advance(const Q& plant, typename P::Scalar t, typename P::State& x,
               const typename P::Input& u, typename P::Scalar h) noexcept {
    any_.advance(plant, t, x, u, h);
  }

 private:
  AnyAdvancer<P> any_;
};

/// The clock of a live loop's controller: the sample the hardware is at, times h.
template <class Hw>
class HardwareClock {
 public:
  HardwareClock(const Hw& hw, double h) noexcept : hw_(&hw), h_(h) {}
  double operator()() const noexcept { return static_cast<double>(hw_->sample_index()) * h_; }
  void reset() noexcept {}

 private:
  const Hw* hw_;
  double h_;
};

/// The time of the tick the loop is at, as its reference function last saw it.
struct TickTime {
  const double* t;
  double operator()() const noexcept { return *t; }
  void reset() noexcept {}
};

/// A LoopControl stepped on a measurement received from outside (UdpHardware<double, NY, NU>),
/// the sample time of each step given by `Clock`.
template <class P, int NY, class Clock>
class MeasuredControl {
 public:
  using Reference = ReferenceValue<double, P::kInputs>;
  struct Faults {
    Fault last = Fault::none;
  };
  MeasuredControl(LoopControl<P>& c, Clock clock) noexcept : c_(c), clock_(std::move(clock)) {}
  [[nodiscard]] typename P::Input step(const Vector<double, NY>& y, const Reference& r) noexcept {
    return c_.step_measured(clock_(), y.data(), r);
  }
  void reset() noexcept {
    clock_.reset();
    c_.reset();
  }
  [[nodiscard]] Faults faults() const noexcept { return {c_.last_fault()}; }

 private:
  LoopControl<P>& c_;
  Clock clock_;
};

inline rt::RtThreadOptions thread_options(const Options::Live& o) {
  rt::RtThreadOptions t;
  t.sched_fifo = o.sched_fifo;
  t.priority = o.priority;
  t.lock_memory = o.lock_memory;
  t.cpu = o.cpu;
  t.log = stderr;
  return t;
}

inline rt::LoopOptions loop_options(const Options::Live& o) {
  rt::LoopOptions l;
  l.overrun = o.overrun == "catch_up" ? rt::OverrunPolicy::catch_up : rt::OverrunPolicy::skip;
  return l;
}

/// Puts the loop's report into the result: JSON under "realtime", text, histogram CSV.
template <class Loop>
void add_live_report(Result& res, const rt::RtReport& rep, const Loop& loop, io::OutputSet& out) {
  std::ostringstream js, text, hist;
  rt::write_report_json(js, rep);
  res.extra["realtime"] = nlohmann::json::parse(js.str());
  rt::write_report_text(text, rep);
  res.text = text.str() + res.text;
  rt::write_histogram_csv(hist, loop.latency_histogram(), 5);
  out.stage("rt_latency_histogram.csv", hist.str());
}

/// The closed loop live against the simulated plant. Compiled once per plant
/// (RTMANIP_INSTANTIATE_RUN).
template <class P>
Result run_plant_live(const RunSpec& spec, const P& plant, LoopControl<P>& control,
                      io::OutputSet& out, const std::string& controller_name) {
  using Full = ProjectedPlant<P, FullState>;
  using Hw = rt::SimulatedPlant<Full, FixedStepAdvancer<P>>;
  const LoopSettings& ls = spec.loop;
  const Options::Live& o = spec.options.live;
  RunRecorder<P> rec(spec, plant, out, {});
  const Full full(plant, FullState{});
  Hw hw(full, FixedStepAdvancer<P>(ls), rec.initial_state(), ls.sample_time);
  FullStateControl<P, HardwareClock<Hw>> ctl(control, HardwareClock<Hw>(hw, ls.sample_time));
  auto ref_fn = [&rec](double t) { return rec.reference(t); };
  ctl.reset();
  rt::PeriodicLoop loop(hw, ctl, ref_fn, ls.sample_time, loop_options(o));
  const long count = rt::samples_for_duration(ls.duration, ls.sample_time);
  rt::RtRunner runner(loop);
  // The drain thread records what the loop did: the state it read, the command it wrote.
  typename P::State last = rec.initial_state();  // the state of the last recorded sample
  auto sink = [&rec, &last](const auto& s) {
    rec.record(s.k, s.t, s.y, s.u, s.faults);
    last = s.y;
  };
  if (!runner.start(count, thread_options(o), sink))
    throw std::runtime_error("rtmanip rt: could not start the loop thread: " + runner.error());
  const rt::RtReport rep = runner.wait();
  Result res = rec.finish(last, {}, {}, controller_name);
  add_live_report(res, rep, loop, out);
  return res;
}

/// The controller live against a plant on the other end of a UDP socket, reading NY numbers.
template <class P, int NY>
Result run_plant_udp_reading(const RunSpec& spec, LoopControl<P>& control, io::OutputSet& out,
                             const std::string& controller_name) {
  constexpr int NU = P::kInputs;
  using Hw = rt::UdpHardware<double, NY, NU>;
  const LoopSettings& ls = spec.loop;
  const Options::Live& o = spec.options.live;
  rt::UdpOptions uo;
  uo.local_port = static_cast<std::uint16_t>(o.udp_port);
  uo.peer_port =
      static_cast<std::uint16_t>(o.udp_peer_port != 0 ? o.udp_peer_port : o.udp_port + 1);
  Hw hw(uo);
  if (!hw.ok()) throw std::runtime_error("rtmanip rt --udp: " + hw.error());
  const ReferenceSignal<double, NU> signal = spec.reference.template as_signal<NU>();
  // The loop samples the reference at each tick's time just before it steps the
  // controller: the controller's clock is that time.
  double tick_time = 0.0;
  auto ref_fn = [&signal, &tick_time](double t) {
    tick_time = t;
    return signal.at(t);
  };
  MeasuredControl<P, NY, TickTime> ctl(control, TickTime{&tick_time});
  ctl.reset();
  rt::PeriodicLoop loop(hw, ctl, ref_fn, ls.sample_time, loop_options(o));
  std::vector<std::string> cols{"k", "t_s"};
  for (int i = 0; i < NY; ++i) cols.push_back("y" + std::to_string(i));
  for (int i = 0; i < NU; ++i) cols.push_back("u" + std::to_string(i));
  for (const char* c : {"fresh", "fault_bits", "latency_us", "step_us"}) cols.emplace_back(c);
  io::CsvStream& csv = out.stream("rt_telemetry.csv", cols);
  std::vector<double> row(cols.size());
  auto sink = [&](const auto& s) {
    std::size_t j = 0;
    row[j++] = static_cast<double>(s.k);
    row[j++] = s.t;
    for (int i = 0; i < NY; ++i) row[j++] = s.y(i);
    for (int i = 0; i < NU; ++i) row[j++] = s.u(i);
    row[j++] = s.fresh ? 1.0 : 0.0;
    row[j++] = static_cast<double>(static_cast<std::uint32_t>(s.faults));
    row[j++] = static_cast<double>(s.latency_ns) * 1e-3;
    row[j++] = static_cast<double>(s.step_ns) * 1e-3;
    csv.write_row(row.data(), row.size());
  };
  const long count = rt::samples_for_duration(ls.duration, ls.sample_time);
  rt::RtRunner runner(loop);
  if (!runner.start(count, thread_options(o), sink))
    throw std::runtime_error("rtmanip rt: could not start the loop thread: " + runner.error());
  const rt::RtReport rep = runner.wait();
  Result res;
  res.controller = controller_name;
  res.metrics = nlohmann::json::object();
  res.text = controller_name +
             " against the UDP plant at 127.0.0.1:" + std::to_string(uo.peer_port) + "\n";
  add_live_report(res, rep, loop, out);
  return res;
}

/// The controller live over UDP: the plant is remote, the model gives only the shapes; the
/// measurement is what the controller reads (its outputs, joint state or full state).
/// Compiled once per plant (RTMANIP_INSTANTIATE_RUN).
template <class P>
Result run_plant_udp(const RunSpec& spec, const P& /*plant*/, LoopControl<P>& control,
                     io::OutputSet& out, const std::string& controller_name) {
  const int ny = control.measurement_size();
  if (ny == P::kStates)
    return run_plant_udp_reading<P, P::kStates>(spec, control, out, controller_name);
  if constexpr (2 * P::kInputs != P::kStates) {
    if (ny == 2 * P::kInputs)
      return run_plant_udp_reading<P, 2 * P::kInputs>(spec, control, out, controller_name);
  }
  if constexpr (P::kOutputs != P::kStates && P::kOutputs != 2 * P::kInputs) {
    if (ny == P::kOutputs)
      return run_plant_udp_reading<P, P::kOutputs>(spec, control, out, controller_name);
  }
  throw std::logic_error("rtmanip rt --udp: a measurement of " + std::to_string(ny) +
                         " numbers is neither the outputs, the joint state nor the state");
}

}  // namespace rtmanip::cli
