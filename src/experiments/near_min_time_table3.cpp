// Experiment: Table 3 of seed 003, the rise time of the near-minimum-time controller for
// cases A-C of Table 1 at the sample times of Table 3. It takes
//   - a scenario with a table3: {sample_times_s, cases: [{name, initial_q_deg,
//     initial_qdot_deg_s, target_q_deg, paper_rise_time_ms, kahn_roth_rise_time_ms}]}
//     section (config/near_min_time/table3.yaml), or
//   - one case's scenario with --table (its row, at the paper: block's sample times).
// Each cell is the scenario run through the one runner with the case's initial state,
// target and sample time set as overrides, exactly as `rtmanip run --set ...` would.
#include <cstdio>
#include <sstream>

#include "entries/controllers/near_min_time.hpp"
#include "runner/registry.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace near_min_time_experiments {

struct Case {
  std::string name;
  std::vector<double> q0_deg, qd0_deg, qf_deg;
  std::vector<double> paper_ms;
  double kahn_roth_ms = std::nan("");
};

std::vector<double> scaled(std::vector<double> v, double s) {
  for (double& x : v) x *= s;
  return v;
}

std::unique_ptr<Job> prepare_table3(const io::Scenario& sc, const Options& opt) {
  (void)prepare_closed_loop(sc, opt);  // checks every key of the scenario itself
  const double T0 = sc.sample_time_s;
  std::vector<Case> cases;
  std::vector<double> periods;
  if (auto t3 = sc.root.optional_child("table3")) {
    periods = t3->numbers("sample_times_s");
    for (double T : periods)
      if (!(T > 0.0)) t3->fail("sample_times_s", "every sample time must be > 0");
    for (const auto& c : t3->list("cases")) {
      Case k;
      k.name = c.text("name");
      k.q0_deg = c.numbers("initial_q_deg", 3);
      k.qd0_deg = c.numbers("initial_qdot_deg_s", 3);
      k.qf_deg = c.numbers("target_q_deg", 3);
      k.paper_ms = c.numbers("paper_rise_time_ms", {}, periods.size());
      k.kahn_roth_ms = c.number("kahn_roth_rise_time_ms", std::nan(""));
      cases.push_back(std::move(k));
    }
    if (cases.empty()) t3->fail("cases", "needs at least one case");
  } else {
    const PaperRow row = read_paper_row(sc, T0);
    periods = row.present ? row.periods : std::vector<double>{T0};
    Case k;
    k.name = row.present ? row.case_name : sc.name;
    k.paper_ms = row.rise_ms;
    k.kahn_roth_ms = row.kahn_roth_ms;
    cases.push_back(std::move(k));
  }
  // One job per cell, prepared now (so bad input stops here).
  Options inner = opt;
  inner.progress = false;
  std::vector<std::shared_ptr<Job>> jobs;
  for (const auto& c : cases) {
    for (double T : periods) {
      std::vector<io::Override> o{{"sample_time_s", io::override_number(T)}};
      if (!c.q0_deg.empty()) {
        o.push_back({"model.initial_q_deg", io::override_numbers(c.q0_deg)});
        o.push_back({"model.initial_qdot_deg_s", io::override_numbers(c.qd0_deg)});
        o.push_back({"reference", "{type: constant, value: " +
                                      io::override_numbers(scaled(c.qf_deg, kRadPerDeg)) + "}"});
      }
      jobs.push_back(prepare_closed_loop(io::reload(sc, o), inner));
    }
  }
  return make_job([name = sc.name, cases, periods, jobs](io::OutputSet& out) {
    Result res;
    res.model = "dh_arm";
    res.controller = "near_min_time";
    io::Table tab;
    tab.name = "table3";
    tab.columns = {"case_index",         "sample_time_ms",         "rise_time_ms",
                   "paper_rise_time_ms", "kahn_roth_rise_time_ms", "max_torque_ratio",
                   "saturated_samples",  "final_state_error",      "eta_max"};
    std::ostringstream s;
    s << "Table 3: rise time t_r (ms), the time at which every joint angle has first come\n"
         "within 1 % of its commanded displacement (this model | the paper)\n        ";
    for (double T : periods) {
      char head[64];
      std::snprintf(head, sizeof head, "%21s",
                    ("T = " + io::format_fixed(T * 1e3, 0) + " ms       ").c_str());
      s << head;
    }
    s << "  Kahn-Roth [1,2]\n";
    long total_sat = 0;
    std::size_t d = 0;
    for (std::size_t ci = 0; ci < cases.size(); ++ci) {
      const Case& c = cases[ci];
      s << "CASE " << c.name << (c.name.size() < 3 ? std::string(3 - c.name.size(), ' ') : "");
      for (std::size_t k = 0; k < periods.size(); ++k, ++d) {
        io::OutputSet discard{std::filesystem::path()};
        const Result r = jobs[d]->execute(discard);
        const double rise = r.metrics["rise_time_ms"].is_number()
                                ? r.metrics["rise_time_ms"].get<double>()
                                : std::nan("");
        const double ratio = r.metrics["max_torque_ratio"].get<double>();
        const long sat = r.metrics["saturated_samples"].get<long>();
        const double err = r.metrics["final_state_error"].get<double>();
        const double eta = r.metrics["eta_max"].get<double>();
        const double paper = k < c.paper_ms.size() ? c.paper_ms[k] : std::nan("");
        char cell[64];
        std::snprintf(cell, sizeof cell, "  %7s | %-6s   ", io::format_fixed(rise, 1).c_str(),
                      io::format_fixed(paper, 0).c_str());
        s << cell;
        tab.add_row({static_cast<double>(ci), periods[k] * 1e3, rise, paper, c.kahn_roth_ms, ratio,
                     static_cast<double>(sat), err, eta});
        const std::string key = c.name + "_T" + io::format_fixed(periods[k] * 1e3, 0) + "ms";
        res.metrics["rise_time_ms_" + key] = number(rise);
        res.metrics["max_torque_ratio_" + key] = ratio;
        res.metrics["final_state_error_" + key] = err;
        res.metrics["eta_max_" + key] = eta;
        res.metrics["saturated_samples_" + key] = sat;
        total_sat += sat;
      }
      s << "  " << io::format_fixed(c.kahn_roth_ms, 1) << "\n";
    }
    s << "saturated samples (last resort) over the table: " << total_sat << "\n";
    res.metrics["saturated_samples"] = total_sat;
    res.text = s.str();
    out.stage(name + "_table3.csv", io::to_csv(tab));
    return res;
  });
}

RTMANIP_REGISTER(experiment,
                 ExperimentEntry{"table3", "run", "dh_arm",
                                 "Table 3 of seed 003: rise times of cases x sample times",
                                 [](const io::Scenario& sc, const Options& opt) {
                                   return sc.controller_type == "near_min_time" &&
                                          (sc.root.has("table3") || opt.flag("table") ||
                                           names_experiment(sc, "table3"));
                                 },
                                 prepare_table3});

/// rtmanip analyze on a near_min_time scenario: the digital minimum-time limit, computed
/// by the near_min_time entry's job (controllers/near_min_time_job.hpp) for the plant the
/// scenario builds.
std::unique_ptr<Job> prepare_minimum_time(const io::Scenario& sc, const Options& opt) {
  Options o = opt;
  o.flags.insert("minimum_time");
  return prepare_closed_loop(sc, o);
}

bool takes_minimum_time(const io::Scenario& sc, const Options&) {
  return sc.controller_type == "near_min_time";
}

RTMANIP_REGISTER(experiment,
                 ExperimentEntry{
                     "minimum_time", "analyze", "dh_arm",
                     "the digital minimum-time limit beside the near_min_time rise time",
                     takes_minimum_time, prepare_minimum_time});
RTMANIP_REGISTER(experiment,
                 ExperimentEntry{
                     "minimum_time", "analyze", "serial_arm",
                     "the digital minimum-time limit beside the near_min_time rise time",
                     takes_minimum_time, prepare_minimum_time});
RTMANIP_REGISTER(experiment,
                 ExperimentEntry{
                     "minimum_time", "analyze", "pendulum",
                     "the digital minimum-time limit beside the near_min_time rise time",
                     takes_minimum_time, prepare_minimum_time});

}  // namespace near_min_time_experiments

}  // namespace rtmanip::cli
