// rtmanip identify (identify.hpp): the record read and checked, the arm identified.
#include "identify.hpp"

#include <chrono>
#include <cstdlib>
#include <exception>

#include "rigid_body.hpp"
#include "rtmanip/io/format.hpp"
#include "rtmanip/io/output.hpp"
#include "rtmanip/solvers/identification.hpp"
#include "rtmanip/solvers/physical_consistency.hpp"

namespace rtmanip::cli {

namespace {

/// io::read_csv's "path:line: reason" as a ScenarioError at that line.
[[noreturn]] void refuse_csv(const std::string& path, const std::exception& e) {
  std::string what = e.what();
  int line = 0;
  if (what.rfind(path + ":", 0) == 0) {
    what = what.substr(path.size() + 1);
    char* end = nullptr;
    line = static_cast<int>(std::strtol(what.c_str(), &end, 10));
    if (end != what.c_str() && *end == ':') what = std::string(end + 1);
    if (!what.empty() && what.front() == ' ') what.erase(0, 1);
  }
  throw io::ScenarioError(path, line, "", what);
}

}  // namespace

IdentifyReport identify_arm(const io::Scenario& sc, const PreparedModel& model,
                            const IdentifyRequest& req) {
  if (!with_serial_arm(model, [](const auto&, const auto&) {}))
    sc.model.fail("type",
                  "identification needs a serial arm (serial_arm); " + model.type + " is none");
  if (model.input_kind != "torque")
    sc.model.fail("type", "identification needs a record of the joint torques; " + model.type +
                              "'s input is a " + model.input_kind);
  io::Table table;
  try {
    table = io::read_csv(req.data);
  } catch (const std::exception& e) {
    refuse_csv(req.data, e);
  }
  const auto column = [&](const std::string& name, bool required) -> int {
    for (std::size_t c = 0; c < table.columns.size(); ++c)
      if (table.columns[c] == name) return static_cast<int>(c);
    if (required)
      throw io::ScenarioError(req.data, 1, name,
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
      rec.q(k, j) = r[static_cast<std::size_t>(qc[static_cast<std::size_t>(j)])];
      rec.tau(k, j) = r[static_cast<std::size_t>(tauc[static_cast<std::size_t>(j)])];
      if (velocity) rec.qd(k, j) = r[static_cast<std::size_t>(qdc[static_cast<std::size_t>(j)])];
    }
  }

  solvers::IdentificationOptions opt;
  opt.cutoff_hz = req.cutoff_hz;
  opt.weighted = req.weighted;
  opt.torque_held = req.torque_held;
  opt.margin = req.margin;
  IdentifyReport rep;
  rep.data = req.data;
  rep.joints = model.joint_names;
  rep.samples = static_cast<long>(rows);
  rep.cutoff_hz = req.cutoff_hz;
  rep.weighted = req.weighted;
  rep.torque_held = req.torque_held;
  rep.velocity_recorded = velocity;
  (void)with_serial_arm(model, [&](const auto&, const auto& arm) {
    const auto start = std::chrono::steady_clock::now();
    solvers::Identification id;
    try {
      id = solvers::identify(arm.model(), rec, opt);
    } catch (const solvers::IdentificationError& e) {
      // Sample k is the CSV's line k + 2 (the header is line 1).
      const long line = e.sample() >= 0 ? e.sample() + 2 : 0;
      throw io::ScenarioError(req.data, static_cast<int>(line), "", e.what());
    }
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rep.samples_used = id.samples_used;
    rep.sample_time = id.sample_time;
    rep.standard_parameters = static_cast<int>(id.base.map.cols());
    rep.names = id.names;
    const auto copy = [](const Eigen::VectorXd& v) {
      return std::vector<double>(v.data(), v.data() + v.size());
    };
    rep.model_value = copy(id.model_value);
    rep.estimate = copy(id.fit.estimate);
    rep.std_dev = copy(id.fit.std_dev);
    rep.joint_sigma = copy(id.fit.joint_sigma);
    rep.residual_rms = id.fit.residual_rms;
    rep.condition = id.fit.condition;
    const Eigen::VectorXd prior = standard_parameters(arm.model());
    rep.standard_names = solvers::standard_parameter_names(n_joints);
    rep.standard_model = copy(prior);
    if (!req.consistent) return;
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
    cr.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    rep.consistent = cr;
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
                  {"standard_parameters", standard}};
  }
  return {{"data", r.data},
          {"joint_names", r.joints},
          {"samples", r.samples},
          {"samples_used", r.samples_used},
          {"sample_time_s", r.sample_time},
          {"cutoff_hz", r.cutoff_hz},
          {"weighted", r.weighted},
          {"torque_held", r.torque_held},
          {"velocity_recorded", r.velocity_recorded},
          {"standard_parameters", r.standard_parameters},
          {"base_parameters", r.names.size()},
          {"joint_sigma", r.joint_sigma},
          {"residual_rms", r.residual_rms},
          {"condition", r.condition},
          {"seconds", r.seconds},
          {"parameters", params},
          {"consistent", consistent}};
}

std::string identified_parameters_csv(const IdentifyReport& r) {
  std::string out =
      r.consistent ? "name,model,estimate,std_dev,consistent\n" : "name,model,estimate,std_dev\n";
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    out += r.names[k] + "," + io::format_number(r.model_value[k], 17) + "," +
           io::format_number(r.estimate[k], 17) + "," + io::format_number(r.std_dev[k], 17);
    if (r.consistent) out += "," + io::format_number(r.consistent->base[k], 17);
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

}  // namespace rtmanip::cli
