// The outputs of `rtmanip tune` (write_tune_report, tune_detail.hpp), from the search's
// outcome: the tuned scenario <out>/<name>_tuned.yaml (the tuned values, the name + "_tuned",
// no tune: block, under a comment naming the objective before and after and NLopt's
// results), the JSON of Result::extra["tune"] (the parameters, the objective and the
// constraints before and after, the stages, the perturbed plants) and the text report.
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "design/tune_detail.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli::tune_detail {

Result write_tune_report(const Tuner& tuner, const TuneOutcome& outcome, io::OutputSet& out) {
  const TuneSpec& spec = tuner.spec();
  const io::Scenario& sc = tuner.scenario();
  const std::size_t n = spec.parameters.size(), m = spec.constraints.size();
  const PointResult& before = outcome.before;
  const PointResult& after = outcome.after;
  const solvers::OptimizeResult& r = outcome.search;
  const std::vector<double>& tuned = outcome.tuned;

  // The tuned scenario: the tuned values, its name + "_tuned", no tune: block.
  std::vector<io::Override> write = tuner.overrides(tuned);
  write.push_back({"name", sc.name + "_tuned"});
  if (sc.root.has("reference") && sc.root.is_mapping("reference")) {
    const io::Params ref = sc.root.child("reference");
    if (ref.has("file")) {
      std::filesystem::path p = ref.text("file");
      if (p.is_relative())
        write.push_back(
            {"reference.file",
             std::filesystem::absolute(std::filesystem::path(sc.file).parent_path() / p).string()});
    }
  }
  std::ostringstream head;
  head << "# Tuned by rtmanip tune from " << sc.file << ": " << spec.objective.metric << " "
       << report_number(before.objective_nominal) << " -> "
       << report_number(after.objective_nominal) << " (nominal plant)";
  head << "; " << r.evaluations << " evaluations";
  for (const auto& st : r.stages) head << "; " << st.algorithm << " " << st.status;
  head << ".\n# Tuned values:";
  for (std::size_t i = 0; i < n; ++i)
    head << " " << spec.parameters[i].key << " = " << io::override_number(tuned[i]);
  head << "\n";
  const std::string file_name = sc.name + "_tuned.yaml";
  out.stage(file_name, head.str() + io::scenario_yaml(sc, write, {"tune"}));

  Result res = after.nominal;
  json tj;
  json params = json::array();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = spec.parameters[i];
    params.push_back({{"key", p.key},
                      {"before", p.has_value ? number(p.value) : json(nullptr)},
                      {"after", tuned[i]},
                      {"lower", p.lower},
                      {"upper", p.upper},
                      {"scale", p.log_scale ? "log" : "linear"}});
  }
  tj["parameters"] = params;
  tj["objective"] = {{"metric", spec.objective.metric},
                     {"direction", spec.objective.maximize ? "maximize" : "minimize"},
                     {"before", number(before.objective)},
                     {"after", number(after.objective)},
                     {"before_nominal", number(before.objective_nominal)},
                     {"after_nominal", number(after.objective_nominal)}};
  json cons = json::array();
  for (std::size_t c = 0; c < m; ++c) {
    const auto& tc = spec.constraints[c];
    const double b = before.ok ? before.constraints[c] : kNaN;
    const bool met_before = before.ok && (tc.upper_bound ? b <= tc.bound : b >= tc.bound);
    cons.push_back({{"constraint", tc.text},
                    {"metric", tc.metric},
                    {"bound", tc.bound},
                    {"sense", tc.upper_bound ? "<=" : ">="},
                    {"before", number(b)},
                    {"after", number(after.constraints[c])},
                    {"met_before", met_before},
                    {"met_after", true}});
  }
  tj["constraints"] = cons;
  tj["evaluations"] = r.evaluations;
  tj["failed_evaluations"] = r.failed_evaluations;
  tj["runs_per_evaluation"] = tuner.plants().size();
  json stages = json::array();
  for (const auto& st : r.stages)
    stages.push_back({{"algorithm", st.algorithm},
                      {"nlopt_result", st.status},
                      {"evaluations", st.evaluations},
                      {"penalty", st.used_penalty}});
  tj["stages"] = stages;
  tj["nlopt_result"] = r.stages.empty() ? "" : r.stages.back().status;
  tj["seed"] = spec.seed;
  if (!spec.perturbations.empty()) {
    json plants = json::array();
    for (std::size_t k = 1; k < tuner.plants().size(); ++k) {
      json pj;
      for (std::size_t q = 0; q < spec.perturbations.size(); ++q)
        pj[spec.perturbations[q].key] = tuner.plants()[k].values[q];
      plants.push_back(pj);
    }
    tj["robust"] = {{"samples", spec.samples}, {"seed", spec.robust_seed}, {"plants", plants}};
  }
  tj["tuned_scenario"] = (out.directory() / file_name).string();
  tj["before_failed"] = before.ok ? json(nullptr) : json(before.failure);
  res.extra["tune"] = tj;

  std::ostringstream s;
  s << "tune: " << spec.objective.metric << " ("
    << (spec.objective.maximize ? "maximize" : "minimize")
    << (spec.perturbations.empty()
            ? ""
            : ", worst of " + std::to_string(tuner.plants().size()) + " plants")
    << ")\n";
  s << "  parameter                       before          after           bounds\n";
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = spec.parameters[i];
    char line[256];
    std::snprintf(line, sizeof line, "  %-30s  %-14s  %-14s  [%s, %s]%s\n", p.key.c_str(),
                  p.has_value ? report_number(p.value).c_str() : "(default)",
                  report_number(tuned[i]).c_str(), report_number(p.lower).c_str(),
                  report_number(p.upper).c_str(), p.log_scale ? " log" : "");
    s << line;
  }
  s << "  objective " << spec.objective.metric << ": " << report_number(before.objective) << " -> "
    << report_number(after.objective);
  if (!spec.perturbations.empty())
    s << " (nominal plant " << report_number(before.objective_nominal) << " -> "
      << report_number(after.objective_nominal) << ")";
  s << "\n";
  for (std::size_t c = 0; c < m; ++c) {
    const auto& tc = spec.constraints[c];
    s << "  constraint " << tc.text << ": "
      << (before.ok ? report_number(before.constraints[c]) : "-") << " -> "
      << report_number(after.constraints[c]) << " (met)\n";
  }
  if (!before.ok) s << "  the scenario's own values fail: " << before.failure << "\n";
  s << "  " << r.evaluations << " evaluations (" << r.failed_evaluations << " failed), "
    << tuner.plants().size() << " run(s) each;";
  for (const auto& st : r.stages)
    s << " " << st.algorithm << (st.used_penalty ? " (penalty)" : "") << ": " << st.status
      << " after " << st.evaluations << ";";
  s << "\n  the tuned run:\n" << after.nominal.text;
  res.text = s.str();
  return res;
}

}  // namespace rtmanip::cli::tune_detail
