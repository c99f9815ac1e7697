// The cross-model scenarios of config/combos/, each run through the one runner and checked
// against physics: where the loop must end, what the command must be there, which limits
// must hold.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/io/output.hpp"
#include "runner/registry.hpp"
#include "temp_dir.hpp"

namespace {

using namespace rtmanip;
namespace fs = std::filesystem;

const fs::path kCombos = fs::path(RTMANIP_SOURCE_DIR) / "config" / "combos";

struct ComboRun {
  io::Scenario scenario;  ///< as loaded, overrides applied
  cli::Result result;
  io::Table series;
  /// The number at a dotted path of the scenario (e.g. "controller.kp", "reference.value.0").
  [[nodiscard]] double value(const std::string& path) const {
    const auto v = io::number_at(scenario, path);
    EXPECT_TRUE(v.has_value()) << path;
    return v.value_or(std::numeric_limits<double>::quiet_NaN());
  }
  [[nodiscard]] double last(const std::string& column) const {
    const auto it = std::find(series.columns.begin(), series.columns.end(), column);
    EXPECT_NE(it, series.columns.end()) << column;
    return series.rows.back()[static_cast<std::size_t>(it - series.columns.begin())];
  }
  [[nodiscard]] double max_abs(const std::string& column) const {
    const auto i = static_cast<std::size_t>(
        std::find(series.columns.begin(), series.columns.end(), column) - series.columns.begin());
    double m = 0.0;
    for (const auto& r : series.rows) m = std::max(m, std::abs(r[i]));
    return m;
  }
};

ComboRun run_combo(const std::string& file, const std::vector<io::Override>& sets = {}) {
  const io::Scenario sc = io::load_scenario((kCombos / file).string(), sets);
  auto job = cli::prepare("run", sc, cli::Options{});
  sc.finish();
  const fs::path dir = rtmanip::test::fresh_test_dir();
  io::OutputSet out(dir);
  ComboRun r;
  r.scenario = sc;
  r.result = job->execute(out);
  const auto written = out.commit();
  r.series = io::read_csv(written.at(0));
  fs::remove_all(dir);
  return r;
}

DhArm<3, double> seed003_arm() { return DhArm<3, double>(paper_three_link_params<double>()); }
const Vector<double, 3> kQf(0.0, 0.0, 1.5707963267948966);

TEST(Combos, PidWithGravityCompensationOnTheDhArmSettlesOnTheHoldingTorque) {
  const ComboRun r = run_combo("dh_arm_pid_gravity.yaml");
  const auto& m = r.result.metrics;
  for (const auto& e : m.at("final_error")) EXPECT_LT(std::abs(e.get<double>()), 1e-4);
  // At rest on X_f with exact gravity compensation nothing else loads the joints, so the
  // integrators end at zero and the command is the holding torque g(q_f).
  const Vector<double, 3> g = seed003_arm().gravity(kQf);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(r.last("U" + std::to_string(j + 1) + "_Nm"), g(j), 1e-3 * (1.0 + std::abs(g(j))))
        << j;
    EXPECT_NEAR(r.last("qd" + std::to_string(j + 1) + "_rad_per_s"), 0.0, 1e-4);
  }
  // The paper's limits hold; with limits that bind, they still hold and the arm still settles.
  const double limits[3] = {225.96, 225.96, 112.98};
  for (int j = 0; j < 3; ++j) EXPECT_LE(r.max_abs("U" + std::to_string(j + 1) + "_Nm"), limits[j]);
  const ComboRun tight =
      run_combo("dh_arm_pid_gravity.yaml", {{"controller.u_max", "[80, 80, 40]"}});
  const double tight_limits[3] = {80, 80, 40};
  for (int j = 0; j < 3; ++j)
    EXPECT_LE(tight.max_abs("U" + std::to_string(j + 1) + "_Nm"), tight_limits[j]);
  EXPECT_GT(tight.result.metrics.at("fault_samples").get<long>(), 0);  // saturated samples raised
  for (const auto& e : tight.result.metrics.at("final_error"))
    EXPECT_LT(std::abs(e.get<double>()), 1e-4);
}

TEST(Combos, ModifiedPidPerJointOnTheDhArmIntegratesGravity) {
  const ComboRun r = run_combo("dh_arm_modified_pid.yaml");
  for (const auto& e : r.result.metrics.at("final_error"))
    EXPECT_LT(std::abs(e.get<double>()), 1e-4);
  // No model feed-forward: at rest the integrators alone hold the arm, u = g(q_f).
  const Vector<double, 3> g = seed003_arm().gravity(kQf);
  for (int j = 0; j < 3; ++j)
    EXPECT_NEAR(r.last("U" + std::to_string(j + 1) + "_Nm"), g(j), 1e-3 * (1.0 + std::abs(g(j))))
        << j;
  EXPECT_LE(r.max_abs("U1_Nm"), 225.96);
  EXPECT_LE(r.max_abs("U3_Nm"), 112.98);
}

TEST(Combos, NearMinTimeOnThePendulumRidesItsTorqueLimitAndStopsAtTheTarget) {
  const ComboRun r = run_combo("pendulum_near_min_time.yaml");
  const auto& m = r.result.metrics;
  EXPECT_LT(m.at("final_state_error").get<double>(), 1e-9);  // X_f = [1 rad, 0], at rest
  EXPECT_LE(r.max_abs("torque_Nm"), 6.0 * (1.0 + 1e-12));
  EXPECT_GT(r.max_abs("torque_Nm"), 6.0 * (1.0 - 1e-6));  // the limit is ridden
  EXPECT_EQ(m.at("saturated_samples").get<long>(), 0);    // never clipped as a last resort
  // Held at the target by m g l sin(1).
  EXPECT_NEAR(r.last("torque_Nm"), 1.0 * 9.81 * 0.5 * std::sin(1.0), 1e-9);
  // Physical bounds on the time to enter the 1 % band (0.99 rad): no torque within the
  // limit accelerates the link faster than u_max / (m l^2) = 24 rad/s^2, so it cannot get
  // there before sqrt(2 * 0.99 / 24) = 0.287 s; and a rest-to-rest move cannot end before
  // sqrt(2 d (a1 + a2) / (a1 a2)) = 0.359 s (a1 = 24 rad/s^2 accelerating, a2 = (u_max +
  // m g l) / (m l^2) = 43.6 rad/s^2 braking, gravity helping). Near-minimum-time: within
  // half as much again of that.
  const double rise = m.at("rise_time_ms").get<double>() / 1e3;
  const double a1 = 6.0 / 0.25, a2 = (6.0 + 9.81 * 0.5) / 0.25;
  EXPECT_GT(rise, std::sqrt(2.0 * 0.99 / a1));
  EXPECT_LT(rise, 1.5 * std::sqrt(2.0 * 1.0 * (a1 + a2) / (a1 * a2)));
}

TEST(Combos, NearMinTimeOnTheLinearizedFlexibleLinkEndsAtItsEquilibrium) {
  const ComboRun r = run_combo("flexible_link_near_min_time.yaml");
  const auto& m = r.result.metrics;
  // X_f is the linearized link's rest state at 45 deg, static deflection included.
  EXPECT_LT(m.at("final_state_error").get<double>(), 1e-9);
  EXPECT_LE(r.max_abs("torque_Nm"), 1.5 * (1.0 + 1e-12));
  EXPECT_NEAR(r.last("torque_Nm"), r.result.metrics.at("holding_torque_Nm").get<double>(), 1e-9);
}

TEST(Combos, ModifiedPidOnThePendulumRemovesTheStaticErrorByIntegralAction) {
  const ComboRun r = run_combo("pendulum_modified_pid.yaml");
  // The plant and the gains as the run read them (the scenario's values, overrides applied).
  const double m = r.value("model.mass"), l = r.value("model.length"), c = r.value("model.damping"),
               g = r.value("model.g"), target = r.value("reference.value.0");
  const double kp = r.value("controller.kp"), ki = r.value("controller.ki"),
               kd = r.value("controller.kd");
  EXPECT_LT(std::abs(r.result.metrics.at("final_error")[0].get<double>()), 1e-6);
  // At rest the integrator alone supplies the holding torque m g l sin(theta*).
  EXPECT_NEAR(r.last("torque_Nm"), m * g * l * std::sin(target), 1e-5);
  // The rigid closed loop m l^2 s^3 + (Kd + c) s^2 + (Kp + m g l cos theta*) s + Ki is
  // stable (Routh: a3 = m l^2 > 0, the others > 0 and a2 a1 > a3 a0), consistent with the
  // decay seen.
  const double a3 = m * l * l, a2 = kd + c, a1 = kp + m * g * l * std::cos(target), a0 = ki;
  EXPECT_GT(a2, 0.0);
  EXPECT_GT(a1, 0.0);
  EXPECT_GT(a0, 0.0);
  EXPECT_GT(a2 * a1, a3 * a0);
}

}  // namespace
