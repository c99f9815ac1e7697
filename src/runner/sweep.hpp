#pragma once
// Parameter sweeps: one scenario run for many samples of override values, each sample the
// scenario reloaded with its overrides (io::reload) and run as `rtmanip run` runs it
// (command.hpp), so a sample's metrics are those of `rtmanip run --set ... --json` bit for
// bit, whichever thread, process or machine runs it. `rtmanip sweep` and the Python
// package (rtmanip.sweep, rtmanip.grid, rtmanip.random) share everything here.
//
//   grid    key=lo:hi:n          n values lo + (hi - lo) i / (n - 1), i = 0..n-1
//   random  key=normal(mu,sigma) a normal draw
//           key=uniform(lo,hi)   a uniform draw on [lo, hi)
//           key=relative(delta)  the scenario's value times 1 + u, u uniform on [-delta, delta)
// The samples are the Cartesian product of the grids (the last grid varies fastest); with
// random axes, each grid point gets `samples` draws. Draws come from one std::mt19937_64
// seeded with `seed`, taken sample by sample and axis by axis in the order given; a uniform
// number is the engine's top 53 bits times 2^-53, a normal one Box-Muller of two uniforms,
// so the same seed gives the same samples everywhere.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "registry.hpp"
#include "rtmanip/io/scenario.hpp"

namespace rtmanip::cli {

struct SweepAxis {
  enum class Kind { grid, normal, uniform, relative };
  std::string key;  ///< dotted scenario path, e.g. "controller.kp" or "model.masses.0"
  Kind kind = Kind::grid;
  double a = 0.0, b = 0.0;  ///< grid lo, hi; normal mu, sigma; uniform lo, hi; relative delta
  long n = 1;               ///< grid points
  std::string option;       ///< "--grid" or "--random", for messages
  std::string text;         ///< as written
};

/// "key=lo:hi:n". Throws io::ScenarioError("--grid", 0, key, ...) when malformed (n >= 1,
/// finite lo <= hi, n == 1 only with lo == hi).
[[nodiscard]] SweepAxis parse_grid(const std::string& text);
/// "key=normal(mu,sigma)" (sigma >= 0), "key=uniform(lo,hi)" (lo < hi) or
/// "key=relative(delta)" (0 <= delta < 1). Throws io::ScenarioError("--random", 0, key, ...).
[[nodiscard]] SweepAxis parse_random(const std::string& text);

/// One sample: the override values, in the order of the axes.
struct SweepSample {
  std::vector<io::Override> overrides;
  std::vector<double> values;
};

/// The sample plan; checks it against the scenario before anything runs: every key is a
/// number the scenario reads (the scenario is prepared with each grid's ends and each random
/// axis's centre, the others at their first values), a relative axis has a nominal value.
/// Throws io::ScenarioError naming the option and the key. `samples` is the number of draws
/// per grid point (it must be 0 without random axes and >= 1 with them).
[[nodiscard]] std::vector<SweepSample> plan_sweep(const io::Scenario& scenario,
                                                  const std::vector<SweepAxis>& axes, long samples,
                                                  unsigned long long seed, const Options& options);

/// The samples without the scenario check (relative axes scale `nominal`, one per axis; 0
/// for the others).
[[nodiscard]] std::vector<SweepSample> make_samples(const std::vector<SweepAxis>& axes,
                                                    const std::vector<double>& nominal,
                                                    long samples, unsigned long long seed);

/// One sample's outcome: the run's metrics flattened (flatten_metrics) or an error.
struct SampleOutcome {
  std::vector<std::pair<std::string, nlohmann::json>> metrics;
  std::string error;  ///< empty when the run succeeded
};

/// Nested metrics as flat columns: an object's members as "a.b", an array's items as "a.0".
void flatten_metrics(const nlohmann::json& value, const std::string& prefix,
                     std::vector<std::pair<std::string, nlohmann::json>>& out);

/// Runs the scenario with the sample's overrides (`rtmanip run`). A bad value
/// (io::ScenarioError), a solver failure or any other exception is the sample's error.
[[nodiscard]] SampleOutcome run_sample(const io::Scenario& scenario,
                                       const std::vector<io::Override>& overrides,
                                       const Options& options);

/// Runs every sample on `jobs` threads (>= 1); the outcomes come back in sample order.
/// `progress(done, failed)` is called from the calling thread about every 0.2 s and once at
/// the end.
[[nodiscard]] std::vector<SampleOutcome> run_sweep(
    const io::Scenario& scenario, const std::vector<SweepSample>& samples, const Options& options,
    int jobs, const std::function<void(long, long)>& progress = {});

/// The sweep as CSV: sample, one column per axis key, every metric any sample reported (in
/// the order first met), error. Numbers with 17 significant digits; a missing metric is an
/// empty cell; text is quoted where it must be.
[[nodiscard]] std::string sweep_csv(const std::vector<SweepAxis>& axes,
                                    const std::vector<SweepSample>& samples,
                                    const std::vector<SampleOutcome>& outcomes);

/// The metric columns of sweep_csv, in order.
[[nodiscard]] std::vector<std::string> metric_columns(const std::vector<SampleOutcome>& outcomes);

}  // namespace rtmanip::cli
