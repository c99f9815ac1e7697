// rtmanip analyze on a near_min_time scenario: the digital minimum-time limit
// (src/design/minimum_time.hpp), run as a user would.
//
// Exact solution: the pendulum with g = 0, no damping, m = 1 kg and l = 1 m is the double
// integrator q'' = u (J = 1 kg m^2), which RK4 integrates exactly under a constant input
// (the solution is a polynomial of degree 2). Under a zero-order hold from rest,
//     q_N = T^2 sum_k u_k (N - k - 1/2),   q'_N = T sum_k u_k,
// so ending at rest needs sum u_k = 0, and then q_N = -T^2 sum_k k u_k. With |u_k| <= U the
// largest such q_N is U T^2 floor(N^2 / 4) (+U for the first floor(N/2) samples, -U for the
// last, 0 between when N is odd), and the reachable rest positions form the interval
// [-D(N), D(N)], D(N) = U T^2 floor(N^2/4) (the feasible set is convex and the map linear).
// The limit for a move d is therefore the smallest N with D(N) >= d.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using rtmanip::test::run_cli;

namespace {

std::string double_integrator(double d, double T, double u_max) {
  return "name: double_integrator\n"
         "sample_time_s: " +
         std::to_string(T) +
         "\n"
         "duration_s: 5.0\n"
         "integrator: rk4\n"
         "substeps: 1\n"
         "model: {type: pendulum, mass: 1.0, length: 1.0, damping: 0.0, g: 0.0, theta0: 0.0, "
         "omega0: 0.0}\n"
         "controller: {type: near_min_time, u_max: [" +
         std::to_string(u_max) +
         "]}\n"
         "reference: {type: constant, value: [" +
         std::to_string(d) + "]}\n";
}

/// The smallest N with U T^2 floor(N^2/4) >= d.
int exact_limit(double d, double T, double u_max) {
  int n = 1;
  while (u_max * T * T * static_cast<double>((n * n) / 4) < d) ++n;
  return n;
}

class MinimumTime : public rtmanip::test::TempDirTest<> {
 protected:
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
};

TEST_F(MinimumTime, DoubleIntegratorLimitIsTheClosedForm) {
  const double T = 0.1, U = 1.0;
  // d = 0.5: D(14) = 0.49 < 0.5 <= D(15) = 0.56; d = 0.33: D(11) = 0.30 < 0.33 <= D(12) = 0.36.
  for (const double d : {0.5, 0.33}) {
    const int n_exact = exact_limit(d, T, U);
    const fs::path f = write("di.yaml", double_integrator(d, T, U));
    const auto r = run_cli("analyze '" + f.string() + "' --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto& m = j.at("metrics");
    std::printf(
        "d = %.2f: limit %d samples (closed form %d), residual %.2e, one sooner %.2e, rise time "
        "%.1f ms "
        "(%.3f x the limit), %d evaluations in %d solves\n",
        d, m.at("minimum_time_samples").get<int>(), n_exact,
        m.at("minimum_time_residual").get<double>(),
        m.at("residual_one_sample_sooner").get<double>(), m.at("rise_time_ms").get<double>(),
        m.at("rise_time_to_limit").get<double>(), m.at("optimizer_evaluations").get<int>(),
        m.at("optimizer_solves").get<int>());
    EXPECT_EQ(m.at("minimum_time_samples").get<int>(), n_exact) << "d = " << d;
    EXPECT_NEAR(m.at("minimum_time_s").get<double>(), n_exact * T, 1e-12);
    EXPECT_LE(m.at("minimum_time_residual").get<double>(), 1e-6);
    // One sample sooner no sequence ends at rest at d (D(N - 1) < d): the least residual
    // stays far above the 1e-6 of arrival.
    EXPECT_GT(m.at("residual_one_sample_sooner").get<double>(), 1e-4);
    // The returned sequence, replayed with the closed form above: within the limits, at d, at rest.
    const auto& u = j.at("minimum_time_inputs");
    ASSERT_EQ(static_cast<int>(u.size()), n_exact);
    double q = 0.0, v = 0.0;
    for (int k = 0; k < n_exact; ++k) {
      const double uk = u[static_cast<std::size_t>(k)][0].get<double>();
      EXPECT_LE(std::abs(uk), U * (1.0 + 1e-12)) << k;
      q += T * T * uk * (n_exact - k - 0.5);
      v += T * uk;
    }
    EXPECT_NEAR(q, d, 1e-6);
    EXPECT_NEAR(T * v, 0.0, 1e-6);
  }
}

TEST_F(MinimumTime, MinimumTimePlanArrivesAtTheLimitOnTheDoubleIntegrator) {
  // selection: minimum_time_plan predicts a linear plant exactly, so the closed loop is the
  // minimum-time control: at rest on d after exactly the closed-form N samples.
  const double T = 0.1, U = 1.0, d = 0.5;
  const fs::path f = write("di.yaml", double_integrator(d, T, U));
  const auto r =
      run_cli("analyze '" + f.string() + "' --json --set controller.selection=minimum_time_plan");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& m = j.at("metrics");
  EXPECT_EQ(m.at("minimum_time_samples").get<int>(), exact_limit(d, T, U));
  EXPECT_EQ(m.at("arrival_samples").get<int>(), exact_limit(d, T, U));
  EXPECT_LE(m.at("rise_time_to_limit").get<double>(), 1.0);
  // run reports the plan's work per sample.
  const auto run = run_cli("run '" + f.string() +
                           "' --json --set controller.selection=minimum_time_plan --out '" +
                           (dir_ / "out").string() + "'");
  ASSERT_EQ(run.code, 0) << run.err;
  const auto rj = nlohmann::json::parse(run.out);
  const auto& rm = rj.at("metrics");
  EXPECT_GT(rm.at("plan_steps").get<int>(), 0);
  EXPECT_LE(rm.at("max_lp_solves_per_sample").get<int>(), 9);  // 4 + ceil(log2 32)
  EXPECT_LE(rm.at("max_torque_ratio").get<double>(), 1.0);
}

TEST_F(MinimumTime, BadPlanKeysAreRefusedWithTheirName) {
  const fs::path f = write("di.yaml", double_integrator(0.5, 0.1, 1.0));
  for (const std::string set :
       {"controller.horizon=40", "controller.prediction_substeps=0",
        "controller.effort_weight_exponent=-1", "controller.selection=fastest"}) {
    const auto r = run_cli("run '" + f.string() + "' --set " + set + " --out '" +
                           (dir_ / "bad").string() + "'");
    EXPECT_EQ(r.code, 2) << set << ": " << r.err;
    const std::string key = set.substr(std::string("controller.").size(),
                                       set.find('=') - std::string("controller.").size());
    EXPECT_NE(r.err.find(key), std::string::npos) << set << ": " << r.err;
  }
}

TEST_F(MinimumTime, AnalyzeNeedsANearMinTimeScenario) {
  // analyze on a pendulum scenario with another controller has no experiment to run.
  const auto r = run_cli(
      "analyze '" + (fs::path(RTMANIP_SOURCE_DIR) / "config/pendulum/pd_step.yaml").string() + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("model.type"), std::string::npos) << r.err;
}

}  // namespace
