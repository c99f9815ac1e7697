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
//   rtmanip list [--json]
//
// Exit codes: 0 success; 2 bad input (scenario or command line), with one message naming
// the file, the line and the key (or the option); 3 a solver failed; 4 the run diverged (its
// state became non-finite: the time, the state and the probable cause); 1 anything else.
// Outputs are streamed to temporary files in --out and renamed only when the command
// succeeded; a failure or an interrupt (SIGINT, SIGTERM) leaves none behind.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "default_scenario.hpp"
#include "design/tune.hpp"
#include "rtmanip/io/output.hpp"
#include "rtmanip/io/scenario.hpp"
#include "rtmanip/solvers/solver_error.hpp"
#include "runner/command.hpp"
#include "runner/divergence.hpp"
#include "runner/registry.hpp"
#include "runner/sweep.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace rtmanip;

namespace {

enum ExitCode { kOk = 0, kFailure = 1, kBadInput = 2, kSolverFailed = 3, kDiverged = 4 };

fs::path config_dir() {
  if (const char* env = std::getenv("RTMANIP_CONFIG_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  if (fs::is_directory(RTMANIP_CONFIG_DIR, ec)) return RTMANIP_CONFIG_DIR;
  return RTMANIP_INSTALLED_CONFIG_DIR;
}

/// A scenario path as given, or else relative to the config directory.
std::string resolve_scenario(const std::string& file) {
  std::error_code ec;
  if (fs::exists(file, ec)) return file;
  const fs::path in_config = config_dir() / file;
  if (fs::exists(in_config, ec)) return in_config.string();
  return file;  // load_scenario reports it missing
}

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

io::Scenario load(const CommonArgs& a, const std::string& fallback_file) {
  std::vector<io::Override> overrides;
  for (const auto& s : a.sets) overrides.push_back(io::parse_override(s));
  if (a.duration > 0)
    overrides.push_back(io::parse_override("duration_s=" + io::override_number(a.duration)));
  if (!a.scenario.empty()) return io::load_scenario(resolve_scenario(a.scenario), overrides);
  if (!fallback_file.empty()) return io::load_scenario(resolve_scenario(fallback_file), overrides);
  return io::load_scenario_text(cli::kDefaultScenarioText,
                                std::string(cli::kDefaultScenarioName) + " (embedded default)",
                                overrides);
}

int execute(const std::string& command, const CommonArgs& a, const std::string& fallback_file) {
  cli::Options opt = a.options;
  opt.integrator = a.integrator;
  opt.progress = command != "rt" && !a.json && ::isatty(STDERR_FILENO) == 1;
  opt.live.enabled = command == "rt";
  const cli::PreparedCommand prepared =
      cli::prepare_command(command, load(a, fallback_file), opt);  // throws ScenarioError
  const io::Scenario& sc = prepared.scenario;
  if (a.check) {
    std::cout << sc.file << ": ok (" << command << ", model " << sc.model_type << ", controller "
              << (sc.controller_type.empty() ? "none" : sc.controller_type) << ")\n";
    return kOk;
  }
  try {
    io::prepare_output_directory(a.out);
  } catch (const std::invalid_argument& e) {
    throw io::ScenarioError("--out", 0, "", e.what());
  }
  io::OutputSet files(a.out);
  cli::Result result = prepared.job->execute(files);
  const auto written = files.commit();

  if (a.json) {
    std::cout << cli::report_json(prepared, result, written).dump(2) << "\n";
  } else {
    std::cout << "scenario " << sc.name << " (" << sc.file << ")\n";
    if (!result.text.empty()) std::cout << result.text;
    for (auto it = result.metrics.begin(); it != result.metrics.end(); ++it) {
      std::cout << "  " << it.key() << " = " << it.value().dump() << "\n";
    }
    for (const auto& p : written) std::cout << "wrote " << p.string() << "\n";
  }
  return kOk;
}

struct SweepArgs {
  CommonArgs common;
  std::vector<std::string> grid, random;
  long samples = 0;
  unsigned long long seed = 1;
  int jobs = 0;  ///< 0: every core
};

/// rtmanip sweep: the plan checked (exit 2) before any run, the samples on a thread pool, one
/// CSV row per sample written atomically.
int sweep(const SweepArgs& s) {
  const CommonArgs& a = s.common;
  cli::Options opt = a.options;
  opt.integrator = a.integrator;
  const io::Scenario sc = load(a, "");
  std::vector<cli::SweepAxis> axes;
  for (const auto& g : s.grid) axes.push_back(cli::parse_grid(g));
  for (const auto& r : s.random) axes.push_back(cli::parse_random(r));
  (void)cli::prepare_command("run", sc, opt);  // the scenario itself, every key read
  const std::vector<cli::SweepSample> samples = cli::plan_sweep(sc, axes, s.samples, s.seed, opt);
  const fs::path out = a.out.empty() || a.out == "out" ? fs::path("out") / (sc.name + "_sweep.csv")
                                                       : fs::path(a.out);
  std::error_code ec;
  if (fs::is_directory(out, ec))
    throw io::ScenarioError("--out", 0, "",
                            "'" + out.string() + "' is a directory; give the CSV file");
  try {
    io::prepare_output_directory(out.has_parent_path() ? out.parent_path() : fs::path("."));
  } catch (const std::invalid_argument& e) {
    throw io::ScenarioError("--out", 0, "", e.what());
  }
  const int jobs =
      s.jobs > 0 ? s.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (a.check) {
    std::cout << sc.file << ": ok (sweep, " << samples.size() << " samples, model " << sc.model_type
              << ", controller " << (sc.controller_type.empty() ? "none" : sc.controller_type)
              << ")\n";
    return kOk;
  }
  const bool bar = !a.json && ::isatty(STDERR_FILENO) == 1;
  const auto start = std::chrono::steady_clock::now();
  const long total = static_cast<long>(samples.size());
  double shown = -1.0;
  const auto progress = [&](long done, long failed) {
    if (!bar) return;
    const double el =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (done < total && el - shown < 0.2) return;  // at most five updates a second
    shown = el;
    const double eta =
        done > 0 ? el * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
    const int width = 30;
    const int fill = static_cast<int>(width * done / std::max(1L, total));
    std::fprintf(stderr, "\r  [%s%s] %ld / %ld samples, %ld failed, ETA %.0f s ",
                 std::string(static_cast<std::size_t>(fill), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - fill), '.').c_str(), done, total,
                 failed, eta);
    if (done == total) std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
  };
  const std::vector<cli::SampleOutcome> outcomes = cli::run_sweep(sc, samples, opt, jobs, progress);
  io::write_file_atomic(out, cli::sweep_csv(axes, samples, outcomes));
  long failed = 0;
  for (const auto& o : outcomes) failed += o.error.empty() ? 0 : 1;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (a.json) {
    json axes_json = json::array();
    for (const auto& x : axes) axes_json.push_back({{"option", x.option}, {"axis", x.text}});
    std::cout << json{{"command", "sweep"},
                      {"scenario", sc.name},
                      {"file", sc.file},
                      {"axes", axes_json},
                      {"samples", total},
                      {"failed", failed},
                      {"jobs", jobs},
                      {"seed", s.seed},
                      {"seconds", seconds},
                      {"columns", cli::metric_columns(outcomes)},
                      {"outputs", json::array({out.string()})}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "sweep " << sc.name << " (" << sc.file << "): " << total << " samples on " << jobs
              << " threads in " << seconds << " s, " << failed << " failed\n"
              << "wrote " << out.string() << "\n";
  }
  return kOk;
}

/// rtmanip dynamics: the whole scenario is checked as for run, then the model's joint-space
/// dynamics at its initial state are printed.
int dynamics(const CommonArgs& a) {
  const io::Scenario sc = load(a, "");
  (void)cli::prepare_closed_loop(sc, a.options);  // throws ScenarioError
  sc.finish();
  const cli::PreparedModel model = cli::build_model(sc, a.options);
  json d = cli::joint_space_dynamics(sc, model);
  if (a.json) {
    d["command"] = "dynamics";
    d["scenario"] = sc.name;
    d["file"] = sc.file;
    d["model"] = model.display;
    std::cout << d.dump(2) << "\n";
    return kOk;
  }
  std::cout << "scenario " << sc.name << " (" << sc.file << "): " << model.display << "\n";
  for (const char* k : {"joint_names", "q", "qdot", "gravity_torque", "bias_torque",
                        "free_acceleration", "locked_joints", "merged_links"})
    if (d.contains(k)) std::cout << "  " << k << " = " << d[k].dump() << "\n";
  std::cout << "  mass_matrix =\n";
  for (const auto& row : d["mass_matrix"]) std::cout << "    " << row.dump() << "\n";
  return kOk;
}

json scenario_list(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file() && it->path().extension() == ".yaml") files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  json arr = json::array();
  for (const auto& f : files) {
    json e;
    e["file"] = fs::relative(f, dir).string();
    try {
      const io::Scenario sc = io::load_scenario(f.string());
      e["name"] = sc.name;
      e["model"] = sc.model_type;
      e["controller"] = sc.controller_type.empty() ? "none" : sc.controller_type;
      e["description"] = sc.description;
    } catch (const std::exception& ex) {
      e["error"] = ex.what();
    }
    arr.push_back(e);
  }
  return arr;
}

bool compatible(const cli::ModelEntry& m, const cli::ControllerEntry& c) {
  for (cli::Capability need : c.needs)
    if (std::find(m.info.offers.begin(), m.info.offers.end(), need) == m.info.offers.end())
      return false;
  return true;
}

int list_all(bool as_json) {
  const fs::path dir = config_dir();
  json models = json::array(), controllers = json::array(), pairs = json::array(),
       experiments = json::array();
  for (const auto* m : cli::models()) {
    json offers = json::array();
    for (auto c : m->info.offers) offers.push_back(cli::name(c));
    models.push_back({{"type", m->info.type},
                      {"summary", m->info.summary},
                      {"dof", m->info.dof},
                      {"inputs", m->info.inputs},
                      {"outputs", m->info.outputs},
                      {"offers", offers}});
  }
  for (const auto* c : cli::controllers()) {
    json needs = json::array();
    for (auto n : c->needs) needs.push_back(cli::name(n));
    controllers.push_back({{"type", c->type}, {"summary", c->summary}, {"needs", needs}});
  }
  for (const auto* m : cli::models())
    for (const auto* c : cli::controllers())
      if (compatible(*m, *c)) pairs.push_back({{"model", m->info.type}, {"controller", c->type}});
  for (const auto* e : cli::experiments())
    experiments.push_back({{"name", e->name},
                           {"command", e->command},
                           {"model", e->model_type},
                           {"summary", e->summary}});
  const json scenarios = scenario_list(dir);
  if (as_json) {
    std::cout << json{{"config_dir", dir.string()}, {"models", models},
                      {"controllers", controllers}, {"pairs", pairs},
                      {"experiments", experiments}, {"scenarios", scenarios}}
                     .dump(2)
              << "\n";
    return kOk;
  }
  std::cout << "models:\n";
  for (const auto& m : models) {
    std::cout << "  " << m["type"].get<std::string>() << ": " << m["summary"].get<std::string>()
              << "\n    offers:";
    for (const auto& o : m["offers"]) std::cout << " " << o.get<std::string>();
    std::cout << "\n";
  }
  std::cout << "controllers:\n";
  for (const auto& c : controllers) {
    std::cout << "  " << c["type"].get<std::string>() << ": " << c["summary"].get<std::string>()
              << "\n    needs:";
    for (const auto& o : c["needs"]) std::cout << " " << o.get<std::string>();
    std::cout << "\n";
  }
  std::cout << "compatible pairs (model / controller):\n";
  for (const auto& p : pairs)
    std::cout << "  " << p["model"].get<std::string>() << " / "
              << p["controller"].get<std::string>() << "\n";
  std::cout << "paper experiments:\n";
  for (const auto& e : experiments)
    std::cout << "  " << e["command"].get<std::string>() << " " << e["model"].get<std::string>()
              << ": " << e["name"].get<std::string>() << " - " << e["summary"].get<std::string>()
              << "\n";
  std::cout << "scenarios in " << dir.string() << ":\n";
  for (const auto& e : scenarios) {
    std::cout << "  " << e["file"].get<std::string>();
    if (e.contains("error")) {
      std::cout << "  (invalid: " << e["error"].get<std::string>() << ")\n";
    } else {
      std::cout << "  [" << e["model"].get<std::string>() << " / "
                << e["controller"].get<std::string>() << "]  "
                << e["description"].get<std::string>() << "\n";
    }
  }
  return kOk;
}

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
    if (*sw) return sweep(sweep_args);
    if (*dyn) return dynamics(dynamics_args);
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
