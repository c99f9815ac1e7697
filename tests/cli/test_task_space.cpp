// Task-space control through the command line, as a user runs it: the cartesian_impedance
// entry with Cartesian references (cartesian_path, cartesian_hold) and a named task frame.
//   - The task frame's pose at the start is Pinocchio's tip placement of the published
//     Panda (tests/data/real_robots/reference.json), so the run's task columns are the tool's.
//   - Without a reference the arm is held where it starts: the law's gravity term is the
//     model's own, so q stays at q0 to round-off (no drift over 1 s).
//   - The reference columns follow the minimum-jerk line, checked at fractions of the
//     segment against s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 by hand.
//   - A held pose 3 cm and 0.1 rad away is reached: on the exact model the closed loop is
//     Lambda e'' + D e' + K e = 0 in the task (plus the damped posture), so the error decays
//     to round-off in 3 s (time constants of tens of ms).
//   - reference.frame names a link: the task columns are that link's origin, as the
//     library's forward kinematics places it.
//   - Bad input: a frame that is no link, a Cartesian reference under a joint-space law, a
//     via-pose without a duration, the law on a model without a task frame: exit 2 at the
//     key, and no outputs.
//   - Force control (the force entry): the Panda presses 10 N on a table (the switch where
//     it first presses 1 N, the ramp, no steady error, friction mu f_n sliding); refused
//     without a contact environment or a plane to press on, and at its bad keys.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "slurp.hpp"
#include "temp_dir.hpp"
#include "rtmanip/io/urdf.hpp"
#include "rtmanip/models/serial_arm.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using rtmanip::test::CliRun;
using rtmanip::test::run_cli;

const fs::path kData = fs::path(RTMANIP_SOURCE_DIR) / "tests/data/real_robots";

/// A run's time series: its columns by name.
struct Series {
  std::map<std::string, std::vector<double>> col;
  [[nodiscard]] const std::vector<double>& operator[](const std::string& name) const {
    return col.at(name);
  }
  [[nodiscard]] std::size_t rows() const { return col.begin()->second.size(); }
};

Series read_series(const fs::path& csv) {
  std::istringstream in(rtmanip::test::slurp(csv));
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::istringstream h(line); std::getline(h, cell, ',');) names.push_back(cell);
  Series s;
  while (std::getline(in, line)) {
    std::istringstream r(line);
    for (std::size_t k = 0; std::getline(r, cell, ','); ++k)
      s.col[names.at(k)].push_back(std::stod(cell));
  }
  return s;
}

/// The samples k in [k0, k1) where the tool slides along +y faster than 2 cm/s (20 slip
/// velocities): there friction opposes it with mu f_n |v_t| / sqrt(|v_t|^2 + v_s^2), within
/// 0.2 % of mu = 0.3 (checked), and `also(k)` checks what the caller adds. Returns their count.
template <class F>
int samples_sliding_against_friction(const Series& s, std::size_t k0, std::size_t k1, F also) {
  int sliding = 0;
  for (std::size_t k = k0; k < k1; ++k) {
    const double vy = (s["task_y_m"][k + 1] - s["task_y_m"][k - 1]) / 0.002;
    if (vy < 0.02) continue;
    ++sliding;
    const double ft = std::hypot(s["contact_fx_n"][k], s["contact_fy_n"][k]);
    EXPECT_NEAR(ft / s["contact_normal_force_n"][k], 0.3, 0.3 * 2e-3) << "t = " << s["t_s"][k];
    also(k);
  }
  return sliding;
}

json panda_state() {
  std::ifstream f(kData / "reference.json");
  return json::parse(f).at("arms").at("panda").at("states").at(0);
}

class TaskSpaceCli : public rtmanip::test::TempDirTest<> {
 protected:
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  /// The published Panda (tip panda_link8) at the fixture's first state, at rest, under
  /// Cartesian impedance; `reference` the scenario's reference: block (may be empty).
  [[nodiscard]] std::string panda(const std::string& reference, double duration,
                                  const std::string& frame_gains = "") const {
    return "name: panda_task\n"
           "sample_time_s: 0.001\n"
           "duration_s: " +
           std::to_string(duration) +
           "\n"
           "integrator: rk4\n"
           "model:\n"
           "  type: serial_arm\n"
           "  urdf: " +
           (kData / "panda/panda.urdf").string() +
           "\n"
           "  tip: panda_link8\n"
           "  gravity_m_s2: [0, 0, -9.80665]\n"
           "  initial_q: " +
           panda_state().at("q").dump() +
           "\n"
           "controller:\n"
           "  type: cartesian_impedance\n"
           "  stiffness: [2000, 2000, 2000, 100, 100, 100]\n"
           "  nullspace_damping: 2.0\n" +
           frame_gains + reference;
  }
  [[nodiscard]] bool has_outputs() const {
    return fs::exists(dir_ / "out") && !fs::is_empty(dir_ / "out");
  }
  /// Runs a scenario's text (task.yaml).
  CliRun run(const std::string& scenario_text) {
    return run_cli("run '" + write("task.yaml", scenario_text).string() + "' --json --out out",
                   dir_);
  }
  /// Runs panda(reference, duration).
  CliRun run(const std::string& reference, double duration) {
    return run(panda(reference, duration));
  }
  [[nodiscard]] Series series() const {
    return read_series(dir_ / "out" / "panda_task_timeseries.csv");
  }
};

TEST_F(TaskSpaceCli, TheTaskFrameStartsAtPinocchiosToolPlacement) {
  const CliRun r = run("", 0.01);
  ASSERT_EQ(r.code, 0) << r.err;
  const Series s = series();
  const json tip = panda_state().at("tip_p");
  const char* axes[] = {"task_x_m", "task_y_m", "task_z_m"};
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(s[axes[i]].front(), tip[static_cast<std::size_t>(i)].get<double>(), 1e-12)
        << axes[i];
}

TEST_F(TaskSpaceCli, WithoutAReferenceTheArmIsHeldWhereItStarts) {
  const CliRun r = run("", 1.0);
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(r.out).at("metrics");
  EXPECT_LT(m.at("max_position_error_m").get<double>(), 1e-9) << m.dump();
  EXPECT_LT(m.at("max_orientation_error_rad").get<double>(), 1e-9) << m.dump();
  EXPECT_EQ(m.at("singular_samples").get<long>(), 0);
  const Series s = series();
  const json q0 = panda_state().at("q");
  for (std::size_t j = 0; j < 7; ++j) {
    const std::vector<double>& q = s["panda_joint" + std::to_string(j + 1) + "_rad"];
    double worst = 0.0;
    for (double v : q) worst = std::max(worst, std::abs(v - q0[j].get<double>()));
    EXPECT_LT(worst, 1e-9) << "joint " << j + 1;
  }
}

TEST_F(TaskSpaceCli, ThePathsReferenceIsTheMinimumJerkLine) {
  // From the start pose, 0.1 m along y in 1 s from t = 0.2 s, the orientation kept.
  const json tip = panda_state().at("tip_p");
  const double x0 = tip[0].get<double>(), y0 = tip[1].get<double>(), z0 = tip[2].get<double>();
  std::ostringstream ref;
  ref.precision(17);
  ref << "reference:\n  type: cartesian_path\n  at_s: 0.2\n  waypoints:\n"
      << "    - {xyz_m: [" << x0 << ", " << y0 + 0.1 << ", " << z0 << "], duration_s: 1.0}\n";
  const CliRun r = run(ref.str(), 1.5);
  ASSERT_EQ(r.code, 0) << r.err;
  const Series s = series();
  auto at = [&](const std::string& c, double t) {
    const auto k = static_cast<std::size_t>(std::lround(t / 0.001));
    EXPECT_NEAR(s["t_s"][k], t, 1e-12);
    return s[c][k];
  };
  auto profile = [](double tau) { return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau); };
  for (double tau : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const double t = 0.2 + tau;
    EXPECT_NEAR(at("task_y_ref_m", t), y0 + 0.1 * profile(tau), 1e-12) << tau;
    EXPECT_NEAR(at("task_x_ref_m", t), x0, 1e-12) << tau;
    EXPECT_NEAR(at("task_z_ref_m", t), z0, 1e-12) << tau;
  }
  EXPECT_NEAR(at("task_y_ref_m", 0.1), y0, 1e-12);  // held before at_s
  // The error column is the distance between the two positions.
  for (std::size_t k = 0; k < s.rows(); k += 97) {
    const double dx = s["task_x_ref_m"][k] - s["task_x_m"][k];
    const double dy = s["task_y_ref_m"][k] - s["task_y_m"][k];
    const double dz = s["task_z_ref_m"][k] - s["task_z_m"][k];
    EXPECT_NEAR(s["task_position_error_m"][k], std::sqrt(dx * dx + dy * dy + dz * dz), 1e-12);
  }
}

TEST_F(TaskSpaceCli, AHeldPoseAwayIsReached) {
  const json st = panda_state();
  const json tip = st.at("tip_p");
  // 3 cm away in x and z, the tool turned by 0.1 rad about the base's z axis:
  // R_d = Rz(0.1) R_0, given as URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).
  Eigen::Matrix3d r0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r0(i, j) = st.at("tip_R")[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  const Eigen::Matrix3d rd =
      Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r0;
  const double roll = std::atan2(rd(2, 1), rd(2, 2)), pitch = -std::asin(rd(2, 0)),
               yaw = std::atan2(rd(1, 0), rd(0, 0));
  std::ostringstream ref;
  ref.precision(17);
  ref << "reference:\n  type: cartesian_hold\n  pose: {xyz_m: [" << tip[0].get<double>() + 0.03
      << ", " << tip[1].get<double>() << ", " << tip[2].get<double>() - 0.03 << "], rpy_rad: ["
      << roll << ", " << pitch << ", " << yaw << "]}\n";
  const CliRun r = run(ref.str(), 3.0);
  ASSERT_EQ(r.code, 0) << r.err;
  const Series s = series();
  EXPECT_NEAR(s["task_position_error_m"].front(), 0.03 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s["task_orientation_error_rad"].front(), 0.1, 1e-12);
  const json m = json::parse(r.out).at("metrics");
  EXPECT_LT(m.at("final_position_error_m").get<double>(), 1e-9) << m.dump();
  EXPECT_LT(m.at("final_orientation_error_rad").get<double>(), 1e-9) << m.dump();
}

TEST_F(TaskSpaceCli, AFrameNamesALinkOrigin) {
  const CliRun r = run("reference: {type: cartesian_hold, frame: panda_link4}\n", 0.01);
  ASSERT_EQ(r.code, 0) << r.err;
  const Series s = series();
  // The library's placement of panda_link4 (the fourth moving body) at q0.
  rtmanip::io::UrdfOptions opt;
  opt.tip_link = "panda_link8";
  opt.gravity = Eigen::Vector3d(0, 0, -9.80665);
  const auto model =
      rtmanip::make_serial_arm_model<7>(rtmanip::io::load_urdf(kData / "panda/panda.urdf", opt));
  ASSERT_TRUE(model.ok) << model.error;
  rtmanip::SerialArmData<7, double> d;
  rtmanip::Vector<double, 7> q;
  const json q0 = panda_state().at("q");
  for (int j = 0; j < 7; ++j) q(j) = q0[static_cast<std::size_t>(j)].get<double>();
  rtmanip::forward_kinematics(model.model, d, q);
  EXPECT_NEAR(s["task_x_m"].front(), d.link_frames[3].p(0), 1e-12);
  EXPECT_NEAR(s["task_y_m"].front(), d.link_frames[3].p(1), 1e-12);
  EXPECT_NEAR(s["task_z_m"].front(), d.link_frames[3].p(2), 1e-12);
  // ... and not the tool's.
  EXPECT_GT(std::abs(s["task_z_m"].front() - panda_state().at("tip_p")[2].get<double>()), 0.05);
}

// ---- contact ----------------------------------------------------------------------------

TEST_F(TaskSpaceCli, ThePandaPressesWithTheSeriesSpringsForceAndSlidesAgainstFriction) {
  const std::string sc =
      std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/panda_press_impedance.yaml";
  const CliRun r = run_cli("run '" + sc + "' --json --out out", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(r.out).at("metrics");
  const Series s = read_series(dir_ / "out" / "panda_press_impedance_timeseries.csv");
  auto row = [&](double t) { return static_cast<std::size_t>(std::lround(t / 0.001)); };
  EXPECT_EQ(s["in_contact"][0], 0.0);  // it starts above the table
  // Pressing, at rest at the end of the hold (1.2 to 2.2 s): two springs in series along z,
  // K_z k_w / (K_z + k_w) delta_d with the scenario's K_z = 500 N/m, k_w = 5e4 N/m and the
  // target 2 cm below the surface.
  const double expect = 500.0 * 5e4 / (500.0 + 5e4) * 0.02;
  EXPECT_NEAR(s["contact_normal_force_n"][row(2.19)], expect, 1e-6 * expect);
  EXPECT_NEAR(s["contact_penetration_m"][row(2.19)], expect / 5e4, 1e-6 * expect / 5e4);
  // Sliding (2.2 to 4.2 s along +y): where the tool moves faster than 2 cm/s (20 slip
  // velocities), friction opposes it with mu f_n |v_t| / sqrt(|v_t|^2 + v_s^2), within 0.2 %
  // of mu = 0.3 there.
  const int sliding = samples_sliding_against_friction(
      s, row(2.3), row(4.1), [&](std::size_t k) { EXPECT_LT(s["contact_fy_n"][k], 0.0); });
  EXPECT_GT(sliding, 1000);
  EXPECT_GT(m.at("time_in_contact_s").get<double>(), 4.0);
  EXPECT_GE(m.at("max_contact_force_n").get<double>(), expect);
}

// ---- operational_space -----------------------------------------------------------------

TEST_F(TaskSpaceCli, TheUr5LinePastANearSingularPoseStaysBoundedOnlyWithTheDamping) {
  const std::string sc =
      std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/ur5_line_operational_space.yaml";
  const CliRun r = run_cli("run '" + sc + "' --json --out out", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(r.out).at("metrics");
  // The damping engaged on the way, and the torques stayed within the UR5's effort limits
  // (150 N m on the first three joints, 28 on the wrist) without any u_max; the tool ends on
  // the line's end.
  EXPECT_GT(m.at("singular_samples").get<long>(), 0);
  EXPECT_LT(m.at("final_position_error_m").get<double>(), 1e-6) << m.dump();
  const Series s = read_series(dir_ / "out" / "ur5_line_operational_space_timeseries.csv");
  const char* joints[] = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                          "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};
  const double limit[] = {150, 150, 150, 28, 28, 28};
  for (int j = 0; j < 6; ++j) {
    double worst = 0;
    for (double u : s[std::string(joints[j]) + "_tau_Nm"]) worst = std::max(worst, std::abs(u));
    EXPECT_LT(worst, limit[j]) << joints[j];
  }
  double flagged = 0;
  for (double v : s["task_singular"]) flagged += v;
  EXPECT_EQ(static_cast<long>(flagged), m.at("singular_samples").get<long>());
  // With the damping engaging only where kappa is below 1e-3, the task inertia grows too
  // large near the singular pose and the loop diverges (exit 4).
  const CliRun undamped =
      run_cli("run '" + sc + "' --out out2 --set controller.singular_threshold=1e-3", dir_);
  EXPECT_EQ(undamped.code, 4) << undamped.err;
}

// ---- rtmanip ik ---------------------------------------------------------------------------

/// URDF roll, pitch, yaw of a rotation (R = Rz(yaw) Ry(pitch) Rx(roll)), away from pitch = +-pi/2.
std::string pose_option(const json& state) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r(i, j) = state.at("tip_R")[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  const json& p = state.at("tip_p");
  std::ostringstream o;
  o.precision(17);
  o << p[0].get<double>() << "," << p[1].get<double>() << "," << p[2].get<double>() << ","
    << std::atan2(r(2, 1), r(2, 2)) << "," << -std::asin(r(2, 0)) << ","
    << std::atan2(r(1, 0), r(0, 0));
  return o.str();
}

TEST_F(TaskSpaceCli, IkFromANearbySeedFindsPinocchiosJointAnglesOfTheUr5) {
  // The published UR5 (tool0), Pinocchio's tool placement at the fixture's first state; the
  // seed 0.03 rad off on every joint. A 6-joint arm has isolated solutions: the one next to
  // the seed is the fixture's q.
  std::ifstream f(kData / "reference.json");
  const json state = json::parse(f).at("arms").at("ur5").at("states").at(0);
  json seed = state.at("q");
  for (std::size_t j = 0; j < 6; ++j) seed[j] = seed[j].get<double>() + (j % 2 == 0 ? 0.03 : -0.03);
  const fs::path sc = write(
      "ur5.yaml",
      "name: ur5_ik\nsample_time_s: 0.001\nduration_s: 0.01\nmodel:\n  type: serial_arm\n  urdf: " +
          (kData / "ur5/ur5_robot.urdf").string() + "\n  tip: tool0\n  initial_q: " + seed.dump() +
          "\ncontroller: {type: none}\n");
  // Both solvers: the Levenberg-Marquardt (the default) and SLSQP with the limits as bounds.
  for (const std::string solver : {"", " --solver lm", " --solver slsqp"}) {
    const CliRun r =
        run_cli("ik '" + sc.string() + "' --pose " + pose_option(state) + " --json" + solver, dir_);
    ASSERT_EQ(r.code, 0) << solver << r.err << r.out;
    const json j = json::parse(r.out);
    EXPECT_EQ(j.at("solver"), solver.find("slsqp") != std::string::npos ? "slsqp" : "lm");
    EXPECT_EQ(j.at("status"), "converged");
    EXPECT_LT(j.at("residual").get<double>(), 1e-10);
    for (std::size_t i = 0; i < 6; ++i)
      EXPECT_NEAR(j.at("q")[i].get<double>(), state.at("q")[i].get<double>(), 1e-8)
          << solver << " " << i;
    EXPECT_LE(j.at("iterations").get<int>(), 100);
  }
  const CliRun bad =
      run_cli("ik '" + sc.string() + "' --pose " + pose_option(state) + " --solver newton", dir_);
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--solver"), std::string::npos) << bad.err;
}

TEST_F(TaskSpaceCli, IkOfAnUnreachablePoseExitsThreeWithTheClosestPose) {
  const fs::path sc = write("p.yaml", panda("", 0.01));
  const CliRun r =
      run_cli("ik '" + sc.string() + "' --pose 2,0,0.5,0,0,0 --position-only --json", dir_);
  EXPECT_EQ(r.code, 3) << r.err << r.out;
  EXPECT_NE(r.err.find("inverse_kinematics"), std::string::npos) << r.err;
  const json j = json::parse(r.out);
  EXPECT_FALSE(j.at("converged").get<bool>());
  // The Panda reaches under 1.2 m from the base: the closest pose is over 0.8 m short.
  EXPECT_GT(j.at("position_error_m").get<double>(), 0.8);
  for (const auto& q : j.at("q")) EXPECT_TRUE(std::isfinite(q.get<double>()));
  // Bad options: a frame that is no link, a pose of five numbers.
  const CliRun frame =
      run_cli("ik '" + sc.string() + "' --pose 0.3,0,0.5,0,0,0 --frame hand", dir_);
  EXPECT_EQ(frame.code, 2) << frame.err;
  EXPECT_NE(frame.err.find("--frame"), std::string::npos) << frame.err;
  EXPECT_NE(frame.err.find("no link 'hand'"), std::string::npos) << frame.err;
  const CliRun five = run_cli("ik '" + sc.string() + "' --pose 0.3,0,0.5,0,0", dir_);
  EXPECT_EQ(five.code, 2) << five.err;
  EXPECT_NE(five.err.find("--pose"), std::string::npos) << five.err;
}

void expect_refused(const CliRun& r, const std::string& key, const std::string& what) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("task.yaml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
}

TEST_F(TaskSpaceCli, BadInputIsRefusedAtItsKey) {
  expect_refused(run("reference: {type: cartesian_hold, frame: panda_elbow}\n", 0.01),
                 "reference.frame", "no link 'panda_elbow'");
  EXPECT_FALSE(has_outputs());
  std::string joint_law = panda("reference: {type: cartesian_hold}\n", 0.01);
  joint_law.replace(joint_law.find("type: cartesian_impedance"),
                    std::string("type: cartesian_impedance").size(), "type: pd");
  expect_refused(run(joint_law), "reference.type", "needs a task-space controller");
  expect_refused(run("reference:\n  type: cartesian_path\n  waypoints:\n"
                     "    - {xyz_m: [0.3, 0, 0.5]}\n",
                     0.01),
                 "reference.waypoints[0].duration_s", "missing required key");
  expect_refused(run("reference:\n  type: cartesian_path\n  waypoints:\n"
                     "    - {xyz_m: [0.3, 0, 0.5], duration_s: 0}\n",
                     0.01),
                 "duration_s", "> 0");
  expect_refused(run("reference: {type: cartesian_path, waypoints: []}\n", 0.01),
                 "reference.waypoints", "via-poses");
  EXPECT_FALSE(has_outputs());
  // model.contact: a zero normal, a point on no link, a plane without its stiffness.
  auto with_contact = [&](const std::string& block) {
    std::string t = panda("", 0.01);
    t.replace(t.find("  tip: panda_link8\n"), std::string("  tip: panda_link8\n").size(),
              "  tip: panda_link8\n  contact:\n" + block);
    return t;
  };
  expect_refused(run(with_contact("    planes: [{point_m: [0, 0, 0], normal: [0, 0, 0], "
                                  "stiffness_n_m: 1e4}]\n")),
                 "model.contact.planes[0].normal", "non-zero");
  expect_refused(run(with_contact("    planes: [{point_m: [0, 0, 0], normal: [0, 0, 1], "
                                  "stiffness_n_m: 1e4}]\n    points: [{link: hand}]\n")),
                 "model.contact.points[0].link", "no link 'hand'");
  expect_refused(run(with_contact("    planes: [{point_m: [0, 0, 0], normal: [0, 0, 1]}]\n")),
                 "model.contact.planes[0].stiffness_n_m", "missing required key");
  EXPECT_FALSE(has_outputs());
  const CliRun pendulum =
      run("name: p\nsample_time_s: 0.001\nduration_s: 0.01\n"
          "model: {type: pendulum, mass: 1.0, length: 0.5}\n"
          "controller: {type: cartesian_impedance, stiffness: [1, 1, 1, 1, 1, 1]}\n");
  expect_refused(pendulum, "controller.type", "needs a task frame");
}

// ---- resolved_rate ------------------------------------------------------------------------

/// The Panda under resolved-rate control and its joint servo (PD, gravity compensation by
/// default) in place of the impedance law of panda(), with `keys` added to its block. The
/// servo's gains put a double pole of each joint at -20 rad/s for its diagonal inertia at
/// the start, Pinocchio's M_ii of the fixture: Kp = M_ii w^2, Kd = 2 M_ii w.
std::string resolved_rate(std::string scenario, const std::string& keys) {
  const json M = panda_state().at("M");
  std::ostringstream kp, kd;
  kp.precision(17);
  kd.precision(17);
  for (std::size_t i = 0; i < 7; ++i) {
    const double m = M[i][i].get<double>(), w = 20.0;
    kp << (i ? ", " : "") << m * w * w;
    kd << (i ? ", " : "") << 2.0 * m * w;
  }
  const std::string law =
      "  type: cartesian_impedance\n  stiffness: [2000, 2000, 2000, 100, 100, 100]\n"
      "  nullspace_damping: 2.0\n";
  scenario.replace(
      scenario.find(law), law.size(),
      "  type: resolved_rate\n  kp: [" + kp.str() + "]\n  kd: [" + kd.str() + "]\n" + keys);
  return scenario;
}

TEST_F(TaskSpaceCli, ResolvedRateAndItsServoReachAHeldPoseAndDrawTheSquare) {
  // A held pose 3 cm away: the commanded pose error decays as exp(-10 t) (e' = -K e), and
  // the servo's PD with the model's own gravity has no steady error, its joints' modes
  // about -20 rad/s, so in 3 s the tool is on the target to round-off (e^-30 of 4 cm).
  const json tip = panda_state().at("tip_p");
  std::ostringstream ref;
  ref.precision(17);
  ref << "reference:\n  type: cartesian_hold\n  pose: {xyz_m: [" << tip[0].get<double>() + 0.03
      << ", " << tip[1].get<double>() << ", " << tip[2].get<double>() - 0.03 << "]}\n";
  const CliRun r = run(resolved_rate(panda(ref.str(), 3.0), "  gain: 10.0\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(series()["task_position_error_m"].front(), 0.03 * std::sqrt(2.0), 1e-12);
  const json m = json::parse(r.out).at("metrics");
  EXPECT_LT(m.at("final_position_error_m").get<double>(), 1e-9) << m.dump();
  EXPECT_LT(m.at("final_orientation_error_rad").get<double>(), 1e-9) << m.dump();
  EXPECT_EQ(m.at("singular_samples").get<long>(), 0);
  // The shipped square: the tool ends at rest on its last corner (1.25 s after the path,
  // exp(-20 x 1.25) of the lag left), the torques within the effort limits.
  const std::string sc =
      (fs::path(RTMANIP_SOURCE_DIR) / "config/serial_arm/panda_square_resolved_rate.yaml").string();
  const CliRun square = run_cli("run '" + sc + "' --json --out out", dir_);
  ASSERT_EQ(square.code, 0) << square.err;
  const json ms = json::parse(square.out).at("metrics");
  EXPECT_LT(ms.at("final_position_error_m").get<double>(), 1e-6) << ms.dump();
  EXPECT_LE(ms.at("max_abs_command").get<double>(), 87.0);
  EXPECT_EQ(ms.at("singular_samples").get<long>(), 0);
}

TEST_F(TaskSpaceCli, ResolvedRateIsRefusedAtItsBadKeys) {
  const std::string hold = "reference: {type: cartesian_hold}\n";
  expect_refused(run(resolved_rate(panda(hold, 0.01), "")), "controller.gain", "is required");
  expect_refused(run(resolved_rate(panda(hold, 0.01), "  gain: 2000\n")), "controller.gain",
                 "must be < 2");
  expect_refused(run(resolved_rate(panda(hold, 0.01), "  gain: 10\n  dls_damping: -1\n")),
                 "controller.dls_damping", ">= 0");
  expect_refused(run(resolved_rate(panda(hold, 0.01), "  gain: 10\n  velocity_limit: -1\n")),
                 "controller.velocity_limit", ">= 0");
  expect_refused(run(resolved_rate(panda(hold, 0.01), "  gain: 10\n  ki: -1\n")), "controller.ki",
                 ">= 0");
  EXPECT_FALSE(has_outputs());
}

// ---- force -------------------------------------------------------------------------------

TEST_F(TaskSpaceCli, ThePandaPressesTenNewtonsUnderForceControlAndSlidesAgainstFriction) {
  const std::string sc =
      std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/panda_press_force.yaml";
  const CliRun r = run_cli("run '" + sc + "' --json --out out", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(r.out).at("metrics");
  const Series s = read_series(dir_ / "out" / "panda_press_force_timeseries.csv");
  auto row = [&](double t) { return static_cast<std::size_t>(std::lround(t / 0.001)); };
  // Above the table under impedance; the switch where the tool first presses with 1 N.
  EXPECT_EQ(s["in_contact"][0], 0.0);
  EXPECT_EQ(s["force_control"][0], 0.0);
  const double at = m.at("force_control_at_s").get<double>();
  ASSERT_GT(at, 1.2);
  const std::size_t k0 = row(at);
  EXPECT_EQ(s["force_control"][k0], 1.0);
  EXPECT_EQ(s["force_control"][k0 - 1], 0.0);
  EXPECT_LT(s["force_applied_n"][k0 - 1], 1.0);
  EXPECT_GE(s["force_applied_n"][k0], 1.0);
  // The sensor's force along -z is the table's normal force (one point, one plane).
  for (const double t : {2.0, 3.0, 4.0, 6.0})
    EXPECT_NEAR(s["force_applied_n"][row(t)], s["contact_fz_n"][row(t)],
                1e-9 * s["contact_fz_n"][row(t)]);
  // The ramp: f_r from the law's command along -z at the switch to 10 N over 0.3 s, then
  // 10 N.
  const double from = s["force_ref_n"][k0];
  EXPECT_NEAR(s["force_ref_n"][k0 + 150], from + (10.0 - from) * 0.5, 1e-9);
  EXPECT_EQ(s["force_ref_n"][k0 + 310], 10.0);
  // At rest pressing (the end of the hold, 3.2 s) and at the end: 10 N, not the springs in
  // series' 9.90 N of panda_press_impedance.yaml (the decay is exp(-k_i t), k_i = 20/s).
  // At the end the tool still creeps along y (the regularised friction, below), which
  // stirs the force at the 1e-5 N level.
  EXPECT_NEAR(s["contact_normal_force_n"][row(3.19)], 10.0, 1e-3);
  EXPECT_NEAR(s["contact_normal_force_n"].back(), 10.0, 1e-4);
  EXPECT_LT(m.at("final_force_error_n").get<double>(), 1e-4);
  // Sliding 10 cm along +y (3.2 to 5.2 s): friction drags at mu f_n where the tool moves
  // faster than 2 cm/s, and the force stays near its reference.
  const int sliding = samples_sliding_against_friction(s, row(3.3), row(5.1), [&](std::size_t k) {
    EXPECT_NEAR(s["contact_normal_force_n"][k], 10.0, 0.5) << "t = " << s["t_s"][k];
  });
  EXPECT_GT(sliding, 1000);
  // At rest friction holds at most mu f_n against the impedance's K_y = 2000 N/m: the tool
  // ends within 3 N / 2000 N/m = 1.5 mm behind its target, and not past it.
  EXPECT_LT(s["task_y_m"].back(), 0.10);
  EXPECT_GT(s["task_y_m"].back(), 0.10 - 0.3 * 10.0 / 2000.0);
  EXPECT_GT(m.at("time_in_contact_s").get<double>(), 3.0);
  EXPECT_LT(m.at("force_error_rms_n").get<double>(), m.at("max_force_error_n").get<double>());
}

TEST_F(TaskSpaceCli, ForceControlIsRefusedWithoutSomethingToPressOn) {
  const std::string table =
      "  contact:\n    planes: [{point_m: [0, 0, 0.3], normal: [0, 0, 1], "
      "stiffness_n_m: 1e4}]\n";
  auto scenario = [&](const std::string& contact, const std::string& gains) {
    std::string t = panda("", 0.01);
    t.replace(t.find("  tip: panda_link8\n"), std::string("  tip: panda_link8\n").size(),
              "  tip: panda_link8\n" + contact);
    t.replace(t.find("  type: cartesian_impedance\n"),
              std::string("  type: cartesian_impedance\n").size(), "  type: force\n" + gains);
    return t;
  };
  expect_refused(run(scenario("", "  force_n: 5\n")), "controller.type",
                 "needs a contact environment");
  expect_refused(run(scenario(table, "  force_n: 5\n  force_direction: [1, 0, 0]\n")),
                 "controller.force_direction", "no contact plane can push back");
  expect_refused(run(scenario(table, "  force_n: 5\n  force_direction: [0, 0, 0]\n")),
                 "controller.force_direction", "non-zero");
  expect_refused(run(scenario(table, "")), "controller.force_n", "missing required key");
  expect_refused(run(scenario(table, "  force_n: 5\n  contact_force_n: 0\n")),
                 "controller.contact_force_n", "> 0");
  expect_refused(run(scenario(table, "  force_n: 5\n  force_frame: world\n")),
                 "controller.force_frame", "base");
  EXPECT_FALSE(has_outputs());
  // A direction in the tool's axes is checked at the start pose (Pinocchio's tip rotation
  // R_0 of the fixture): R_0^T (0, 0, -1) presses down on the table, R_0^T (1, 0, 0) along it.
  const json R0 = panda_state().at("tip_R");
  auto tool_axes = [&](double x, double y, double z) {
    std::ostringstream o;
    o.precision(17);
    o << "  force_direction: [";
    for (std::size_t i = 0; i < 3; ++i)
      o << (i ? ", " : "")
        << R0[0][i].get<double>() * x + R0[1][i].get<double>() * y + R0[2][i].get<double>() * z;
    o << "]\n";
    return o.str();
  };
  expect_refused(run(scenario(table, "  force_n: 5\n  force_frame: tool\n" + tool_axes(1, 0, 0))),
                 "controller.force_direction", "no contact plane can push back");
  const CliRun ok =
      run(scenario(table, "  force_n: 5\n  force_frame: tool\n" + tool_axes(0, 0, -1)));
  EXPECT_EQ(ok.code, 0) << ok.err;
}

}  // namespace
