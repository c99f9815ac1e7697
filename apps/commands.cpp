// The commands of the command line (commands.hpp): scenario resolution, the runs, the
// sweep, the dynamics and the listing; what they print is format.cpp's.
#include "commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "default_scenario.hpp"
#include "format.hpp"
#include "rtmanip/io/output.hpp"
#include "rtmanip/io/scenario.hpp"
#include "runner/command.hpp"
#include "runner/identify.hpp"
#include "runner/sweep.hpp"

namespace rtmanip::app {
namespace {

namespace fs = std::filesystem;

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

/// --out made ready for outputs, or refused at the option (exit 2).
void prepare_out(const fs::path& directory) {
  try {
    io::prepare_output_directory(directory);
  } catch (const std::invalid_argument& e) {
    throw io::ScenarioError("--out", 0, "", e.what());
  }
}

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

std::vector<Listing::Scenario> scenario_list(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file() && it->path().extension() == ".yaml") files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Listing::Scenario> list;
  for (const auto& f : files) {
    Listing::Scenario e;
    e.file = fs::relative(f, dir).string();
    try {
      const io::Scenario sc = io::load_scenario(f.string());
      e.name = sc.name;
      e.model = sc.model_type;
      e.controller = sc.controller_type.empty() ? "none" : sc.controller_type;
      e.description = sc.description;
    } catch (const std::exception& ex) {
      e.error = ex.what();
    }
    list.push_back(std::move(e));
  }
  return list;
}

bool compatible(const cli::ModelEntry& m, const cli::ControllerEntry& c) {
  for (cli::Capability need : c.needs)
    if (std::find(m.info.offers.begin(), m.info.offers.end(), need) == m.info.offers.end())
      return false;
  return true;
}

}  // namespace

int execute(const std::string& command, const CommonArgs& a, const std::string& fallback_file) {
  cli::Options opt = a.options;
  opt.integrator = a.integrator;
  opt.progress = command != "rt" && !a.json && ::isatty(STDERR_FILENO) == 1;
  opt.live.enabled = command == "rt";
  const cli::PreparedCommand prepared =
      cli::prepare_command(command, load(a, fallback_file), opt);  // throws ScenarioError
  const io::Scenario& sc = prepared.scenario;
  if (a.check) {
    print_check(std::cout, sc, command);
    return kOk;
  }
  prepare_out(a.out);
  io::OutputSet files(a.out);
  cli::Result result = prepared.job->execute(files);
  const auto written = files.commit();

  if (a.json) {
    print_json(std::cout, cli::report_json(prepared, result, written));
  } else {
    print_report(std::cout, sc, result.text, result.metrics, written);
  }
  return kOk;
}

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
  prepare_out(out.has_parent_path() ? out.parent_path() : fs::path("."));
  const int jobs =
      s.jobs > 0 ? s.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (a.check) {
    print_check(std::cout, sc, "sweep, " + std::to_string(samples.size()) + " samples");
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
    print_sweep_progress(stderr, done, total, failed, eta);
  };
  const std::vector<cli::SampleOutcome> outcomes = cli::run_sweep(sc, samples, opt, jobs, progress);
  io::write_file_atomic(out, cli::sweep_csv(axes, samples, outcomes));
  long failed = 0;
  for (const auto& o : outcomes) failed += o.error.empty() ? 0 : 1;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  SweepSummary summary;
  for (const auto& x : axes) summary.axes.push_back({x.option, x.text});
  summary.samples = total;
  summary.failed = failed;
  summary.jobs = jobs;
  summary.seed = s.seed;
  summary.seconds = seconds;
  summary.columns = cli::metric_columns(outcomes);
  summary.out = out;
  print_sweep_summary(std::cout, sc, summary, a.json);
  return kOk;
}

int dynamics(const CommonArgs& a) {
  const io::Scenario sc = load(a, "");
  (void)cli::prepare_closed_loop(sc, a.options);  // throws ScenarioError
  cli::finish_scenario(sc, nullptr);
  const cli::PreparedModel model = cli::build_model(sc, a.options);
  nlohmann::json d = cli::joint_space_dynamics(sc, model);
  print_dynamics(std::cout, sc, model.display, std::move(d), a.json);
  return kOk;
}

int ik(const IkArgs& a) {
  const io::Scenario sc = load(a.common, "");
  (void)cli::prepare_closed_loop(sc, a.common.options);  // throws ScenarioError
  cli::finish_scenario(sc, nullptr);
  const cli::PreparedModel model = cli::build_model(sc, a.common.options);
  cli::IkRequest req;
  req.pose = a.pose;
  req.frame = a.frame;
  req.position_only = a.position_only;
  req.max_iterations = a.max_iterations;
  req.solver = a.solver;
  nlohmann::json r = cli::task_inverse_kinematics(sc, model, req);
  print_ik(std::cout, sc, model.display, r, a.common.json);
  if (r.at("converged").get<bool>()) return kOk;
  std::cerr << "rtmanip: solver failed: inverse_kinematics ("
            << (a.solver == "slsqp" ? "SLSQP, NLopt" : "Levenberg-Marquardt")
            << "): " << r.at("status").get<std::string>() << " after "
            << r.at("iterations").get<int>() << " iterations, residual "
            << r.at("residual").get<double>() << "\n";
  return kSolverFailed;
}

int identify(const IdentifyArgs& a) {
  const io::Scenario sc = load(a.common, "");
  if (!a.common.out.empty()) prepare_out(a.common.out);
  cli::Options opt = a.common.options;
  opt.integrator = a.common.integrator;
  cli::IdentifyRequest req;
  req.data = a.data;
  req.cutoff_hz = a.cutoff_hz;
  req.weighted = !a.ordinary;
  req.torque_held = a.held;
  req.margin = a.margin;
  req.consistent = a.consistent;
  req.validation = a.validation;
  const cli::IdentifyReport r = cli::identify_scenario(sc, opt, req);
  std::vector<std::string> written;
  if (!a.common.out.empty()) {
    const std::filesystem::path file =
        std::filesystem::path(a.common.out) / "identified_parameters.csv";
    io::write_file_atomic(file, cli::identified_parameters_csv(r));
    written.push_back(file.string());
    if (r.consistent) {
      const std::filesystem::path standard =
          std::filesystem::path(a.common.out) / "consistent_standard_parameters.csv";
      io::write_file_atomic(standard, cli::consistent_standard_parameters_csv(r));
      written.push_back(standard.string());
      if (!r.consistent->urdf.empty()) {
        const std::filesystem::path urdf = std::filesystem::path(a.common.out) / "identified.urdf";
        io::write_file_atomic(urdf, r.consistent->urdf);
        written.push_back(urdf.string());
      }
    }
  }
  print_identify(std::cout, sc, r, written, a.common.json);
  return kOk;
}

int list_all(bool as_json) {
  Listing l;
  l.config_dir = config_dir();
  for (const auto* m : cli::models()) {
    Listing::Model e{m->info.type,   m->info.summary, m->info.dof,
                     m->info.inputs, m->info.outputs, {}};
    for (auto c : m->info.offers) e.offers.emplace_back(cli::name(c));
    l.models.push_back(std::move(e));
  }
  for (const auto* c : cli::controllers()) {
    Listing::Controller e{c->type, c->summary, {}};
    for (auto n : c->needs) e.needs.emplace_back(cli::name(n));
    l.controllers.push_back(std::move(e));
  }
  for (const auto* m : cli::models())
    for (const auto* c : cli::controllers())
      if (compatible(*m, *c)) l.pairs.push_back({m->info.type, c->type});
  for (const auto* e : cli::experiments())
    l.experiments.push_back({e->name, e->command, e->model_type, e->summary});
  l.scenarios = scenario_list(l.config_dir);
  print_listing(std::cout, l, as_json);
  return kOk;
}

}  // namespace rtmanip::app
