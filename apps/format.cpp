// The text and JSON the command line prints (format.hpp).
#include "format.hpp"

#include <algorithm>
#include <iomanip>

#include "rtmanip/io/format.hpp"
#include "runner/identify.hpp"

namespace rtmanip::app {

using nlohmann::json;

void print_json(std::ostream& os, const json& value) { os << value.dump(2) << "\n"; }

void print_check(std::ostream& os, const io::Scenario& sc, const std::string& what) {
  os << sc.file << ": ok (" << what << ", model " << sc.model_type << ", controller "
     << (sc.controller_type.empty() ? "none" : sc.controller_type) << ")\n";
}

void print_report(std::ostream& os, const io::Scenario& sc, const std::string& text,
                  const json& metrics, const std::vector<std::filesystem::path>& written) {
  os << "scenario " << sc.name << " (" << sc.file << ")\n";
  if (!text.empty()) os << text;
  for (auto it = metrics.begin(); it != metrics.end(); ++it) {
    os << "  " << it.key() << " = " << it.value().dump() << "\n";
  }
  for (const auto& p : written) os << "wrote " << p.string() << "\n";
}

void print_sweep_progress(std::FILE* out, long done, long total, long failed, double eta) {
  const int width = 30;
  const int fill = static_cast<int>(width * done / std::max(1L, total));
  std::fprintf(out, "\r  [%s%s] %ld / %ld samples, %ld failed, ETA %.0f s ",
               std::string(static_cast<std::size_t>(fill), '#').c_str(),
               std::string(static_cast<std::size_t>(width - fill), '.').c_str(), done, total,
               failed, eta);
  if (done == total) std::fputs("\r\033[K", out);
  std::fflush(out);
}

void print_sweep_summary(std::ostream& os, const io::Scenario& sc, const SweepSummary& s,
                         bool as_json) {
  if (as_json) {
    json axes_json = json::array();
    for (const auto& x : s.axes) axes_json.push_back({{"option", x.option}, {"axis", x.text}});
    print_json(os, json{{"command", "sweep"},
                        {"scenario", sc.name},
                        {"file", sc.file},
                        {"axes", axes_json},
                        {"samples", s.samples},
                        {"failed", s.failed},
                        {"jobs", s.jobs},
                        {"seed", s.seed},
                        {"seconds", s.seconds},
                        {"columns", s.columns},
                        {"outputs", json::array({s.out.string()})}});
  } else {
    os << "sweep " << sc.name << " (" << sc.file << "): " << s.samples << " samples on " << s.jobs
       << " threads in " << s.seconds << " s, " << s.failed << " failed\n"
       << "wrote " << s.out.string() << "\n";
  }
}

void print_dynamics(std::ostream& os, const io::Scenario& sc, const std::string& model, json d,
                    bool as_json) {
  if (as_json) {
    d["command"] = "dynamics";
    d["scenario"] = sc.name;
    d["file"] = sc.file;
    d["model"] = model;
    print_json(os, d);
    return;
  }
  os << "scenario " << sc.name << " (" << sc.file << "): " << model << "\n";
  for (const char* k : {"joint_names", "q", "qdot", "gravity_torque", "bias_torque",
                        "free_acceleration", "locked_joints", "merged_links"})
    if (d.contains(k)) os << "  " << k << " = " << d[k].dump() << "\n";
  os << "  mass_matrix =\n";
  for (const auto& row : d["mass_matrix"]) os << "    " << row.dump() << "\n";
}

void print_ik(std::ostream& os, const io::Scenario& sc, const std::string& model, json r,
              bool as_json) {
  if (as_json) {
    r["command"] = "ik";
    r["scenario"] = sc.name;
    r["file"] = sc.file;
    r["model"] = model;
    print_json(os, r);
    return;
  }
  os << "scenario " << sc.name << " (" << sc.file << "): " << model << "\n";
  os << "  frame " << r["frame"].get<std::string>() << " at pose " << r["pose"].dump()
     << " (x, y, z m; roll, pitch, yaw rad)\n";
  for (const char* k : {"joint_names", "q", "q0"}) os << "  " << k << " = " << r[k].dump() << "\n";
  os << "  " << r["status"].get<std::string>() << " after " << r["iterations"].dump()
     << " iterations: residual " << r["residual"].dump() << ", position error "
     << r["position_error_m"].dump() << " m, rotation error " << r["rotation_error_rad"].dump()
     << " rad" << (r["at_limit"].get<bool>() ? ", a joint on its limit" : "") << "\n";
}

void print_identify(std::ostream& os, const io::Scenario& sc, const cli::IdentifyReport& r,
                    const std::vector<std::string>& written, bool as_json) {
  if (as_json) {
    json j = {
        {"command", "identify"}, {"scenario", sc.name}, {"file", sc.file}, {"model", r.model}};
    j.update(cli::identify_json(r));
    j["written"] = written;
    print_json(os, j);
    return;
  }
  os << "scenario " << sc.name << " (" << sc.file << "): " << r.model << "\n";
  if (r.simulation) {
    const cli::SimulationReport& m = *r.simulation;
    os << "  record simulated: the scenario's run, " << io::format_number(m.duration_s)
       << " s, measured with q noise " << io::format_number(m.position_noise, 3) << ", step "
       << io::format_number(m.position_step, 3) << ", torque noise "
       << io::format_number(m.torque_noise, 3) << " N m (seed " << m.seed << ")\n";
  }
  os << "  record " << r.data << ": " << r.samples << " samples at "
     << io::format_number(r.sample_time) << " s, " << r.samples_used << " used (every "
     << r.decimation << "); " << (r.velocity_recorded ? "q' recorded" : "q' from q")
     << (r.torque_held ? ", torque held over each sample" : "") << ", low-pass "
     << (r.cutoff_hz > 0 ? io::format_number(r.cutoff_hz) + " Hz (zero phase)" : "none") << "\n";
  os << "  " << (r.weighted ? "weighted" : "ordinary") << " least squares: " << r.names.size()
     << " base parameters of " << r.standard_parameters << ", condition "
     << io::format_number(r.condition, 4) << ", residual rms "
     << io::format_number(r.residual_rms, 4) << " (per joint";
  for (double s : r.joint_sigma) os << " " << io::format_number(s, 3);
  os << "), " << io::format_number(r.seconds, 3) << " s\n";
  os << "  residual correlation time per joint (rows):";
  for (double t : r.correlation_time) os << " " << io::format_number(t, 3);
  os << "\n";
  std::size_t width = 4;
  for (const auto& n : r.names) width = std::max(width, n.size());
  os << "  " << std::left << std::setw(static_cast<int>(width)) << "name" << std::right
     << std::setw(16) << "model" << std::setw(16) << "estimate" << std::setw(14) << "std dev"
     << (r.consistent ? "      consistent" : "") << (r.simulation ? "   error / std dev" : "")
     << "\n";
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    os << "  " << std::left << std::setw(static_cast<int>(width)) << r.names[k] << std::right
       << std::setw(16) << io::format_number(r.model_value[k], 8) << std::setw(16)
       << io::format_number(r.estimate[k], 8) << std::setw(14)
       << io::format_number(r.std_dev[k], 3);
    if (r.consistent) os << std::setw(16) << io::format_number(r.consistent->base[k], 8);
    if (r.simulation)
      os << std::setw(18)
         << io::format_number((r.estimate[k] - r.model_value[k]) / r.std_dev[k], 3);
    os << "\n";
  }
  if (r.consistent) {
    const cli::ConsistentReport& c = *r.consistent;
    os << "  physically consistent: "
       << (c.moved
               ? "moved " + io::format_number(c.distance_sigma, 3) +
                     " standard deviations (largest " + io::format_number(c.largest_move_sigma, 3) +
                     "), " + std::to_string(c.iterations) + " Newton steps, " + c.status
               : std::string("the estimate is consistent as it stands"))
       << "; least pseudo-inertia eigenvalue";
    for (double l : c.least_eigenvalue) os << " " << io::format_number(l, 3);
    os << " kg m^2\n";
    if (!c.urdf_note.empty()) os << "  " << c.urdf_note << "\n";
  }
  if (r.validation) {
    const cli::ValidationReport& m = *r.validation;
    const auto joints = [&](const std::vector<double>& v) {
      std::string t;
      for (double x : v) t += " " + io::format_number(x, 3);
      return t;
    };
    const bool simulated = r.simulation.has_value();
    os << "  validation " << (simulated ? "run" : "record " + m.data) << " ("
       << io::format_number(m.duration_s) << " s, " << m.samples_used
       << " samples used): torque rms per joint, N m\n"
       << "    estimate  " << joints(m.rms) << "\n"
       << "    model     " << joints(m.rms_model)
       << (simulated ? " (the truth: the noise alone)\n" : " (the scenario's)\n");
    if (!m.rms_consistent.empty()) os << "    consistent" << joints(m.rms_consistent) << "\n";
  }
  for (const auto& w : written) os << "  wrote " << w << "\n";
}

namespace {

json listing_json(const Listing& l) {
  json models = json::array(), controllers = json::array(), pairs = json::array(),
       experiments = json::array(), scenarios = json::array();
  for (const auto& m : l.models)
    models.push_back({{"type", m.type},
                      {"summary", m.summary},
                      {"dof", m.dof},
                      {"inputs", m.inputs},
                      {"outputs", m.outputs},
                      {"offers", m.offers}});
  for (const auto& c : l.controllers)
    controllers.push_back({{"type", c.type}, {"summary", c.summary}, {"needs", c.needs}});
  for (const auto& p : l.pairs) pairs.push_back({{"model", p.model}, {"controller", p.controller}});
  for (const auto& e : l.experiments)
    experiments.push_back(
        {{"name", e.name}, {"command", e.command}, {"model", e.model}, {"summary", e.summary}});
  for (const auto& s : l.scenarios) {
    json e;
    e["file"] = s.file;
    if (s.error) {
      e["error"] = *s.error;
    } else {
      e["name"] = s.name;
      e["model"] = s.model;
      e["controller"] = s.controller;
      e["description"] = s.description;
    }
    scenarios.push_back(e);
  }
  return json{{"config_dir", l.config_dir.string()}, {"models", models},
              {"controllers", controllers},          {"pairs", pairs},
              {"experiments", experiments},          {"scenarios", scenarios}};
}

}  // namespace

void print_listing(std::ostream& os, const Listing& l, bool as_json) {
  if (as_json) {
    print_json(os, listing_json(l));
    return;
  }
  os << "models:\n";
  for (const auto& m : l.models) {
    os << "  " << m.type << ": " << m.summary << "\n    offers:";
    for (const auto& o : m.offers) os << " " << o;
    os << "\n";
  }
  os << "controllers:\n";
  for (const auto& c : l.controllers) {
    os << "  " << c.type << ": " << c.summary << "\n    needs:";
    for (const auto& o : c.needs) os << " " << o;
    os << "\n";
  }
  os << "compatible pairs (model / controller):\n";
  for (const auto& p : l.pairs) os << "  " << p.model << " / " << p.controller << "\n";
  os << "paper experiments:\n";
  for (const auto& e : l.experiments)
    os << "  " << e.command << " " << e.model << ": " << e.name << " - " << e.summary << "\n";
  os << "scenarios in " << l.config_dir.string() << ":\n";
  for (const auto& e : l.scenarios) {
    os << "  " << e.file;
    if (e.error) {
      os << "  (invalid: " << *e.error << ")\n";
    } else {
      os << "  [" << e.model << " / " << e.controller << "]  " << e.description << "\n";
    }
  }
}

}  // namespace rtmanip::app
