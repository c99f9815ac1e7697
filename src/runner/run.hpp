#pragma once
// The one runner: any plant of PlantVariant with any controller that it satisfies, through
// ClosedLoop (core/simulate.hpp) and the scenario's integrator, with
//   - the reference: block evaluated at every sample and mapped to the controller's
//     reference (its value, rate, ... as the controller reads them);
//   - the measurement the controller reads: the plant's output, its joint state [q, q_dot]
//     or its full state (core/adapters.hpp's projections);
//   - the metrics every closed-loop run reports, from running accumulators over every
//     sample: final_error (per joint, reference - measurement, output units),
//     max_abs_error, max_abs_command, fault_samples, ise, iae, itae, and the step metrics
//     of each joint against the reference's final value (the worst joint);
//   - the time series streamed to <out>/<scenario>_timeseries.csv every record_every
//     samples: t_s, the state, the reference, the command, the controller's fault bits,
//     then the model's and the controller's own columns;
//   - the model's report (PreparedModel::report, reports.hpp) and the controller's;
//   - a stop at the first sample whose state is not finite (DivergedError, divergence.hpp:
//     exit 4), naming the state that diverged and the probable cause.
// Memory does not grow with the run's length.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "advance.hpp"
#include "divergence.hpp"
#include "external_control.hpp"
#include "loop_control.hpp"
#include "realtime.hpp"
#include "registry.hpp"
#include "reports.hpp"
#include "rtmanip/core/adapters.hpp"
#include "rtmanip/core/metrics.hpp"
#include "rtmanip/core/simulate.hpp"
#include "units.hpp"

namespace rtmanip::cli {

/// y = the plant's own output.
struct PlantOutput {
  template <Plant P>
  static constexpr int outputs = P::kOutputs;
  template <Plant P>
  [[nodiscard]] typename P::Output operator()(const P& p, typename P::Scalar t,
                                              const typename P::State& x) const noexcept {
    return p.output(t, x);
  }
};

/// A controller without columns or metrics of its own. A controller report has
///   columns(); sample(controller, t, x, q, cols) at every sample (q: the joint
///   positions); finish(controller, metrics, text).
struct NoControllerReport {
  [[nodiscard]] std::vector<std::string> columns() const { return {}; }
  template <class C, class X, class Q>
  void sample(const C&, double, const X&, const Q&, double*) {}
  template <class C>
  void finish(const C&, nlohmann::json&, std::ostream&) {}
};

/// A progress line on stderr for runs expected to last more than about 2 s.
class Progress {
 public:
  Progress(bool enabled, long total) : enabled_(enabled), total_(total) {
    start_ = std::chrono::steady_clock::now();
  }
  ~Progress() {
    if (shown_) std::fputs("\r\033[K", stderr);
  }
  void update(long k, double t, double t_end) {
    if (!enabled_ || (k & 4095) != 0 || k == 0) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double frac = static_cast<double>(k) / static_cast<double>(total_);
    const double eta = elapsed * (1.0 - frac) / std::max(frac, 1e-12);
    if (!shown_ && (elapsed < 0.5 || elapsed + eta < 2.0)) return;
    if (elapsed - last_ < 0.2) return;
    last_ = elapsed;
    shown_ = true;
    std::fprintf(stderr, "\r  %5.1f %%  t = %.6g / %.6g s  ETA %.0f s ", 100.0 * frac, t, t_end,
                 eta);
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  long total_;
  std::chrono::steady_clock::time_point start_;
  double last_ = 0.0;
  bool shown_ = false;
};

/// The accumulators of the metrics every run reports, for N joints.
template <int N>
class RunMetrics {
 public:
  RunMetrics(const Vector<double, N>& q0, const Vector<double, N>& target) {
    for (int j = 0; j < N; ++j) step_.emplace_back(q0(j), target(j));
    zero_step_ = (target - q0).cwiseAbs().maxCoeff() == 0.0;
    for (int j = 0; j < N; ++j) moving_[static_cast<std::size_t>(j)] = target(j) != q0(j);
  }
  template <class U>
  void add(double t, const Vector<double, N>& q, const Vector<double, N>& r, const U& u,
           Fault fault) {
    const Vector<double, N> e = r - q;
    integrals_.add(t, e);
    max_err_ = std::max(max_err_, e.cwiseAbs().maxCoeff());
    if (u.size() > 0) max_u_ = std::max(max_u_, static_cast<double>(u.cwiseAbs().maxCoeff()));
    finite_ = finite_ && q.allFinite() && u.allFinite();
    if (any(fault)) ++fault_samples_;
    for (int j = 0; j < N; ++j) step_[static_cast<std::size_t>(j)].add(t, q(j));
    last_error_ = e;
  }
  void put(nlohmann::json& m) const {
    m["final_error"] = to_json(last_error_);
    m["max_abs_error"] = number(max_err_);
    m["max_abs_command"] = number(max_u_);
    m["fault_samples"] = fault_samples_;
    m["ise"] = number(integrals_.ise());
    m["iae"] = number(integrals_.iae());
    m["itae"] = number(integrals_.itae());
    m["finite"] = finite_;
    // Step metrics: the worst of the joints that move.
    StepMetrics worst;
    bool have = false;
    for (int j = 0; j < N; ++j) {
      if (!moving_[static_cast<std::size_t>(j)]) continue;
      const StepMetrics s = step_[static_cast<std::size_t>(j)].result();
      if (!s.ok) continue;
      if (!have) {
        worst = s;
        have = true;
        continue;
      }
      worst.rise_time = std::max(worst.rise_time, s.rise_time);
      worst.overshoot_percent = std::max(worst.overshoot_percent, s.overshoot_percent);
      worst.settling_time = std::max(worst.settling_time, s.settling_time);
      worst.peak_time = std::max(worst.peak_time, s.peak_time);
    }
    if (have) put_step_metrics(m, worst);
  }
  [[nodiscard]] const StepMetrics step(int j) const {
    return step_[static_cast<std::size_t>(j)].result();
  }
  [[nodiscard]] double max_abs_command() const noexcept { return max_u_; }
  [[nodiscard]] double max_abs_error() const noexcept { return max_err_; }
  [[nodiscard]] const Vector<double, N>& final_error() const noexcept { return last_error_; }
  [[nodiscard]] bool finite() const noexcept { return finite_; }

 private:
  std::vector<StepMetricsAccumulator> step_;
  std::array<bool, static_cast<std::size_t>(N)> moving_{};
  bool zero_step_ = true;
  ErrorIntegrals integrals_;
  double max_err_ = 0.0, max_u_ = 0.0;
  long fault_samples_ = 0;
  bool finite_ = true;
  Vector<double, N> last_error_ = Vector<double, N>::Zero();
};

/// The time-series columns of a run: t_s, state, reference, command, faults, extras.
inline std::vector<std::string> base_columns(const PreparedModel& m) {
  std::vector<std::string> c{"t_s"};
  for (const auto& s : m.state_columns) c.push_back(s);
  for (std::size_t j = 0; j < m.joint_names.size(); ++j)
    c.push_back(m.joint_names[j] + "_ref_" + m.joint_units[j]);
  for (const auto& s : m.input_columns) c.push_back(s);
  c.push_back("faults");
  return c;
}

/// Everything a run does per sample that depends on the plant only: the reference, the
/// joint positions, the metrics, the model's report, the time-series row. Compiled once
/// per plant (RTMANIP_INSTANTIATE_RUN, in the model entries), so that a controller entry
/// instantiates only the loop itself for each plant.
template <class P>
class RunRecorder {
 public:
  static constexpr int NJ = P::kInputs;
  using State = typename P::State;
  using Input = typename P::Input;
  using Joints = Vector<double, NJ>;

  RunRecorder(const RunSpec& spec, const P& plant, io::OutputSet& out,
              const std::vector<std::string>& controller_columns);
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  [[nodiscard]] State initial_state() const;
  [[nodiscard]] ReferenceValue<double, NJ> reference(double t) const noexcept;
  [[nodiscard]] Joints joints(const State& x) const noexcept;
  /// Where a controller report writes its columns for the next record().
  [[nodiscard]] double* controller_columns() noexcept;
  /// One sample: metrics and the model's report always, the CSV row every record_every.
  void record(long k, double t, const State& x, const Input& u, Fault fault);
  /// The same, with the reference value at t given (the one the controller was stepped with).
  void record(long k, double t, const State& x, const Joints& r, const Input& u, Fault fault);
  void progress(long k, double t);
  /// Stops a run whose state x at time t is not finite: throws DivergedError naming the
  /// state that diverged first (of the non-finite ones, the largest at the last finite
  /// state `last`) and the probable cause (explicit_stiffness at `last`, advance.hpp).
  [[noreturn]] void diverged(double t, const State& last, const State& x) const;
  /// The metrics, the model's report and the one-line summary.
  [[nodiscard]] Result finish(const State& x_final,
                              const std::vector<solvers::CvodeEvent>& events,
                              const solvers::CvodeStats& stats,
                              const std::string& controller_name);

 private:
  const RunSpec& spec_;
  const P& plant_;
  ReferenceSignal<double, NJ> signal_;
  std::unique_ptr<ModelReport> mreport_;  ///< null: the model adds nothing
  std::size_t n_base_ = 0, n_model_ = 0;
  io::CsvStream* csv_ = nullptr;
  std::vector<double> row_;
  RunMetrics<NJ> metrics_;
  Progress progress_;
};

template <class P>
RunRecorder<P>::RunRecorder(const RunSpec& spec, const P& plant, io::OutputSet& out,
                            const std::vector<std::string>& controller_columns)
    : spec_(spec),
      plant_(plant),
      signal_(spec.reference.template as_signal<NJ>()),
      mreport_(spec.model().report ? spec.model().report(spec) : nullptr),
      metrics_(plant.joint_state(State(spec.model().x0)).template head<NJ>(),
               signal_.final_value()),
      progress_(spec.options.progress, spec.loop.samples) {
  std::vector<std::string> cols = base_columns(spec.model());
  n_base_ = cols.size();
  const std::vector<std::string> mcols =
      mreport_ ? mreport_->columns() : std::vector<std::string>{};
  n_model_ = mcols.size();
  cols.insert(cols.end(), mcols.begin(), mcols.end());
  cols.insert(cols.end(), controller_columns.begin(), controller_columns.end());
  row_.assign(cols.size(), 0.0);
  csv_ = &out.stream(spec.scenario.name + "_timeseries.csv", std::move(cols));
  csv_->expect_rows(spec.loop.samples / spec.loop.record_every + 1);
}

template <class P>
typename RunRecorder<P>::State RunRecorder<P>::initial_state() const {
  return State(spec_.model().x0);
}

template <class P>
ReferenceValue<double, RunRecorder<P>::NJ> RunRecorder<P>::reference(double t) const noexcept {
  return signal_.at(t);
}

template <class P>
typename RunRecorder<P>::Joints RunRecorder<P>::joints(const State& x) const noexcept {
  return plant_.joint_state(x).template head<NJ>();
}

template <class P>
double* RunRecorder<P>::controller_columns() noexcept {
  return row_.data() + n_base_ + n_model_;
}

template <class P>
void RunRecorder<P>::record(long k, double t, const State& x, const Input& u, Fault fault) {
  record(k, t, x, signal_(t), u, fault);
}

template <class P>
void RunRecorder<P>::record(long k, double t, const State& x, const Joints& r, const Input& u,
                            Fault fault) {
  metrics_.add(t, joints(x), r, u, fault);
  if (mreport_) mreport_->sample(t, x, u, row_.data() + n_base_);
  const long every = spec_.loop.record_every;
  if (every != 1 && k % every != 0) return;
  std::size_t i = 0;
  row_[i++] = t;
  for (Eigen::Index j = 0; j < x.size(); ++j) row_[i++] = x(j);
  for (int j = 0; j < NJ; ++j) row_[i++] = r(j);
  for (Eigen::Index j = 0; j < u.size(); ++j) row_[i++] = u(j);
  row_[i++] = static_cast<double>(static_cast<unsigned>(fault));
  csv_->write_row(row_.data(), row_.size());
}

template <class P>
void RunRecorder<P>::progress(long k, double t) {
  progress_.update(k, t, static_cast<double>(spec_.loop.samples) * spec_.loop.sample_time);
}

template <class P>
void RunRecorder<P>::diverged(double t, const State& last, const State& x) const {
  Eigen::Index first = -1;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (std::isfinite(x(i))) continue;
    if (first < 0 || std::abs(last(i)) > std::abs(last(first))) first = i;
  }
  const auto& cols = spec_.model().state_columns;
  const auto at = static_cast<std::size_t>(first);
  const std::string state = first < 0          ? "the loop's own state (the law's integral)"
                            : at < cols.size() ? cols[at]
                                               : "state " + std::to_string(at);
  const Stiffness st = explicit_stiffness(plant_, last, spec_.loop, spec_.model().joint_names);
  const std::string cause =
      st.beyond() ? "probable cause: " + stiffness_message(st, spec_.loop)
                  : "probable cause: the closed loop grew without bound (no friction or drive "
                    "beyond " +
                        spec_.loop.integrator +
                        "'s stability bound at the last finite "
                        "state); try a smaller sample_time_s, more substeps, integrator cvode or "
                        "smaller gains";
  throw DivergedError(t, state, cause);
}

template <class P>
Result RunRecorder<P>::finish(const State& x_final,
                              const std::vector<solvers::CvodeEvent>& events,
                              const solvers::CvodeStats& stats,
                              const std::string& controller_name) {
  const LoopSettings& ls = spec_.loop;
  Result res;
  res.model = spec_.model().display;
  res.controller = controller_name.empty() ? spec_.scenario.controller_type : controller_name;
  if (res.controller.empty()) res.controller = "none";
  metrics_.put(res.metrics);
  std::ostringstream text;
  text << res.controller << " on " << res.model << ", " << ls.duration
       << " s at h = " << ls.sample_time << " s (" << ls.integrator << "): final error";
  for (int j = 0; j < NJ; ++j) text << " " << metrics_.final_error()(j);
  text << ", max |error| " << metrics_.max_abs_error() << ", max |u| " << metrics_.max_abs_command()
       << "\n";
  ModelOutcome outcome{x_final, events, stats, ls.integrator == "cvode"};
  if (mreport_) mreport_->finish(outcome, res.metrics, text);
  res.text = text.str();
  return res;
}

/// The sampled closed loop of one plant, its controller behind LoopControl: the reference
/// at every sample, the command held over each period (ZOH) by the scenario's integrator,
/// every sample recorded. Compiled once per plant (RTMANIP_INSTANTIATE_RUN).
template <class P>
Result run_plant_loop(const RunSpec& spec, const P& plant, LoopControl<P>& control,
                      io::OutputSet& out, const std::string& controller_name) {
  using Full = ProjectedPlant<P, FullState>;
  using Control = FullStateControl<P, CountingClock>;
  const LoopSettings& ls = spec.loop;
  RunRecorder<P> rec(spec, plant, out, control.columns());
  const Full full(plant, FullState{});
  auto ref_fn = [&rec](double t) { return rec.reference(t); };
  const AnyAdvancer<P> advancer(ls);
  Control ctl(control, CountingClock(ls.sample_time));
  ctl.reset();
  ClosedLoop loop(full, ctl, ref_fn, advancer, ls.sample_time, rec.initial_state());
  auto sink = [&](const Sample<Full, typename Control::Reference>& s) {
    control.sample(s.t, s.x, rec.joints(s.x), rec.controller_columns());
    rec.record(s.k, s.t, s.x, s.r.value, s.u, s.fault);  // s.r: the reference at s.t
  };
  const auto& probe = spec.options.loop_probe;
  typename P::State last = rec.initial_state();  // the last finite state
  for (long k = 0; k < ls.samples; ++k) {
    loop.step(sink);
    if (k == 0 && probe) probe(true);
    if (!loop.state().allFinite()) rec.diverged(loop.time(), last, loop.state());
    last = loop.state();
    rec.progress(k, loop.time());
  }
  if (probe) probe(false);
  loop.sample(sink);
  Result res =
      rec.finish(loop.state(), loop.advancer().events(), loop.advancer().stats(), controller_name);
  std::ostringstream text;
  control.finish(res.metrics, text);
  res.text += text.str();
  return res;
}

/// Runs one closed loop and returns its report. `to_reference` maps the reference value
/// (ReferenceValue<double, kInputs>) to the controller's Reference; `Measure` picks what
/// the controller reads (PlantOutput, JointState, FullState). Offline (rtmanip run), or
/// live under rtmanip rt (realtime.hpp).
template <class P, class C, class Measure, class ToReference, class CReport = NoControllerReport>
Result run_closed_loop(const RunSpec& spec, const P& plant, C& controller, Measure measure,
                       ToReference to_reference, io::OutputSet& out, CReport creport = {},
                       const std::string& controller_name = "") {
  if (spec.options.hand_out) {
    spec.options.hand_out(
        std::make_unique<OwnedExternalController<P, C, Measure, ToReference, CReport>>(
            plant, controller, measure, to_reference, creport));
    return Result{};
  }
  EntryControl<P, C, Measure, ToReference, CReport> control(plant, controller, measure,
                                                            to_reference, creport);
  if (spec.options.live.enabled) {
    if (spec.options.live.udp_port != 0)
      return run_plant_udp(spec, plant, control, out, controller_name);
    return run_plant_live(spec, plant, control, out, controller_name);
  }
  return run_plant_loop(spec, plant, control, out, controller_name);
}

}  // namespace rtmanip::cli

// Compiled once per plant, in the model entries (RTMANIP_INSTANTIATE_RUN).
#define RTMANIP_EXTERN_RUN(...)                                                                  \
  extern template class rtmanip::cli::RunRecorder<__VA_ARGS__>;                                  \
  extern template rtmanip::cli::Result rtmanip::cli::run_plant_loop<__VA_ARGS__>(                \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);                                              \
  extern template rtmanip::cli::Result rtmanip::cli::run_plant_live<__VA_ARGS__>(                \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);                                              \
  extern template rtmanip::cli::Result rtmanip::cli::run_plant_udp<__VA_ARGS__>(                 \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);
RTMANIP_PLANTS(RTMANIP_EXTERN_RUN)
#undef RTMANIP_EXTERN_RUN

/// In a model entry: compile the runner's per-plant parts (integrators, recorder and the
/// loops: offline, live, live over UDP).
#define RTMANIP_INSTANTIATE_RUN(...)                                                             \
  template class rtmanip::cli::AnyAdvancer<__VA_ARGS__>;                                         \
  template class rtmanip::cli::RunRecorder<__VA_ARGS__>;                                         \
  template rtmanip::cli::Result rtmanip::cli::run_plant_loop<__VA_ARGS__>(                       \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);                                              \
  template rtmanip::cli::Result rtmanip::cli::run_plant_live<__VA_ARGS__>(                       \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);                                              \
  template rtmanip::cli::Result rtmanip::cli::run_plant_udp<__VA_ARGS__>(                        \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&, rtmanip::cli::LoopControl<__VA_ARGS__>&, \
      rtmanip::io::OutputSet&, const std::string&);
