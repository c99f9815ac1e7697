#pragma once
// The plant's side of every run (RunRecorder): the reference at each sample, the metrics
// (run_metrics.hpp), the model's report (reports.hpp), the time series streamed to
// <out>/<scenario>_timeseries.csv every record_every samples (t_s, the state, the
// reference, the command, the controller's fault bits, then the model's and the
// controller's own columns), the progress line, and the stop at the first state that is
// not finite (DivergedError, divergence.hpp: exit 4), naming the state that diverged and
// the probable cause. Memory does not grow with the run's length.
#include <cmath>
#include <cstddef>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "advance.hpp"
#include "divergence.hpp"
#include "progress.hpp"
#include "registry.hpp"
#include "reports.hpp"
#include "rtmanip/core/reference.hpp"
#include "rtmanip/io/output.hpp"
#include "run_metrics.hpp"
#include "units.hpp"

namespace rtmanip::cli {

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
  [[nodiscard]] Result finish(const State& x_final, const std::vector<solvers::CvodeEvent>& events,
                              const solvers::CvodeStats& stats, const std::string& controller_name);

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
Result RunRecorder<P>::finish(const State& x_final, const std::vector<solvers::CvodeEvent>& events,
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

}  // namespace rtmanip::cli
