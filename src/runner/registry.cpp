#include "registry.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "advance.hpp"
#include "rtmanip/core/simulate.hpp"

namespace rtmanip::cli {
namespace {

template <class E>
std::map<std::string, E>& table() {
  static std::map<std::string, E> t;
  return t;
}

}  // namespace

bool register_model(ModelEntry e) {
  const std::string k = e.info.type;
  table<ModelEntry>().insert_or_assign(k, std::move(e));
  return true;
}
bool register_controller(ControllerEntry e) {
  const std::string k = e.type;
  table<ControllerEntry>().insert_or_assign(k, std::move(e));
  return true;
}
bool register_experiment(ExperimentEntry e) {
  const std::string k =
      e.command + "/" + e.model_type + "/" + e.name;  // one entry may serve several models
  table<ExperimentEntry>().insert_or_assign(k, std::move(e));
  return true;
}
bool register_command(CommandEntry e) {
  const std::string k = e.name;
  table<CommandEntry>().insert_or_assign(k, std::move(e));
  return true;
}
const ModelEntry* find_model(const std::string& type) {
  const auto it = table<ModelEntry>().find(type);
  return it == table<ModelEntry>().end() ? nullptr : &it->second;
}
const ControllerEntry* find_controller(const std::string& type) {
  const auto it = table<ControllerEntry>().find(type);
  return it == table<ControllerEntry>().end() ? nullptr : &it->second;
}
template <class E>
std::vector<const E*> all() {
  std::vector<const E*> out;
  for (const auto& [k, e] : table<E>()) out.push_back(&e);
  return out;
}
std::vector<const ModelEntry*> models() { return all<ModelEntry>(); }
std::vector<const ControllerEntry*> controllers() { return all<ControllerEntry>(); }
std::vector<const ExperimentEntry*> experiments() { return all<ExperimentEntry>(); }
const CommandEntry* find_command(const std::string& name) {
  const auto it = table<CommandEntry>().find(name);
  return it == table<CommandEntry>().end() ? nullptr : &it->second;
}
std::vector<const CommandEntry*> commands() { return all<CommandEntry>(); }

LoopSettings loop_settings(const io::Scenario& scenario, const Options& options) {
  LoopSettings s;
  s.integrator = options.integrator.empty() ? scenario.integrator : options.integrator;
  s.substeps = scenario.substeps;
  s.sample_time = scenario.sample_time_s;
  s.duration = scenario.duration_s;
  s.samples = sample_count(s.duration, s.sample_time);
  if (s.samples < 1) {
    scenario.root.fail("duration_s", "must cover at least one sample of sample_time_s");
  }
  const long every = scenario.root.integer("record_every", 1);
  if (every < 1) scenario.root.fail("record_every", "must be an integer >= 1");
  s.record_every = every;
  if (options.live.enabled && s.integrator == "cvode") {
    const std::string msg =
        "rtmanip rt advances the simulated plant between deadlines with a fixed-step method "
        "(euler, heun, rk4, semi_implicit_euler); cvode allocates and may throw, so it is for "
        "rtmanip run only";
    if (!options.integrator.empty()) throw io::ScenarioError("--integrator", 0, "", msg);
    scenario.root.fail("integrator", msg);
  }
  const long rows = s.samples / every + 1;
  if (rows > options.max_rows) {
    scenario.root.fail("duration_s", "the time series would have " + std::to_string(rows) +
                                         " rows (limit " + std::to_string(options.max_rows) +
                                         "): raise record_every, or the limit with --max-rows");
  }
  if (auto c = scenario.root.optional_child("cvode")) {
    const std::string method = c->choice("method", {"bdf", "adams"}, "bdf");
    s.cvode.method = method == "adams" ? solvers::CvodeOptions::Method::adams
                                       : solvers::CvodeOptions::Method::bdf;
    s.cvode.rtol = c->positive("rtol", s.cvode.rtol);
    s.cvode.atol = c->positive("atol", s.cvode.atol);
    const long max_steps = c->integer("max_steps", s.cvode.max_steps);
    if (max_steps < 1) c->fail("max_steps", "must be >= 1");
    s.cvode.max_steps = max_steps;
    s.cvode.max_step = c->non_negative("max_step", 0.0);
  }
  return s;
}

namespace {

std::vector<double> joint_values(const io::Params& r, const char* key, std::size_t n,
                                 const std::vector<double>& fallback) {
  if (!r.has(key)) {
    (void)r.numbers(key, fallback, n);
    return fallback;
  }
  if (!r.is_list(key)) return std::vector<double>(n, r.number(key));
  return r.numbers(key, n);
}

/// A CSV of time and one value per joint (a header row is skipped if not numeric).
void read_table_file(const io::Params& r, const std::string& path, std::size_t n,
                     ReferenceBlock& b) {
  std::ifstream f(path);
  if (!f) r.fail("file", "cannot read the reference table '" + path + "'");
  std::string line;
  long lineno = 0;
  while (std::getline(f, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> vals;
    bool numeric = true;
    while (std::getline(ss, cell, ',')) {
      try {
        std::size_t used = 0;
        const double v = std::stod(cell, &used);
        if (!std::isfinite(v)) numeric = false;
        vals.push_back(v);
      } catch (const std::exception&) {
        numeric = false;
      }
    }
    if (!numeric) {
      if (b.table_time.empty() && lineno == 1) continue;  // header
      r.fail("file", path + ":" + std::to_string(lineno) + ": not a row of finite numbers");
    }
    if (vals.size() != n + 1)
      r.fail("file", path + ":" + std::to_string(lineno) + ": expected a time and " +
                         std::to_string(n) + " values");
    b.table_time.push_back(vals[0]);
    b.table_values.insert(b.table_values.end(), vals.begin() + 1, vals.end());
  }
}

/// A pose from xyz_m and rpy_rad (URDF's R = Rz(yaw) Ry(pitch) Rx(roll)).
ReferenceBlock::CartesianPose read_pose(const io::Params& p) {
  ReferenceBlock::CartesianPose pose;
  const std::vector<double> xyz = p.numbers("xyz_m", 3);
  pose.position = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  if (p.has("rpy_rad")) {
    const std::vector<double> rpy = p.numbers("rpy_rad", 3);
    pose.rotation = rotation_rpy(rpy[0], rpy[1], rpy[2]);
  }
  return pose;
}

/// The Cartesian reference types: a path of via-poses (each a minimum-jerk line with
/// slerp, core/cartesian_reference.hpp) or a pose held.
void read_cartesian(const io::Params& r, bool path, ReferenceBlock::Cartesian& c) {
  c.given = true;
  c.path = path;
  c.frame = r.text("frame", "");
  if (!path) {
    if (r.has("pose")) c.poses.push_back(read_pose(r.child("pose")));
    return;
  }
  (void)r.choice("profile", {"minimum_jerk"}, "minimum_jerk");
  c.at = r.non_negative("at_s", 0.0);
  const std::vector<io::Params> waypoints = r.list("waypoints");
  // CartesianPath<double, 16>: the start pose and 15 via-poses.
  constexpr std::size_t kMaxWaypoints = 15;
  if (waypoints.empty() || waypoints.size() > kMaxWaypoints)
    r.fail("waypoints", "give 1 to " + std::to_string(kMaxWaypoints) + " via-poses");
  for (const io::Params& w : waypoints) {
    c.poses.push_back(read_pose(w));
    c.poses.back().duration = w.positive("duration_s");
  }
}

}  // namespace

ReferenceBlock read_reference(const io::Scenario& sc, const std::vector<double>& q0) {
  return read_reference_block(sc.root.optional_child("reference"), q0);
}

ReferenceBlock read_reference_block(const std::optional<io::Params>& r,
                                    const std::vector<double>& q0) {
  ReferenceBlock b;
  const std::size_t n = q0.size();
  b.from = q0;
  b.to = q0;
  if (!r) return b;
  b.given = true;
  const std::string type =
      r->choice("type",
                {"constant", "step", "ramp", "minimum_jerk", "cycloid", "filtered_step", "table",
                 "fourier", "cartesian_path", "cartesian_hold"},
                "constant");
  if (type == "cartesian_path" || type == "cartesian_hold") {
    read_cartesian(*r, type == "cartesian_path", b.cartesian);
  } else if (type == "constant") {
    b.shape = ReferenceShape::constant;
    b.to = b.from = joint_values(*r, "value", n, q0);
  } else if (type == "fourier") {
    b.shape = ReferenceShape::fourier;
    b.from = joint_values(*r, "from", n, q0);
    b.to = b.from;
    b.at = r->number("at_s", 0.0);
    b.base_frequency_hz = r->positive("base_frequency_hz");
    const long harmonics = r->integer("harmonics");
    if (harmonics < 1) r->fail("harmonics", "must be >= 1");
    b.harmonics = static_cast<int>(harmonics);
    const long periods = r->integer("periods", 1);
    if (periods < 1) r->fail("periods", "must be >= 1");
    b.periods = static_cast<int>(periods);
    const std::size_t size = n * static_cast<std::size_t>(harmonics);
    b.fourier_a = r->numbers("a", size);
    b.fourier_b = r->numbers("b", size);
  } else if (type == "table") {
    b.shape = ReferenceShape::table;
    const bool has_file = r->has("file"), has_rows = r->has("rows");
    if (has_file == has_rows)
      r->fail("type", "a table reference needs exactly one of file: or rows:");
    if (has_file) {
      std::filesystem::path p = r->text("file");
      if (p.is_relative()) p = std::filesystem::path(r->file()).parent_path() / p;
      read_table_file(*r, p.string(), n, b);
    } else {
      const std::vector<double> flat = r->numbers("rows");
      if (flat.size() % (n + 1) != 0)
        r->fail("rows",
                "give rows: as a flat list of [t, " + std::to_string(n) + " values] groups");
      for (std::size_t k = 0; k < flat.size(); k += n + 1) {
        b.table_time.push_back(flat[k]);
        b.table_values.insert(b.table_values.end(), flat.begin() + static_cast<long>(k) + 1,
                              flat.begin() + static_cast<long>(k + n + 1));
      }
    }
    if (!b.table_time.empty()) {
      b.from.assign(b.table_values.begin(), b.table_values.begin() + static_cast<long>(n));
      b.to.assign(b.table_values.end() - static_cast<long>(n), b.table_values.end());
    }
  } else {
    b.shape = type == "step"           ? ReferenceShape::step
              : type == "ramp"         ? ReferenceShape::ramp
              : type == "minimum_jerk" ? ReferenceShape::minimum_jerk
              : type == "cycloid"      ? ReferenceShape::cycloid
                                       : ReferenceShape::filtered_step;
    b.from = joint_values(*r, "from", n, q0);
    b.to = r->numbers("to", n);
    b.at = r->number("at_s", 0.0);
    if (b.shape == ReferenceShape::ramp || b.shape == ReferenceShape::minimum_jerk ||
        b.shape == ReferenceShape::cycloid) {
      b.duration = r->positive("duration_s");
    }
    if (b.shape == ReferenceShape::filtered_step) {
      b.bandwidth_hz = r->positive("bandwidth_hz");
      const long order = r->integer("order", 2);
      if (order != 1 && order != 2) r->fail("order", "must be 1 or 2");
      b.order = static_cast<int>(order);
    }
  }
  for (double v : b.from)
    if (!std::isfinite(v)) r->fail("from", "must be finite");
  for (std::size_t k = 1; k < b.table_time.size(); ++k)
    if (!(b.table_time[k] > b.table_time[k - 1]))
      r->fail("type", "table times must be strictly increasing");
  if (b.shape == ReferenceShape::table && b.table_time.empty())
    r->fail("type", "the table has no rows");
  return b;
}

bool names_experiment(const io::Scenario& sc, const std::string& name) {
  return sc.root.has("experiment") && sc.root.text("experiment") == name;
}

namespace {

const ExperimentEntry* find_experiment(const std::string& command, const io::Scenario& sc,
                                       const Options& opt) {
  for (const ExperimentEntry* e : experiments()) {
    if (e->command == command && e->model_type == sc.model_type && e->applies(sc, opt)) return e;
  }
  return nullptr;
}

std::string known_models() {
  std::string s;
  for (const auto* e : models()) s += (s.empty() ? "" : ", ") + e->info.type;
  return s;
}

}  // namespace

std::unique_ptr<Job> prepare(const std::string& command, const io::Scenario& sc,
                             const Options& opt) {
  const ModelEntry* me = find_model(sc.model_type);
  if (me == nullptr)
    sc.model.fail("type",
                  "unknown model type '" + sc.model_type + "' (known: " + known_models() + ")");
  if (const ExperimentEntry* ex = find_experiment(command, sc, opt)) return ex->prepare(sc, opt);
  if (command != "run") {
    std::string have;
    for (const auto* e : experiments())
      if (e->command == command) have += (have.empty() ? "" : ", ") + e->model_type;
    sc.model.fail("type", "model type '" + sc.model_type + "' has no '" + command + "' command (" +
                              command + " covers: " + have + ")");
  }
  return prepare_closed_loop(sc, opt);
}

PreparedModel build_model(const io::Scenario& sc, const Options& opt) {
  const ModelEntry* me = find_model(sc.model_type);
  if (me == nullptr)
    sc.model.fail("type",
                  "unknown model type '" + sc.model_type + "' (known: " + known_models() + ")");
  return me->prepare(sc, opt);
}

std::unique_ptr<Job> prepare_closed_loop(const io::Scenario& sc, const Options& opt) {
  if (sc.root.has("experiment")) (void)sc.root.text("experiment");
  const auto model_ptr = std::make_shared<const PreparedModel>(build_model(sc, opt));
  const PreparedModel& model = *model_ptr;
  const std::string ctype = sc.controller_type.empty() ? "none" : sc.controller_type;
  const ControllerEntry* ce = find_controller(ctype);
  if (ce == nullptr) {
    std::string known;
    for (const auto* c : controllers()) known += (known.empty() ? "" : ", ") + c->type;
    sc.controller.fail("type", "unknown controller type '" + ctype + "' (known: " + known + ")");
  }
  // The model's joint positions at the start: the default reference.
  std::vector<double> q0;
  std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        if constexpr (JointStatePlant<P>) {
          const typename P::State x0 = model.x0;
          const auto js = p.joint_state(x0);
          for (int j = 0; j < P::kInputs; ++j) q0.push_back(js(j));
        }
      },
      model.plant);
  RunSpec spec{sc, opt, model_ptr, loop_settings(sc, opt), read_reference(sc, q0)};
  // A Cartesian reference is a task frame's: only a task-space law reads one.
  if (spec.reference.cartesian.given &&
      std::find(ce->needs.begin(), ce->needs.end(), Capability::task_space) == ce->needs.end())
    sc.root.child("reference")
        .fail("type", "a Cartesian reference needs a task-space controller (one that needs " +
                          std::string(name(Capability::task_space)) + "); " + ctype +
                          " tracks joint references");
  // Semi-implicit Euler needs a mechanical state [q, q_dot].
  if (spec.loop.integrator == "semi_implicit_euler") {
    const bool mech = std::visit(
        [](const auto& p) {
          using P = std::decay_t<decltype(p)>;
          if constexpr (std::is_same_v<P, std::monostate>) {
            return false;
          } else {
            return MechanicalPlant<P>;
          }
        },
        model.plant);
    if (!mech) {
      const std::string msg = "semi_implicit_euler needs a mechanical plant (state [q, q_dot]); " +
                              sc.model_type + " is not one";
      if (!opt.integrator.empty()) throw io::ScenarioError("--integrator", 0, "", msg);
      sc.root.fail("integrator", msg);
    }
  }
  // A decay beyond the integrator's stability bound (a maker's URDF damping on a light link
  // under euler or heun): one line, not an error (the run stops if it diverges, recorder.hpp).
  if (opt.warnings) {
    std::visit(
        [&](const auto& p) {
          using P = std::decay_t<decltype(p)>;
          if constexpr (!std::is_same_v<P, std::monostate>) {
            const Stiffness st =
                explicit_stiffness(p, typename P::State(model.x0), spec.loop, model.joint_names);
            if (st.beyond())
              std::cerr << "rtmanip: warning: " << sc.file << ": "
                        << (opt.integrator.empty() ? "integrator" : "--integrator") << ": "
                        << stiffness_message(st, spec.loop) << "\n";
          }
        },
        model.plant);
  }
  return ce->prepare(spec);
}

int task_frame_link(const PreparedModel& model, const std::string& name) {
  if (name.empty() || name == model.tip_link) return -1;
  for (std::size_t k = 0; k < model.link_names.size(); ++k)
    if (model.link_names[k] == name) return static_cast<int>(k);
  return -2;
}

std::string task_frame_names(const PreparedModel& model) {
  std::string known = model.tip_link + " (the tip)";
  for (const std::string& l : model.link_names)
    if (l != model.tip_link) known += ", " + l;
  return known;
}

}  // namespace rtmanip::cli
