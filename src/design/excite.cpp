// `rtmanip excite SCENARIO`: the excitation trajectory of the scenario's serial arm
// (solvers/excitation.hpp: a Fourier series from the initial joint positions, its condition
// number minimised with NLopt within the limits of the scenario's excitation: block),
// written as <out>/<name>_excitation.yaml, the scenario with a fourier reference that its
// controller tracks. Keys: docs/scenarios.md, "Excitation".
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtmanip/io/format.hpp"
#include "rtmanip/io/output.hpp"
#include "rtmanip/solvers/excitation.hpp"
#include "runner/registry.hpp"
#include "runner/rigid_body.hpp"

namespace rtmanip::cli {

namespace {

struct ExciteSpec {
  solvers::ExcitationOptions options;
  int periods = 1;
  std::vector<double> velocity, acceleration;  ///< as given (one value broadcasts)
};

std::vector<double> joint_limits(const io::Params& e, const std::string& key, bool required) {
  if (!required && !e.has(key)) return {};
  if (e.is_list(key)) return e.numbers(key);
  return {e.positive(key)};
}

ExciteSpec read_excitation(const io::Scenario& sc) {
  const io::Params e = sc.root.child("excitation");
  ExciteSpec s;
  auto& o = s.options;
  o.base_frequency_hz = e.positive("base_frequency_hz", o.base_frequency_hz);
  const long harmonics = e.integer("harmonics", o.harmonics);
  if (harmonics < 2 || harmonics > 50) e.fail("harmonics", "must be 2 to 50");
  o.harmonics = static_cast<int>(harmonics);
  const long periods = e.integer("periods", 1);
  if (periods < 1) e.fail("periods", "must be >= 1");
  s.periods = static_cast<int>(periods);
  const long samples = e.integer("samples", o.samples);
  if (samples < 1) e.fail("samples", "must be >= 1");
  o.samples = static_cast<int>(samples);
  const long limit_samples = e.integer("limit_samples", o.limit_samples);
  if (limit_samples < 2 * o.harmonics) e.fail("limit_samples", "must be >= 2 harmonics");
  o.limit_samples = static_cast<int>(limit_samples);
  o.position_margin = e.non_negative("position_margin", o.position_margin);
  o.position_range = e.positive("position_range", o.position_range);
  s.velocity = joint_limits(e, "velocity_limit", false);
  s.acceleration = joint_limits(e, "acceleration_limit", true);
  const long starts = e.integer("starts", o.starts);
  if (starts < 1) e.fail("starts", "must be >= 1");
  o.starts = static_cast<int>(starts);
  const long evals = e.integer("max_evaluations", o.max_evaluations);
  if (evals < 1) e.fail("max_evaluations", "must be >= 1");
  o.max_evaluations = static_cast<int>(evals);
  const long seed = e.integer("seed", 1);
  if (seed < 0) e.fail("seed", "must be >= 0");
  o.seed = static_cast<unsigned>(seed);
  return s;
}

Eigen::VectorXd per_joint(const io::Params& e, const std::string& key, const std::vector<double>& v,
                          int joints) {
  if (v.empty()) return {};
  if (v.size() == 1) return Eigen::VectorXd::Constant(joints, v[0]);
  if (v.size() != static_cast<std::size_t>(joints))
    e.fail(key, "give one value, or one per joint (" + std::to_string(joints) + ")");
  return Eigen::Map<const Eigen::VectorXd>(v.data(), joints);
}

std::string numbers_text(const Eigen::MatrixXd& m) {
  std::vector<double> v;
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index l = 0; l < m.cols(); ++l) v.push_back(m(i, l));
  return io::override_numbers(v);
}

}  // namespace

std::unique_ptr<Job> prepare_excite(const io::Scenario& sc, const Options& opt) {
  if (!sc.root.has("excitation"))
    sc.root.fail("", "has no excitation: block (see docs/scenarios.md, Excitation)");
  ExciteSpec spec = read_excitation(sc);
  (void)prepare_closed_loop(sc, opt);  // checks every key of the scenario itself
  const PreparedModel model = build_model(sc, opt);
  const io::Params e = sc.root.child("excitation");
  spec.options.velocity_limit = per_joint(e, "velocity_limit", spec.velocity, model.joints());
  spec.options.acceleration_limit =
      per_joint(e, "acceleration_limit", spec.acceleration, model.joints());
  if (model.input_kind != "torque")
    sc.model.fail("type", "the excitation is designed on the torque-level arm; " + model.type +
                              "'s input is a " + model.input_kind);
  bool arm = false;
  (void)with_serial_arm(model, [&](const auto&, const auto&) { arm = true; });
  if (!arm)
    sc.model.fail("type",
                  "an excitation needs a serial arm (serial_arm); " + model.type + " is none");
  return make_job([sc, spec, model](io::OutputSet& out) {
    solvers::ExcitationDesign d;
    (void)with_serial_arm(model, [&](const auto& p, const auto& a) {
      using P = std::decay_t<decltype(p)>;
      constexpr int N = P::kInputs;
      const auto js = p.joint_state(typename P::State(model.x0));
      const Eigen::VectorXd from = js.template head<N>();
      try {
        d = solvers::design_excitation(a.model(), from, spec.options);
      } catch (const std::invalid_argument& err) {
        const std::string what = err.what();
        const auto colon = what.find(':');
        const std::string key = what.substr(0, colon);
        const std::string why = colon == std::string::npos ? what : what.substr(colon + 2);
        if (key == "from") sc.model.fail("initial_q", "the excitation starts here: " + why);
        sc.root.child("excitation").fail(key, why);
      }
    });
    const double duration = spec.periods / d.base_frequency_hz;
    std::vector<io::Override> write = {{"name", sc.name + "_excitation"},
                                       {"duration_s", io::override_number(duration)}};
    if (sc.model.has("urdf")) {
      std::filesystem::path urdf = sc.model.text("urdf");
      if (urdf.is_relative())
        write.push_back({"model.urdf", std::filesystem::absolute(
                                           std::filesystem::path(sc.file).parent_path() / urdf)
                                           .string()});
    }
    std::ostringstream head;
    head << "# Excitation designed by rtmanip excite from " << sc.file << ": condition "
         << io::format_number(d.condition, 4) << " (best random start "
         << io::format_number(d.initial_condition, 4) << "), " << d.evaluations
         << " evaluations, LN_COBYLA " << d.status << ".\n";
    std::ostringstream ref;
    ref << "reference:\n  type: fourier\n  base_frequency_hz: "
        << io::override_number(d.base_frequency_hz) << "\n  harmonics: " << d.a.cols()
        << "\n  periods: " << spec.periods << "\n  a: " << numbers_text(d.a)
        << "\n  b: " << numbers_text(d.b) << "\n";
    const std::string file_name = sc.name + "_excitation.yaml";
    out.stage(file_name,
              head.str() + io::scenario_yaml(sc, write, {"excitation", "reference"}) + ref.str());

    Result res;
    res.model = model.display;
    res.controller = sc.controller_type.empty() ? "none" : sc.controller_type;
    const auto vec = [](const Eigen::VectorXd& v) {
      return std::vector<double>(v.data(), v.data() + v.size());
    };
    nlohmann::json ej;
    ej["condition"] = d.condition;
    ej["initial_condition"] = d.initial_condition;
    ej["evaluations"] = d.evaluations;
    ej["nlopt_result"] = d.status;
    ej["base_frequency_hz"] = d.base_frequency_hz;
    ej["harmonics"] = d.a.cols();
    ej["periods"] = spec.periods;
    ej["duration_s"] = duration;
    ej["from"] = vec(d.from);
    ej["position_min"] = vec(d.position_min);
    ej["position_max"] = vec(d.position_max);
    ej["velocity_peak"] = vec(d.velocity_peak);
    ej["acceleration_peak"] = vec(d.acceleration_peak);
    ej["lower"] = vec(d.lower);
    ej["upper"] = vec(d.upper);
    ej["velocity_limit"] = vec(d.velocity_limit);
    ej["acceleration_limit"] = vec(d.acceleration_limit);
    ej["scenario"] = (out.directory() / file_name).string();
    res.extra["excitation"] = ej;
    std::ostringstream s;
    s << "excitation: " << d.a.cols() << " harmonics of " << io::format_number(d.base_frequency_hz)
      << " Hz, " << spec.periods << " period(s), " << io::format_number(duration) << " s\n"
      << "  condition " << io::format_number(d.condition, 4) << " (best random start "
      << io::format_number(d.initial_condition, 4) << "), " << d.evaluations
      << " evaluations, LN_COBYLA " << d.status << "\n"
      << "  joint   q min       q max       |q'| peak / limit      |q''| peak / limit\n";
    for (Eigen::Index i = 0; i < d.from.size(); ++i)
      s << "  " << model.joint_names[static_cast<std::size_t>(i)] << "  "
        << io::format_number(d.position_min(i), 5) << "  "
        << io::format_number(d.position_max(i), 5) << "  "
        << io::format_number(d.velocity_peak(i), 4) << " / "
        << io::format_number(d.velocity_limit(i), 4) << "  "
        << io::format_number(d.acceleration_peak(i), 4) << " / "
        << io::format_number(d.acceleration_limit(i), 4) << "\n";
    res.text = s.str();
    return res;
  });
}

RTMANIP_REGISTER(command, CommandEntry{"excite", "excitation", prepare_excite,
                                       [](const io::Scenario& sc) { (void)read_excitation(sc); }});

}  // namespace rtmanip::cli
