// The published URDFs of tests/data/real_robots/ (UR5, Panda with hand and fingers, Kinova
// j2s6s200, xArm 7, Unitree Z1 with gripper, TIAGo Pro), loaded as shipped through
// io::load_urdf with the tip and the default locking, against Pinocchio 4.1's values
// of the same arms (tests/data/real_robots/reference.json, written by make_reference.py in
// that folder from pin.buildModelFromUrdf + pin.buildReducedModel): the joint names and
// order, the locked joints and their positions, the chain's moving mass, and at five states
// per arm M, g, C qdot + g, RNEA, ABA, the tip pose, the tip Jacobian, J' qdot (the tip's
// classical acceleration at qddot = 0, getFrameClassicalAcceleration) and the links' columns
// of the joint torque regressor (computeJointTorqueRegressor: ten per link, in the link's
// joint frame about its origin, models/serial_arm_regressor.hpp). Each arm again as
// io::to_urdf writes it and the loader reads it back: the same values.
//
// Tolerance: 1e-10 of the largest entry of each quantity. Both sides evaluate the same
// rigid-body model in double precision by different recursions (Pinocchio in joint frames,
// rtmanip in base-frame axes), so they differ by rounding only. Measured (printed by each
// test): M, g, C qdot + g, RNEA and the tip at most 1.2e-14, ABA (a solve with M) at most
// 2.9e-13, except on the Kinova, up to 5.1e-13 everywhere: its placements give pi and pi/2
// as 3.14159265359 and 1.57079632679, which SerialArmModel snaps to exact axis
// permutations (within 1e-12). The bound leaves room for other compilers and flags without
// hiding a modelling difference: the Panda without its hand is 8.7e-2 off in g at the
// fixture's first state (checked below to be over 1e-2).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_description.hpp"
#include "rtmanip/models/serial_arm_kinematics.hpp"
#include "rtmanip/models/serial_arm_regressor.hpp"
#include "rtmanip/io/urdf.hpp"

namespace {
using namespace rtmanip;
using nlohmann::json;

const std::filesystem::path kDir =
    std::filesystem::path(RTMANIP_SOURCE_DIR) / "tests/data/real_robots";
constexpr double kTolerance = 1e-10;

const json& fixture() {
  static const json j = [] {
    std::ifstream f(kDir / "reference.json");
    if (!f) throw std::runtime_error("cannot open " + (kDir / "reference.json").string());
    return json::parse(f);
  }();
  return j;
}

Eigen::VectorXd vec(const json& v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) x(static_cast<Eigen::Index>(i)) = v[i].get<double>();
  return x;
}
Eigen::MatrixXd mat(const json& rows) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()),
                    static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size(); ++j)
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j].get<double>();
  return m;
}
/// The difference relative to the largest entry of the reference.
double rel(const Eigen::MatrixXd& got, const Eigen::MatrixXd& ref) {
  return (got - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

io::UrdfOptions options_of(const json& arm) {
  io::UrdfOptions opt;
  opt.tip_link = arm.at("tip").get<std::string>();
  return opt;
}

/// What does not depend on N: the description against the fixture. Returns it.
SerialArmDescription check_description(const std::string& name) {
  const json& arm = fixture().at("arms").at(name);
  const SerialArmDescription desc =
      io::load_urdf(kDir / arm.at("file").get<std::string>(), options_of(arm));
  EXPECT_EQ(desc.joint_names(), arm.at("joint_names").get<std::vector<std::string>>());
  EXPECT_EQ(desc.tip_link, arm.at("tip").get<std::string>());
  // The fixture's gravity is the loader's default.
  EXPECT_EQ(vec(arm.at("gravity")), Eigen::VectorXd(io::UrdfOptions{}.gravity));
  EXPECT_EQ(desc.gravity, io::UrdfOptions{}.gravity);
  const json& locked = arm.at("locked_joints");
  EXPECT_EQ(desc.locked_joints.size(), locked.size());
  for (std::size_t i = 0; i < std::min(locked.size(), desc.locked_joints.size()); ++i) {
    const auto& l = desc.locked_joints[i];
    EXPECT_EQ(l.name, locked[i].at("name").get<std::string>()) << i;
    EXPECT_EQ(l.value, locked[i].at("value").get<double>()) << l.name;
    EXPECT_EQ(l.leader, locked[i].value("leader", std::string())) << l.name;
  }
  double mass = 0.0;
  for (const auto& j : desc.joints) mass += j.joint.link.mass;
  // A sum of the same link masses in another order: rounding only.
  EXPECT_NEAR(mass, arm.at("moving_mass").get<double>(), 1e-13 * mass) << name;
  return desc;
}

template <int N>
void compare_dynamics(const std::string& name, const SerialArmDescription& desc,
                      const std::string& label) {
  ASSERT_EQ(desc.dof(), N);
  const auto built = make_serial_arm_model<N>(desc);
  ASSERT_TRUE(built.ok) << built.error;
  const SerialArmModel<N>& model = built.model;
  SerialArmData<N> data;
  using Vec = Vector<double, N>;
  const char* names[] = {"M",
                         "g",
                         "nle",
                         "rnea",
                         "aba",
                         "tip_R",
                         "tip_p",
                         "tip_jacobian",
                         "tip_bias_acceleration",
                         "regressor"};
  constexpr int kCompared = 10;
  double worst[kCompared] = {};
  for (const json& s : fixture().at("arms").at(name).at("states")) {
    const Vec q = vec(s.at("q")), qd = vec(s.at("qdot")), qdd = vec(s.at("qddot"));
    const Vec tau = vec(s.at("tau"));
    const SquareMatrix<double, N> M = crba(model, data, q);
    const Vec g = gravity(model, data, q);
    const Vec b = bias(model, data, q, qd);
    const Vec id = rnea(model, data, q, qd, qdd);
    const Vec fd = aba(model, data, q, qd, tau);
    forward_kinematics(model, data, q);
    const Matrix<double, 6, N> J = tip_jacobian(model, data);
    const Vector<double, 6> bias_acc =
        frame_bias_acceleration(model, data, tip_frame(model, data), qd);
    // The links' columns of the torque regressor (Pinocchio's has no armature or friction).
    const Eigen::MatrixXd Y =
        joint_torque_regressor(model, data, q, qd, qdd).template leftCols<10 * N>();
    const double d[kCompared] = {rel(M, mat(s.at("M"))),
                                 rel(g, vec(s.at("g"))),
                                 rel(b, vec(s.at("nle"))),
                                 rel(id, vec(s.at("rnea"))),
                                 rel(fd, vec(s.at("aba"))),
                                 rel(data.tip_frame.R, mat(s.at("tip_R"))),
                                 rel(data.tip_frame.p, vec(s.at("tip_p"))),
                                 rel(J, mat(s.at("tip_jacobian"))),
                                 rel(bias_acc, vec(s.at("tip_bias_acceleration"))),
                                 rel(Y, mat(s.at("regressor")))};
    for (int k = 0; k < kCompared; ++k) {
      EXPECT_LT(d[k], kTolerance) << label << " " << names[k] << " at q = " << q.transpose();
      worst[k] = std::max(worst[k], d[k]);
    }
  }
  std::string line = label + ": largest relative difference from Pinocchio:";
  for (int k = 0; k < kCompared; ++k) {
    char buf[48];
    std::snprintf(buf, sizeof buf, " %s %.1e", names[k], worst[k]);
    line += buf;
  }
  std::printf("%s\n", line.c_str());
}

/// The arm as loaded, and as io::to_urdf writes it and the loader reads it back (one
/// inertial per moving body, the merged and locked bodies in it): both against the fixture.
template <int N>
void check_dynamics(const std::string& name) {
  const SerialArmDescription desc = check_description(name);
  compare_dynamics<N>(name, desc, name);
  const std::string text = io::to_urdf(desc);
  io::UrdfOptions opt;
  opt.tip_link = desc.tip_link;  // as for the file as shipped
  const SerialArmDescription back = io::parse_urdf(text, name + " written", opt);
  EXPECT_EQ(back.joint_names(), desc.joint_names());
  EXPECT_EQ(back.tip_link, desc.tip_link);
  EXPECT_EQ(back.base_link, desc.base_link);
  EXPECT_EQ(back.merged_links, desc.tip_link == desc.joints.back().link ? 0 : 1);
  EXPECT_TRUE(back.locked_joints.empty());
  for (std::size_t i = 0; i < desc.joints.size(); ++i) {
    const SerialArmJoint<double>& a = desc.joints[i].joint;
    const SerialArmJoint<double>& b = back.joints[i].joint;
    EXPECT_EQ(b.type, a.type) << name << " " << i;
    EXPECT_EQ(b.link.mass, a.link.mass) << name << " " << i;  // 17 digits: exact
    EXPECT_EQ(b.friction.viscous, a.friction.viscous) << name << " " << i;
    EXPECT_EQ(b.friction.coulomb, a.friction.coulomb) << name << " " << i;
    EXPECT_EQ(b.limits.lower, a.limits.lower) << name << " " << i;
    EXPECT_EQ(b.limits.upper, a.limits.upper) << name << " " << i;
    EXPECT_EQ(b.limits.effort, a.limits.effort) << name << " " << i;
    EXPECT_EQ(b.limits.velocity, a.limits.velocity) << name << " " << i;
  }
  compare_dynamics<N>(name, back, name + " (written by to_urdf and read back)");
}

TEST(RealRobots, Ur5WithItsFrameMarkers) {
  // ee_link and tool0 (mass 0, zero tensor) are frames merged into wrist_3_link.
  check_dynamics<6>("ur5");
  EXPECT_EQ(check_description("ur5").merged_links, 2);
}

TEST(RealRobots, PandaWithTheHandMergedAndTheFingersLocked) {
  check_dynamics<7>("panda");
  // panda_link8, panda_hand, panda_hand_tcp and the two fingers merged into panda_link7.
  EXPECT_EQ(check_description("panda").merged_links, 5);
}

TEST(RealRobots, PandaWithoutATipNamesCandidates) {
  // The fingers branch at panda_hand (line 223 of the file, by its text).
  const std::filesystem::path file = kDir / "panda/panda.urdf";
  try {
    (void)io::load_urdf(file);
    FAIL() << "the official Panda loaded without a tip";
  } catch (const io::UrdfError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), 223);
    EXPECT_EQ(e.element(), "link 'panda_hand'");
    EXPECT_NE(
        e.reason().find("joints 'panda_finger_joint1', 'panda_finger_joint2' lead to movable"),
        std::string::npos)
        << e.what();
    EXPECT_NE(e.reason().find("e.g. 'panda_hand' (where it branches"), std::string::npos)
        << e.what();
    EXPECT_NE(e.reason().find("a leaf: 'panda_leftfinger', 'panda_rightfinger'"), std::string::npos)
        << e.what();
  }
}

TEST(RealRobots, PandaWithDropBeyondTipIsTheBareChain) {
  // The old behaviour: the hand's subtree holds the fingers' joints and is left out whole,
  // the hand (0.73 kg) and the fingers (2 x 0.015 kg, the file's masses) with it.
  const json& arm = fixture().at("arms").at("panda");
  io::UrdfOptions opt = options_of(arm);
  opt.drop_beyond_tip = true;
  const SerialArmDescription d = io::load_urdf(kDir / "panda/panda.urdf", opt);
  double mass = 0.0;
  for (const auto& j : d.joints) mass += j.joint.link.mass;
  EXPECT_NEAR(mass, arm.at("moving_mass").get<double>() - 0.76, 1e-13 * mass);
  EXPECT_TRUE(d.locked_joints.empty());
  EXPECT_EQ(d.merged_links, 1);  // panda_link8, on the chain to the tip
  // What the fixture would see of it: g off by more than 1e-2 of its largest entry.
  const auto bare = make_serial_arm_model<7>(d);
  ASSERT_TRUE(bare.ok) << bare.error;
  SerialArmData<7> data;
  const json& s0 = arm.at("states").at(0);
  const Vector<double, 7> g = gravity(bare.model, data, Vector<double, 7>(vec(s0.at("q"))));
  EXPECT_GT(rel(g, vec(s0.at("g"))), 1e-2);
}

TEST(RealRobots, KinovaWithContinuousJoints) {
  check_dynamics<6>("kinova_j2s6s200");
  const SerialArmDescription d = check_description("kinova_j2s6s200");
  EXPECT_TRUE(std::isinf(d.joints[0].joint.limits.upper));  // continuous
  EXPECT_EQ(d.joints[1].joint.limits.lower, 0.820304748437);
}

TEST(RealRobots, Xarm7WithJointFriction) {
  check_dynamics<7>("xarm7");
  // <dynamics damping friction> of joint1 (the file's values).
  const SerialArmDescription d = check_description("xarm7");
  EXPECT_GT(d.joints[0].joint.friction.viscous, 0.0);
  EXPECT_GT(d.joints[0].joint.friction.coulomb, 0.0);
}

TEST(RealRobots, Z1WithTheGripperLocked) { check_dynamics<6>("z1"); }

TEST(RealRobots, TiagoProLeftArmWithEverythingElseLocked) {
  // Eight joints (the torso's prismatic lift and the left arm): a description for now, as
  // the command line compiles 1..7; the header-only model takes N = 8 here.
  const SerialArmDescription d = check_description("tiago_pro");
  EXPECT_EQ(d.dof(), 8);
  EXPECT_EQ(d.joints[0].joint.type, JointType::prismatic);
  EXPECT_EQ(d.base_link, "base_footprint");
  check_dynamics<8>("tiago_pro");
}

}  // namespace
