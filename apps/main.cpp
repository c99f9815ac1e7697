// rtmanip: run, analyse and list scenarios of any model with any controller.
//
//   rtmanip run [SCENARIO.yaml] [--json] [--out DIR] [--set key.path=value]... [--integrator X]
//               [--table] [--max-rows N] [--check]
//   rtmanip modes [SCENARIO.yaml] [--compare-paper] [--json]
//   rtmanip analyze SCENARIO.yaml [--kp VALUE]... [--json]
//   rtmanip rt [SCENARIO.yaml] [--duration S] [--priority P] [--cpu C] [--udp PORT]
//              [--overrun skip|catch_up] [--json] [--out DIR] [--set key.path=value]...
//   rtmanip tune SCENARIO.yaml [--json] [--out DIR] [--set key.path=value]... [--check]
//   rtmanip sweep SCENARIO.yaml [--grid key=lo:hi:n]... [--random key=normal(mu,sigma)]...
//                 [--samples N] [--seed S] [--jobs J] [--out results.csv] [--json] [--set ...]
//   rtmanip dynamics SCENARIO.yaml [--json] [--set key.path=value]...
//   rtmanip ik SCENARIO.yaml --pose x,y,z,roll,pitch,yaw [--frame LINK] [--position-only]
//              [--max-iterations N] [--json] [--set key.path=value]...
//   rtmanip list [--json]
//
// Exit codes: 0 success; 2 bad input (scenario or command line), with one message naming
// the file, the line and the key (or the option); 3 a solver failed; 4 the run diverged (its
// state became non-finite: the time, the state and the probable cause); 1 anything else.
// Outputs are streamed to temporary files in --out and renamed only when the command
// succeeded; a failure or an interrupt (SIGINT, SIGTERM) leaves none behind.
//
// This file is the wiring of the command line (CLI11): its subcommands and options. The
// commands themselves are in commands.cpp, what they print in format.cpp.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rtmanip/io/output.hpp"
#include "rtmanip/io/scenario.hpp"
#include "rtmanip/solvers/solver_error.hpp"
#include "runner/divergence.hpp"

using namespace rtmanip;
using namespace rtmanip::app;  // the commands (commands.hpp)

namespace {

void add_common(CLI::App* sub, CommonArgs& a, bool scenario_required) {
  auto* opt = sub->add_option("scenario", a.scenario,
                              "scenario YAML file (path, or relative to the config directory)");
  if (scenario_required) opt->required();
  sub->add_flag("--json", a.json, "print one JSON object on stdout");
  sub->add_option("--out", a.out, "directory for CSV outputs (default ./out)");
  sub->add_option("--set", a.sets, "override a scenario value: key.path=value (repeatable)");
  sub->add_flag("--check", a.check, "only parse and validate the scenario, then exit");
  sub->add_option("--max-rows", a.options.max_rows,
                  "largest time series a run may write (default 1e8 rows)")
      ->check(CLI::PositiveNumber);
}

}  // namespace

int main(int argc, char** argv) {
  io::install_cleanup_handlers();
  // RTMANIP_KEY_LOG=<file>: append the path of every scenario key read (the test that the
  // key reference in docs/scenarios.md is complete uses it).
  if (const char* f = std::getenv("RTMANIP_KEY_LOG"); f != nullptr && *f != '\0') {
    static std::ofstream log(f, std::ios::app);
    static std::mutex log_mutex;  // a sweep reads keys on several threads
    io::set_key_log([](const std::string& k) {
      const std::lock_guard<std::mutex> lock(log_mutex);
      log << k << '\n';
    });
  }
  CLI::App app{"rtmanip: real-time control of robot manipulators - any model with any controller"};
  app.require_subcommand(1);
  CommonArgs run_args, modes_args, analyze_args, rt_args, tune_args;
  bool list_json = false;

  auto* run =
      app.add_subcommand("run", "simulate a scenario (the embedded default if none is given)");
  add_common(run, run_args, false);
  run->add_option("--integrator", run_args.integrator,
                  "integrator: euler|heun|rk4|semi_implicit_euler|cvode")
      ->check(CLI::IsMember(io::integrator_names()));
  bool run_table = false, modes_compare_paper = false;
  std::vector<double> analyze_kp;
  run->add_flag("--table", run_table,
                "print the paper's table where the scenario is one of its rows");

  auto* modes = app.add_subcommand("modes", "mode shapes and natural frequencies");
  add_common(modes, modes_args, false);
  modes->add_flag("--compare-paper", modes_compare_paper,
                  "print the paper's tables: measured, computed, relative error");

  auto* analyze = app.add_subcommand("analyze", "linear analysis of a scenario");
  add_common(analyze, analyze_args, true);
  analyze->add_option("--kp", analyze_kp, "proportional gain(s) to analyse (repeatable)");

  auto* rt =
      app.add_subcommand("rt", "run the closed loop live on a periodic real-time thread (Linux)");
  add_common(rt, rt_args, false);
  rt->add_option("--integrator", rt_args.integrator, "fixed-step integrator of the simulated plant")
      ->check(
          CLI::IsMember(std::vector<std::string>{"euler", "heun", "rk4", "semi_implicit_euler"}));
  rt->add_option("--duration", rt_args.duration,
                 "seconds to run (default: the scenario's duration_s)")
      ->check(CLI::PositiveNumber);
  rt->add_option("--priority", rt_args.options.live.priority, "SCHED_FIFO priority (default 80)")
      ->check(CLI::Range(1, 99));
  rt->add_option("--cpu", rt_args.options.live.cpu, "pin the loop thread to this CPU")
      ->check(CLI::NonNegativeNumber);
  rt->add_option("--udp", rt_args.options.live.udp_port,
                 "receive measurements on this loopback port (an external plant; docs/realtime.md)")
      ->check(CLI::Range(1, 65535));
  rt->add_option("--udp-peer", rt_args.options.live.udp_peer_port,
                 "send commands to this port (default --udp + 1)")
      ->check(CLI::Range(1, 65535));
  rt->add_option("--overrun", rt_args.options.live.overrun,
                 "after a missed deadline: skip (default) or catch_up")
      ->check(CLI::IsMember(std::vector<std::string>{"skip", "catch_up"}));
  rt->add_flag("!--no-fifo", rt_args.options.live.sched_fifo, "do not ask for SCHED_FIFO");
  rt->add_flag("!--no-mlock", rt_args.options.live.lock_memory, "do not ask for mlockall");
  auto* tune =
      app.add_subcommand("tune", "tune the values named in the scenario's tune: block (NLopt)");
  add_common(tune, tune_args, true);
  CommonArgs excite_args;
  auto* excite = app.add_subcommand(
      "excite", "design the excitation trajectory of the scenario's excitation: block (NLopt)");
  add_common(excite, excite_args, true);

  SweepArgs sweep_args;
  auto* sw = app.add_subcommand("sweep",
                                "run a scenario over a grid or random samples of its values (CSV)");
  add_common(sw, sweep_args.common, true);
  sw->get_option("--out")->description("the CSV file (default out/<name>_sweep.csv)");
  sw->add_option("--grid", sweep_args.grid,
                 "key.path=lo:hi:n: n values from lo to hi (repeatable)");
  sw->add_option("--random", sweep_args.random,
                 "key.path=normal(mu,sigma) | uniform(lo,hi) | relative(delta) (repeatable)");
  sw->add_option("--samples", sweep_args.samples, "random draws (per grid point)")
      ->check(CLI::PositiveNumber);
  sw->add_option("--seed", sweep_args.seed, "seed of the random draws (default 1)");
  sw->add_option("--jobs,-j", sweep_args.jobs, "threads (default: every core)")
      ->check(CLI::PositiveNumber);
  sw->add_option("--integrator", sweep_args.common.integrator,
                 "integrator: euler|heun|rk4|semi_implicit_euler|cvode")
      ->check(CLI::IsMember(io::integrator_names()));

  CommonArgs dynamics_args;
  auto* dyn = app.add_subcommand(
      "dynamics", "mass matrix, gravity and bias torques, free acceleration at the initial state");
  dyn->add_option("scenario", dynamics_args.scenario,
                  "scenario YAML file (path, or relative to the config directory)")
      ->required();
  dyn->add_flag("--json", dynamics_args.json, "print one JSON object on stdout");
  dyn->add_option("--set", dynamics_args.sets,
                  "override a scenario value: key.path=value (repeatable)");

  IkArgs ik_args;
  auto* ikc = app.add_subcommand(
      "ik", "joint angles that place the tool (or a link) at a pose, from the initial joints");
  ikc->add_option("scenario", ik_args.common.scenario,
                  "scenario YAML file (path, or relative to the config directory)")
      ->required();
  ikc->add_option("--pose", ik_args.pose,
                  "x,y,z (m),roll,pitch,yaw (rad; R = Rz(yaw) Ry(pitch) Rx(roll)), base frame")
      ->required()
      ->delimiter(',')
      ->expected(6);
  ikc->add_option("--frame", ik_args.frame, "the link to place (default: the tip)");
  ikc->add_flag("--position-only", ik_args.position_only, "place the position only");
  ikc->add_option("--max-iterations", ik_args.max_iterations,
                  "iteration budget (default 100; slsqp: evaluations)")
      ->check(CLI::PositiveNumber);
  ikc->add_option("--solver", ik_args.solver,
                  "lm (Levenberg-Marquardt, the default) or slsqp (NLopt, the limits as bounds)")
      ->check(CLI::IsMember({"lm", "slsqp"}));
  ikc->add_flag("--json", ik_args.common.json, "print one JSON object on stdout");
  ikc->add_option("--set", ik_args.common.sets,
                  "override a scenario value: key.path=value (repeatable)");

  IdentifyArgs id_args;
  id_args.common.out = "";
  auto* idc = app.add_subcommand(
      "identify",
      "the arm's base parameters from a recorded or simulated run (least squares on the "
      "regressor)");
  idc->add_option("scenario", id_args.common.scenario,
                  "scenario YAML file of the arm (path, or relative to the config directory)")
      ->required();
  idc->add_option("--data", id_args.data,
                  "the record: a run's timeseries CSV, or any CSV with t_s and the run's q and "
                  "tau columns (q' used where present); default: the scenario's run, measured "
                  "as its identify: block says");
  idc->add_option("--validation", id_args.validation,
                  "a second record with the same columns, not fitted: the torque rms per joint "
                  "that the estimate, the scenario's model (and the consistent parameters) "
                  "predict along it (with --data)");
  idc->add_option("--cutoff-hz", id_args.cutoff_hz,
                  "zero-phase low-pass of the record before differentiating (default 10; 0: none)")
      ->check(CLI::NonNegativeNumber);
  idc->add_flag("--ordinary", id_args.ordinary,
                "ordinary least squares (default: weighted by each joint's residual)");
  idc->add_flag("--held", id_args.held,
                "the torque is a command held over each sample, as in a run's CSV (default: a "
                "measured torque)");
  idc->add_option("--margin", id_args.margin,
                  "samples dropped at each end (default: fs / (2 cutoff), 1 without a filter)")
      ->check(CLI::NonNegativeNumber);
  idc->add_flag("--consistent", id_args.consistent,
                "also the physically consistent parameters nearest the estimate (pseudo-inertias "
                "positive semi-definite, friction >= 0), the scenario's model as the prior");
  idc->add_option("--out", id_args.common.out,
                  "directory for identified_parameters.csv (and, with --consistent, "
                  "consistent_standard_parameters.csv and identified.urdf; default: none "
                  "written)");
  idc->add_flag("--json", id_args.common.json, "print one JSON object on stdout");
  idc->add_option("--set", id_args.common.sets,
                  "override a scenario value: key.path=value (repeatable)");

  auto* list =
      app.add_subcommand("list", "list the models, controllers, compatible pairs and scenarios");
  list->add_flag("--json", list_json, "print JSON");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "rtmanip: error: " << e.what() << "\n";
    return kBadInput;
  }

  try {
    if (*list) return list_all(list_json);
    // The commands' own options, handed to the entries and experiments that read them.
    if (run_table) run_args.options.flags.insert("table");
    if (modes_compare_paper) modes_args.options.flags.insert("compare_paper");
    if (!analyze_kp.empty()) analyze_args.options.numbers["kp"] = analyze_kp;
    if (*run) return execute("run", run_args, "");
    if (*modes) return execute("modes", modes_args, "flexible_link/modes.yaml");
    if (*analyze) return execute("analyze", analyze_args, "");
    if (*rt) return execute("rt", rt_args, "");
    if (*tune) return execute("tune", tune_args, "");
    if (*excite) return execute("excite", excite_args, "");
    if (*sw) return sweep(sweep_args);
    if (*dyn) return dynamics(dynamics_args);
    if (*ikc) return ik(ik_args);
    if (*idc) return identify(id_args);
  } catch (const io::ScenarioError& e) {
    std::cerr << "rtmanip: error: " << e.what() << "\n";
    return kBadInput;
  } catch (const solvers::SolverError& e) {
    std::cerr << "rtmanip: solver failed: " << e.what() << "\n";
    return kSolverFailed;
  } catch (const cli::DivergedError& e) {
    std::cerr << "rtmanip: error: " << e.what() << "\n"
              << "rtmanip: " << e.cause() << "\n";
    return kDiverged;
  } catch (const std::exception& e) {
    std::cerr << "rtmanip: error: " << e.what() << "\n";
    return kFailure;
  }
  return kFailure;
}
