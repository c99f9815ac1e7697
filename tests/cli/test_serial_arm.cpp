// The serial_arm model entry through the command line, as a user runs it: URDF refusals
// (exit 2, the scenario's file:line:key with the URDF's own file, element and reason, no
// output), `rtmanip dynamics --json` against the library, and the seed 003 arm built from
// DH rows on SerialArmPlant<3> against the dh_arm entry (Table 3 rise times).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "temp_dir.hpp"
#include "rtmanip/models/serial_arm_description.hpp"
#include "rtmanip/reference/scenario.hpp"
#include "rtmanip/reference/urdf.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using rtmanip::test::CliRun;
using rtmanip::test::run_cli;

class SerialArmCli : public rtmanip::test::TempDirTest<> {
 protected:
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  [[nodiscard]] bool has_outputs() const { return fs::exists(dir_ / "out") && !fs::is_empty(dir_ / "out"); }
};

std::string config(const std::string& file) {
  return std::string(RTMANIP_SOURCE_DIR) + "/config/" + file;
}

// ---- URDF refusals ------------------------------------------------------------------------

const char* kInertial =
    "<inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"1\"/>"
    "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.015\"/></inertial>";

std::string urdf_link(const std::string& name, const std::string& inertial = kInertial) {
  return "<link name=\"" + name + "\">" + inertial + "</link>\n";
}
std::string urdf_joint(const std::string& name, const std::string& type, const std::string& parent,
                       const std::string& child, const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" +
         child + "\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" "
         "velocity=\"2\"/>" + extra + "</joint>\n";
}
std::string urdf_robot(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"bad_arm\">\n" + body + "</robot>\n";
}

// The scenario that loads arm.urdf; line 4 is the urdf: key.
const std::string kUrdfScenario =
    "name: bad_urdf\n"            // 1
    "model:\n"                    // 2
    "  type: serial_arm\n"        // 3
    "  urdf: arm.urdf\n"          // 4
    "controller: {type: none}\n"  // 5
    "duration_s: 0.01\n"          // 6
    "sample_time_s: 0.001\n";     // 7

struct Refusal {
  std::string what, body, element, reason;
};

TEST_F(SerialArmCli, UrdfRefusalsAreBadInputNamingScenarioKeyAndUrdfElement) {
  const std::string two = urdf_link("base", "") + urdf_link("a") + urdf_link("b") +
                          urdf_joint("j1", "revolute", "base", "a") + urdf_joint("j2", "revolute", "a", "b");
  const std::string not_pd =
      "<inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"1\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0.02\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>";
  const std::string zero_mass =
      "<inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"0\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.015\"/></inertial>";
  const Refusal cases[] = {
      {"branching tree without a tip",
       two + urdf_link("f") + urdf_joint("finger", "prismatic", "a", "f"), "link 'a'", "branches"},
      {"floating joint", urdf_link("base", "") + urdf_link("a") + urdf_joint("free", "floating", "base", "a"),
       "joint 'free'", "floating joints are not supported"},
      {"mimic joint",
       two + urdf_link("c") + urdf_joint("j3", "revolute", "b", "c", "<mimic joint=\"j2\" multiplier=\"2\"/>"),
       "joint 'j3'", "mimic joints are not supported"},
      {"non-positive-definite inertia",
       urdf_link("base", "") + urdf_link("a", not_pd) + urdf_joint("j1", "revolute", "base", "a"), "link 'a'",
       "not positive definite"},
      {"zero mass", urdf_link("base", "") + urdf_link("a", zero_mass) + urdf_joint("j1", "revolute", "base", "a"),
       "link 'a'", "mass must be > 0"},
  };
  const fs::path scenario = write("bad.yaml", kUrdfScenario);
  for (const Refusal& c : cases) {
    SCOPED_TRACE(c.what);
    write("arm.urdf", urdf_robot(c.body));
    const CliRun r = run_cli("run '" + scenario.string() + "' --out out", dir_);
    EXPECT_EQ(r.code, 2) << r.err;
    // The scenario's file, line and key, then the URDF's file, element and reason.
    EXPECT_NE(r.err.find("bad.yaml:4: model.urdf: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("arm.urdf: " + c.element + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.reason), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(has_outputs());
  }
  // With tip: the branching tree loads (the chain base -> b).
  write("arm.urdf", urdf_robot(cases[0].body));
  std::string with_tip = kUrdfScenario;
  with_tip.replace(with_tip.find("  urdf: arm.urdf\n"), 17, "  urdf: arm.urdf\n  tip: b\n");
  const fs::path tip = write("tip.yaml", with_tip);
  const CliRun ok = run_cli("dynamics '" + tip.string() + "' --json", dir_);
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(json::parse(ok.out).at("joint_names"), (json{"j1", "j2"}));
}

TEST_F(SerialArmCli, MissingUrdfFileAndTooManyJointsAreBadInput) {
  const fs::path scenario = write("bad.yaml", kUrdfScenario);
  const CliRun missing = run_cli("run '" + scenario.string() + "' --out out", dir_);
  EXPECT_EQ(missing.code, 2) << missing.err;
  EXPECT_NE(missing.err.find("bad.yaml:4: model.urdf: "), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("arm.urdf"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("cannot open"), std::string::npos) << missing.err;
  EXPECT_FALSE(has_outputs());
  // Eight joints: refused at the urdf key.
  std::string body = urdf_link("l0", "");
  for (int i = 1; i <= 8; ++i)
    body += urdf_link("l" + std::to_string(i)) +
            urdf_joint("j" + std::to_string(i), "revolute", "l" + std::to_string(i - 1), "l" + std::to_string(i));
  write("arm.urdf", urdf_robot(body));
  const CliRun eight = run_cli("run '" + scenario.string() + "' --out out", dir_);
  EXPECT_EQ(eight.code, 2) << eight.err;
  EXPECT_NE(eight.err.find("bad.yaml:4: model.urdf: "), std::string::npos) << eight.err;
  EXPECT_NE(eight.err.find("has 8 joints; serial_arm takes 1..7"), std::string::npos) << eight.err;
  EXPECT_FALSE(has_outputs());
}

// ---- rtmanip dynamics ----------------------------------------------------------------------

TEST_F(SerialArmCli, DynamicsJsonAgreesWithTheLibrary) {
  const CliRun r = run_cli("dynamics '" + config("serial_arm/ur5_pid_gravity.yaml") + "' --json", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d.at("joint_names"), (json{"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                       "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"}));
  // The library's model of the same arm: the URDF with the scenario's gravity and armature.
  const rtmanip::io::Scenario sc = rtmanip::io::load_scenario(config("serial_arm/ur5_pid_gravity.yaml"));
  const auto g0 = sc.model.numbers("gravity_m_s2", 3);
  const auto armature = sc.model.numbers("armature", 6);
  rtmanip::reference::UrdfOptions opt;
  opt.gravity = Eigen::Vector3d(g0[0], g0[1], g0[2]);
  rtmanip::SerialArmDescription desc = rtmanip::reference::load_urdf(config("serial_arm/ur5.urdf"), opt);
  for (std::size_t i = 0; i < 6; ++i) desc.joints[i].joint.armature = armature[i];
  EXPECT_GT(armature[0], 0.0);
  const auto arm = rtmanip::make_serial_arm_model<6>(desc);
  ASSERT_TRUE(arm.ok) << arm.error;
  Eigen::Matrix<double, 6, 1> q, qd;
  for (int i = 0; i < 6; ++i) {
    q(i) = d.at("q").at(i).get<double>();
    qd(i) = d.at("qdot").at(i).get<double>();
  }
  EXPECT_GT(q.cwiseAbs().maxCoeff(), 0.1);  // a pose other than zero
  rtmanip::SerialArmData<6> data;
  const Eigen::Matrix<double, 6, 6> M = rtmanip::crba(arm.model, data, q);
  const Eigen::Matrix<double, 6, 1> g = rtmanip::gravity(arm.model, data, q);
  const Eigen::Matrix<double, 6, 1> b = rtmanip::bias(arm.model, data, q, qd);
  const Eigen::Matrix<double, 6, 1> free_acc = rtmanip::aba(arm.model, data, q, qd, Eigen::Matrix<double, 6, 1>::Zero());
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(d["mass_matrix"][i][j].get<double>(), M(i, j), 1e-12);
    EXPECT_NEAR(d["gravity_torque"][i].get<double>(), g(i), 1e-12);
    EXPECT_NEAR(d["bias_torque"][i].get<double>(), b(i), 1e-12);
    EXPECT_NEAR(d["free_acceleration"][i].get<double>(), free_acc(i), 1e-12);
  }
  // The text form names the same things.
  const CliRun text = run_cli("dynamics '" + config("serial_arm/ur5_pid_gravity.yaml") + "'", dir_);
  ASSERT_EQ(text.code, 0) << text.err;
  for (const char* k : {"joint_names", "mass_matrix", "gravity_torque", "bias_torque", "free_acceleration"})
    EXPECT_NE(text.out.find(k), std::string::npos) << k;
}

TEST_F(SerialArmCli, DynamicsRefusesAModelWithoutJointSpaceDynamics) {
  const CliRun r = run_cli("dynamics '" + config("flexible_link/position_pid.yaml") + "'", dir_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("model.type"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rtmanip dynamics needs"), std::string::npos) << r.err;
}

// ---- The shipped scenarios: what they compute ---------------------------------------------
// No paper gives figures for these arms: the values pinned here are what rtmanip computes
// (docs/serial_arm.md lists them), each beside a physical check that does not depend on the
// pin. The pins are relative 1e-6: the runs are deterministic, and the sanitized -O1 build
// and the -O3 release build differ only in rounding (FMA contraction, instruction order).

struct Pinned {
  const char* file;
  double max_abs_error, max_abs_command, overshoot_percent, settling_time_s, rise_time_ms;
  int fault_samples;
};

double final_error_norm(const json& m) {
  double e = 0.0;
  for (const auto& v : m["final_error"]) e = std::max(e, std::abs(v.get<double>()));
  return e;
}

void expect_rel(const json& v, double pinned, const char* what, const char* file) {
  ASSERT_TRUE(v.is_number()) << file << " " << what << ": " << v.dump();
  EXPECT_NEAR(v.get<double>(), pinned, 1e-6 * std::max(1.0, std::abs(pinned))) << file << " " << what;
}

TEST_F(SerialArmCli, ShippedScenariosComputeWhatTheDocsState) {
  const Pinned pins[] = {
      {"ur5_pid_gravity", 0.6, 150.0, 26.66450416850075, 0.8887695366012841, -1.0, 35},
      {"ur5_computed_torque", 1.215425309908369e-05, 38.84239483417081, 0.0, 1.7294755840718496, -1.0, 0},
      {"ur5_near_min_time", 0.6, 149.99999999985084, 2.0939978723182318, 0.23114090977677074,
       205.6563030392573, 0},
      {"ur5_drives_feedback_linearization", 0.024414165889863615, 7.648189069221784, 0.187274803275983,
       1.7811142307352998, -1.0, 0},
      {"panda_pid_gravity", 0.5559999999999998, 87.0, 54.21183381208643, 0.9832593218381113, -1.0, 22},
      {"panda_computed_torque", 2.629058248326821e-05, 18.802982771155342, 0.0, 1.7062785098859299, -1.0, 0},
      {"panda_near_min_time", 0.5559999999999998, 86.99999999961835, 18.482326280150517,
       0.2122088023179811, 179.793681086936, 0},
  };
  for (const Pinned& p : pins) {
    const std::string file = std::string("serial_arm/") + p.file + ".yaml";
    const CliRun r = run_cli("run '" + config(file) + "' --json --out out", dir_);
    ASSERT_EQ(r.code, 0) << p.file << ": " << r.err;
    const json m = json::parse(r.out)["metrics"];
    expect_rel(m["max_abs_error"], p.max_abs_error, "max_abs_error", p.file);
    expect_rel(m["max_abs_command"], p.max_abs_command, "max_abs_command", p.file);
    expect_rel(m["overshoot_percent"], p.overshoot_percent, "overshoot_percent", p.file);
    expect_rel(m["settling_time_s"], p.settling_time_s, "settling_time_s", p.file);
    EXPECT_EQ(m["fault_samples"].get<int>(), p.fault_samples) << p.file;
    const std::string name = p.file;
    if (p.rise_time_ms > 0.0) {
      expect_rel(m["rise_time_ms"], p.rise_time_ms, "rise_time_ms", p.file);
      // Near-minimum-time rides the URDF's effort limits without passing them, and the
      // deadbeat tail lands on X_f.
      EXPECT_LE(m["max_torque_ratio"].get<double>(), 1.0 + 1e-9) << p.file;
      EXPECT_GT(m["max_torque_ratio"].get<double>(), 0.999) << p.file;
      EXPECT_EQ(m["saturated_samples"].get<int>(), 0) << p.file;
      EXPECT_LT(m["final_state_error"].get<double>(), 1e-10) << p.file;
    }
    if (name.find("computed_torque") != std::string::npos) {
      // The law inverts the exact model: only the 1 ms zero-order hold of a moving reference
      // leaves an error, and none is left once the reference rests.
      EXPECT_LT(m["max_abs_error"].get<double>(), 1e-4) << p.file;
      EXPECT_LT(final_error_norm(m), 1e-10) << p.file;
    }
    if (name.find("pid_gravity") != std::string::npos) {
      // Integral action with gravity compensation: no static error once the transient has
      // left the torque limits (the fault samples are the saturated ones).
      EXPECT_LT(final_error_norm(m), 1e-6) << p.file;
      EXPECT_EQ(m["max_abs_command"].get<double>(), p.max_abs_command) << p.file << ": the limit";
    }
    if (name.find("feedback_linearization") != std::string::npos) {
      // The plain law under 5 % error keeps a static error (no integral action), small
      // against the 0.6..1.8 rad moves with the (s + 100)^3 design.
      EXPECT_LT(final_error_norm(m), 2e-3) << p.file;
      EXPECT_GT(final_error_norm(m), 1e-5) << p.file << ": a 5 % error leaves no static error?";
    }
  }
}

}  // namespace
