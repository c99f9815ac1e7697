// Wake-up latency and step time of a controller in the periodic real-time loop at 1 ms on
// this host (not a Google Benchmark: one run of --duration seconds, report on stdout as
// one JSON object, latency and step-time histograms as CSV). bench/rt_latency.sh runs it
// with and without SCHED_FIFO, idle and under `stress-ng --cpu 2`, and plots the result.
//
//   rt_latency --controller near_min_time|modified_pid [--duration 30] [--priority 80]
//              [--cpu C] [--no-mlock] [--label L] [--histogram FILE] [--step-histogram FILE]
//              [--merge-bins N]
//
// --priority 0 asks for no SCHED_FIFO (the thread stays SCHED_OTHER).
// near_min_time: seed 003, DhArm<3> with the paper's links, case A of Table 1
//   (config/near_min_time/case_a.yaml) designed at T = 1 ms, RK4 with a 1 ms step; the
//   manoeuvre from X_0 is repeated every 2 s (the plant is put back to X_0), so the eta
//   search runs throughout.
// modified_pid: seed 000, FlexibleLink<2> (paper Table 1, paper shortening) with the gains of
//   config/flexible_link/position_pid.yaml, 0 -> 45 deg, RK4 at 1 ms.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>

#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/solvers/assumed_modes.hpp"
#include "rtmanip/rt/rt.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::rt;

constexpr double kH = 1e-3;
constexpr double kDeg = std::numbers::pi / 180.0;

struct Args {
  std::string controller = "modified_pid";
  double duration = 30.0;
  int priority = 80;
  int cpu = -1;
  bool mlock = true;
  std::string label;
  std::string histogram;
  std::string step_histogram;
  std::size_t merge_bins = 1;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr, "rt_latency: %s\n", why);
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing value after " + k).c_str());
      return argv[++i];
    };
    if (k == "--controller")
      a.controller = value();
    else if (k == "--duration")
      a.duration = std::atof(value().c_str());
    else if (k == "--priority")
      a.priority = std::atoi(value().c_str());
    else if (k == "--cpu")
      a.cpu = std::atoi(value().c_str());
    else if (k == "--no-mlock")
      a.mlock = false;
    else if (k == "--label")
      a.label = value();
    else if (k == "--histogram")
      a.histogram = value();
    else if (k == "--step-histogram")
      a.step_histogram = value();
    else if (k == "--merge-bins")
      a.merge_bins = static_cast<std::size_t>(std::atoi(value().c_str()));
    else
      usage(("unknown option " + k).c_str());
  }
  if (a.controller != "near_min_time" && a.controller != "modified_pid")
    usage("--controller is near_min_time or modified_pid");
  if (!(a.duration > 0)) usage("--duration must be > 0");
  return a;
}

/// Puts the simulated plant back to x0 every `every` samples (a repeated manoeuvre).
template <class Sim>
struct Repeating {
  using Scalar = typename Sim::Scalar;
  using Measurement = typename Sim::Measurement;
  using Command = typename Sim::Command;
  Sim* sim;
  typename Sim::State x0;
  long every;
  Measurement read(const Tick<Scalar>& tick) noexcept {
    if (tick.k > 0 && tick.k % every == 0) sim->set_state(x0, tick.k);
    return sim->read(tick);
  }
  void write(const Tick<Scalar>& tick, const Command& u) noexcept { sim->write(tick, u); }
  [[nodiscard]] HardwareStats stats() const noexcept { return sim->stats(); }
};

template <class Loop>
int run(Loop& loop, const Args& a) {
  RtThreadOptions t;
  t.sched_fifo = a.priority > 0;
  t.priority = a.priority > 0 ? a.priority : 1;
  t.cpu = a.cpu;
  t.lock_memory = a.mlock;
  const RtReport r = run_realtime(loop, samples_for_duration(a.duration, kH), t);
  std::ostringstream js;
  write_report_json(js, r);
  std::string body = js.str();
  while (!body.empty() && body.back() == '\n') body.pop_back();
  std::cout << "{\"label\":\"" << a.label << "\",\"controller\":\"" << a.controller
            << "\",\"report\":" << body << "}\n";
  write_report_text(std::cerr, r);
  if (!a.histogram.empty()) {
    std::ofstream f(a.histogram);
    write_histogram_csv(f, loop.latency_histogram(), a.merge_bins, "latency");
  }
  if (!a.step_histogram.empty()) {
    std::ofstream f(a.step_histogram);
    write_histogram_csv(f, loop.step_histogram(), a.merge_bins, "step");
  }
  return 0;
}

int run_near_min_time(const Args& a) {
  const DhArm<3> arm(paper_three_link_params<double>());
  const Eigen::Vector3d q_f = Eigen::Vector3d(0, 0, 90) * kDeg;  // Table 1, X_f
  const auto design = design_near_min_time(arm, q_f, kH, 1e-6);
  if (!design.ok) usage(design.error);
  NearMinTimeParams<double, 3> p;  // config/near_min_time/case_a.yaml
  p.u_max << 225.96, 225.96, 112.98;
  p.eta_max = 0.999;
  p.scan_points = 200;
  p.bisection_iterations = 30;
  p.max_candidates = 4;
  p.selection = EtaSelection::torque_reversal;
  NearMinTimeController<double, 3> ctl(design, p);
  DhArm<3>::State x0;
  x0 << -7.7, -24.8, 73.55, 2.03, 314.55, 1.41;  // Table 1, X_0 (deg, deg/s)
  x0 *= kDeg;
  SimulatedPlant sim(arm, FixedStep<Rk4>{1}, x0, kH);
  Repeating<decltype(sim)> hw{&sim, x0, 2000};
  const auto x_f = design.x_f;
  PeriodicLoop loop(
      hw, ctl, [x_f](double) { return x_f; }, kH);
  return run(loop, a);
}

int run_modified_pid(const Args& a) {
  const auto params = solvers::paper_table1(1, 1, Shortening::paper);
  const FlexibleLink<2> plant(params, solvers::flexible_link_modal_data<2>(params));
  ModifiedPidParams<double> g;  // config/flexible_link/position_pid.yaml
  g.kp = 0.9960;
  g.ki = 2.0462;
  g.kd = 0.7207;
  g.b = 0.3;
  g.n = 5000;
  ModifiedPid<double> pid(g, kH);
  SimulatedPlant sim(plant, FixedStep<Rk4>{1}, FlexibleLink<2>::State::Zero().eval(), kH);
  PeriodicLoop loop(
      sim, pid, [](double) { return Vector<double, 1>(std::numbers::pi / 4); }, kH);
  return run(loop, a);
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  return a.controller == "near_min_time" ? run_near_min_time(a) : run_modified_pid(a);
}
