// rtmanip identify (identify.hpp): the record read and checked, the arm identified.
#include "identify.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "command.hpp"
#include "rigid_body.hpp"
#include "splitmix.hpp"
#include "rtmanip/io/format.hpp"
#include "rtmanip/io/urdf.hpp"
#include "rtmanip/models/serial_arm_description.hpp"
#include "rtmanip/models/serial_arm_regressor.hpp"
#include "rtmanip/io/output.hpp"
#include "rtmanip/io/scenario.hpp"
#include "rtmanip/solvers/identification.hpp"
#include "rtmanip/solvers/physical_consistency.hpp"

namespace rtmanip::cli {

namespace {

/// The identify: block (docs/scenarios.md, "Identification").
struct IdentifySpec {
  double position_noise = 0.0, torque_noise = 0.0, position_step = 0.0;
  unsigned long long seed = 1;
  std::optional<io::Params> validation;
  double validation_duration_s = 0.0;
};

IdentifySpec read_identify(const io::Scenario& sc) {
  const io::Params b = sc.root.child("identify");
  IdentifySpec s;
  if (const auto n = b.optional_child("noise")) {
    s.position_noise = n->non_negative("position_rad", 0.0);
    s.torque_noise = n->non_negative("torque_n_m", 0.0);
    s.position_step = n->non_negative("position_step_rad", 0.0);
  }
  const long seed = b.integer("seed", 1);
  if (seed < 0) b.fail("seed", "must be >= 0");
  s.seed = static_cast<unsigned long long>(seed);
  s.validation = b.optional_child("validation");
  if (s.validation) {
    s.validation_duration_s = s.validation->positive("duration_s", sc.duration_s);
    (void)s.validation->child("reference");
  }
  return s;
}

/// The validation reference read for the model's joints (its keys checked where they are).
void check_validation(const IdentifySpec& s, const PreparedModel& model) {
  if (!s.validation) return;
  (void)with_serial_arm(model, [&](const auto& p, const auto&) {
    using P = std::decay_t<decltype(p)>;
    const auto js = p.joint_state(typename P::State(model.x0));
    std::vector<double> q0(js.data(), js.data() + P::kInputs);
    (void)read_reference_block(s.validation->child("reference"), q0);
  });
}

/// The q and tau columns (and q' where every joint has one) of a table, named as a run
/// names them. `file` is the table's file for messages (a missing column at line 1).
solvers::JointRecord joint_record(const io::Table& table, const PreparedModel& model,
                                  const std::string& file, bool* velocity_recorded) {
  const auto column = [&](const std::string& name, bool required) -> int {
    for (std::size_t c = 0; c < table.columns.size(); ++c)
      if (table.columns[c] == name) return static_cast<int>(c);
    if (required)
      throw io::ScenarioError(file, 1, name,
                              "no such column; the record needs t_s, and q and tau of every "
                              "joint, named as a run names them");
    return -1;
  };
  const int n_joints = model.joints();
  std::vector<int> qc, qdc, tauc;
  const int tc = column("t_s", true);
  bool velocity = true;
  for (int j = 0; j < n_joints; ++j) {
    const std::string& name = model.joint_names[static_cast<std::size_t>(j)];
    const std::string& unit = model.joint_units[static_cast<std::size_t>(j)];
    qc.push_back(column(name + "_" + unit, true));
    qdc.push_back(column(name + "_dot_" + unit + "_s", false));
    velocity = velocity && qdc.back() >= 0;
    tauc.push_back(column(model.input_columns[static_cast<std::size_t>(j)], true));
  }
  const auto rows = static_cast<Eigen::Index>(table.rows.size());
  solvers::JointRecord rec;
  rec.t.resize(rows);
  rec.q.resize(rows, n_joints);
  rec.tau.resize(rows, n_joints);
  if (velocity) rec.qd.resize(rows, n_joints);
  for (Eigen::Index k = 0; k < rows; ++k) {
    const auto& r = table.rows[static_cast<std::size_t>(k)];
    rec.t(k) = r[static_cast<std::size_t>(tc)];
    for (int j = 0; j < n_joints; ++j) {
      const auto J = static_cast<std::size_t>(j);
      rec.q(k, j) = r[static_cast<std::size_t>(qc[J])];
      rec.tau(k, j) = r[static_cast<std::size_t>(tauc[J])];
      if (velocity) rec.qd(k, j) = r[static_cast<std::size_t>(qdc[J])];
    }
  }
  *velocity_recorded = velocity;
  return rec;
}

/// The scenario run in memory, its time series measured as `spec` says: q with Gaussian
/// noise, then quantised, tau (the command held over each sample) with Gaussian noise, q'
/// dropped (an encoder's record).
solvers::JointRecord simulated_record(const io::Scenario& sc, const Options& opt,
                                      const PreparedModel& model, const IdentifySpec& spec,
                                      SplitMix& rng) {
  Options quiet = opt;
  quiet.progress = false;
  const PreparedCommand run = prepare_command("run", sc, quiet);
  MemoryRun r = run_in_memory(run, true);
  const std::string suffix = "_timeseries.csv";
  for (io::MemoryOutput& o : r.outputs) {
    if (o.file_name.size() < suffix.size() ||
        o.file_name.compare(o.file_name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    io::Table table;
    table.columns = o.columns;
    table.rows.assign(static_cast<std::size_t>(o.rows), std::vector<double>(o.columns.size()));
    for (std::size_t c = 0; c < o.columns.size(); ++c)
      for (long k = 0; k < o.rows; ++k)
        table.rows[static_cast<std::size_t>(k)][c] =
            o.values[c * static_cast<std::size_t>(o.rows) + static_cast<std::size_t>(k)];
    bool velocity = false;
    solvers::JointRecord rec = joint_record(table, model, sc.file + " (the run)", &velocity);
    rec.qd.resize(0, 0);
    for (Eigen::Index k = 0; k < rec.q.rows(); ++k)
      for (Eigen::Index j = 0; j < rec.q.cols(); ++j) {
        double q = rec.q(k, j) + spec.position_noise * rng.normal();
        if (spec.position_step > 0.0) q = spec.position_step * std::round(q / spec.position_step);
        rec.q(k, j) = q;
        rec.tau(k, j) += spec.torque_noise * rng.normal();
      }
    return rec;
  }
  throw std::logic_error("the run of " + sc.name + " wrote no time series");
}

std::vector<double> copy(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

/// The URDF of the scenario's arm carrying the standard parameters pi, or why none.
template <int N>
void identified_urdf(const SerialArmModel<N>& arm, const PreparedModel& model,
                     const Eigen::VectorXd& pi, const std::string& name, const std::string& source,
                     ConsistentReport& out) {
  const Vector<double, kRegressorColumns<N>> p = pi;
  const auto built = make_serial_arm_model(spec_with_standard_parameters(arm, p));
  if (!built.ok) {
    out.urdf_note = std::string("the consistent parameters make no valid arm: ") + built.error;
    return;
  }
  SerialArmDescription d;
  d.name = name;
  d.base_link = model.base_link;
  d.tip_link = model.tip_link;
  d.joints.resize(static_cast<std::size_t>(N));
  for (std::size_t i = 0; i < d.joints.size(); ++i) {
    d.joints[i].name = model.joint_names[i];
    d.joints[i].link = model.link_names[i];
  }
  try {
    out.urdf = io::to_urdf(with_spec(std::move(d), built.model.spec()),
                           "Identified by rtmanip identify from " + source +
                               ": the scenario's arm with the physically consistent\n"
                               "parameters nearest the estimate, one inertial per moving "
                               "body (merged bodies included).");
  } catch (const std::invalid_argument& e) {
    out.urdf_note = std::string("no URDF: ") + e.what();
  }
}

}  // namespace

void check_identify_block(const io::Scenario& sc) {
  const IdentifySpec spec = read_identify(sc);
  if (spec.validation) check_validation(spec, build_model(sc, Options{}));
}

IdentifyReport identify_scenario(const io::Scenario& sc, const Options& opt,
                                 const IdentifyRequest& req) {
  (void)prepare_closed_loop(sc, opt);  // checks every key of the scenario itself
  std::optional<IdentifySpec> spec;
  if (sc.root.has("identify")) spec = read_identify(sc);
  const PreparedModel model = build_model(sc, opt);
  if (spec) check_validation(*spec, model);
  finish_scenario(sc, find_command("identify"));
  if (!with_serial_arm(model, [](const auto&, const auto&) {}))
    sc.model.fail("type",
                  "identification needs a serial arm (serial_arm); " + model.type + " is none");
  if (model.input_kind != "torque")
    sc.model.fail("type", "identification needs a record of the joint torques; " + model.type +
                              "'s input is a " + model.input_kind);
  const bool simulated = req.data.empty();
  if (simulated && !req.validation.empty())
    throw io::ScenarioError("--validation", 0, "",
                            "scores a fit to a recorded --data; a simulated record is validated by "
                            "the scenario's identify.validation block");
  if (simulated && !spec)
    sc.root.fail("",
                 "has no identify: block and no record was given (--data): give one of "
                 "them (docs/identification.md)");

  IdentifyReport rep;
  rep.model = model.display;
  rep.joints = model.joint_names;
  rep.cutoff_hz = req.cutoff_hz;
  rep.weighted = req.weighted;
  solvers::IdentificationOptions o;
  o.cutoff_hz = req.cutoff_hz;
  o.weighted = req.weighted;
  o.torque_held = req.torque_held || simulated;  // a run's torque is its held command
  o.margin = req.margin;
  rep.torque_held = o.torque_held;
  SplitMix rng(spec ? spec->seed : 1);
  solvers::JointRecord rec;
  if (simulated) {
    rep.data = "simulated";
    rec = simulated_record(sc, opt, model, *spec, rng);
    SimulationReport s;
    s.position_noise = spec->position_noise;
    s.torque_noise = spec->torque_noise;
    s.position_step = spec->position_step;
    s.seed = spec->seed;
    s.duration_s = sc.duration_s;
    rep.simulation = s;
  } else {
    rep.data = req.data;
    rec = joint_record(io::read_csv(req.data), model, req.data, &rep.velocity_recorded);
  }
  rep.samples = static_cast<long>(rec.t.size());
  const std::string& where = simulated ? sc.file : req.data;

  (void)with_serial_arm(model, [&](const auto&, const auto& arm) {
    const auto start = std::chrono::steady_clock::now();
    solvers::Identification id;
    try {
      id = solvers::identify(arm.model(), rec, o);
    } catch (const solvers::IdentificationError& e) {
      // Sample k is the CSV's line k + 2 (the header is line 1).
      const long line = !simulated && e.sample() >= 0 ? e.sample() + 2 : 0;
      throw io::ScenarioError(where, static_cast<int>(line), "", e.what());
    }
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rep.samples_used = id.samples_used;
    rep.decimation = id.decimation;
    rep.sample_time = id.sample_time;
    rep.standard_parameters = static_cast<int>(id.base.map.cols());
    rep.names = id.names;
    rep.model_value = copy(id.model_value);
    rep.estimate = copy(id.fit.estimate);
    rep.std_dev = copy(id.fit.std_dev);
    rep.joint_sigma = copy(id.fit.joint_sigma);
    rep.correlation_time = copy(id.fit.correlation_time);
    rep.residual_rms = id.fit.residual_rms;
    rep.condition = id.fit.condition;
    const Eigen::VectorXd prior = standard_parameters(arm.model());
    rep.standard_names = solvers::standard_parameter_names(model.joints());
    rep.standard_model = copy(prior);
    if (req.consistent) {
      const auto begin = std::chrono::steady_clock::now();
      const solvers::ConsistentParameters c =
          solvers::physically_consistent(id.base, prior, id.fit.estimate, id.fit.std_dev);
      ConsistentReport cr;
      cr.moved = c.moved;
      cr.distance_sigma = c.distance_sigma;
      cr.largest_move_sigma = c.largest_move_sigma;
      cr.iterations = c.iterations;
      cr.status = c.status;
      cr.base = copy(c.base);
      cr.standard = copy(c.standard);
      cr.least_eigenvalue = copy(c.least_eigenvalue);
      identified_urdf(arm.model(), model, c.standard, sc.name + "_identified",
                      simulated ? sc.file + " (its run, simulated)" : req.data, cr);
      cr.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
      rep.consistent = cr;
    }
    // The validation record: of a simulated fit the same arm, controller and measurement
    // along the validation reference with fresh noise (the generator runs on); of a
    // recorded one the --validation CSV.
    solvers::JointRecord vrec;
    ValidationReport v;
    if (simulated && spec->validation) {
      v.data = "simulated";
      v.duration_s = spec->validation_duration_s;
      const auto reference = io::yaml_at(sc, "identify.validation.reference");
      const io::Scenario vsc =
          io::reload(sc, {{"name", sc.name + "_validation"},
                          {"duration_s", io::override_number(spec->validation_duration_s)},
                          {"reference", reference.value_or("{}")}});
      vrec = simulated_record(vsc, opt, model, *spec, rng);
    } else if (!req.validation.empty()) {
      v.data = req.validation;
      bool recorded = false;
      vrec = joint_record(io::read_csv(req.validation), model, req.validation, &recorded);
      v.duration_s = vrec.t.size() > 0 ? vrec.t(vrec.t.size() - 1) - vrec.t(0) : 0.0;
    } else {
      return;
    }
    try {
      const auto error = [&](const Eigen::VectorXd& theta) {
        return solvers::prediction_error(arm.model(), id.base, theta, vrec, o);
      };
      const solvers::PredictionError fit = error(id.fit.estimate);
      v.samples_used = fit.samples_used;
      v.rms = copy(fit.rms);
      v.rms_model = copy(error(id.model_value).rms);
      if (rep.consistent) {
        const std::vector<double>& c = rep.consistent->base;
        v.rms_consistent = copy(
            error(Eigen::Map<const Eigen::VectorXd>(c.data(), static_cast<Eigen::Index>(c.size())))
                .rms);
      }
    } catch (const solvers::IdentificationError& e) {
      if (simulated)
        sc.root.child("identify")
            .fail("validation", std::string("the validation run: ") + e.what());
      const long line = e.sample() >= 0 ? e.sample() + 2 : 0;
      throw io::ScenarioError(req.validation, static_cast<int>(line), "", e.what());
    }
    rep.validation = v;
  });
  return rep;
}

nlohmann::json identify_json(const IdentifyReport& r) {
  nlohmann::json params = nlohmann::json::array();
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    nlohmann::json p = {{"name", r.names[k]},
                        {"model", r.model_value[k]},
                        {"estimate", r.estimate[k]},
                        {"std_dev", r.std_dev[k]}};
    if (r.consistent) p["consistent"] = r.consistent->base[k];
    if (r.simulation) {
      const double error = r.estimate[k] - r.model_value[k];
      p["error"] = error;
      p["relative_error"] =
          r.model_value[k] != 0.0 ? nlohmann::json(error / std::abs(r.model_value[k])) : nullptr;
    }
    params.push_back(p);
  }
  nlohmann::json consistent = nullptr;
  if (r.consistent) {
    const ConsistentReport& c = *r.consistent;
    nlohmann::json standard = nlohmann::json::array();
    for (std::size_t k = 0; k < r.standard_names.size(); ++k)
      standard.push_back({{"name", r.standard_names[k]},
                          {"model", r.standard_model[k]},
                          {"consistent", c.standard[k]}});
    consistent = {{"moved", c.moved},
                  {"distance_sigma", c.distance_sigma},
                  {"largest_move_sigma", c.largest_move_sigma},
                  {"iterations", c.iterations},
                  {"status", c.status},
                  {"seconds", c.seconds},
                  {"least_eigenvalue", c.least_eigenvalue},
                  {"standard_parameters", standard},
                  {"urdf", c.urdf.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.urdf)},
                  {"urdf_note", c.urdf_note}};
  }
  nlohmann::json simulation = nullptr;
  if (r.simulation) {
    const SimulationReport& m = *r.simulation;
    simulation = {{"position_noise_rad", m.position_noise},
                  {"torque_noise_n_m", m.torque_noise},
                  {"position_step_rad", m.position_step},
                  {"seed", m.seed},
                  {"duration_s", m.duration_s}};
  }
  nlohmann::json validation = nullptr;
  if (r.validation) {
    const ValidationReport& v = *r.validation;
    validation = {{"data", v.data},
                  {"duration_s", v.duration_s},
                  {"samples_used", v.samples_used},
                  {"torque_rms", v.rms},
                  {"torque_rms_model", v.rms_model},
                  {"torque_rms_consistent", v.rms_consistent}};
  }
  return {{"data", r.data},
          {"joint_names", r.joints},
          {"samples", r.samples},
          {"samples_used", r.samples_used},
          {"decimation", r.decimation},
          {"sample_time_s", r.sample_time},
          {"cutoff_hz", r.cutoff_hz},
          {"weighted", r.weighted},
          {"torque_held", r.torque_held},
          {"velocity_recorded", r.velocity_recorded},
          {"standard_parameters", r.standard_parameters},
          {"base_parameters", r.names.size()},
          {"joint_sigma", r.joint_sigma},
          {"correlation_time", r.correlation_time},
          {"residual_rms", r.residual_rms},
          {"condition", r.condition},
          {"seconds", r.seconds},
          {"parameters", params},
          {"consistent", consistent},
          {"simulation", simulation},
          {"validation", validation}};
}

std::string identified_parameters_csv(const IdentifyReport& r) {
  std::string out = std::string("name,model,estimate,std_dev") +
                    (r.consistent ? ",consistent" : "") + (r.simulation ? ",error" : "") + "\n";
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    out += r.names[k] + "," + io::format_number(r.model_value[k], 17) + "," +
           io::format_number(r.estimate[k], 17) + "," + io::format_number(r.std_dev[k], 17);
    if (r.consistent) out += "," + io::format_number(r.consistent->base[k], 17);
    if (r.simulation) out += "," + io::format_number(r.estimate[k] - r.model_value[k], 17);
    out += "\n";
  }
  return out;
}

std::string consistent_standard_parameters_csv(const IdentifyReport& r) {
  std::string out = "name,model,consistent\n";
  if (!r.consistent) return out;
  for (std::size_t k = 0; k < r.standard_names.size(); ++k)
    out += r.standard_names[k] + "," + io::format_number(r.standard_model[k], 17) + "," +
           io::format_number(r.consistent->standard[k], 17) + "\n";
  return out;
}

namespace {

std::unique_ptr<Job> refuse_identify(const io::Scenario& sc, const Options&) {
  sc.root.fail("", "identification is its own command: rtmanip identify (runner/identify.hpp)");
}

}  // namespace

RTMANIP_REGISTER(command,
                 CommandEntry{"identify", "identify", refuse_identify, check_identify_block});

}  // namespace rtmanip::cli
