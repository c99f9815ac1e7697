#pragma once
// The parts of `rtmanip tune` (tune.hpp) that its files share, private to src/design/:
// the Tuner, which evaluates a point of the search on every plant (the nominal one and the
// perturbed ones), what one evaluation gives (PointResult), the search's outcome
// (TuneOutcome), and the number format of the report. The files:
//   tune_keys.cpp    read_tune: the tune: block's keys, read and checked
//   tune.cpp         the Tuner, the NLopt search (run_tune_search), prepare_tune and the
//                    command's registration
//   tune_output.cpp  write_tune_report: the tuned scenario (YAML), the JSON and the text
// Everything here is in tune_detail: the files build as one unit (cmake/RtmanipRunner.cmake,
// group "design"), so their names must not meet those of the other design commands.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "design/tune.hpp"
#include "rtmanip/io/scenario.hpp"
#include "rtmanip/solvers/optimize.hpp"
#include "runner/registry.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli::tune_detail {

using nlohmann::json;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A number of the tuning report: 6 significant digits; "-" for NaN, "inf", "-inf".
inline std::string report_number(double v) {
  return std::isfinite(v) ? io::format_number(v, 6) : io::format_fixed(v);
}

struct PlantCase {
  std::vector<io::Override> overrides;  ///< the perturbation (empty: nominal)
  std::vector<double> values;           ///< the perturbed values, for the report
};

/// One point evaluated on every plant.
struct PointResult {
  bool ok = false;
  std::string failure;      ///< why not ok
  double objective = kNaN;  ///< worst J over the plants (max if minimised, min if maximised)
  std::vector<double> constraints;  ///< worst metric value of each constraint
  double objective_nominal = kNaN;
  std::vector<double> constraints_nominal;
  Result nominal;  ///< the nominal run's report
};

/// The closed-loop runs of one tuning: the scenario, the spec and the plants (the nominal
/// one first, then `samples` perturbed ones drawn from the robust: seed). Defined in
/// tune.cpp.
class Tuner {
 public:
  Tuner(io::Scenario sc, Options opt, TuneSpec spec);

  /// Parameter i's value at z in [0, 1] (z clamped), and back (NaN or inf: 0.5).
  [[nodiscard]] double value_of(std::size_t i, double z) const;
  [[nodiscard]] double z_of(std::size_t i, double v) const;

  [[nodiscard]] std::vector<io::Override> overrides(const std::vector<double>& values) const;

  /// One closed-loop run (nominal or perturbed) with these overrides.
  Result run(const std::vector<io::Override>& o) const;

  /// The point `values` (parameter values; empty = the scenario's own) on every plant.
  PointResult evaluate(const std::vector<double>& values, bool keep_report = false) const;

  [[nodiscard]] bool meets(const std::vector<double>& worst_values) const;

  [[nodiscard]] const TuneSpec& spec() const noexcept { return spec_; }
  [[nodiscard]] const io::Scenario& scenario() const noexcept { return sc_; }
  [[nodiscard]] const std::vector<PlantCase>& plants() const noexcept { return plants_; }
  [[nodiscard]] bool progress() const noexcept { return show_progress_; }
  void set_progress(bool on) noexcept { show_progress_ = on; }

 private:
  io::Scenario sc_;
  Options opt_;
  TuneSpec spec_;
  std::vector<PlantCase> plants_;
  bool show_progress_ = false;
};

/// What the search found: the scenario's own values and the tuned ones, each evaluated on
/// every plant (`after` with the nominal run's report), and NLopt's result.
struct TuneOutcome {
  PointResult before;
  PointResult after;
  solvers::OptimizeResult search;
  std::vector<double> tuned;  ///< the tuned parameter values
};

/// The search (tune.cpp): the scenario's own values, then solvers::optimize, then the tuned
/// point again. Throws SolverError when no point meets the constraints, or when the tuned
/// point does not evaluate as it did in the search.
TuneOutcome run_tune_search(const Tuner& tuner);

/// The outputs (tune_output.cpp): stages <name>_tuned.yaml in `out` and returns the tuned
/// run's Result with extra["tune"] (the JSON) and the text report.
Result write_tune_report(const Tuner& tuner, const TuneOutcome& outcome, io::OutputSet& out);

}  // namespace rtmanip::cli::tune_detail
