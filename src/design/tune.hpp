#pragma once
// `rtmanip tune SCENARIO`: tunes the values named in the scenario's tune: block so that a
// closed-loop metric is minimised (or maximised) under metric constraints, optionally over
// the worst of a set of perturbed plants. Every evaluation is the full closed-loop run of
// the scenario with the candidate values set as overrides (io::reload, then
// prepare_closed_loop), so the tuned values are those a user runs; a failed or unstable run
// counts as infeasible. The search is solvers::optimize (NLopt, src/solvers/optimize.cpp): a
// global stage (GN_ISRES or GN_DIRECT_L), then a local one (LN_BOBYQA, LN_COBYLA or
// AUGLAG), on the parameters scaled to [0, 1]. The tuned scenario is written atomically to
// <out>/<name>_tuned.yaml without its tune: block. Keys: docs/scenarios.md, "Tuning".
#include <memory>
#include <string>
#include <vector>

#include "runner/registry.hpp"

namespace rtmanip::cli {

struct TuneParameter {
  std::string key;  ///< dotted scenario path, e.g. "controller.kp" or "controller.kp.0"
  double lower = 0.0, upper = 1.0;
  bool log_scale = false;
  bool has_value = false;  ///< the scenario gives the key a number
  double value = 0.0;      ///< that number (the search starts there)
};

struct TuneMetric {
  std::string metric;       ///< a run metric, e.g. "itae"
  bool maximize = false;    ///< objective only
  std::string text;         ///< a constraint as written, e.g. "overshoot_percent <= 2"
  bool upper_bound = true;  ///< constraint: metric <= bound (else >= bound)
  double bound = 0.0;
  std::string where;  ///< the key path, for messages
};

struct TunePerturbation {
  std::string key;
  bool relative = true;
  double amount = 0.0;   ///< relative fraction, or absolute amount (the key's units)
  double nominal = 0.0;  ///< the scenario's value
};

struct TuneSpec {
  std::vector<TuneParameter> parameters;
  TuneMetric objective;
  std::vector<TuneMetric> constraints;
  std::vector<TunePerturbation> perturbations;
  int samples = 0;
  unsigned long robust_seed = 1;
  std::string global = "GN_ISRES", local;  ///< "" = no stage
  int max_evaluations = 400, global_evaluations = 200;
  unsigned long seed = 1;
  double xtol_rel = 1e-6;
  double initial_step = 0.1;
  int population = 0;
};

/// Reads and checks the tune: block (no run): every key, the bounds, the metrics'
/// syntax, the algorithms. Throws ScenarioError naming the file, the line and the key.
TuneSpec read_tune(const io::Scenario& scenario);

/// The tune command: read_tune, then (prepare time) the scenario's own run, which checks the
/// metric names, and a run at each end of every parameter's bounds.
std::unique_ptr<Job> prepare_tune(const io::Scenario& scenario, const Options& options);

}  // namespace rtmanip::cli
