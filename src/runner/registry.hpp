#pragma once
// The command line's registries. Two kinds of entry, joined by one runner (run.hpp):
//   - a model entry (src/entries/models/<type>.cpp) parses the scenario's model: block and builds
//     one plant of PlantVariant, with its shape (joints, inputs, state columns, units);
//   - a controller entry (src/entries/controllers/<type>.cpp) parses the controller: block, states
//     the capabilities it needs, and for the plant the model built instantiates the runner.
// A pair whose model lacks a needed capability is refused at prepare time (exit 2).
// Paper experiments (tables, mode analyses) are a third kind (src/experiments/), which
// takes a whole scenario and uses the same runner.
//
// Every command works in two phases so that bad input never leaves output behind:
//   1. prepare: parse the scenario (Params throw ScenarioError with file, line and key),
//      build the model and controller, refuse impossible pairs; Scenario::finish() then
//      rejects any key nobody read;
//   2. execute: compute, streaming outputs to temporary files renamed at the end.
#include <any>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "capabilities.hpp"
#include "plants.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/reference.hpp"
#include "rtmanip/solvers/cvode.hpp"
#include "rtmanip/io/output.hpp"
#include "rtmanip/io/scenario.hpp"

namespace rtmanip::cli {

class ExternalController;  // runner/external_control.hpp
class ModelReport;         // runner/reports.hpp
struct RunSpec;
/// Makes a model's report for one run (runner/reports.hpp, model_report<P, R>()).
using ModelReportFactory = std::function<std::unique_ptr<ModelReport>(const RunSpec&)>;

/// What a command produced: reported metrics and text; files go through the OutputSet.
struct Result {
  std::string model;       ///< model name for the report
  std::string controller;  ///< controller name ("none" for open loop)
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json extra = nlohmann::json::object();  ///< merged into the top-level JSON
  std::string text;                                 ///< the human-readable report
};

/// Options of the command line that reach an entry.
struct Options {
  std::string integrator;  ///< --integrator ("" = the scenario's)
  /// Options of single commands, set by the command line (or an experiment) and read only
  /// by the entry or experiment they concern: the runner passes them on and reads none.
  /// Flags: "table" (run --table), "compare_paper" (modes --compare-paper), "minimum_time"
  /// (analyze on a near_min_time scenario: the digital minimum-time limit instead of the
  /// loop); numbers: "kp" (analyze --kp).
  std::set<std::string> flags;
  std::map<std::string, std::vector<double>> numbers;
  [[nodiscard]] bool flag(const std::string& name) const { return flags.count(name) != 0; }
  [[nodiscard]] std::vector<double> numbers_of(const std::string& name) const {
    const auto it = numbers.find(name);
    return it == numbers.end() ? std::vector<double>{} : it->second;
  }
  long max_rows = 100000000;  ///< --max-rows: largest planned time-series table
  bool progress = false;      ///< a progress line on stderr (a terminal, not --json)
  /// Prepare's warnings on stderr (an integrator beyond its stability bound): off for the
  /// runs of a sweep or tune, whose scenario was prepared (and warned about) once before.
  bool warnings = true;
  /// Called with true once the first sample of a sampled closed loop has run and with false
  /// after its last: between the two, every sample (controller, plant, integrator,
  /// recording) must allocate nothing (tests/composition/test_pairing.cpp counts it).
  std::function<void(bool)> loop_probe;
  /// Set: a sampled closed loop is not run; its controller entry hands its controller to
  /// this function instead (runner/external_control.hpp) and its job returns an empty
  /// Result.
  std::function<void(std::unique_ptr<ExternalController>)> hand_out;
  /// rtmanip rt: run the closed loop live, on a periodic real-time thread (realtime.hpp).
  struct Live {
    bool enabled = false;
    int priority = 80;             ///< --priority: SCHED_FIFO priority, 1..99
    int cpu = -1;                  ///< --cpu: pin the loop thread (-1: no affinity)
    bool sched_fifo = true;        ///< --no-fifo: stay under SCHED_OTHER
    bool lock_memory = true;       ///< --no-mlock: skip mlockall
    std::string overrun = "skip";  ///< --overrun: skip | catch_up
    int udp_port = 0;              ///< --udp: receive measurements here (0: simulated plant)
    int udp_peer_port = 0;         ///< --udp-peer: send commands there (0: udp_port + 1)
  } live;
};

/// A prepared computation: everything parsed and validated, nothing computed yet.
/// execute() may be called more than once (a Python Scenario runs its job at every run):
/// each call starts from the prepared state, so it gives the same result.
class Job {
 public:
  virtual ~Job() = default;
  virtual Result execute(io::OutputSet& out) const = 0;
};

/// A job from a callable F(io::OutputSet&) -> Result. A mutable lambda (one that steps the
/// controller it captured, say) runs on a copy of itself, so the prepared state is kept for
/// the next call; a const one runs as it is.
template <class F>
class LambdaJob final : public Job {
 public:
  explicit LambdaJob(F f) : f_(std::move(f)) {}
  Result execute(io::OutputSet& out) const override {
    if constexpr (std::is_invocable_v<const F&, io::OutputSet&>) {
      return f_(out);
    } else {
      F f = f_;
      return f(out);
    }
  }

 private:
  F f_;
};
template <class F>
std::unique_ptr<Job> make_job(F f) {
  return std::make_unique<LambdaJob<F>>(std::move(f));
}

/// The loop keys of a scenario, read and checked at prepare time.
struct LoopSettings {
  std::string integrator;  ///< euler | heun | rk4 | semi_implicit_euler | cvode
  int substeps = 1;
  double sample_time = 1e-3;
  double duration = 1.0;
  long samples = 1000;
  long record_every = 1;  ///< keep every N-th sample in the time series
  /// The reference integrator defaults to tight tolerances (a scenario's cvode: overrides).
  solvers::CvodeOptions cvode = [] {
    solvers::CvodeOptions o;
    o.rtol = 1e-10;
    o.atol = 1e-12;
    return o;
  }();
};

/// Reads sample_time_s, duration_s, integrator, substeps, record_every and cvode:
/// {method: bdf|adams, rtol, atol, max_steps, max_step}; --integrator overrides the
/// scenario. Refuses a duration shorter than one sample and a time series over
/// options.max_rows rows.
LoopSettings loop_settings(const io::Scenario& scenario, const Options& options);

/// The reference: block, parsed (values in the model's output units) and kept as owned
/// data; as_signal<N>() gives the header-only signal over it.
struct ReferenceBlock {
  ReferenceShape shape = ReferenceShape::constant;
  bool given = false;  ///< false: hold the initial joint positions
  std::vector<double> from, to;
  double at = 0.0, duration = 1.0, bandwidth_hz = 1.0;
  int order = 2;
  std::vector<double> table_time, table_values;
  double base_frequency_hz = 0.1;            ///< fourier
  int harmonics = 0, periods = 1;            ///< fourier
  std::vector<double> fourier_a, fourier_b;  ///< fourier: harmonics per joint, row-major

  /// A Cartesian reference (type cartesian_path or cartesian_hold) of a task frame: the
  /// joint part above then holds the initial joint positions. Resolved against the arm by
  /// the task-space controller entries (src/entries/controllers/task_reference.hpp).
  struct CartesianPose {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    std::optional<Eigen::Matrix3d> rotation;  ///< absent: the orientation before it
    double duration = 0.0;                    ///< path: the segment's (s)
  };
  struct Cartesian {
    bool given = false;
    bool path = false;                 ///< cartesian_path (else cartesian_hold)
    std::string frame;                 ///< a link of the arm; empty: the tip
    std::vector<CartesianPose> poses;  ///< path: the via-poses; hold: none (the start) or one
    double at = 0.0;                   ///< path: the start of the first segment (s)
  } cartesian;

  template <int N>
  [[nodiscard]] ReferenceSignal<double, N> as_signal() const {
    ReferenceSpec<double, N> s;
    s.shape = shape;
    for (int i = 0; i < N; ++i) {
      s.from(i) = from[static_cast<std::size_t>(i)];
      s.to(i) = to[static_cast<std::size_t>(i)];
    }
    s.at = at;
    s.duration = duration;
    s.bandwidth_hz = bandwidth_hz;
    s.order = order;
    s.table_time = table_time;
    s.table_values = table_values;
    s.base_frequency_hz = base_frequency_hz;
    s.harmonics = harmonics;
    s.periods = periods;
    s.fourier_a = fourier_a;
    s.fourier_b = fourier_b;
    return ReferenceSignal<double, N>(s);
  }
};

/// The built model: the plant, its initial state and how to name its signals.
struct PreparedModel {
  std::string type;     ///< model.type
  std::string display;  ///< the model's name in reports
  PlantVariant plant;
  Eigen::VectorXd x0;                      ///< initial state (the plant's State)
  std::vector<std::string> state_columns;  ///< with units, e.g. "theta_rad"
  std::vector<std::string> joint_names;    ///< the actuated joints (reference columns)
  std::vector<std::string> joint_units;    ///< "rad" or "m", per joint
  std::vector<std::string> input_columns;  ///< with units, e.g. "torque_Nm"
  /// The task frames a task-space reference may name (reference.frame): the link each
  /// joint moves, in joint order, and the tip's link (models with a task frame only).
  std::vector<std::string> link_names;
  std::string tip_link;
  std::string base_link;              ///< the link the chain starts from (serial arms)
  std::string input_kind = "torque";  ///< torque | voltage
  std::any extra;  ///< model-specific data its report needs (src/entries/models/<type>.hpp)
  /// The model's report on every run (empty: it adds nothing).
  ModelReportFactory report;
  /// What the model adds to `rtmanip dynamics` (empty: nothing), e.g. a serial arm's build.
  std::function<void(nlohmann::json&)> describe;
  [[nodiscard]] int joints() const noexcept { return static_cast<int>(joint_names.size()); }
};

/// What `rtmanip list` says of a model type.
struct ModelInfo {
  std::string type;
  std::string summary;
  nlohmann::json dof;                ///< a number, or a string such as "N + 1 (N = 1..4)"
  std::vector<std::string> inputs;   ///< e.g. "hub torque (N m)"
  std::vector<std::string> outputs;  ///< the tracked outputs, e.g. "theta (rad)"
  std::vector<Capability> offers;
};

struct ModelEntry {
  ModelInfo info;
  std::function<PreparedModel(const io::Scenario&, const Options&)> prepare;
  /// A minimal scenario body with the model: and reference: blocks (YAML), run with every
  /// controller by tests/composition/test_pairing.cpp.
  std::string example;
};

/// Everything a controller entry needs to make its job (copyable: a job keeps its own).
struct RunSpec {
  io::Scenario scenario;
  Options options;
  std::shared_ptr<const PreparedModel> model_ptr;
  LoopSettings loop;
  ReferenceBlock reference;
  [[nodiscard]] const PreparedModel& model() const noexcept { return *model_ptr; }
};

struct ControllerEntry {
  std::string type;
  std::string summary;
  std::vector<Capability> needs;
  std::function<std::unique_ptr<Job>(const RunSpec&)> prepare;
  /// A minimal controller: block (YAML), run on every model by the pairing test.
  std::string example;
};

/// A paper experiment: a whole scenario in, its own report out.
struct ExperimentEntry {
  std::string name;
  std::string command;     ///< run | analyze | modes
  std::string model_type;  ///< the model type it reads
  std::string summary;
  /// Whether this experiment takes the scenario (e.g. it has a table3: section, or --table).
  std::function<bool(const io::Scenario&, const Options&)> applies;
  std::function<std::unique_ptr<Job>(const io::Scenario&, const Options&)> prepare;
};

/// A command that prepares a whole scenario its own way (tune), instead of an experiment
/// or the closed loop of a model and a controller entry. It owns a top-level block of the
/// scenario (tune:), which every other command checks with check_block and then ignores.
struct CommandEntry {
  std::string name;   ///< the command, e.g. "tune"
  std::string block;  ///< the top-level scenario key it owns ("" for none)
  std::function<std::unique_ptr<Job>(const io::Scenario&, const Options&)> prepare;
  std::function<void(const io::Scenario&)> check_block;  ///< the block's keys, read
};

bool register_model(ModelEntry e);
bool register_controller(ControllerEntry e);
bool register_experiment(ExperimentEntry e);
bool register_command(CommandEntry e);
[[nodiscard]] const ModelEntry* find_model(const std::string& type);
[[nodiscard]] const ControllerEntry* find_controller(const std::string& type);
[[nodiscard]] std::vector<const ModelEntry*> models();
[[nodiscard]] std::vector<const ControllerEntry*> controllers();
[[nodiscard]] std::vector<const ExperimentEntry*> experiments();
[[nodiscard]] const CommandEntry* find_command(const std::string& name);
[[nodiscard]] std::vector<const CommandEntry*> commands();

/// The prepare phase of a command on a loaded scenario: picks the experiment that applies
/// or the model and controller entries, and returns the job. Throws ScenarioError (exit 2)
/// for bad input and refused pairs. Does not call Scenario::finish().
std::unique_ptr<Job> prepare(const std::string& command, const io::Scenario& scenario,
                             const Options& options);

/// The model entry's prepare phase alone: the scenario's model: block, built.
PreparedModel build_model(const io::Scenario& scenario, const Options& options);

/// rtmanip dynamics: at the model's initial state, the joint names, the mass matrix (list
/// of rows), the gravity torque g(q), the bias torque C(q, q') q' + g(q) and the free
/// acceleration (q'' under zero joint torque). Refuses (at model.type) a model without
/// joint-space dynamics. Torque-level terms for a voltage-driven arm (rotors included). On a
/// serial_arm model also the build of its arm (models/serial_arm_build.hpp).
nlohmann::json joint_space_dynamics(const io::Scenario& scenario, const PreparedModel& model);

/// The link of the task frame `name` names: -1 for the tip (an empty name, or the tip's
/// link), k for the origin of the link joint k moves, -2 where no link has that name.
[[nodiscard]] int task_frame_link(const PreparedModel& model, const std::string& name);
/// The names task_frame_link() accepts, for messages ("panda_link8 (the tip), panda_link1, ...").
[[nodiscard]] std::string task_frame_names(const PreparedModel& model);

/// rtmanip ik: the joint angles that place a task frame at a pose, from the scenario's
/// initial joint positions, by the Levenberg-Marquardt of
/// models/serial_arm_inverse_kinematics.hpp or NLopt's SLSQP (solvers/inverse_kinematics.hpp).
struct IkRequest {
  std::vector<double> pose;    ///< x, y, z (m), roll, pitch, yaw (rad, URDF's convention)
  std::string frame;           ///< as reference.frame; empty: the tip
  bool position_only = false;  ///< weights [1 1 1 0 0 0]
  int max_iterations = 100;    ///< LM: iterations; SLSQP: evaluations of the error and gradient
  std::string solver = "lm";   ///< lm | slsqp
};
/// The result as JSON: q, status, converged, residual, position_error_m,
/// rotation_error_rad, iterations, at_limit, solver. A frame that is no link fails at
/// --frame, a solver other than lm or slsqp at --solver.
[[nodiscard]] nlohmann::json task_inverse_kinematics(const io::Scenario& scenario,
                                                     const PreparedModel& model,
                                                     const IkRequest& request);

/// The closed-loop run of a scenario (model entry + controller entry, no experiment).
std::unique_ptr<Job> prepare_closed_loop(const io::Scenario& scenario, const Options& options);

/// Whether the scenario names this experiment (experiment: <name>).
bool names_experiment(const io::Scenario& scenario, const std::string& name);

/// Parses the reference: block for the model's joints (absent: hold the initial joint
/// positions; `from` absent: the initial joint positions). `q0` are those positions.
ReferenceBlock read_reference(const io::Scenario& scenario, const std::vector<double>& q0);
/// The same for a reference block found elsewhere (identify.validation.reference), or none.
ReferenceBlock read_reference_block(const std::optional<io::Params>& block,
                                    const std::vector<double>& q0);

}  // namespace rtmanip::cli

#define RTMANIP_CONCAT_INNER(a, b) a##b
#define RTMANIP_CONCAT(a, b) RTMANIP_CONCAT_INNER(a, b)
// __COUNTER__, not __LINE__: entries compiled as one unit (cmake/RtmanipRunner.cmake) may
// register on the same line of their files.
#define RTMANIP_REGISTER(kind, ...)                                                     \
  [[maybe_unused]] static const bool RTMANIP_CONCAT(rtmanip_registered_, __COUNTER__) = \
      ::rtmanip::cli::register_##kind(__VA_ARGS__)
