#pragma once
// The commands of the command line, as main.cpp calls them once CLI11 has parsed the
// arguments: `rtmanip run | modes | analyze | rt | tune` (execute), `sweep`, `dynamics` and
// `list`. Each loads its scenario (a path, or relative to the config directory, or the
// embedded default), runs it through the runner and prints through format.hpp; each returns
// the exit code of a success and throws what main() maps to the others.
#include <string>
#include <vector>

#include "runner/registry.hpp"

namespace rtmanip::app {

enum ExitCode { kOk = 0, kFailure = 1, kBadInput = 2, kSolverFailed = 3, kDiverged = 4 };

/// The options every scenario command shares (main.cpp's add_common).
struct CommonArgs {
  std::string scenario;
  bool json = false;
  std::string out = "out";
  std::vector<std::string> sets;
  std::string integrator;
  bool check = false;   ///< parse and validate only
  double duration = 0;  ///< rt --duration (0: the scenario's duration_s)
  cli::Options options;
};

struct SweepArgs {
  CommonArgs common;
  std::vector<std::string> grid, random;
  long samples = 0;
  unsigned long long seed = 1;
  int jobs = 0;  ///< 0: every core
};

/// rtmanip run | modes | analyze | rt | tune: prepare (throws io::ScenarioError), then --check
/// or execute into --out and report. `fallback_file` is the scenario when none is given ("":
/// the embedded default).
int execute(const std::string& command, const CommonArgs& a, const std::string& fallback_file);

/// rtmanip sweep: the plan checked (exit 2) before any run, the samples on a thread pool, one
/// CSV row per sample written atomically.
int sweep(const SweepArgs& s);

/// rtmanip dynamics: the whole scenario is checked as for run, then the model's joint-space
/// dynamics at its initial state are printed.
int dynamics(const CommonArgs& a);

/// rtmanip ik: the scenario's arm; the pose, frame and options of the request.
struct IkArgs {
  CommonArgs common;
  std::vector<double> pose;  ///< x, y, z, roll, pitch, yaw
  std::string frame;
  bool position_only = false;
  int max_iterations = 100;
  std::string solver = "lm";  ///< lm (Levenberg-Marquardt) | slsqp (NLopt)
};

/// rtmanip ik: the whole scenario is checked as for run, then the joint angles that place
/// the frame at the pose, from the initial joint positions, are printed; exit 3 when the
/// solver does not converge (the closest pose found is printed all the same).
int ik(const IkArgs& a);

/// rtmanip identify: the scenario's arm, the record and the estimator's options.
struct IdentifyArgs {
  CommonArgs common;  ///< common.out: the directory of identified_parameters.csv ("": none)
  std::string data;
  double cutoff_hz = 10.0;
  bool ordinary = false;  ///< ordinary least squares (else weighted per joint)
  bool held = false;      ///< the torque is a command held over each sample
  int margin = -1;
  bool consistent = false;  ///< also the physically consistent parameters
  std::string validation;   ///< a recorded CSV scored, not fitted (with data)
};

/// rtmanip identify: the whole scenario is checked as for run, then its arm's base
/// parameters are estimated from the record and printed (and written to --out).
int identify(const IdentifyArgs& a);

/// rtmanip list: the models, controllers, compatible pairs, paper experiments and the
/// scenarios of the config directory.
int list_all(bool as_json);

}  // namespace rtmanip::app
