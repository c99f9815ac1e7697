// The serial_arm model entry through the command line, as a user runs it: URDF refusals
// (exit 2, the scenario's file:line:key with the URDF's own file:line, element and reason,
// no output), locked_joints and drop_beyond_tip refused at their keys, the locked joints and
// merged links in the reports, `rtmanip dynamics --json` against the library and, on the
// official Panda with its hand, against Pinocchio's values (tests/data/real_robots/), the
// pinned results of the shipped scenarios, and the xArm 7 from its maker's URDF (joint
// friction) under computed torque at 1 ms: tracking with friction compensation against a
// derived bound, the old error without it, and the stop of an explicit integrator's
// diverging run (exit 4, the prepare warning).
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
#include "rtmanip/io/scenario.hpp"
#include "rtmanip/io/urdf.hpp"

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
  [[nodiscard]] bool has_outputs() const {
    return fs::exists(dir_ / "out") && !fs::is_empty(dir_ / "out");
  }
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
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child +
         "\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" "
         "velocity=\"2\"/>" +
         extra + "</joint>\n";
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
  std::string what, body, element, at, reason;  // `at`: the text of the line to name
};

/// The 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  const auto end = text.begin() + static_cast<std::ptrdiff_t>(std::min(at, text.size()));
  return 1 + static_cast<int>(std::count(text.begin(), end, '\n'));
}

TEST_F(SerialArmCli, UrdfRefusalsAreBadInputNamingScenarioKeyAndUrdfElement) {
  const std::string two = urdf_link("base", "") + urdf_link("a") + urdf_link("b") +
                          urdf_joint("j1", "revolute", "base", "a") +
                          urdf_joint("j2", "revolute", "a", "b");
  const std::string not_pd =
      "<inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"1\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0.02\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" "
      "izz=\"0.01\"/></inertial>";
  const std::string negative_mass =
      "<inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"-1\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.015\"/></inertial>";
  const Refusal cases[] = {
      {"branching tree without a tip",
       two + urdf_link("f") + urdf_joint("finger", "prismatic", "a", "f"), "link 'a'",
       "<link name=\"a\"", "branches"},
      {"floating joint",
       urdf_link("base", "") + urdf_link("a") + urdf_joint("free", "floating", "base", "a"),
       "joint 'free'", "<joint name=\"free\"", "floating joints are not supported"},
      {"mimic joint",
       two + urdf_link("c") +
           urdf_joint("j3", "revolute", "b", "c", "<mimic joint=\"j2\" multiplier=\"2\"/>"),
       "joint 'j3'", "<joint name=\"j3\"", "mimic joints are not supported on the chain"},
      {"inertia not positive semi-definite",
       urdf_link("base", "") + urdf_link("a", not_pd) + urdf_joint("j1", "revolute", "base", "a"),
       "link 'a'", "<link name=\"a\"", "link inertia must be positive semi-definite"},
      {"negative mass",
       urdf_link("base", "") + urdf_link("a", negative_mass) +
           urdf_joint("j1", "revolute", "base", "a"),
       "link 'a'", "<link name=\"a\"", "link mass must be finite and >= 0"},
      {"syntax error", urdf_link("base", "") + "<link name=\"a\">\n</lnk>\n", "", "</lnk>",
       "not a valid URDF (Error reading end tag.)"},
  };
  const fs::path scenario = write("bad.yaml", kUrdfScenario);
  for (const Refusal& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string urdf = urdf_robot(c.body);
    write("arm.urdf", urdf);
    const CliRun r = run_cli("run '" + scenario.string() + "' --out out", dir_);
    EXPECT_EQ(r.code, 2) << r.err;
    // The scenario's file, line and key, then the URDF's file, line, element and reason.
    EXPECT_NE(r.err.find("bad.yaml:4: model.urdf: "), std::string::npos) << r.err;
    const std::string where = "arm.urdf:" + std::to_string(line_of(urdf, c.at)) + ": ";
    EXPECT_NE(r.err.find(where + (c.element.empty() ? "" : c.element + ": ")), std::string::npos)
        << r.err;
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
  const json d = json::parse(ok.out);
  EXPECT_EQ(d.at("joint_names"), (json{"j1", "j2"}));
  // The finger is locked at 0 and merged into a.
  EXPECT_EQ(d.at("locked_joints"), (json{{"finger", 0.0}}));
  EXPECT_EQ(d.at("merged_links"), 1);
}

TEST_F(SerialArmCli, LockedJointsAndDropBeyondTipAreRefusedAtTheirKeys) {
  // base -> a -> b with a prismatic finger on a (limits [-1, 1]).
  const std::string urdf = urdf_robot(urdf_link("base", "") + urdf_link("a") + urdf_link("b") +
                                      urdf_link("f") + urdf_joint("j1", "revolute", "base", "a") +
                                      urdf_joint("j2", "revolute", "a", "b") +
                                      urdf_joint("finger", "prismatic", "a", "f"));
  write("arm.urdf", urdf);
  const std::string finger_line = std::to_string(line_of(urdf, "<joint name=\"finger\""));
  const std::string j2_line = std::to_string(line_of(urdf, "<joint name=\"j2\""));
  const auto scenario = [&](const std::string& keys) {
    return write("keys.yaml",
                 "name: keys\n"          // 1
                 "model:\n"              // 2
                 "  type: serial_arm\n"  // 3
                 "  urdf: arm.urdf\n"    // 4
                 "  tip: b\n"            // 5
                     + keys +            // 6..
                     "controller: {type: none}\n"
                     "duration_s: 0.01\n"
                     "sample_time_s: 0.001\n");
  };
  struct Case {
    std::string keys, where, message;
  };
  const Case cases[] = {
      {"  locked_joints: {finger: 5}\n", "keys.yaml:6: model.locked_joints[finger]: ",
       "arm.urdf:" + finger_line +
           ": joint 'finger': the locked value 5 is outside the joint's "
           "limits [-1, 1]"},
      {"  locked_joints: {j2: 0.1}\n", "keys.yaml:6: model.locked_joints[j2]: ",
       "arm.urdf:" + j2_line + ": joint 'j2': is on the chain"},
      {"  locked_joints: {thumb: 0}\n", "keys.yaml:6: model.locked_joints[thumb]: ",
       "arm.urdf: joint 'thumb': locked_joints names no joint of the URDF"},
      {"  locked_joints: {finger: wide}\n", "keys.yaml:6: model.locked_joints[finger]: ", ""},
      {"  locked_joints: [1, 2]\n", "keys.yaml:6: model.locked_joints: ", "expected a mapping"},
      {"  drop_beyond_tip: maybe\n", "keys.yaml:6: model.drop_beyond_tip: ", ""},
  };
  // The URDF is named by its path, beside the scenario.
  const std::string urdf_dir = (dir_ / "").string();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.keys);
    const CliRun r = run_cli("run '" + scenario(c.keys).string() + "' --out out", dir_);
    EXPECT_EQ(r.code, 2) << r.err;
    const bool urdf_message = c.message.rfind("arm.urdf", 0) == 0;
    EXPECT_NE(r.err.find(c.where + (urdf_message ? urdf_dir : "") + c.message), std::string::npos)
        << r.err;
    EXPECT_FALSE(has_outputs());
  }
  // An unknown tip at model.tip.
  const std::string text =
      "name: keys\nmodel:\n  type: serial_arm\n  urdf: arm.urdf\n  tip: nowhere\n"
      "controller: {type: none}\nduration_s: 0.01\nsample_time_s: 0.001\n";
  const CliRun tip = run_cli("run '" + write("tip.yaml", text).string() + "' --out out", dir_);
  EXPECT_EQ(tip.code, 2) << tip.err;
  EXPECT_NE(tip.err.find("tip.yaml:5: model.tip: " + urdf_dir +
                         "arm.urdf: link 'nowhere': the tip link does not exist"),
            std::string::npos)
      << tip.err;
  // Accepted: the finger at 0.5 m, in the run's metrics and text; drop_beyond_tip leaves it out.
  const CliRun run = run_cli(
      "run '" + scenario("  locked_joints: {finger: 0.5}\n").string() + "' --json --out out", dir_);
  ASSERT_EQ(run.code, 0) << run.err;
  const json m = json::parse(run.out).at("metrics");
  EXPECT_EQ(m.at("locked_joints"), (json{{"finger", 0.5}}));
  EXPECT_EQ(m.at("merged_links"), 1);
  const CliRun said = run_cli(
      "run '" + scenario("  locked_joints: {finger: 0.5}\n").string() + "' --out out", dir_);
  ASSERT_EQ(said.code, 0) << said.err;
  EXPECT_NE(said.out.find("locked joints: finger = 0.5; merged links: 1"), std::string::npos)
      << said.out;
  const CliRun bare =
      run_cli("dynamics '" + scenario("  drop_beyond_tip: true\n").string() + "' --json", dir_);
  ASSERT_EQ(bare.code, 0) << bare.err;
  EXPECT_EQ(json::parse(bare.out).at("locked_joints"), json::object());
  EXPECT_EQ(json::parse(bare.out).at("merged_links"), 0);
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
    body += urdf_link("l" + std::to_string(i)) + urdf_joint("j" + std::to_string(i), "revolute",
                                                            "l" + std::to_string(i - 1),
                                                            "l" + std::to_string(i));
  write("arm.urdf", urdf_robot(body));
  const CliRun eight = run_cli("run '" + scenario.string() + "' --out out", dir_);
  EXPECT_EQ(eight.code, 2) << eight.err;
  EXPECT_NE(eight.err.find("bad.yaml:4: model.urdf: "), std::string::npos) << eight.err;
  EXPECT_NE(eight.err.find("has 8 joints; serial_arm takes 1..7"), std::string::npos) << eight.err;
  EXPECT_FALSE(has_outputs());
}

TEST_F(SerialArmCli, TiagoProsEightJointArmIsRefusedAtTheUrdfKey) {
  // The torso's lift and the left arm: a chain of 8 joints, which the loader describes and
  // the command line (1..7) refuses.
  const std::string urdf =
      std::string(RTMANIP_SOURCE_DIR) + "/tests/data/real_robots/tiago_pro/tiago_pro.urdf";
  const fs::path scenario =
      write("tiago.yaml", "name: tiago\nmodel:\n  type: serial_arm\n  urdf: " + urdf +
                              "\n  tip: arm_left_tool_link\ncontroller: {type: none}\n"
                              "duration_s: 0.01\nsample_time_s: 0.001\n");
  const CliRun r = run_cli("run '" + scenario.string() + "' --out out", dir_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("tiago.yaml:4: model.urdf: tiago_pro has 8 joints; serial_arm takes 1..7"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(has_outputs());
}

// ---- rtmanip dynamics ----------------------------------------------------------------------

TEST_F(SerialArmCli, DynamicsOfTheOfficialPandaCarriesItsHand) {
  // The published Panda with tip panda_link8: the hand is merged and the fingers locked, and
  // g(q) at the fixture's first state is Pinocchio's (1e-10 of its largest entry, the bound
  // of tests/serial_arm/test_real_robots.cpp; without the hand it is 8.7e-2 off).
  const fs::path data = fs::path(RTMANIP_SOURCE_DIR) / "tests/data/real_robots";
  std::ifstream f(data / "reference.json");
  ASSERT_TRUE(f) << "no reference.json";
  const json state = json::parse(f).at("arms").at("panda").at("states").at(0);
  const fs::path scenario =
      write("panda.yaml", "name: panda_official\nmodel:\n  type: serial_arm\n  urdf: " +
                              (data / "panda/panda.urdf").string() +
                              "\n  tip: panda_link8\n  initial_q: " + state.at("q").dump() +
                              "\ncontroller: {type: none}\nduration_s: 0.01\n"
                              "sample_time_s: 0.001\n");
  const CliRun r = run_cli("dynamics '" + scenario.string() + "' --json", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  const json& g_ref = state.at("g");
  double largest = 0.0, diff = 0.0;
  for (std::size_t i = 0; i < 7; ++i) {
    largest = std::max(largest, std::abs(g_ref[i].get<double>()));
    const double got = d.at("gravity_torque")[i].get<double>();
    diff = std::max(diff, std::abs(got - g_ref[i].get<double>()));
  }
  EXPECT_LT(diff, 1e-10 * largest) << d.at("gravity_torque").dump();
  EXPECT_EQ(d.at("locked_joints"),
            (json{{"panda_finger_joint1", 0.0}, {"panda_finger_joint2", 0.0}}));
  EXPECT_EQ(d.at("merged_links"), 5);
  // The text form says the same.
  const CliRun text = run_cli("dynamics '" + scenario.string() + "'", dir_);
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("locked_joints = {\"panda_finger_joint1\":0.0,"
                          "\"panda_finger_joint2\":0.0}"),
            std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("merged_links = 5"), std::string::npos) << text.out;
  // A run's text names the mimic joint's leader.
  const CliRun run = run_cli("run '" + scenario.string() + "' --out out", dir_);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("locked joints: panda_finger_joint1 = 0, panda_finger_joint2 = 0 (follows "
                         "panda_finger_joint1); merged links: 5"),
            std::string::npos)
      << run.out;
}

TEST_F(SerialArmCli, DynamicsJsonAgreesWithTheLibrary) {
  const CliRun r =
      run_cli("dynamics '" + config("serial_arm/ur5_pid_gravity.yaml") + "' --json", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d.at("joint_names"), (json{"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                       "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"}));
  // The library's model of the same arm: the URDF with the scenario's gravity and armature.
  const rtmanip::io::Scenario sc =
      rtmanip::io::load_scenario(config("serial_arm/ur5_pid_gravity.yaml"));
  const auto g0 = sc.model.numbers("gravity_m_s2", 3);
  const auto armature = sc.model.numbers("armature", 6);
  rtmanip::io::UrdfOptions opt;
  opt.gravity = Eigen::Vector3d(g0[0], g0[1], g0[2]);
  rtmanip::SerialArmDescription desc = rtmanip::io::load_urdf(config("serial_arm/ur5.urdf"), opt);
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
  const Eigen::Matrix<double, 6, 1> free_acc =
      rtmanip::aba(arm.model, data, q, qd, Eigen::Matrix<double, 6, 1>::Zero());
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(d["mass_matrix"][i][j].get<double>(), M(i, j), 1e-12);
    EXPECT_NEAR(d["gravity_torque"][i].get<double>(), g(i), 1e-12);
    EXPECT_NEAR(d["bias_torque"][i].get<double>(), b(i), 1e-12);
    EXPECT_NEAR(d["free_acceleration"][i].get<double>(), free_acc(i), 1e-12);
  }
  // The text form names the same things.
  const CliRun text = run_cli("dynamics '" + config("serial_arm/ur5_pid_gravity.yaml") + "'", dir_);
  ASSERT_EQ(text.code, 0) << text.err;
  for (const char* k :
       {"joint_names", "mass_matrix", "gravity_torque", "bias_torque", "free_acceleration"})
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
  EXPECT_NEAR(v.get<double>(), pinned, 1e-6 * std::max(1.0, std::abs(pinned)))
      << file << " " << what;
}

TEST_F(SerialArmCli, ShippedScenariosComputeWhatTheDocsState) {
  const Pinned pins[] = {
      {"ur5_pid_gravity", 0.6, 150.0, 26.66450416850075, 0.8887695366012841, -1.0, 35},
      {"ur5_computed_torque", 1.215425309908369e-05, 38.84239483417081, 0.0, 1.7294755840718496,
       -1.0, 0},
      {"ur5_near_min_time", 0.6, 149.99999999985084, 2.0939978723182318, 0.23114090977677074,
       205.6563030392573, 0},
      {"ur5_drives_feedback_linearization", 0.024414165889863615, 7.648189069221784,
       0.187274803275983, 1.7811142307352998, -1.0, 0},
      {"panda_pid_gravity", 0.5559999999999998, 87.0, 54.21183381208643, 0.9832593218381113, -1.0,
       22},
      {"panda_computed_torque", 2.629058248326821e-05, 18.802982771155342, 0.0, 1.7062785098859299,
       -1.0, 0},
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

// ---- the xArm 7 (config/serial_arm/xarm7_computed_torque.yaml) ------------------------------

json run_json(const CliRun& r) {
  EXPECT_EQ(r.code, 0) << r.err;
  return r.code == 0 ? json::parse(r.out) : json::object();
}

// Computed torque with friction compensation on the maker's URDF at h = 1 ms, RK4 (the
// friction implicit): a bound of the tracking error, per joint, from a linear model of the
// sampled loop. The reference is a minimum-jerk move of at most 0.8 rad in T = 2 s:
// max|q_d''| = (10 / sqrt 3) 0.8 / T^2 = 1.1547 rad/s^2, max|q_d'''| = 60 * 0.8 / T^3 = 6.
// (1) The zero-order hold: on the exact model the error obeys e'' + Kd e' + Kp e = f with
// |f| <= h (|q_d'''| + Kd |q_d''|) / 2 (the hold delays the acceleration by h/2; a joint whose
// friction time constant is below h reaches its new velocity at once, which turns the delay
// into a lead of the position by h q_d'' / 2 per Kd); its poles are a double -20, whose
// impulse response is positive with integral 1 / Kp: |e| <= 1e-3 (6 + 40 * 1.1547) / 800 =
// 6.5e-5. (2) RK4's implicit part steps a friction transient of rate D/M by R(-h D/M) in
// place of e^(-h D/M), which leaves at most rho = max_x |R(-x) - e^-x| = 0.1713 (x = 19) of
// each sample's velocity change undone: the joint then follows (1 - rho) of the commanded
// acceleration, e = rho q_d'' / ((1 - rho) Kp) quasi-statically, at most
// 0.2067 * 1.1547 / 400 = 6.0e-4 (the poles move to 18.3 rad/s, zeta 0.91: the impulse
// response's integral stays within 0.2 % of 1 / ((1 - rho) Kp)). Bound: 6.6e-4 rad.
// After the move (1 s at rest) the error decays at zeta w >= 16.7 1/s: below
// 6.6e-4 e^-16.7 (1 + 18.3) / sqrt(1 - 0.91^2) = 1.7e-9; 1e-8 allows the nonlinear coupling
// six times that.
TEST_F(SerialArmCli, Xarm7ComputedTorqueTracksAtOneMillisecondWithRk4) {
  const CliRun r = run_cli(
      "run '" + config("serial_arm/xarm7_computed_torque.yaml") + "' --json --out out", dir_);
  const json m = run_json(r)["metrics"];
  EXPECT_TRUE(r.err.empty()) << r.err;  // rk4 takes the friction implicitly: no warning
  ASSERT_TRUE(m.contains("finite")) << r.out;
  EXPECT_TRUE(m["finite"].get<bool>());
  EXPECT_LE(m["max_abs_error"].get<double>(), 6.6e-4);
  for (const auto& e : m["final_error"]) EXPECT_LE(std::abs(e.get<double>()), 1e-8);
  EXPECT_LE(m["max_abs_command"].get<double>(), 50.0);
}

// The same with semi_implicit_euler (backward Euler in the friction): rho = max_x
// |1/(1 + x) - e^-x| = 0.2036 (x = 2.5), so the bound is 0.2036 / 0.7964 * 1.1547 / 400 +
// 6.5e-5 = 8.0e-4 rad.
TEST_F(SerialArmCli, Xarm7ComputedTorqueTracksWithSemiImplicitEuler) {
  const CliRun r = run_cli("run '" + config("serial_arm/xarm7_computed_torque.yaml") +
                               "' --integrator semi_implicit_euler --json --out out",
                           dir_);
  const json m = run_json(r)["metrics"];
  ASSERT_TRUE(m.contains("finite")) << r.out;
  EXPECT_TRUE(m["finite"].get<bool>());
  EXPECT_LE(m["max_abs_error"].get<double>(), 8.0e-4);
}

// Without friction compensation the wrist (M_77 = 1.4e-4 kg m^2, 1 N m of Coulomb friction
// smoothed over 0.01 rad/s) cannot move: the law's M_77 Kp e is 0.056 e N m, far below the
// Coulomb force for any error, so the joint creeps at M_77 Kp e / (D = 102 N m s/rad),
// e' = -5.5e-4 e: over 3 s its error stays above 0.8 (1 - 3 * 5.5e-4) = 0.7987 rad.
TEST_F(SerialArmCli, Xarm7WithoutFrictionCompensationKeepsTheOldError) {
  const CliRun r = run_cli("run '" + config("serial_arm/xarm7_computed_torque.yaml") +
                               "' --set controller.friction_compensation=false --json --out out",
                           dir_);
  const json m = run_json(r)["metrics"];
  ASSERT_TRUE(m.contains("final_error")) << r.out;
  EXPECT_TRUE(m["finite"].get<bool>());
  EXPECT_GE(m["final_error"][6].get<double>(), 0.7987);
  EXPECT_LE(m["final_error"][6].get<double>(), 0.8);
}

// Explicit Euler and Heun take the friction explicitly: prepare warns (one line naming the
// joint and h D / M = 730 against the bound 2), the wrist's rate grows by at least
// |1 - 730| = 729 a step (Heun: |1 - x + x^2/2| = 2.7e5) from at least round-off, 1e-16 rad/s,
// so it passes 1.8e308 within ln(1.8e324) / ln(729) = 113 steps: the run stops before
// t = 0.2 s, at the first non-finite sample, with exit 4, the time, the state that diverged
// first (one of the wrist's) and the probable cause; nothing is written. Friction compensation
// is off: with it, one explicit Euler step per sample sees the very friction the law
// cancelled, at the
// sampled q', and the wrist stays stable (Heun's second stage does not), so the run would
// not show the integrator's bound.
TEST_F(SerialArmCli, Xarm7UnderAnExplicitIntegratorStopsWhenItDiverges) {
  for (const char* integrator : {"euler", "heun"}) {
    SCOPED_TRACE(integrator);
    const CliRun r =
        run_cli("run '" + config("serial_arm/xarm7_computed_torque.yaml") + "' --integrator " +
                    integrator + " --set controller.friction_compensation=false --out out",
                dir_);
    EXPECT_EQ(r.code, 4) << r.err;
    std::istringstream lines(r.err);
    std::string warning, error, cause, rest;
    std::getline(lines, warning);
    std::getline(lines, error);
    std::getline(lines, cause);
    EXPECT_FALSE(std::getline(lines, rest)) << r.err;
    EXPECT_EQ(warning.rfind("rtmanip: warning: ", 0), 0u) << r.err;
    EXPECT_NE(warning.find("xarm7_computed_torque.yaml: --integrator: joint7's friction slope"),
              std::string::npos)
        << warning;
    EXPECT_NE(warning.find(std::string("beyond ") + integrator + "'s stability bound 2 "),
              std::string::npos)
        << warning;
    const std::string lead = "rtmanip: error: the run diverged at t = ";
    ASSERT_EQ(error.rfind(lead, 0), 0u) << error;
    const double t = std::stod(error.substr(lead.size()));
    EXPECT_GT(t, 0.0);
    EXPECT_LT(t, 0.2);
    // The wrist's three joints are each beyond the bound on their own (h D / M_ii = 27.5, 8.8
    // and 730 at the start, M_ii from `rtmanip dynamics`); through M's coupling any of their
    // rates can overflow first.
    const bool wrist = error.find(" s: joint5_dot") != std::string::npos ||
                       error.find(" s: joint6_dot") != std::string::npos ||
                       error.find(" s: joint7_dot") != std::string::npos;
    EXPECT_TRUE(wrist) << error;
    EXPECT_EQ(cause.rfind("rtmanip: probable cause: joint7's friction slope over its inertia", 0),
              0u)
        << cause;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(has_outputs());
  }
}

}  // namespace
