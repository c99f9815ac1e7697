// rtmanip._core: the Python module. It binds the command line's registries and runner
// (src/runner): a scenario is prepared and run exactly as `rtmanip run` does
// (runner/command.hpp), swept as `rtmanip sweep` does (runner/sweep.hpp); a model is built
// by its model entry; the PID controller is the header-only JointPid. The GIL is released
// while C++ runs. Pure-Python API: python/rtmanip/__init__.py.
//
// One translation unit (the runner's headers are costly to parse; a second unit would parse
// them again), in sections:
//   Parse     Python's arguments as C++ values, checked (overrides, options, sizes, gains,
//             sweep axes, loop settings);
//   Compute   the C++ work: scenarios prepared and run, sweeps, models, controllers and the
//             closed-loop simulations. A function that releases the GIL says so;
//   Format    C++ results as Python values (reports, tables as numpy arrays, metric rows,
//             axes, fault names);
//   Errors    the module's exception types and the translation of C++ exceptions to them;
//   Bindings  one bind_* function per area (runs, sweeps, scenario numbers, models,
//             controllers, simulation), called in that order from NB_MODULE.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <variant>
#include <vector>

#include "rtmanip/control/pid.hpp"
#include "rtmanip/io/scenario.hpp"
#include "rtmanip/solvers/solver_error.hpp"
#include "runner/advance.hpp"
#include "runner/arm_figure.hpp"
#include "runner/identify.hpp"
#include "runner/command.hpp"
#include "runner/external_control.hpp"
#include "runner/run.hpp"
#include "runner/sweep.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace rtmanip;

namespace {

using Overrides = std::vector<std::pair<std::string, std::string>>;
using Vec = Eigen::VectorXd;
using VecRef = Eigen::Ref<const Eigen::VectorXd>;
/// A sweep axis as Python passes and takes it: (kind, key, a, b, n).
using AxisTuple = std::tuple<std::string, std::string, double, double, long>;
/// A sweep's progress callback: (samples done, samples failed); empty for None.
using Progress = std::function<void(long, long)>;

template <int N>
using Pid = JointPid<double, N>;
/// The PID for 1 to 6 joints.
using AnyPid = std::variant<Pid<1>, Pid<2>, Pid<3>, Pid<4>, Pid<5>, Pid<6>>;

// ========================================================================================
// Parse: Python's arguments as C++ values, checked.

std::vector<io::Override> to_overrides(const Overrides& o) {
  std::vector<io::Override> out;
  for (const auto& [k, v] : o) out.push_back(io::parse_override(k + "=" + v));
  return out;
}

io::Scenario load(const std::string& text, const std::string& file, const Overrides& o) {
  return io::load_scenario_text(text, file, to_overrides(o));
}

cli::Options options(const std::string& integrator) {
  cli::Options opt;
  if (!integrator.empty()) {
    const auto& names = io::integrator_names();
    if (std::find(names.begin(), names.end(), integrator) == names.end())
      throw io::ScenarioError(
          "integrator=", 0, "",
          "must be one of euler, heun, rk4, semi_implicit_euler, cvode; got '" + integrator + "'");
  }
  opt.integrator = integrator;
  return opt;
}

/// A sweep's samples, each a list of overrides, as the sample plan (no axis values).
std::vector<cli::SweepSample> sweep_plan(const std::vector<Overrides>& samples) {
  std::vector<cli::SweepSample> plan;
  for (const auto& s : samples) plan.push_back({to_overrides(s), {}});
  return plan;
}

cli::SweepAxis::Kind parse_axis_kind(const std::string& kind) {
  return kind == "grid"       ? cli::SweepAxis::Kind::grid
         : kind == "normal"   ? cli::SweepAxis::Kind::normal
         : kind == "uniform"  ? cli::SweepAxis::Kind::uniform
         : kind == "relative" ? cli::SweepAxis::Kind::relative
                              : throw nb::value_error(("unknown axis kind " + kind).c_str());
}

std::vector<cli::SweepAxis> parse_axes(const std::vector<AxisTuple>& axes) {
  std::vector<cli::SweepAxis> ax;
  for (const auto& [kind, key, a, b, n] : axes) {
    cli::SweepAxis x;
    x.key = key;
    x.kind = parse_axis_kind(kind);
    x.a = a;
    x.b = b;
    x.n = n;
    ax.push_back(x);
  }
  return ax;
}

/// A vector of exactly N values.
template <int N>
Vector<double, N> fixed(const VecRef& v, const char* what) {
  if (v.size() != N)
    throw nb::value_error((std::string(what) + ": expected " + std::to_string(N) + " values, got " +
                           std::to_string(v.size()))
                              .c_str());
  return Vector<double, N>(v);
}

/// A PID parameter per joint: one value for all N joints, N values, or none (`fallback`).
template <int N>
Vector<double, N> per_joint(const std::vector<double>& v, const char* key, double fallback) {
  Vector<double, N> out = Vector<double, N>::Constant(fallback);
  if (v.size() == 1)
    out.setConstant(v[0]);
  else if (v.size() == static_cast<std::size_t>(N))
    for (int i = 0; i < N; ++i) out(i) = v[static_cast<std::size_t>(i)];
  else if (!v.empty())
    throw nb::value_error(
        (std::string(key) + ": expected 1 or " + std::to_string(N) + " values").c_str());
  return out;
}

/// The PID's joint count: the length of its per-joint parameters (1 if all are scalars).
std::size_t pid_joints(const std::vector<double>& kp, const std::vector<double>& ki,
                       const std::vector<double>& kd, const std::vector<double>& u_max,
                       const std::vector<double>& ff, const std::vector<double>& tt) {
  std::size_t n = 1;
  for (const auto* v : {&kp, &ki, &kd, &u_max, &ff, &tt})
    if (v->size() > 1) {
      if (n > 1 && v->size() != n) throw nb::value_error("per-joint gains of different lengths");
      n = v->size();
    }
  return n;
}

PidAntiWindup parse_anti_windup(const std::string& anti_windup) {
  return anti_windup == "none"          ? PidAntiWindup::none
         : anti_windup == "conditional" ? PidAntiWindup::conditional
         : anti_windup == "back_calculation"
             ? PidAntiWindup::back_calculation
             : throw nb::value_error("anti_windup: none, conditional or back_calculation");
}

/// The PID's gains for N joints (not yet validated).
template <int N>
PidGains<double, N> pid_gains(const std::vector<double>& kp, const std::vector<double>& ki,
                              const std::vector<double>& kd, const std::vector<double>& u_max,
                              const std::vector<double>& ff, PidAntiWindup aw,
                              const std::vector<double>& tt) {
  PidGains<double, N> g;
  g.kp = per_joint<N>(kp, "kp", 0.0);
  g.ki = per_joint<N>(ki, "ki", 0.0);
  g.kd = per_joint<N>(kd, "kd", 0.0);
  g.u_max = per_joint<N>(u_max, "u_max", 0.0);
  g.feedforward = per_joint<N>(ff, "feedforward", 0.0);
  g.tracking_time = per_joint<N>(tt, "tracking_time", 1.0);
  g.anti_windup = aw;
  return g;
}

/// simulate's loop settings, its arguments checked.
cli::LoopSettings simulation_settings(double h, long n, const std::string& integrator,
                                      int substeps) {
  if (n < 0) throw nb::value_error("n must be >= 0");
  cli::LoopSettings ls;
  ls.integrator = integrator;
  ls.substeps = substeps;
  ls.sample_time = h;
  ls.samples = n;
  const auto& names = io::integrator_names();
  if (std::find(names.begin(), names.end(), integrator) == names.end())
    throw nb::value_error(("integrator: unknown '" + integrator + "'").c_str());
  if (!valid_sample_time(h)) throw nb::value_error("h: must be finite and > 0");
  if (substeps < 1) throw nb::value_error("substeps: must be >= 1");
  return ls;
}

/// simulate's reference for a PID of m / 2 joints: one row [q_d, q_d'] or n + 1 of them.
void check_pid_reference(const Eigen::MatrixXd& reference, int m, long n) {
  if (reference.cols() != m || (reference.rows() != 1 && reference.rows() != n + 1))
    throw nb::value_error(("reference: expected shape (" + std::to_string(m) + ",) or (n + 1, " +
                           std::to_string(m) + ") for [q_d, q_d']")
                              .c_str());
}

// ========================================================================================
// Compute: scenarios and commands.

/// `rtmanip <command>` of a scenario, in memory. The GIL is released while it runs.
cli::MemoryRun run_scenario(const std::string& text, const std::string& file, const Overrides& o,
                            const std::string& integrator, bool keep_outputs,
                            const std::string& command) {
  nb::gil_scoped_release release;
  const cli::PreparedCommand p =
      cli::prepare_command(command, load(text, file, o), options(integrator));
  return cli::run_in_memory(p, keep_outputs);
}

// A scenario prepared once (parsed, checked, its model and controller built: what load()
// does) and run at every Scenario.run without that work again. A job's execute() starts
// from the prepared state each time (runner/registry.hpp), so every run gives the same
// result as a fresh prepare would. Runs from two threads at once do not share it: the one
// that finds it busy prepares its own.

class PreparedScenario {
 public:
  PreparedScenario(std::string text, std::string file, Overrides o, std::string integrator,
                   std::string command)
      : text_(std::move(text)),
        file_(std::move(file)),
        overrides_(std::move(o)),
        integrator_(std::move(integrator)),
        command_(std::move(command)),
        prepared_(std::make_shared<Slot>(prepare())) {}

  [[nodiscard]] const std::string& command() const noexcept { return command_; }
  [[nodiscard]] const std::string& integrator() const noexcept { return integrator_; }

  /// (name, description, model, controller, sample_time_s, duration_s, integrator)
  using Info =
      std::tuple<std::string, std::string, std::string, std::string, double, double, std::string>;
  [[nodiscard]] Info info() const {
    const io::Scenario& sc = prepared_->p.scenario;
    return {sc.name,
            sc.description,
            sc.model_type,
            sc.controller_type.empty() ? "none" : sc.controller_type,
            sc.sample_time_s,
            sc.duration_s,
            integrator_.empty() ? sc.integrator : integrator_};
  }

  [[nodiscard]] cli::MemoryRun run(bool keep_outputs) const {
    std::unique_lock<std::mutex> lock(prepared_->busy, std::try_to_lock);
    if (lock.owns_lock()) return cli::run_in_memory(prepared_->p, keep_outputs);
    return cli::run_in_memory(prepare(), keep_outputs);
  }

 private:
  struct Slot {
    explicit Slot(cli::PreparedCommand&& prepared) : p(std::move(prepared)) {}
    cli::PreparedCommand p;
    std::mutex busy;
  };
  [[nodiscard]] cli::PreparedCommand prepare() const {
    return cli::prepare_command(command_, load(text_, file_, overrides_), options(integrator_));
  }

  std::string text_, file_;
  Overrides overrides_;
  std::string integrator_, command_;
  std::shared_ptr<Slot> prepared_;
};

/// The scenario prepared for `rtmanip <command>`. The GIL is released while it runs.
PreparedScenario prepare_scenario(const std::string& text, const std::string& file,
                                  const Overrides& o, const std::string& integrator,
                                  const std::string& command) {
  nb::gil_scoped_release release;
  return PreparedScenario(text, file, o, integrator, command);
}

/// `rtmanip run --check`: the scenario prepared, its Info. The GIL is released while it runs.
PreparedScenario::Info check_scenario(const std::string& text, const std::string& file,
                                      const Overrides& o, const std::string& integrator) {
  nb::gil_scoped_release release;
  return PreparedScenario(text, file, o, integrator, "run").info();
}

/// A prepared scenario run. The GIL is released while it runs.
cli::MemoryRun run_prepared(const PreparedScenario& s, bool keep_outputs) {
  nb::gil_scoped_release release;
  return s.run(keep_outputs);
}

// ----------------------------------------------------------------------------------------
// Compute: sweeps.

/// One sweep sample as `rtmanip sweep` runs it. The GIL is released while it runs.
cli::SampleOutcome run_one_sample(const std::string& text, const std::string& file,
                                  const Overrides& o, const Overrides& sample,
                                  const std::string& integrator) {
  nb::gil_scoped_release release;
  const io::Scenario sc = load(text, file, o);
  return cli::run_sample(sc, to_overrides(sample), options(integrator));
}

/// Every sample on a thread pool of `jobs` threads, `progress` called (with the GIL) as they
/// finish. The GIL is released while it runs.
std::vector<cli::SampleOutcome> run_sweep_samples(const std::string& text, const std::string& file,
                                                  const Overrides& o,
                                                  const std::vector<Overrides>& samples,
                                                  const std::string& integrator, int jobs,
                                                  const Progress& progress) {
  nb::gil_scoped_release release;
  const io::Scenario sc = load(text, file, o);
  const std::vector<cli::SweepSample> plan = sweep_plan(samples);
  const auto report = [&progress](long done, long failed) {
    if (!progress) return;
    nb::gil_scoped_acquire acquire;
    progress(done, failed);
  };
  return cli::run_sweep(sc, plan, options(integrator), std::max(1, jobs), report);
}

/// The sample values of `rtmanip sweep` for the axes and their nominal values.
std::vector<cli::SweepSample> sweep_samples(const std::vector<cli::SweepAxis>& axes,
                                            const std::vector<double>& nominal, long samples,
                                            unsigned long long seed) {
  if (nominal.size() != axes.size()) throw nb::value_error("one nominal value per axis");
  return cli::make_samples(axes, nominal, samples, seed);
}

// ----------------------------------------------------------------------------------------
// Compute: a scenario's controller, as its controller entry builds it for `rtmanip run`
// (Options::hand_out), stepped from Python.

struct PyController {
  std::shared_ptr<cli::ExternalController> c;
  std::string type;
  double h = 0.0;

  Vec step(const VecRef& y, const VecRef& r) {
    const int ny = c->measurement_size(), nj = c->inputs();
    if (y.size() != ny)
      throw nb::value_error((type + ".step: y has " + std::to_string(y.size()) +
                             " values, the measurement " + std::to_string(ny))
                                .c_str());
    if (r.size() == 0 || r.size() > 4 * nj || r.size() % nj != 0)
      throw nb::value_error((type + ".step: r is the reference value of " + std::to_string(nj) +
                             " joints, optionally followed by its rate, acceleration and jerk (" +
                             std::to_string(nj) + ", " + std::to_string(2 * nj) + ", " +
                             std::to_string(3 * nj) + " or " + std::to_string(4 * nj) +
                             " values); got " + std::to_string(r.size()))
                                .c_str());
    Vec rr = Vec::Zero(4 * nj);
    rr.head(r.size()) = r;
    Vec u(nj);
    const Vec yy = y;
    c->step(yy.data(), rr.data(), u.data());
    return u;
  }
};

/// The scenario's controller, taken from its `run`. The GIL is released while it runs.
PyController make_controller(const std::string& text, const std::string& file, const Overrides& o) {
  nb::gil_scoped_release release;
  std::unique_ptr<cli::ExternalController> got;
  cli::Options opt;
  opt.hand_out = [&got](std::unique_ptr<cli::ExternalController> c) {
    if (!got) got = std::move(c);
  };
  const cli::PreparedCommand p = cli::prepare_command("run", load(text, file, o), opt);
  io::OutputSet discard{std::filesystem::path()};
  (void)p.job->execute(discard);
  const io::Scenario& sc = p.scenario;
  if (!got)
    throw io::ScenarioError(
        sc.file, 0, "controller.type",
        "the scenario's command runs no sampled closed loop to take a controller from");
  return PyController{std::shared_ptr<cli::ExternalController>(std::move(got)),
                      sc.controller_type.empty() ? "none" : sc.controller_type, sc.sample_time_s};
}

// ----------------------------------------------------------------------------------------
// Compute: models, as their model entries build them.

struct Model {
  std::shared_ptr<const cli::PreparedModel> m;

  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(
        [&](const auto& p) -> decltype(auto) {
          using P = std::decay_t<decltype(p)>;
          if constexpr (std::is_same_v<P, std::monostate>) {
            throw std::logic_error("the model entry built no plant");
            return f(Pendulum<double>({1.0, 1.0, 0.0, 9.81}));  // never reached; fixes the type
          } else {
            return f(p);
          }
        },
        m->plant);
  }
};

[[noreturn]] void lacks(const Model& m, const char* what) {
  throw nb::type_error(("model " + m.m->type + " has no " + what).c_str());
}

Model make_model(const std::string& text, const std::string& file, const Overrides& o) {
  const io::Scenario sc = load(text, file, o);
  const cli::ModelEntry* e = cli::find_model(sc.model_type);
  if (e == nullptr) sc.model.fail("type", "unknown model type '" + sc.model_type + "'");
  return Model{std::make_shared<const cli::PreparedModel>(e->prepare(sc, cli::Options{}))};
}

auto model_states(const Model& s) {
  return s.visit([](const auto& p) { return std::decay_t<decltype(p)>::kStates; });
}

auto model_inputs(const Model& s) {
  return s.visit([](const auto& p) { return std::decay_t<decltype(p)>::kInputs; });
}

auto model_outputs(const Model& s) {
  return s.visit([](const auto& p) { return std::decay_t<decltype(p)>::kOutputs; });
}

Vec model_derivative(const Model& s, double t, const VecRef& x, const VecRef& u) {
  return s.visit([&](const auto& p) -> Vec {
    using P = std::decay_t<decltype(p)>;
    return p.derivative(t, fixed<P::kStates>(x, "x"), fixed<P::kInputs>(u, "u"));
  });
}

Vec model_output(const Model& s, double t, const VecRef& x) {
  return s.visit([&](const auto& p) -> Vec {
    using P = std::decay_t<decltype(p)>;
    return p.output(t, fixed<P::kStates>(x, "x"));
  });
}

Vec model_joint_state(const Model& s, const VecRef& x) {
  return s.visit([&](const auto& p) -> Vec {
    using P = std::decay_t<decltype(p)>;
    if constexpr (JointStatePlant<P>)
      return p.joint_state(fixed<P::kStates>(x, "x"));
    else
      lacks(s, "joint_state");
  });
}

Vec model_gravity(const Model& s, const VecRef& q) {
  return s.visit([&](const auto& p) -> Vec {
    using P = std::decay_t<decltype(p)>;
    if constexpr (GravityPlant<P>)
      return p.gravity(fixed<P::kInputs>(q, "q"));
    else
      lacks(s, "gravity");
  });
}

Eigen::MatrixXd model_mass_matrix(const Model& s, const VecRef& q) {
  return s.visit([&](const auto& p) -> Eigen::MatrixXd {
    using P = std::decay_t<decltype(p)>;
    if constexpr (InverseDynamicsPlant<P>)
      return p.mass_matrix(fixed<P::kInputs>(q, "q"));
    else
      lacks(s, "mass_matrix");
  });
}

Vec model_bias(const Model& s, const VecRef& q, const VecRef& qd) {
  return s.visit([&](const auto& p) -> Vec {
    using P = std::decay_t<decltype(p)>;
    if constexpr (InverseDynamicsPlant<P>)
      return p.bias(fixed<P::kInputs>(q, "q"), fixed<P::kInputs>(qd, "qd"));
    else
      lacks(s, "bias");
  });
}

Vec model_rnea(const Model& s, const VecRef& q, const VecRef& qd, const VecRef& qdd) {
  return s.visit([&](const auto& p) -> Vec {
    using P = std::decay_t<decltype(p)>;
    if constexpr (InverseDynamicsPlant<P>) {
      const auto qv = fixed<P::kInputs>(q, "q"), qdv = fixed<P::kInputs>(qd, "qd"),
                 qddv = fixed<P::kInputs>(qdd, "qdd");
      if constexpr (requires { p.inverse_dynamics(qv, qdv, qddv); })
        return p.inverse_dynamics(qv, qdv, qddv);
      else
        return Vec(p.mass_matrix(qv) * qddv + p.bias(qv, qdv));
    } else {
      lacks(s, "rnea (inverse dynamics)");
    }
  });
}

// ----------------------------------------------------------------------------------------
// Compute: the PID controller (include/rtmanip/control/pid.hpp) for 1 to 6 joints.

template <int N>
AnyPid build_pid(const std::vector<double>& kp, const std::vector<double>& ki,
                 const std::vector<double>& kd, double h, const std::vector<double>& u_max,
                 const std::vector<double>& ff, PidAntiWindup aw, const std::vector<double>& tt) {
  const PidGains<double, N> g = pid_gains<N>(kp, ki, kd, u_max, ff, aw, tt);
  if (const Validation v = g.validate(); !v.ok)
    throw nb::value_error((std::string(v.key) + ": " + v.message).c_str());
  if (!valid_sample_time(h)) throw nb::value_error("h: the sample time must be finite and > 0");
  return AnyPid(std::in_place_type<Pid<N>>, g, h);
}

AnyPid make_pid(const std::vector<double>& kp, const std::vector<double>& ki,
                const std::vector<double>& kd, double h, const std::vector<double>& u_max,
                const std::vector<double>& ff, const std::string& anti_windup,
                const std::vector<double>& tt) {
  const std::size_t n = pid_joints(kp, ki, kd, u_max, ff, tt);
  const PidAntiWindup aw = parse_anti_windup(anti_windup);
  switch (n) {
    case 1: return build_pid<1>(kp, ki, kd, h, u_max, ff, aw, tt);
    case 2: return build_pid<2>(kp, ki, kd, h, u_max, ff, aw, tt);
    case 3: return build_pid<3>(kp, ki, kd, h, u_max, ff, aw, tt);
    case 4: return build_pid<4>(kp, ki, kd, h, u_max, ff, aw, tt);
    case 5: return build_pid<5>(kp, ki, kd, h, u_max, ff, aw, tt);
    case 6: return build_pid<6>(kp, ki, kd, h, u_max, ff, aw, tt);
    default: throw nb::value_error("PID: 1 to 6 joints");
  }
}

class PyPid {
 public:
  PyPid(const std::vector<double>& kp, const std::vector<double>& ki, const std::vector<double>& kd,
        double h, const std::vector<double>& u_max, const std::vector<double>& feedforward,
        const std::string& anti_windup, const std::vector<double>& tracking_time)
      : pid_(make_pid(kp, ki, kd, h, u_max, feedforward, anti_windup, tracking_time)) {}

  [[nodiscard]] int joints() const {
    return std::visit([](const auto& c) { return static_cast<int>(c.last_command().size()); },
                      pid_);
  }

  Vec step(const VecRef& y, const VecRef& r) {
    return std::visit(
        [&](auto& c) -> Vec {
          using C = std::decay_t<decltype(c)>;
          constexpr int M = C::Measurement::RowsAtCompileTime;
          return c.step(fixed<M>(y, "y"), fixed<M>(r, "r"));
        },
        pid_);
  }
  Vec step_dt(const VecRef& y, const VecRef& r, double dt) {
    return std::visit(
        [&](auto& c) -> Vec {
          using C = std::decay_t<decltype(c)>;
          constexpr int M = C::Measurement::RowsAtCompileTime;
          return c.step(fixed<M>(y, "y"), fixed<M>(r, "r"), dt);
        },
        pid_);
  }
  void reset() {
    std::visit([](auto& c) { c.reset(); }, pid_);
  }
  [[nodiscard]] FaultStatus faults() const {
    return std::visit([](const auto& c) { return c.faults(); }, pid_);
  }
  [[nodiscard]] Vec integral() const {
    return std::visit([](const auto& c) -> Vec { return c.integral(); }, pid_);
  }
  [[nodiscard]] double sample_time() const {
    return std::visit([](const auto& c) { return c.sample_time(); }, pid_);
  }
  AnyPid& any() { return pid_; }

 private:
  AnyPid pid_;
};

// ----------------------------------------------------------------------------------------
// Compute: simulate(model, controller, reference, h, n), the C++ closed loop
// (core/simulate.hpp) of a model entry's plant and a controller.

struct SimOut {
  std::vector<double> t, x, u, r;
  std::vector<double> faults;
  long rows = 0;
  int nx = 0, nu = 0, nr = 0;
  /// Room for n + 1 samples of nx states, nu commands and nr reference values.
  void allocate(long n, int states, int commands, int references) {
    nx = states;
    nu = commands;
    nr = references;
    const auto k = static_cast<std::size_t>(n + 1);
    t.resize(k);
    x.resize(k * static_cast<std::size_t>(nx));
    u.resize(k * static_cast<std::size_t>(nu));
    r.resize(k * static_cast<std::size_t>(nr));
    faults.resize(k);
  }
};

/// The initial state: the model's, or x0 given (the integrator checked against the plant).
template <class P>
typename P::State initial_state(const Model& model, const std::optional<Vec>& x0_in,
                                const std::string& integrator) {
  if (integrator == "semi_implicit_euler" && !MechanicalPlant<P>)
    throw nb::value_error("semi_implicit_euler needs a mechanical plant (state [q, q_dot])");
  typename P::State x0 = model.m->x0;
  if (x0_in) {
    if (x0_in->size() != P::kStates)
      throw nb::value_error(("x0: expected " + std::to_string(P::kStates) + " values").c_str());
    x0 = *x0_in;
  }
  return x0;
}

/// The loop of a model entry's plant and a PID measuring the joint state [q, q']. The GIL
/// is released while the loop runs.
SimOut simulate_pid(const Model& model, PyPid& pid, const Eigen::MatrixXd& reference, double h,
                    long n, const std::optional<Vec>& x0_in, const std::string& integrator,
                    int substeps) {
  const cli::LoopSettings ls = simulation_settings(h, n, integrator, substeps);
  SimOut out;
  model.visit([&](const auto& plant) {
    using P = std::decay_t<decltype(plant)>;
    if constexpr (!JointStatePlant<P>) {
      lacks(model, "joint state for a PID");
    } else {
      constexpr int NJ = P::kInputs;
      std::visit(
          [&](auto& ctl) {
            using C = std::decay_t<decltype(ctl)>;
            constexpr int M = C::Measurement::RowsAtCompileTime;
            if constexpr (M != 2 * NJ) {
              throw nb::value_error(("the PID has " + std::to_string(M / 2) + " joints, model " +
                                     model.m->type + " " + std::to_string(NJ))
                                        .c_str());
            } else {
              using Ref = typename C::Reference;
              check_pid_reference(reference, M, n);
              const typename P::State x0 = initial_state<P>(model, x0_in, integrator);
              out.allocate(n, P::kStates, NJ, M);
              const auto rows = static_cast<std::size_t>(n + 1);
              const Eigen::MatrixXd ref = reference;
              const bool constant = ref.rows() == 1;
              auto ref_fn = [&ref, constant, h](double t) -> Ref {
                const long k = constant ? 0 : std::lround(t / h);
                return ref.row(k).transpose();
              };
              using Proj = ProjectedPlant<P, JointState>;
              const Proj pp(plant, JointState{});
              const cli::AnyAdvancer<P> advancer(ls);
              nb::gil_scoped_release release;
              auto sink = [&](const Sample<Proj, Ref>& s) {
                const auto k = static_cast<std::size_t>(s.k);
                if (k >= rows) return;
                out.t[k] = s.t;
                for (int i = 0; i < P::kStates; ++i)
                  out.x[k * P::kStates + static_cast<std::size_t>(i)] = s.x(i);
                for (int i = 0; i < NJ; ++i) out.u[k * NJ + static_cast<std::size_t>(i)] = s.u(i);
                for (int i = 0; i < M; ++i) out.r[k * M + static_cast<std::size_t>(i)] = s.r(i);
                out.faults[k] = static_cast<double>(static_cast<unsigned>(s.fault));
              };
              (void)simulate(pp, ctl, ref_fn, advancer, h, x0, n, sink);
              out.rows = n + 1;
            }
          },
          pid.any());
    }
    return 0;
  });
  return out;
}

/// simulate's reference for a scenario's controller of nj joints: nj to 4 nj columns (the
/// value per joint, then its rate, acceleration and jerk), one row or n + 1.
void check_controller_reference(const PyController& pc, const Eigen::MatrixXd& reference, long n) {
  const int nj = pc.c->inputs();
  const auto cols = static_cast<int>(reference.cols());
  if (cols == 0 || cols > 4 * nj || cols % nj != 0 ||
      (reference.rows() != 1 && reference.rows() != n + 1))
    throw nb::value_error((pc.type + ": reference: expected shape (" + std::to_string(nj) +
                           ",) or (n + 1, " + std::to_string(nj) +
                           "): the value per joint, optionally followed by its rate, " +
                           "acceleration and jerk (up to " + std::to_string(4 * nj) + " columns)")
                              .c_str());
}

// simulate(model, controller, ...) with a scenario's controller (Scenario.controller()):
// the entry's measurement is taken of the model's state as the runner's closed loop takes
// it (ExternalController::step_state), so the loop is `rtmanip run`'s for the same plant.
// The GIL is released while the loop runs.
SimOut simulate_controller(const Model& model, PyController& pc, const Eigen::MatrixXd& reference,
                           double h, long n, const std::optional<Vec>& x0_in,
                           const std::string& integrator, int substeps) {
  const cli::LoopSettings ls = simulation_settings(h, n, integrator, substeps);
  check_controller_reference(pc, reference, n);
  const int nj = pc.c->inputs();
  const auto cols = static_cast<int>(reference.cols());
  SimOut out;
  model.visit([&](const auto& plant) {
    using P = std::decay_t<decltype(plant)>;
    if (P::kStates != pc.c->state_size() || P::kInputs != nj)
      throw nb::value_error((pc.type + " was built for a plant of " +
                             std::to_string(pc.c->state_size()) + " states and " +
                             std::to_string(nj) + " inputs; model " + model.m->type + " has " +
                             std::to_string(P::kStates) + " and " + std::to_string(P::kInputs))
                                .c_str());
    typename P::State x = initial_state<P>(model, x0_in, integrator);
    out.allocate(n, P::kStates, nj, cols);
    cli::AnyAdvancer<P> advancer(ls);
    Vec r = Vec::Zero(4 * nj);
    typename P::Input u;
    nb::gil_scoped_release release;
    for (long k = 0; k <= n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double t = static_cast<double>(k) * h;
      r.head(cols) = reference.row(reference.rows() == 1 ? 0 : k).transpose();
      pc.c->step_state(t, x.data(), r.data(), u.data());
      out.t[i] = t;
      for (int j = 0; j < P::kStates; ++j)
        out.x[i * P::kStates + static_cast<std::size_t>(j)] = x(j);
      for (int j = 0; j < nj; ++j)
        out.u[i * static_cast<std::size_t>(nj) + static_cast<std::size_t>(j)] = u(j);
      for (int j = 0; j < cols; ++j)
        out.r[i * static_cast<std::size_t>(cols) + static_cast<std::size_t>(j)] = r(j);
      out.faults[i] = static_cast<double>(static_cast<unsigned>(pc.c->last_fault()));
      if (k < n) advancer.advance(plant, t, x, u, h);
    }
    out.rows = n + 1;
    return 0;
  });
  return out;
}

// ========================================================================================
// Format: C++ results as Python values.

/// A JSON scalar as a Python object.
nb::object scalar(const nlohmann::json& v) {
  if (v.is_boolean()) return nb::bool_(v.get<bool>());
  if (v.is_number_integer()) return nb::int_(v.get<long long>());
  if (v.is_number_unsigned()) return nb::int_(static_cast<long long>(v.get<unsigned long long>()));
  if (v.is_number()) return nb::float_(v.get<double>());
  if (v.is_string()) return nb::str(v.get<std::string>().c_str());
  return nb::none();
}

nb::list flat_row(const std::vector<std::pair<std::string, nlohmann::json>>& m) {
  nb::list row;
  for (const auto& [k, v] : m) row.append(nb::make_tuple(k, scalar(v)));
  return row;
}

/// A sweep sample's outcome: ([(metric, value)], error).
nb::tuple sample_row(const cli::SampleOutcome& out) {
  return nb::make_tuple(flat_row(out.metrics), out.error);
}

/// A sweep's outcomes in sample order: [([(metric, value)], error)].
nb::list sample_rows(const std::vector<cli::SampleOutcome>& outcomes) {
  nb::list rows;
  for (const auto& out : outcomes) rows.append(sample_row(out));
  return rows;
}

/// An array (rows, cols) that owns `values` (row-major). A streamed table, which keeps its
/// values column by column, is handed over as (columns, samples): Python takes each column
/// as a contiguous view and copies nothing.
nb::ndarray<nb::numpy, double, nb::ndim<2>> table_array(std::vector<double>&& values,
                                                        std::size_t rows, std::size_t cols) {
  auto* data = new std::vector<double>(std::move(values));
  nb::capsule owner(data, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
  return nb::ndarray<nb::numpy, double, nb::ndim<2>>(data->data(), {rows, cols}, owner);
}

/// A run in memory as Python takes it: (the --json report as text,
/// [(file_name, columns, values (columns, rows), text)]).
nb::tuple memory_run(cli::MemoryRun&& r) {
  nb::list outputs;
  for (auto& t : r.outputs) {
    const std::size_t rows = static_cast<std::size_t>(t.rows), cols = t.columns.size();
    outputs.append(nb::make_tuple(t.file_name, t.columns,
                                  table_array(std::move(t.values), cols, rows), t.text));
  }
  return nb::make_tuple(r.report.dump(), outputs);
}

/// A simulation's samples as arrays (t, x, u, r, faults), one row per sample.
nb::tuple sim_arrays(SimOut&& s) {
  const auto rows = static_cast<std::size_t>(s.rows);
  return nb::make_tuple(table_array(std::move(s.t), rows, 1),
                        table_array(std::move(s.x), rows, static_cast<std::size_t>(s.nx)),
                        table_array(std::move(s.u), rows, static_cast<std::size_t>(s.nu)),
                        table_array(std::move(s.r), rows, static_cast<std::size_t>(s.nr)),
                        table_array(std::move(s.faults), rows, 1));
}

const char* axis_kind_name(cli::SweepAxis::Kind kind) {
  return kind == cli::SweepAxis::Kind::grid      ? "grid"
         : kind == cli::SweepAxis::Kind::normal  ? "normal"
         : kind == cli::SweepAxis::Kind::uniform ? "uniform"
                                                 : "relative";
}

AxisTuple axis_tuple(const cli::SweepAxis& a) {
  return std::make_tuple(std::string(axis_kind_name(a.kind)), a.key, a.a, a.b, a.n);
}

/// The samples' axis values: one list per sample.
std::vector<std::vector<double>> sample_values(const std::vector<cli::SweepSample>& samples) {
  std::vector<std::vector<double>> values;
  for (const auto& s : samples) values.push_back(s.values);
  return values;
}

nb::list fault_names(Fault f) {
  static const std::pair<Fault, const char*> names[] = {
      {Fault::bad_sample_time, "bad_sample_time"},
      {Fault::non_finite_input, "non_finite_input"},
      {Fault::saturated, "saturated"},
      {Fault::solver, "solver"},
      {Fault::stale_measurement, "stale_measurement"},
      {Fault::sample_time_jitter, "sample_time_jitter"},
      {Fault::invalid_parameters, "invalid_parameters"}};
  nb::list out;
  for (const auto& [bit, name] : names)
    if (has(f, bit)) out.append(name);
  return out;
}

// ========================================================================================
// Errors: ScenarioError, SolverError and DivergedError, raised for their C++ exceptions
// with the exceptions' details as attributes.

PyObject* scenario_error_type = nullptr;
PyObject* solver_error_type = nullptr;
PyObject* diverged_error_type = nullptr;

void translate_error(const std::exception_ptr& p, void*) {
  try {
    std::rethrow_exception(p);
  } catch (const io::ScenarioError& e) {
    nb::object inst = nb::handle(scenario_error_type)(e.what());
    inst.attr("file") = e.file();
    inst.attr("line") = e.line();
    inst.attr("key") = e.key();
    PyErr_SetObject(scenario_error_type, inst.ptr());
  } catch (const solvers::SolverError& e) {
    nb::object inst = nb::handle(solver_error_type)(e.what());
    inst.attr("solver") = e.solver();
    inst.attr("where") = e.where();
    PyErr_SetObject(solver_error_type, inst.ptr());
  } catch (const cli::DivergedError& e) {
    nb::object inst = nb::handle(diverged_error_type)(std::string(e.what()) + "; " + e.cause());
    inst.attr("time") = e.time();
    inst.attr("state") = e.state();
    inst.attr("cause") = e.cause();
    PyErr_SetObject(diverged_error_type, inst.ptr());
  }
}

void bind_errors(nb::module_& m) {
  scenario_error_type = PyErr_NewExceptionWithDoc(
      "rtmanip._core.ScenarioError",
      "A bad scenario or override: the message holds file:line: key as on the command line; "
      "attributes file, line (0 if unknown) and key.",
      PyExc_ValueError, nullptr);
  solver_error_type = PyErr_NewExceptionWithDoc(
      "rtmanip._core.SolverError",
      "A numerical solver failed (CVODE, NLopt): attributes solver and where.", PyExc_RuntimeError,
      nullptr);
  diverged_error_type = PyErr_NewExceptionWithDoc(
      "rtmanip._core.DivergedError",
      "The run's state became non-finite (exit code 4 on the command line): attributes time "
      "(s), state (the state column that diverged first) and cause (the probable cause).",
      PyExc_RuntimeError, nullptr);
  m.attr("ScenarioError") = nb::handle(scenario_error_type);
  m.attr("SolverError") = nb::handle(solver_error_type);
  m.attr("DivergedError") = nb::handle(diverged_error_type);
  nb::register_exception_translator(&translate_error);
}

// ========================================================================================
// Bindings.

/// ik: `rtmanip ik --json`'s object for the scenario's arm (the result whether or not it
/// converged; the caller reads "converged").
std::string scenario_ik(const std::string& text, const std::string& file, const Overrides& o,
                        const std::vector<double>& pose, const std::string& frame,
                        bool position_only, int max_iterations, const std::string& solver) {
  const io::Scenario sc = load(text, file, o);
  (void)cli::prepare_closed_loop(sc, cli::Options{});  // throws ScenarioError
  cli::finish_scenario(sc, nullptr);
  if (pose.size() != 6)
    throw io::ScenarioError("pose", 0, "", "give six numbers: x, y, z (m), roll, pitch, yaw (rad)");
  if (max_iterations < 1) throw io::ScenarioError("max_iterations", 0, "", "must be >= 1");
  const cli::PreparedModel model = cli::build_model(sc, cli::Options{});
  cli::IkRequest req;
  req.pose = pose;
  req.frame = frame;
  req.position_only = position_only;
  req.max_iterations = max_iterations;
  req.solver = solver;
  return cli::task_inverse_kinematics(sc, model, req).dump();
}

/// identify: `rtmanip identify --json`'s object (runner/identify.hpp) for the scenario's
/// arm and the record `data` (a CSV path; "": the scenario's run, simulated as its
/// identify: block says).
std::string scenario_identify(const std::string& text, const std::string& file, const Overrides& o,
                              const std::string& data, double cutoff_hz, bool weighted, int margin,
                              bool held, bool consistent, const std::string& validation) {
  const io::Scenario sc = load(text, file, o);
  if (!(cutoff_hz >= 0.0)) throw io::ScenarioError("cutoff_hz", 0, "", "must be >= 0");
  cli::IdentifyRequest req;
  req.data = data;
  req.cutoff_hz = cutoff_hz;
  req.weighted = weighted;
  req.margin = margin;
  req.torque_held = held;
  req.consistent = consistent;
  req.validation = validation;
  const cli::IdentifyReport r = cli::identify_scenario(sc, cli::Options{}, req);
  nlohmann::json j = cli::identify_json(r);
  j["model"] = r.model;
  return j.dump();
}

/// arm_figure: the stick figure of the scenario's arm (runner/arm_figure.hpp) at the joint
/// vectors q (row after row): (point names, x y z per row and point, [(plane point, normal)]).
std::tuple<std::vector<std::string>, std::vector<double>,
           std::vector<std::pair<std::vector<double>, std::vector<double>>>>
scenario_arm_figure(const std::string& text, const std::string& file, const Overrides& o,
                    const std::vector<double>& q) {
  const io::Scenario sc = load(text, file, o);
  (void)cli::prepare_closed_loop(sc, cli::Options{});  // throws ScenarioError
  cli::finish_scenario(sc, nullptr);
  const cli::PreparedModel model = cli::build_model(sc, cli::Options{});
  cli::ArmFigure fig = cli::arm_figure(sc, model, q);
  std::vector<std::pair<std::vector<double>, std::vector<double>>> planes;
  for (const auto& pl : fig.planes)
    planes.emplace_back(std::vector<double>(pl.point.begin(), pl.point.end()),
                        std::vector<double>(pl.normal.begin(), pl.normal.end()));
  return {std::move(fig.points), std::move(fig.xyz), std::move(planes)};
}

/// Prepared, prepare, check, run: scenarios run as `rtmanip <command>` runs them.
void bind_runs(nb::module_& m) {
  nb::class_<PreparedScenario>(
      m, "Prepared",
      "A scenario prepared once for one command (`rtmanip <command> --check`'s "
      "work) and run as often as asked.")
      .def_prop_ro("info", &PreparedScenario::info,
                   "(name, description, model, controller, sample_time_s, duration_s, integrator)")
      .def_prop_ro("command", &PreparedScenario::command)
      .def_prop_ro("integrator", &PreparedScenario::integrator)
      .def(
          "run",
          [](const PreparedScenario& s, bool keep_outputs) {
            return memory_run(run_prepared(s, keep_outputs));
          },
          "keep_outputs"_a = true, "Runs it as `run` does: (the --json report as text, outputs).");

  m.def("prepare", &prepare_scenario, "text"_a, "file"_a, "overrides"_a, "integrator"_a = "",
        "command"_a = "run",
        "Prepares the scenario for `rtmanip <command>` as `--check` does, to run it without "
        "preparing it "
        "again. Raises ScenarioError.");

  m.def("check", &check_scenario, "text"_a, "file"_a, "overrides"_a, "integrator"_a = "",
        "Prepares the scenario as `rtmanip run --check` does: (name, description, model, "
        "controller, "
        "sample_time_s, duration_s, integrator). Raises ScenarioError.");

  m.def(
      "run",
      [](const std::string& text, const std::string& file, const Overrides& o,
         const std::string& integrator, bool keep_outputs, const std::string& command) {
        return memory_run(run_scenario(text, file, o, integrator, keep_outputs, command));
      },
      "text"_a, "file"_a, "overrides"_a, "integrator"_a = "", "keep_outputs"_a = true,
      "command"_a = "run",
      "Runs the scenario as `rtmanip <command>` does, in memory: (the --json report as text, "
      "[(file_name, columns, values (columns, rows): one row per column, text)]). Raises "
      "ScenarioError, SolverError.");

  m.def("ik", &scenario_ik, "text"_a, "file"_a, "overrides"_a, "pose"_a, "frame"_a = "",
        "position_only"_a = false, "max_iterations"_a = 100, "solver"_a = "lm",
        "`rtmanip ik --json`'s object (as text) for the scenario's arm. Raises ScenarioError.");

  m.def("identify", &scenario_identify, "text"_a, "file"_a, "overrides"_a, "data"_a,
        "cutoff_hz"_a = 10.0, "weighted"_a = true, "margin"_a = -1, "held"_a = false,
        "consistent"_a = false, "validation"_a = "",
        "rtmanip identify --json's object for the scenario's arm and a recorded CSV");
  m.def("arm_figure", &scenario_arm_figure, "text"_a, "file"_a, "overrides"_a, "q"_a,
        "The scenario's arm as a stick figure at the joint vectors q (row after row): (point "
        "names: base, the link of each joint, tip; x y z of each point per row, base frame, m; "
        "the contact planes as (point, normal)). Raises ScenarioError.");
}

/// run_sample, sweep, make_samples, parse_axis: `rtmanip sweep`'s samples and runs.
void bind_sweeps(nb::module_& m) {
  m.def(
      "run_sample",
      [](const std::string& text, const std::string& file, const Overrides& o,
         const Overrides& sample, const std::string& integrator) {
        return sample_row(run_one_sample(text, file, o, sample, integrator));
      },
      "text"_a, "file"_a, "overrides"_a, "sample"_a, "integrator"_a = "",
      "One sweep sample as `rtmanip sweep` runs it: ([(metric, value)], error). A failure is the "
      "error text.");

  m.def(
      "sweep",
      [](const std::string& text, const std::string& file, const Overrides& o,
         const std::vector<Overrides>& samples, const std::string& integrator, int jobs,
         Progress progress) {
        return sample_rows(run_sweep_samples(text, file, o, samples, integrator, jobs, progress));
      },
      "text"_a, "file"_a, "overrides"_a, "samples"_a, "integrator"_a = "", "jobs"_a = 1,
      "progress"_a = nb::none(),
      "Runs every sample on a C++ thread pool of `jobs` threads: [([(metric, value)], error)] in "
      "sample order.");

  m.def(
      "make_samples",
      [](const std::vector<AxisTuple>& axes, const std::vector<double>& nominal, long samples,
         unsigned long long seed) {
        return sample_values(sweep_samples(parse_axes(axes), nominal, samples, seed));
      },
      "axes"_a, "nominal"_a, "samples"_a, "seed"_a,
      "The sample values of `rtmanip sweep` for axes (kind, key, a, b, n): one list per sample.");

  m.def(
      "parse_axis",
      [](const std::string& option, const std::string& text) {
        return axis_tuple(option == "grid" ? cli::parse_grid(text) : cli::parse_random(text));
      },
      "option"_a, "text"_a,
      "An axis as `rtmanip sweep --grid/--random` reads it: (kind, key, a, b, n).");
}

/// number_at, format_number: a scenario's numbers read and written as override text.
void bind_scenario_numbers(nb::module_& m) {
  m.def(
      "number_at",
      [](const std::string& text, const std::string& file, const Overrides& o,
         const std::string& key) { return io::number_at(load(text, file, o), key); },
      "text"_a, "file"_a, "overrides"_a, "key"_a,
      "The number at a dotted key of the scenario, or None.");

  m.def("format_number", &io::override_number, "v"_a,
        "A number as override text (17 significant digits).");
}

/// Model, model: plants as their model entries build them.
void bind_models(nb::module_& m) {
  nb::class_<Model>(m, "Model",
                    "A plant as its model entry builds it from a scenario's model: block.")
      .def_prop_ro("type", [](const Model& s) { return s.m->type; })
      .def_prop_ro("name", [](const Model& s) { return s.m->display; })
      .def_prop_ro("x0", [](const Model& s) { return Vec(s.m->x0); })
      .def_prop_ro("state_columns", [](const Model& s) { return s.m->state_columns; })
      .def_prop_ro("input_columns", [](const Model& s) { return s.m->input_columns; })
      .def_prop_ro("joint_names", [](const Model& s) { return s.m->joint_names; })
      .def_prop_ro("n_states", &model_states)
      .def_prop_ro("n_inputs", &model_inputs)
      .def_prop_ro("n_outputs", &model_outputs)
      .def("derivative", &model_derivative, "t"_a, "x"_a, "u"_a, "dx/dt = f(t, x, u)")
      .def("output", &model_output, "t"_a, "x"_a, "y = h(t, x)")
      .def("joint_state", &model_joint_state, "x"_a, "[q, q'] of the actuated joints")
      .def("gravity", &model_gravity, "q"_a, "g(q): the input that holds the joints still at q")
      .def("mass_matrix", &model_mass_matrix, "q"_a, "M(q)")
      .def("bias", &model_bias, "q"_a, "qd"_a, "C(q, q') q' + g(q)")
      .def("rnea", &model_rnea, "q"_a, "qd"_a, "qdd"_a,
           "the joint inputs for the motion (q, q', q''): M(q) q'' + C(q, q') q' + g(q)");

  m.def("model", &make_model, "text"_a, "file"_a, "overrides"_a,
        "The model of a scenario, built by its model entry.");
}

/// PID, Controller, controller: the header-only PID and a scenario's controller.
void bind_controllers(nb::module_& m) {
  nb::class_<PyPid>(
      m, "PID",
      "Per-joint PID (include/rtmanip/control/pid.hpp): u = Kp e + I + Kd (q_d' - q') + u_ff, "
      "clipped to u_max, anti-windup; y = [q, q'], r = [q_d, q_d'].")
      .def(nb::init<const std::vector<double>&, const std::vector<double>&,
                    const std::vector<double>&, double, const std::vector<double>&,
                    const std::vector<double>&, const std::string&, const std::vector<double>&>(),
           "kp"_a, "ki"_a, "kd"_a, "h"_a, "u_max"_a, "feedforward"_a, "anti_windup"_a,
           "tracking_time"_a)
      .def("step", &PyPid::step, "y"_a, "r"_a, "One sample: the command u.")
      .def("step", &PyPid::step_dt, "y"_a, "r"_a, "dt"_a, "One sample after a measured dt.")
      .def("reset", &PyPid::reset)
      .def_prop_ro("joints", &PyPid::joints)
      .def_prop_ro("h", &PyPid::sample_time)
      .def_prop_ro("integral", &PyPid::integral)
      .def_prop_ro(
          "faults", [](const PyPid& c) { return fault_names(c.faults().last); },
          "the faults the last step raised (names)")
      .def_prop_ro("latched_faults", [](const PyPid& c) { return fault_names(c.faults().latched); })
      .def_prop_ro("fault_count", [](const PyPid& c) { return c.faults().count; });

  nb::class_<PyController>(
      m, "Controller",
      "A scenario's controller as its controller entry builds it for `rtmanip run`: the "
      "same law, gains, limits, estimate and sample checks.")
      .def("step", &PyController::step, "y"_a, "r"_a,
           "One sample: the command u from the measurement y (measurement_size values, the entry's "
           "layout) and the reference r (the value per joint, optionally followed by its rate, "
           "acceleration and jerk). A NaN or stale sample holds the last command and raises a "
           "fault.")
      .def("reset", [](PyController& c) { c.c->reset(); })
      .def_prop_ro("type", [](const PyController& c) { return c.type; })
      .def_prop_ro(
          "h", [](const PyController& c) { return c.h; }, "the sample time (s)")
      .def_prop_ro("measurement_size",
                   [](const PyController& c) { return c.c->measurement_size(); })
      .def_prop_ro("inputs", [](const PyController& c) { return c.c->inputs(); })
      .def_prop_ro(
          "faults", [](const PyController& c) { return fault_names(c.c->last_fault()); },
          "the faults the last step raised (names)");

  m.def("controller", &make_controller, "text"_a, "file"_a, "overrides"_a,
        "The scenario's controller, built by its controller entry for its model. Raises "
        "ScenarioError.");
}

/// simulate: the C++ closed loop of a model and a PID or a scenario's controller.
void bind_simulate(nb::module_& m) {
  m.def(
      "simulate",
      [](const Model& model, PyPid& pid, const Eigen::MatrixXd& reference, double h, long n,
         std::optional<Vec> x0, const std::string& integrator, int substeps) {
        return sim_arrays(simulate_pid(model, pid, reference, h, n, x0, integrator, substeps));
      },
      "model"_a, "controller"_a, "reference"_a, "h"_a, "n"_a, "x0"_a = nb::none(),
      "integrator"_a = "rk4", "substeps"_a = 1,
      "The C++ closed loop of the model and the PID: (t, x, u, r, faults) over n + 1 samples.");
  m.def(
      "simulate",
      [](const Model& model, PyController& c, const Eigen::MatrixXd& reference, double h, long n,
         std::optional<Vec> x0, const std::string& integrator, int substeps) {
        return sim_arrays(simulate_controller(model, c, reference, h, n, x0, integrator, substeps));
      },
      "model"_a, "controller"_a, "reference"_a, "h"_a, "n"_a, "x0"_a = nb::none(),
      "integrator"_a = "rk4", "substeps"_a = 1,
      "The C++ closed loop of the model and a scenario's controller, its measurement taken of the "
      "model's "
      "state as `rtmanip run` takes it: (t, x, u, r, faults) over n + 1 samples.");
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() =
      "rtmanip's C++ core: scenarios run as `rtmanip run` runs them, sweeps, models, controllers";
  nb::set_leak_warnings(false);
  bind_errors(m);
  bind_runs(m);
  bind_sweeps(m);
  bind_scenario_numbers(m);
  bind_models(m);
  bind_controllers(m);
  bind_simulate(m);
}
