// The papers' figures that the command line computes, pinned: what rtmanip computes, with a
// tolerance from the computation's own accuracy, and the paper's figure beside it in the
// message where they differ (the reasons are in docs/papers/seed-00*.md).
//
// Tolerances:
//   - linear algebra and root finding on fixed data (modes, FRF on a fixed grid, poles,
//     Lyapunov bound): 1e-9 relative, far above round-off (~1e-15) and far below any change
//     of model or method;
//   - CVODE runs (rtol 1e-10, atol 1e-12 in every scenario here): 1e-6 relative, four
//     orders above the local tolerance for the growth of the global error over the run;
//   - RK4 runs: ten times the step-halving estimate |x(h) - x(h/2)| computed in the test.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "cli_run.hpp"
#include "temp_dir.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using rtmanip::test::run_cli;

json run_json(const std::string& args) {
  const fs::path dir = rtmanip::test::fresh_test_dir();
  const auto r = run_cli(args + " --json --out '" + (dir / "out").string() + "'");
  fs::remove_all(dir);
  EXPECT_EQ(r.code, 0) << args << ": " << r.err;
  if (r.code != 0) return json::object();
  return json::parse(r.out);
}

double at(const json& j, const std::string& dotted) {
  const json* p = &j;
  std::size_t start = 0;
  while (true) {
    const auto dot = dotted.find('.', start);
    const std::string k =
        dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!k.empty() && std::all_of(k.begin(), k.end(), ::isdigit))
      p = &p->at(static_cast<std::size_t>(std::stoul(k)));
    else
      p = &p->at(k);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return p->get<double>();
}

void expect_rel(double computed, double pinned, double rel, const std::string& what,
                const std::string& paper) {
  EXPECT_NEAR(computed, pinned, rel * std::abs(pinned))
      << what << ": computed " << computed << ", pinned " << pinned << "; paper: " << paper;
}

TEST(PaperFigures, Seed001Table1) {
  const json j = run_json("run armature_arm/table1.yaml --table");
  ASSERT_TRUE(j.contains("table1"));
  struct Row {
    const char* name;
    double final_deg[3], max_deg[3];
  };
  // What the paper's law computes on the paper's arm with the stated parameter errors
  // (CVODE). The paper's Table 1 reports errors below 0.4 deg; docs/papers/seed-001-*.md
  // explains why the printed figures cannot be those of the printed law (the static error
  // k1^-1 Dc^-1 (P - Pc) alone is tens of degrees).
  const Row rows[] = {
      {"err5_payload0",
       {1.4131178226496395, -11.233040592440847, 65.85002101824098},
       {15.417592315034325, 22.261091848713207, 73.22349859206867}},
      {"err5_payload2",
       {0.282678612223774, -10.919426061874837, 66.8466848349094},
       {14.378965381392607, 21.62313344167066, 74.70802225470936}},
      {"err10_payload0",
       {9.036095633177894, -14.80546006766844, 101.64872504892179},
       {26.020596661447797, 26.61422265003403, 103.234444024887}},
      {"err10_payload2",
       {6.248502782271404, -13.080858964983056, 103.98363576795718},
       {24.48356982364023, 24.75389854684985, 106.22697946451557}},
  };
  const json& m = j.at("metrics");
  for (const Row& row : rows) {
    const std::string n = row.name;
    json paper;
    for (const auto& r : j.at("table1"))
      if (r.at("name").get<std::string>() == n) paper = r;
    ASSERT_FALSE(paper.is_null()) << n;
    for (int i = 0; i < 3; ++i) {
      const std::string idx = std::to_string(i);
      const auto k = static_cast<std::size_t>(i);
      expect_rel(at(m, n + "_final_error_deg." + idx), row.final_deg[i], 1e-6,
                 n + " final error joint " + idx,
                 std::to_string(paper.at("paper_final_error_deg").at(k).get<double>()) + " deg");
      expect_rel(at(m, n + "_max_error_deg." + idx), row.max_deg[i], 1e-6,
                 n + " max error joint " + idx,
                 std::to_string(paper.at("paper_max_error_deg").at(k).get<double>()) + " deg");
    }
  }
}

TEST(PaperFigures, Seed001LyapunovBound) {
  const json j = run_json("analyze armature_arm/table1_err5_payload0.yaml");
  const json& m = j.at("metrics");
  expect_rel(at(m, "epsilon"), 132.9719029110288, 1e-9, "epsilon", "Theorem 4.2 condition 1");
  expect_rel(at(m, "epsilon_bound"), 0.38499508885989586, 1e-9, "epsilon bound 1/s", "-");
  // Found by bisection on delta: its last interval, not round-off, sets the tolerance.
  expect_rel(at(m, "max_certified_uncertainty"), 0.00013793182373046875, 1e-6,
             "largest certified delta", "the paper claims robustness at 5-10 %");
  EXPECT_FALSE(m.at("robust_condition_holds").get<bool>())
      << "pinned: condition 1 does not certify a 5 % error (largest certified 1.4e-4); the paper "
         "claims it does";
}

TEST(PaperFigures, Seed002TrackingErrorsCase1) {
  const std::string base = "run master_slave/sim3_case1.yaml";
  const json h = run_json(base), h2 = run_json(base + " --set substeps=2");
  for (const auto& [key, pinned, paper] :
       {std::tuple{"max_link_error_deg", 1.1355579384080332, "1.0 deg"},
        std::tuple{"max_drive_error_deg", 0.6555613108044313, "0.58 deg"}}) {
    const double v = at(h, std::string("metrics.") + key),
                 v2 = at(h2, std::string("metrics.") + key);
    const double tol = std::max(10 * std::abs(v - v2), 1e-12);
    EXPECT_NEAR(v, pinned, tol) << key << " (paper " << paper << "); halving estimate "
                                << std::abs(v - v2);
  }
}

TEST(PaperFigures, Seed002FrequencyResponsePeaks) {
  const json s1 = run_json("analyze master_slave/sim1.yaml");
  expect_rel(at(s1, "frf.peak_hz"), 39.06572584450913, 1e-9, "sim. 1 FRF peak (Hz)", "-");
  expect_rel(at(s1, "frf.peak_gain"), 10.878641699466076, 1e-9, "sim. 1 FRF peak gain", "-");
  const json s3 = run_json("analyze master_slave/sim3_case1.yaml");
  expect_rel(at(s3, "frf.peak_hz"), 3.2081386287015508, 1e-9, "sim. 3 FRF peak (Hz)", "near 4 Hz");
  expect_rel(at(s3, "frf.peak_gain"), 2.2588615360994275, 1e-9, "sim. 3 FRF peak gain", "-");
  expect_rel(at(s3, "frf.bandwidth_hz"), 1.8086453520402108, 1e-9, "sim. 3 +-3 dB band edge (Hz)",
             "-");
}

TEST(PaperFigures, Seed000ModesAgainstThePaper) {
  const json j = run_json("modes flexible_link/modes.yaml --compare-paper");
  const json& m = j.at("metrics");
  expect_rel(at(m, "f1_hz"), 1.1410113823201438, 1e-9, "first clamped frequency (Hz)", "-");
  expect_rel(at(m, "max_abs_rel_err_percent_table2"), 48.24377937588948, 1e-8,
             "worst error vs measured, Table 2",
             "the paper's own computed values are within 3.5 % of its measurements");
  expect_rel(at(m, "max_abs_rel_err_percent_table3"), 31.356954654454245, 1e-8, "Table 3", "-");
  expect_rel(at(m, "max_abs_rel_err_percent_table4"), 13.957269932535517, 1e-8, "Table 4", "-");
  expect_rel(at(m, "max_abs_rel_err_percent_table5"), 28.542632584559897, 1e-8, "Table 5", "-");
  const json& first = j.at("paper_comparison").at(0);
  expect_rel(first.at("computed_hz").get<double>(), 3.125966865469798, 1e-9,
             "Table 2, L = 0.6 m, end mass 1, mode 1 (measured 2.88 Hz)", "2.78 Hz");
  EXPECT_EQ(first.at("measured_hz").get<double>(), 2.88);
  EXPECT_EQ(first.at("paper_computed_hz").get<double>(), 2.78);
}

TEST(PaperFigures, Seed000GainDesignPoles) {
  const json j = run_json("analyze flexible_link/position_pid.yaml");
  const json& rigid = j.at("rigid_closed_loop_poles");
  ASSERT_EQ(rigid.size(), 3u);
  expect_rel(rigid[0][0].get<double>(), -2.1001753549425604, 1e-9, "rigid pole (real)", "-");
  expect_rel(rigid[1][0].get<double>(), -2.4860069334459567, 1e-9, "rigid pair (real)", "-");
  expect_rel(std::abs(rigid[1][1].get<double>()), 1.8386183814571821, 1e-9, "rigid pair (imag)",
             "-");
  expect_rel(at(j, "metrics.flexible_closed_loop_max_real"), -1.7833565764144919, 1e-9,
             "slowest pole with the flexible modes", "-");
  expect_rel(at(j, "metrics.xi1_kg_m2"), 0.10190621, 1e-9, "xi1 = J_h + rho A l^3/3 + Me l^2", "-");
}

}  // namespace
