// URDF loading: the shipped UR5 and Panda files against their published DH tables (to
// 1e-12), fixed-joint merging and <inertial> rotations, a hand with two fingers locked at
// given positions, a mimic finger, a branch off a chain link locked at its lower limit,
// frame markers, mass-0 tensors and point masses, each against a hand computation;
// <dynamics> and <limit>, the tip option and drop_beyond_tip, loading relative to a
// directory, and every refusal with its file, line, element and reason (nothing printed by
// urdfdom). The published arms of tests/data/real_robots/ are in test_real_robots.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "arms.hpp"
#include "temp_dir.hpp"
#include "rtmanip/io/format.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;
using io::UrdfError;
using io::UrdfOptions;

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}

template <int N>
void expect_same_dynamics(const SerialArmModel<N>& a, const SerialArmModel<N>& b) {
  SerialArmData<N> da, db;
  Random<N> rnd;
  for (int k = 0; k < 20; ++k) {
    const Vector<double, N> q = rnd(3.0), qd = rnd(2.0), qdd = rnd(5.0);
    EXPECT_LT(rel(crba(a, da, q), crba(b, db, q)), 1e-12);
    EXPECT_LT(rel(rnea(a, da, q, qd, qdd), rnea(b, db, q, qd, qdd)), 1e-12);
    EXPECT_LT(rel(gravity(a, da, q), gravity(b, db, q)), 1e-12);
    EXPECT_LT(rel(aba(a, da, q, qd, qdd), aba(b, db, q, qd, qdd)), 1e-12);
    forward_kinematics(a, da, q);
    forward_kinematics(b, db, q);
    EXPECT_LT((da.tip_frame.p - db.tip_frame.p).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((da.tip_frame.R - db.tip_frame.R).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Urdf, ShippedUr5MatchesItsDhTable) {
  UrdfOptions opt;
  opt.tip_link = "tool0";
  const SerialArmDescription desc = io::load_urdf(arm_file("ur5.urdf"), opt);
  EXPECT_EQ(desc.name, "ur5");
  EXPECT_EQ(desc.base_link, "base_link");
  EXPECT_EQ(desc.tip_link, "tool0");
  EXPECT_EQ(desc.joint_names(),
            (std::vector<std::string>{"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                      "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"}));
  const SerialArmModel<6> urdf = checked(make_serial_arm_model<6>(desc));
  const SerialArmModel<6> dh = ur5_from_dh();
  expect_same_dynamics<6>(urdf, dh);
  EXPECT_EQ(urdf.effort_limit(), dh.effort_limit());
  EXPECT_LT((urdf.velocity_limit() - dh.velocity_limit()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((urdf.position_upper() - dh.position_upper()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((urdf.position_lower() - dh.position_lower()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Urdf, ShippedPandaMatchesItsDhTable) {
  UrdfOptions opt;
  opt.tip_link = "panda_link8";
  const SerialArmDescription desc = io::load_urdf(arm_file("panda.urdf"), opt);
  ASSERT_EQ(desc.dof(), 7);
  EXPECT_EQ(desc.joints[3].name, "panda_joint4");
  const SerialArmModel<7> urdf = checked(make_serial_arm_model<7>(desc));
  const SerialArmModel<7> dh = panda_from_dh();
  expect_same_dynamics<7>(urdf, dh);
  EXPECT_EQ(urdf.effort_limit(), dh.effort_limit());
  EXPECT_EQ(urdf.position_lower(), dh.position_lower());
  EXPECT_EQ(urdf.position_upper(), dh.position_upper());
  // Without a tip the chain ends at the last moving link, panda_link7.
  const SerialArmDescription plain = io::load_urdf(arm_file("panda.urdf"));
  EXPECT_EQ(plain.tip_link, "panda_link7");
  EXPECT_LT((plain.tip.p).norm(), 1e-15);
}

// ---- small URDFs ---------------------------------------------------------------------------

std::string robot(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"test\">\n" + body + "</robot>\n";
}
std::string link(const std::string& name, const std::string& inertial = "") {
  return "<link name=\"" + name + "\">" + inertial + "</link>\n";
}
std::string inertial(double mass, const std::string& xyz = "0 0 0",
                     const std::string& rpy = "0 0 0",
                     const std::string& tensor =
                         "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.015\"") {
  return "<inertial><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/><mass value=\"" +
         std::to_string(mass) + "\"/><inertia " + tensor + "/></inertial>";
}
std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& extra = "",
                  const std::string& xyz = "0 0 0.1", const std::string& rpy = "0 0 0") {
  std::string s = "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
                  "\"/><child link=\"" + child + "\"/><origin xyz=\"" + xyz + "\" rpy=\"" + rpy +
                  "\"/>";
  if (type == "revolute" || type == "prismatic")
    s += "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>";
  return s + extra + "</joint>\n";
}
/// base -> a -> b, two revolute joints.
std::string two_links(const std::string& extra = "") {
  return link("base") + link("a", inertial(1.0)) + link("b", inertial(2.0)) +
         joint("j1", "revolute", "base", "a") + joint("j2", "revolute", "a", "b") + extra;
}

TEST(Urdf, FixedJointsMergeAndInertialRotationsAreHonoured) {
  // Link a carries, by a fixed joint at (0.3, 0, 0.1) turned 90 deg about z, a link c whose
  // inertial frame is at (0.05, 0.02, 0) turned 90 deg about x; c has a fixed child d with
  // no inertial (a frame), which must merge to nothing.
  const std::string tensor_c =
      "ixx=\"0.01\" ixy=\"0.002\" ixz=\"0\" iyy=\"0.03\" iyz=\"0\" izz=\"0.025\"";
  const std::string xml =
      robot(link("base") + link("a", inertial(1.5, "0.1 0 0", "0 0 0")) +
            link("c", inertial(0.5, "0.05 0.02 0", "1.5707963267948966 0 0", tensor_c)) +
            link("d") + joint("j1", "revolute", "base", "a", "<axis xyz=\"0 1 0\"/>") +
            joint("fix_c", "fixed", "a", "c", "", "0.3 0 0.1", "0 0 1.5707963267948966") +
            joint("fix_d", "fixed", "c", "d", "", "0 0 0.2"));
  const SerialArmDescription desc = io::parse_urdf(xml, "merge.urdf");
  ASSERT_EQ(desc.dof(), 1);
  const LinkInertia<double>& got = desc.joints[0].joint.link;
  // By hand: c's centre of mass in a's frame: Rz(90) (0.05, 0.02, 0) + (0.3, 0, 0.1)
  // = (0.28, 0.05, 0.1); its tensor in a's axes: R I_c R^T with R = Rz(90) Rx(90),
  // R = [[0, 0, 1], [1, 0, 0], [0, 1, 0]].
  Eigen::Matrix3d R;
  R << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  Eigen::Matrix3d Ic;
  Ic << 0.01, 0.002, 0, 0.002, 0.03, 0, 0, 0, 0.025;
  const Eigen::Vector3d ca(0.1, 0, 0), cc(0.28, 0.05, 0.1);
  const double ma = 1.5, mc = 0.5, m = ma + mc;
  const Eigen::Vector3d c = (ma * ca + mc * cc) / m;
  const auto steiner = [&](double mk, const Eigen::Vector3d& ck) {
    const Eigen::Vector3d dk = ck - c;
    return Eigen::Matrix3d(mk *
                           (dk.squaredNorm() * Eigen::Matrix3d::Identity() - dk * dk.transpose()));
  };
  const Eigen::Matrix3d Ia = Eigen::Vector3d(0.01, 0.02, 0.015).asDiagonal();
  const Eigen::Matrix3d I = Ia + steiner(ma, ca) + R * Ic * R.transpose() + steiner(mc, cc);
  EXPECT_NEAR(got.mass, m, 1e-15);
  EXPECT_LT((got.com - c).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((got.inertia - I).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((desc.joints[0].joint.axis - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  // The tip defaults to the moving link; with tip "d" it is d's frame in a.
  EXPECT_EQ(desc.tip_link, "a");
  UrdfOptions opt;
  opt.tip_link = "d";
  const SerialArmDescription to_d = io::parse_urdf(xml, "merge.urdf", opt);
  EXPECT_EQ(to_d.tip_link, "d");
  EXPECT_LT((to_d.tip.p - Eigen::Vector3d(0.3, 0, 0.3)).norm(), 1e-15);
  EXPECT_NEAR(to_d.joints[0].joint.link.mass, m, 1e-15);
}

TEST(Urdf, FixedJointsBeforeTheFirstJointPlaceTheChain) {
  // world -> (fixed, lifted and turned) base -> j1: the fixed links belong to the base.
  const std::string xml =
      robot(link("world") + link("base", inertial(9.0)) + link("a", inertial(1.0)) +
            joint("mount", "fixed", "world", "base", "", "0 0 0.5", "0 0 0.3") +
            joint("j1", "continuous", "base", "a", "<axis xyz=\"1 0 0\"/>", "0.1 0 0"));
  const SerialArmDescription desc = io::parse_urdf(xml, "mount.urdf");
  ASSERT_EQ(desc.dof(), 1);
  EXPECT_EQ(desc.base_link, "world");
  EXPECT_NEAR(desc.joints[0].joint.link.mass, 1.0, 1e-15);
  const Placement<double> expected =
      placement_xyz_rpy<double>(Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(0, 0, 0.3)) *
      placement_xyz_rpy<double>(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_LT((desc.joints[0].joint.placement.p - expected.p).norm(), 1e-15);
  EXPECT_LT((desc.joints[0].joint.placement.R - expected.R).cwiseAbs().maxCoeff(), 1e-15);
  // continuous: no position limits.
  EXPECT_TRUE(std::isinf(desc.joints[0].joint.limits.lower));
  EXPECT_TRUE(std::isinf(desc.joints[0].joint.limits.upper));
}

TEST(Urdf, DynamicsLimitsAndPrismaticJoints) {
  const std::string xml = robot(
      link("base") + link("a", inertial(1.0)) + link("b", inertial(2.0)) +
      joint("lift", "prismatic", "base", "a",
            "<axis xyz=\"0 0 2\"/><dynamics damping=\"3.5\" friction=\"1.25\"/>") +
      joint("turn", "revolute", "a", "b", "<axis xyz=\"0 -1 0\"/><dynamics damping=\"0.5\"/>"));
  UrdfOptions opt;
  opt.coulomb_width = 0.02;
  const SerialArmDescription desc = io::parse_urdf(xml, "dyn.urdf", opt);
  ASSERT_EQ(desc.dof(), 2);
  const auto& lift = desc.joints[0].joint;
  EXPECT_EQ(lift.type, JointType::prismatic);
  EXPECT_LT((lift.axis - Eigen::Vector3d::UnitZ()).norm(), 1e-15);  // normalised
  EXPECT_EQ(lift.friction.viscous, 3.5);
  EXPECT_EQ(lift.friction.coulomb, 1.25);
  EXPECT_EQ(lift.friction.coulomb_width, 0.02);
  EXPECT_EQ(lift.limits.lower, -1.0);
  EXPECT_EQ(lift.limits.upper, 1.0);
  EXPECT_EQ(lift.limits.effort, 10.0);
  EXPECT_EQ(lift.limits.velocity, 2.0);
  EXPECT_EQ(desc.joints[1].joint.type, JointType::revolute);
  EXPECT_EQ(desc.joints[1].joint.friction.viscous, 0.5);
  EXPECT_EQ(desc.joints[1].joint.friction.coulomb, 0.0);
  const SerialArmModel<2> m = checked(make_serial_arm_model<2>(desc));
  EXPECT_EQ(m.viscous_friction(), Eigen::Vector2d(3.5, 0.5));
  // The friction torque of the plant: viscous + Coulomb tanh(qd / width).
  const SerialArmPlant<2> plant(m);
  const Eigen::Vector2d qd(0.01, -0.3);
  EXPECT_NEAR(plant.friction(qd)(0), 3.5 * 0.01 + 1.25 * std::tanh(0.01 / 0.02), 1e-15);
}

std::string num(double v) { return rtmanip::io::format_number(v, 17); }
/// A diagonal tensor as <inertia> attributes.
std::string diag(double ixx, double iyy, double izz) {
  return "ixx=\"" + num(ixx) + "\" ixy=\"0\" ixz=\"0\" iyy=\"" + num(iyy) + "\" iyz=\"0\" izz=\"" +
         num(izz) + "\"";
}
/// A joint with its own <origin>, <axis> and <limit> (and `extra` elements).
std::string limited(const std::string& name, const std::string& type, const std::string& parent,
                    const std::string& child, const std::string& xyz, const std::string& axis,
                    double lower, double upper, const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/><origin xyz=\"" + xyz +
         "\" rpy=\"0 0 0\"/><axis xyz=\"" + axis + "\"/><limit lower=\"" + num(lower) +
         "\" upper=\"" + num(upper) + "\" effort=\"10\" velocity=\"2\"/>" + extra + "</joint>\n";
}
/// The 1-based line of the first occurrence of `needle` in `text` (0, and a failure, if none).
int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) {
    ADD_FAILURE() << "'" << needle << "' is not in the file";
    return 0;
  }
  const auto end = text.begin() + static_cast<std::ptrdiff_t>(at);
  return 1 + static_cast<int>(std::count(text.begin(), end, '\n'));
}

/// m (|d|^2 E - d d^T), d = c_k - c: the parallel-axis term of a mass m_k at c_k about c.
Eigen::Matrix3d steiner(double mk, const Eigen::Vector3d& ck, const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = ck - c;
  return mk * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}
/// Rigid bodies (mass, centre of mass, tensor about it, all in one frame) merged by hand.
LinkInertia<double> by_hand(const std::vector<LinkInertia<double>>& parts) {
  LinkInertia<double> r;
  for (const auto& p : parts) r.mass += p.mass;
  for (const auto& p : parts) r.com += p.mass * p.com / r.mass;
  for (const auto& p : parts) r.inertia += p.inertia + steiner(p.mass, p.com, r.com);
  return r;
}
void expect_inertia(const LinkInertia<double>& got, const LinkInertia<double>& want) {
  // Sums of a few products of exact inputs: rounding only.
  EXPECT_NEAR(got.mass, want.mass, 1e-15);
  EXPECT_LT((got.com - want.com).cwiseAbs().maxCoeff(), 1e-15) << got.com.transpose();
  EXPECT_LT((got.inertia - want.inertia).cwiseAbs().maxCoeff(), 1e-15) << got.inertia;
}

TEST(Urdf, TipChoosesOneBranchAndTheOtherIsLocked) {
  // base -> a -> b, with a second movable branch a -> f (a finger, prismatic along x at
  // (0, 0, 0.1) in a, limits [-1, 1], so locked at 0 by default).
  const std::string xml = robot(two_links() + link("f", inertial(0.1)) +
                                joint("finger", "prismatic", "a", "f", "<axis xyz=\"1 0 0\"/>"));
  try {
    (void)io::parse_urdf(xml, "tree.urdf");
    FAIL() << "a branching tree was accepted";
  } catch (const UrdfError& e) {
    EXPECT_EQ(e.file(), "tree.urdf");
    EXPECT_EQ(e.line(), line_of(xml, "<link name=\"a\""));
    EXPECT_EQ(e.element(), "link 'a'");
    EXPECT_NE(e.reason().find("branches"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("joints 'j2', 'finger' lead to movable joints"), std::string::npos)
        << e.what();
    // The candidates: the link where it branches and the leaves.
    EXPECT_NE(e.reason().find("name the tip link"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("'a' (where it branches"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("a leaf: 'b', 'f'"), std::string::npos) << e.what();
  }
  UrdfOptions opt;
  opt.tip_link = "b";
  const SerialArmDescription to_b = io::parse_urdf(xml, "tree.urdf", opt);
  EXPECT_EQ(to_b.joint_names(), (std::vector<std::string>{"j1", "j2"}));
  // a (1 kg at its origin) carries the finger (0.1 kg at (0, 0, 0.1)): 1.1 kg at
  // (0, 0, 0.01/1.1).
  const Eigen::Matrix3d I = Eigen::Vector3d(0.01, 0.02, 0.015).asDiagonal();
  expect_inertia(to_b.joints[0].joint.link, by_hand({{1.0, Eigen::Vector3d::Zero(), I},
                                                     {0.1, Eigen::Vector3d(0, 0, 0.1), I}}));
  ASSERT_EQ(to_b.locked_joints.size(), 1u);
  EXPECT_EQ(to_b.locked_joints[0].name, "finger");
  EXPECT_EQ(to_b.locked_joints[0].value, 0.0);
  EXPECT_EQ(to_b.locked_joints[0].leader, "");
  EXPECT_EQ(to_b.merged_links, 1);
  // To f: j2 is locked and b (2 kg at (0, 0, 0.1)) merges into a.
  opt.tip_link = "f";
  const SerialArmDescription to_f = io::parse_urdf(xml, "tree.urdf", opt);
  EXPECT_EQ(to_f.joint_names(), (std::vector<std::string>{"j1", "finger"}));
  EXPECT_NEAR(to_f.joints[0].joint.link.mass, 3.0, 1e-15);
  ASSERT_EQ(to_f.locked_joints.size(), 1u);
  EXPECT_EQ(to_f.locked_joints[0].name, "j2");
  // drop_beyond_tip: the bare chain, the finger left out.
  opt.tip_link = "b";
  opt.drop_beyond_tip = true;
  const SerialArmDescription bare = io::parse_urdf(xml, "tree.urdf", opt);
  EXPECT_NEAR(bare.joints[0].joint.link.mass, 1.0, 1e-15);
  EXPECT_TRUE(bare.locked_joints.empty());
  EXPECT_EQ(bare.merged_links, 0);
}

// ---- a hand with two fingers ---------------------------------------------------------------

// base -j1 (z, at (0, 0, 0.1))-> a (1 kg) -wrist (fixed, at (0, 0, 0.2))-> hand (0.6 kg,
// centre of mass (0, 0, 0.03)), and two prismatic fingers from (0, 0, 0.05) in the hand:
// finger_l along +y to fl, finger_r along -y to fr (0.02 kg each, centre of mass (0, 0, 0.01)
// in their frames), limits [0, 0.04]. `finger_r_extra` goes into finger_r (a <mimic>).
const Eigen::Matrix3d kIa = Eigen::Vector3d(0.01, 0.02, 0.015).asDiagonal();
const Eigen::Matrix3d kIhand = Eigen::Vector3d(0.001, 0.002, 0.003).asDiagonal();
const Eigen::Matrix3d kIfinger = Eigen::Vector3d(2e-6, 1e-6, 2e-6).asDiagonal();
std::string hand_urdf(const std::string& finger_r_extra = "") {
  return robot(link("base") + link("a", inertial(1.0)) +
               link("hand", inertial(0.6, "0 0 0.03", "0 0 0", diag(0.001, 0.002, 0.003))) +
               link("fl", inertial(0.02, "0 0 0.01", "0 0 0", diag(2e-6, 1e-6, 2e-6))) +
               link("fr", inertial(0.02, "0 0 0.01", "0 0 0", diag(2e-6, 1e-6, 2e-6))) +
               joint("j1", "revolute", "base", "a") +
               joint("wrist", "fixed", "a", "hand", "", "0 0 0.2") +
               limited("finger_l", "prismatic", "hand", "fl", "0 0 0.05", "0 1 0", 0.0, 0.04) +
               limited("finger_r", "prismatic", "hand", "fr", "0 0 0.05", "0 -1 0", 0.0, 0.04,
                       finger_r_extra));
}
/// The hand's body in a's frame with the fingers open by yl (+y) and yr (-y), by hand: the
/// hand's centre of mass at 0.2 + 0.03, a finger's frame at (0, +-y, 0.25) and its centre
/// of mass 0.01 above; no rotation anywhere, so the tensors add as they are.
LinkInertia<double> hand_body(double yl, double yr) {
  return by_hand({{1.0, Eigen::Vector3d::Zero(), kIa},
                  {0.6, Eigen::Vector3d(0, 0, 0.23), kIhand},
                  {0.02, Eigen::Vector3d(0, yl, 0.26), kIfinger},
                  {0.02, Eigen::Vector3d(0, -yr, 0.26), kIfinger}});
}

TEST(Urdf, HandWithTwoFingersLockedAtGivenPositions) {
  const std::string xml = hand_urdf();
  UrdfOptions opt;
  opt.tip_link = "hand";  // where the fingers branch
  opt.locked_joints = {{"finger_l", 0.01}, {"finger_r", 0.03}};
  const SerialArmDescription d = io::parse_urdf(xml, "hand.urdf", opt);
  ASSERT_EQ(d.dof(), 1);
  expect_inertia(d.joints[0].joint.link, hand_body(0.01, 0.03));
  EXPECT_EQ(d.tip_link, "hand");
  EXPECT_LT((d.tip.p - Eigen::Vector3d(0, 0, 0.2)).norm(), 1e-15);
  ASSERT_EQ(d.locked_joints.size(), 2u);  // file order
  EXPECT_EQ(d.locked_joints[0].name, "finger_l");
  EXPECT_EQ(d.locked_joints[0].value, 0.01);
  EXPECT_EQ(d.locked_joints[1].name, "finger_r");
  EXPECT_EQ(d.locked_joints[1].value, 0.03);
  EXPECT_EQ(d.merged_links, 3);  // hand, fl, fr
  // By default both are at 0 (inside [0, 0.04]).
  opt.locked_joints.clear();
  const SerialArmDescription closed = io::parse_urdf(xml, "hand.urdf", opt);
  expect_inertia(closed.joints[0].joint.link, hand_body(0.0, 0.0));
  // drop_beyond_tip with the tip at a: the hand's fixed subtree holds movable joints and is
  // left out whole (the old behaviour); with the tip at the hand, the hand is on the chain.
  opt.drop_beyond_tip = true;
  opt.tip_link = "a";
  const SerialArmDescription bare_a = io::parse_urdf(xml, "hand.urdf", opt);
  expect_inertia(bare_a.joints[0].joint.link, {1.0, Eigen::Vector3d::Zero(), kIa});
  EXPECT_EQ(bare_a.merged_links, 0);
  opt.tip_link = "hand";
  const SerialArmDescription bare_hand = io::parse_urdf(xml, "hand.urdf", opt);
  expect_inertia(
      bare_hand.joints[0].joint.link,
      by_hand({{1.0, Eigen::Vector3d::Zero(), kIa}, {0.6, Eigen::Vector3d(0, 0, 0.23), kIhand}}));
  EXPECT_EQ(bare_hand.merged_links, 1);
}

TEST(Urdf, MimicFingerFollowsItsLeader) {
  // finger_r = 2 finger_l + 0.005: finger_l at 0.015 puts finger_r at 0.035, at 0 (its
  // default) at 0.005.
  const std::string xml =
      hand_urdf("<mimic joint=\"finger_l\" multiplier=\"2\" offset=\"0.005\"/>");
  UrdfOptions opt;
  opt.tip_link = "hand";
  opt.locked_joints = {{"finger_l", 0.015}};
  const SerialArmDescription d = io::parse_urdf(xml, "mimic.urdf", opt);
  expect_inertia(d.joints[0].joint.link, hand_body(0.015, 0.035));
  ASSERT_EQ(d.locked_joints.size(), 2u);
  EXPECT_EQ(d.locked_joints[1].name, "finger_r");
  EXPECT_NEAR(d.locked_joints[1].value, 0.035, 1e-17);
  EXPECT_EQ(d.locked_joints[1].leader, "finger_l");
  opt.locked_joints.clear();
  const SerialArmDescription by_default = io::parse_urdf(xml, "mimic.urdf", opt);
  expect_inertia(by_default.joints[0].joint.link, hand_body(0.0, 0.005));
}

TEST(Urdf, BranchOffAChainLinkLocksAtItsLowerLimitWhereZeroIsOutside) {
  // base -> a -> b, and a revolute branch a -> c about z at (0.2, 0, 0) with limits
  // [0.3, 1]: 0 is outside, so it locks at 0.3. c: 0.5 kg, centre of mass (0.1, 0, 0) in its
  // frame, tensor diag(0.001, 0.004, 0.005). In a's frame, by hand: the centre of mass at
  // (0.2 + 0.1 cos 0.3, 0.1 sin 0.3, 0) and the tensor Rz(0.3) I Rz(0.3)^T.
  const std::string xml =
      robot(two_links() + link("c", inertial(0.5, "0.1 0 0", "0 0 0", diag(0.001, 0.004, 0.005))) +
            limited("side", "revolute", "a", "c", "0.2 0 0", "0 0 1", 0.3, 1.0));
  UrdfOptions opt;
  opt.tip_link = "b";
  const SerialArmDescription d = io::parse_urdf(xml, "side.urdf", opt);
  const double t = 0.3;
  Eigen::Matrix3d Rz;
  Rz << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
  const Eigen::Matrix3d Ic = Eigen::Vector3d(0.001, 0.004, 0.005).asDiagonal();
  expect_inertia(d.joints[0].joint.link,
                 by_hand({{1.0, Eigen::Vector3d::Zero(), kIa},
                          {0.5, Eigen::Vector3d(0.2 + 0.1 * std::cos(t), 0.1 * std::sin(t), 0),
                           Rz * Ic * Rz.transpose()}}));
  ASSERT_EQ(d.locked_joints.size(), 1u);
  EXPECT_EQ(d.locked_joints[0].name, "side");
  EXPECT_EQ(d.locked_joints[0].value, 0.3);
  EXPECT_EQ(d.merged_links, 1);
  // The same rule where 0 lies above the limits: the lower limit.
  const std::string below =
      robot(two_links() + link("c", inertial(0.5)) +
            limited("side", "revolute", "a", "c", "0.2 0 0", "0 0 1", -1.0, -0.4));
  EXPECT_EQ(io::parse_urdf(below, "side.urdf", opt).locked_joints[0].value, -1.0);
}

TEST(Urdf, FloatingJointOffTheChainIsLockedAtIdentity) {
  // A payload on a floating joint at (0.1, 0, 0.1) in a weighs as if it were fixed there.
  const std::string payload = link("p", inertial(0.3));
  const auto with = [&](const char* type) {
    return robot(two_links() + payload + joint("free", type, "a", "p", "", "0.1 0 0.1"));
  };
  UrdfOptions opt;
  opt.tip_link = "b";
  const SerialArmDescription d = io::parse_urdf(with("floating"), "float.urdf", opt);
  const SerialArmDescription fixed = io::parse_urdf(with("fixed"), "fixed.urdf", opt);
  expect_inertia(d.joints[0].joint.link, fixed.joints[0].joint.link);
  EXPECT_NEAR(d.joints[0].joint.link.mass, 1.3, 1e-15);
  ASSERT_EQ(d.locked_joints.size(), 1u);
  EXPECT_EQ(d.locked_joints[0].name, "free");
  EXPECT_EQ(d.locked_joints[0].value, 0.0);
}

TEST(Urdf, JointsOfTheBaseAreLockedAndCarryNothing) {
  // A wheel on the base (before the first movable joint) belongs to the base: reported as
  // locked, its mass on no moving body.
  const std::string xml =
      robot(two_links() + link("wheel", inertial(5.0)) +
            joint("wheel_joint", "continuous", "base", "wheel", "<axis xyz=\"0 1 0\"/>"));
  UrdfOptions opt;
  opt.tip_link = "b";
  const SerialArmDescription d = io::parse_urdf(xml, "wheel.urdf", opt);
  EXPECT_NEAR(d.joints[0].joint.link.mass + d.joints[1].joint.link.mass, 3.0, 1e-15);
  ASSERT_EQ(d.locked_joints.size(), 1u);
  EXPECT_EQ(d.locked_joints[0].name, "wheel_joint");
  EXPECT_EQ(d.merged_links, 0);
}

TEST(Urdf, FrameMarkersAndMassZeroTensorsAreTakenAsGiven) {
  // a (1 kg) carries a frame marker (mass 0, zero tensor: nothing) and a mass-0 body with a
  // tensor diag(0.001, 0.002, 0.003), fixed 0.5 m away turned 90 deg about x: a mass-0 body
  // has no parallel-axis term, so a's tensor gains Rx(90) diag(1, 2, 3) Rx(90)^T 1e-3 =
  // diag(1, 3, 2) 1e-3 and its mass and centre of mass stay.
  const std::string zero_tensor = diag(0, 0, 0);
  const std::string xml =
      robot(link("base") + link("a", inertial(1.0)) +
            link("marker", inertial(0.0, "0 0 0", "0 0 0", zero_tensor)) +
            link("rotor", inertial(0.0, "0 0 0", "0 0 0", diag(0.001, 0.002, 0.003))) +
            joint("j1", "revolute", "base", "a") +
            joint("fix_marker", "fixed", "a", "marker", "", "0 0 0.3") +
            joint("fix_rotor", "fixed", "a", "rotor", "", "0.5 0 0", "1.5707963267948966 0 0"));
  UrdfOptions opt;
  opt.tip_link = "marker";
  const SerialArmDescription d = io::parse_urdf(xml, "markers.urdf", opt);
  const Eigen::Matrix3d rotor = Eigen::Vector3d(0.001, 0.003, 0.002).asDiagonal();
  expect_inertia(d.joints[0].joint.link,
                 {1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d(kIa + rotor)});
  EXPECT_EQ(d.merged_links, 2);
  EXPECT_LT((d.tip.p - Eigen::Vector3d(0, 0, 0.3)).norm(), 1e-15);
}

TEST(Urdf, PointMassesLoad) {
  // One joint about z carrying a point mass of 0.5 kg at (0.3, 0, 0) and, fixed to it 0.1
  // above, one of 0.2 kg at (0, 0.4, 0) in its frame: M = 0.5 0.3^2 + 0.2 0.4^2 = 0.077. A
  // tensor of zero is positive semi-definite and meets the triangle inequality; the two
  // merged are a rod (principal moments 0, I, I), on the triangle inequality's edge.
  const std::string zero = diag(0, 0, 0);
  const std::string xml = robot(link("base") + link("a", inertial(0.5, "0.3 0 0", "0 0 0", zero)) +
                                link("p", inertial(0.2, "0 0.4 0", "0 0 0", zero)) +
                                joint("j1", "revolute", "base", "a", "<axis xyz=\"0 0 1\"/>") +
                                joint("fix", "fixed", "a", "p"));
  const SerialArmDescription d = io::parse_urdf(xml, "points.urdf");
  const SerialArmModel<1> m = checked(make_serial_arm_model<1>(d));
  SerialArmData<1> data;
  EXPECT_NEAR(crba(m, data, Vector<double, 1>(0.7))(0, 0), 0.077, 1e-15);
}

TEST(Urdf, AMassLessMovingBodyLoadsAndTheModelCheckIsTheGuard) {
  // base -j1 (about x, urdfdom's default axis)-> a (no <inertial>) -j2 (about y)-> b: the
  // loader takes it, and b (2 kg, 0.2 above j1, its own tensor) keeps M(0) positive definite.
  const std::string two = robot(link("base") + link("a") + link("b", inertial(2.0)) +
                                joint("j1", "revolute", "base", "a") +
                                joint("j2", "revolute", "a", "b", "<axis xyz=\"0 1 0\"/>"));
  const SerialArmDescription d = io::parse_urdf(two, "massless.urdf");
  EXPECT_EQ(d.joints[0].joint.link.mass, 0.0);
  const auto ok = make_serial_arm_model<2>(d);
  EXPECT_TRUE(ok.ok) << ok.error;
  // One joint moving nothing but a frame marker: M(0) = 0, which the model refuses.
  const std::string nothing =
      robot(link("base") + link("a", inertial(0.0, "0 0 0", "0 0 0", diag(0, 0, 0))) +
            joint("j1", "revolute", "base", "a"));
  const auto refused = make_serial_arm_model<1>(io::parse_urdf(nothing, "massless.urdf"));
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.error.find("the mass matrix is not positive definite at q = 0"),
            std::string::npos)
      << refused.error;
}

// ---- refusals ------------------------------------------------------------------------------

/// One refusal: the file, what is expected of the error (the element, the text whose line
/// it must give, "" for none, part of the reason, the option at fault).
struct Refusal {
  std::string name, xml;
  UrdfOptions options;
  std::string element, at, reason, option;
};

UrdfOptions with_tip(const std::string& tip) {
  UrdfOptions o;
  o.tip_link = tip;
  return o;
}
UrdfOptions locking(const std::string& joint, double value, const std::string& tip = "hand") {
  UrdfOptions o = with_tip(tip);
  o.locked_joints[joint] = value;
  return o;
}

std::vector<Refusal> refusals() {
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  const std::string two = two_links();
  const std::string not_psd =
      "ixx=\"0.01\" ixy=\"0.02\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"";
  const std::string mimic_hand = hand_urdf("<mimic joint=\"finger_l\"/>");
  UrdfOptions zero_width;
  zero_width.coulomb_width = 0.0;
  UrdfOptions drop = locking("finger_l", 0.01);
  drop.drop_beyond_tip = true;
  // A revolute joint a -> `name` (about y, limits [-1, 1]) that mimics `leader`.
  const auto mimic = [](const std::string& name, const std::string& leader) {
    return limited(name, "revolute", "a", name, "0 0 0.1", "0 1 0", -1.0, 1.0,
                   "<mimic joint=\"" + leader + "\"/>");
  };
  return {
      {"syntax_error",
       robot(link("base") + "<link name=\"a\">\n</lnk>\n"),
       {},
       "",
       "</lnk>",
       "not a valid URDF (Error reading end tag.)",
       ""},
      {"no_robot_element",
       "<?xml version=\"1.0\"?>\n<rabbit/>\n",
       {},
       "",
       "",
       "not a valid URDF (Could not find the 'robot' element",
       ""},
      {"joint_without_limits",
       robot(link("base") + link("a") +
             "<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/>"
             "</joint>\n"),
       {},
       "joint 'j'",
       "<joint name=\"j\"",
       "does not specify limits",
       ""},
      {"unknown_child_link",
       robot(two + joint("j3", "revolute", "b", "ghost")),
       {},
       "joint 'j3'",
       "<joint name=\"j3\"",
       "child link [ghost] of joint [j3] not found",
       ""},
      {"non_finite_inertia",
       robot(link("base") + link("a", inertial(1.0, "0 0 0", "0 0 0", diag(0.01, 0.01, kInf))) +
             joint("j1", "revolute", "base", "a")),
       {},
       "link 'a'",
       "<link name=\"a\"",
       "izz is not a valid double",
       ""},
      {"non_finite_mass",
       robot(link("base") + link("a", inertial(kNaN)) + joint("j1", "revolute", "base", "a")),
       {},
       "link 'a'",
       "<link name=\"a\"",
       "mass [nan] is not a float",
       ""},
      {"two_parents",
       robot(two + joint("j3", "revolute", "b", "a")),
       {},
       "joint 'j3'",
       "<joint name=\"j3\"",
       "link 'a' already has the parent joint 'j1'",
       ""},
      {"cycle",
       robot(two + link("c", inertial(1.0)) + link("d", inertial(1.0)) +
             joint("j3", "revolute", "c", "d") + joint("j4", "revolute", "d", "c")),
       {},
       "joint 'j3'",
       "<joint name=\"j3\"",
       "the joints form a cycle (link 'c' is its own ancestor)",
       ""},
      {"second_root",
       robot(two + link("stray", inertial(1.0))),
       {},
       "link 'stray'",
       "<link name=\"stray\"",
       "a second root link (the first is 'base')",
       ""},
      {"branching_without_tip",
       robot(two + link("f", inertial(0.1)) + joint("finger", "prismatic", "a", "f")),
       {},
       "link 'a'",
       "<link name=\"a\"",
       "the tree branches here",
       ""},
      {"unknown_tip", robot(two), with_tip("nowhere"), "link 'nowhere'", "",
       "the tip link does not exist", "tip_link"},
      {"tip_is_the_root", robot(two), with_tip("base"), "link 'base'", "<link name=\"base\"",
       "the chain from link 'base' to the tip has no movable joint", "tip_link"},
      {"no_movable_joint",
       robot(link("base") + link("a", inertial(1.0)) + joint("j1", "fixed", "base", "a")),
       {},
       "",
       "",
       "the chain from link 'base' has no movable joint",
       ""},
      {"floating_on_the_chain",
       robot(link("base") + link("a", inertial(1.0)) + joint("free", "floating", "base", "a")),
       {},
       "joint 'free'",
       "<joint name=\"free\"",
       "floating joints are not supported on the chain",
       ""},
      {"planar_on_the_chain",
       robot(link("base") + link("a", inertial(1.0)) + joint("slide", "planar", "base", "a")),
       {},
       "joint 'slide'",
       "<joint name=\"slide\"",
       "planar joints are not supported on the chain",
       ""},
      {"mimic_on_the_chain",
       robot(two + link("c", inertial(1.0)) +
             joint("j3", "revolute", "b", "c", "<mimic joint=\"j2\" multiplier=\"2\"/>")),
       {},
       "joint 'j3'",
       "<joint name=\"j3\"",
       "mimic joints are not supported on the chain (joint 'j2' drives it)",
       ""},
      {"zero_axis",
       robot(link("base") + link("a", inertial(1.0)) +
             joint("j1", "revolute", "base", "a", "<axis xyz=\"0 0 0\"/>")),
       {},
       "joint 'j1'",
       "<joint name=\"j1\"",
       "the joint axis is zero",
       ""},
      {"negative_mass",
       robot(link("base") + link("a", inertial(-2.0)) + joint("j1", "revolute", "base", "a")),
       {},
       "link 'a'",
       "<link name=\"a\"",
       "link mass must be finite and >= 0",
       ""},
      {"tensor_not_positive_semi_definite",
       robot(link("base") + link("a", inertial(1.0, "0 0 0", "0 0 0", not_psd)) +
             joint("j1", "revolute", "base", "a")),
       {},
       "link 'a'",
       "<link name=\"a\"",
       "link inertia must be positive semi-definite",
       ""},
      {"tensor_breaks_the_triangle_inequality",
       robot(link("base") + link("a", inertial(1.0, "0 0 0", "0 0 0", diag(0.01, 0.01, 0.05))) +
             joint("j1", "revolute", "base", "a")),
       {},
       "link 'a'",
       "<link name=\"a\"",
       "link inertia violates the triangle inequality",
       ""},
      {"coulomb_width_not_positive", robot(two), zero_width, "", "",
       "the Coulomb smoothing width must be > 0", "coulomb_width"},
      {"locked_unknown_joint", hand_urdf(), locking("thumb", 0.0), "joint 'thumb'", "",
       "locked_joints names no joint of the URDF", "locked_joints"},
      {"locked_fixed_joint", hand_urdf(), locking("wrist", 0.0, "a"), "joint 'wrist'",
       "<joint name=\"wrist\"", "is a fixed joint", "locked_joints"},
      {"locked_chain_joint", hand_urdf(), locking("j1", 0.5), "joint 'j1'", "<joint name=\"j1\"",
       "is on the chain (it moves)", "locked_joints"},
      {"locked_mimic_joint", mimic_hand, locking("finger_r", 0.01), "joint 'finger_r'",
       "<joint name=\"finger_r\"",
       "is a mimic joint (it follows joint 'finger_l'); name its leader", "locked_joints"},
      {"locked_floating_joint",
       robot(two + link("p", inertial(0.3)) + joint("free", "floating", "a", "p")),
       locking("free", 0.1, "b"), "joint 'free'", "<joint name=\"free\"",
       "is locked at identity and takes no value", "locked_joints"},
      {"locked_value_not_finite", hand_urdf(), locking("finger_l", kNaN), "joint 'finger_l'",
       "<joint name=\"finger_l\"", "the locked value must be finite", "locked_joints"},
      {"locked_value_outside_the_limits", hand_urdf(), locking("finger_l", 0.05),
       "joint 'finger_l'", "<joint name=\"finger_l\"",
       "the locked value 0.05 is outside the joint's limits [0, 0.04]", "locked_joints"},
      {"locked_with_drop_beyond_tip", hand_urdf(), drop, "joint 'finger_l'",
       "<joint name=\"finger_l\"", "nothing is locked with drop_beyond_tip", "locked_joints"},
      {"mimic_of_a_chain_joint", robot(two + link("f", inertial(0.1)) + mimic("f", "j2")),
       with_tip("b"), "joint 'f'", "<joint name=\"f\"",
       "follows joint 'j2' (mimic), which is on the chain", ""},
      {"mimic_of_no_joint", hand_urdf("<mimic joint=\"ghost\"/>"), with_tip("hand"),
       "joint 'finger_r'", "<joint name=\"finger_r\"",
       "follows joint 'ghost' (mimic), which does not exist", ""},
      {"mimic_of_a_fixed_joint", hand_urdf("<mimic joint=\"wrist\"/>"), with_tip("hand"),
       "joint 'finger_r'", "<joint name=\"finger_r\"",
       "follows joint 'wrist' (mimic), which is not a revolute", ""},
      {"mimic_cycle",
       robot(two + link("f", inertial(0.1)) + link("g", inertial(0.1)) + mimic("f", "g") +
             mimic("g", "f")),
       with_tip("b"), "joint 'f'", "<joint name=\"f\"",
       "follows joint 'g' (mimic) in a cycle of mimic joints", ""},
  };
}

class UrdfRefusal : public testing::TestWithParam<Refusal> {};

TEST_P(UrdfRefusal, NamesTheFileTheLineTheElementAndTheReason) {
  const Refusal& c = GetParam();
  testing::internal::CaptureStderr();
  try {
    (void)io::parse_urdf(c.xml, "bad.urdf", c.options);
    ADD_FAILURE() << "accepted; expected: " << c.element << ": " << c.reason;
  } catch (const UrdfError& e) {
    const int line = c.at.empty() ? 0 : line_of(c.xml, c.at);
    EXPECT_EQ(e.file(), "bad.urdf");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.element(), c.element) << e.what();
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
    EXPECT_EQ(e.option(), c.option) << e.what();
    // what() = "file:line: element: reason", without the parts that are not known.
    const std::string where = "bad.urdf" + (line > 0 ? ":" + std::to_string(line) : std::string());
    const std::string element = c.element.empty() ? "" : c.element + ": ";
    EXPECT_EQ(std::string(e.what()), where + ": " + element + e.reason());
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");  // urdfdom's diagnostics captured
}

INSTANTIATE_TEST_SUITE_P(Urdf, UrdfRefusal, testing::ValuesIn(refusals()),
                         [](const testing::TestParamInfo<Refusal>& p) { return p.param.name; });

TEST(Urdf, ModelChecksNameTheJoint) {
  // URDF-level fine, refused by the model check (effort limit 0): the message names the arm
  // and the joint.
  std::string body = two_links();
  const std::string from = "effort=\"10\"";
  body.replace(body.rfind(from), from.size(), "effort=\"0\"");
  const SerialArmDescription desc = io::parse_urdf(robot(body), "zero_effort.urdf");
  const auto r = make_serial_arm_model<2>(desc);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "test: joint 'j2': effort limit must be > 0");
  const auto wrong_n = make_serial_arm_model<3>(desc);
  EXPECT_EQ(wrong_n.error, "test: has 2 joints, the model was asked for 3");
  const auto no_drives = make_serial_arm_drives<2>(desc);
  EXPECT_EQ(no_drives.error, "test: joint 'j1': has no drive");
}

TEST(Urdf, FilesAndDirectories) {
  try {
    (void)io::load_urdf("/nonexistent/arm.urdf");
    FAIL();
  } catch (const UrdfError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/arm.urdf");
    EXPECT_NE(e.reason().find("cannot open"), std::string::npos);
  }
  const std::filesystem::path dir = std::filesystem::path(RTMANIP_SOURCE_DIR) / "config";
  const SerialArmDescription a = io::load_urdf(dir, "serial_arm/ur5.urdf", UrdfOptions{});
  const SerialArmDescription b =
      io::load_urdf("/ignored", dir / "serial_arm/ur5.urdf", UrdfOptions{});
  EXPECT_EQ(a.dof(), 6);
  EXPECT_EQ(b.dof(), 6);
  // A URDF error inside a file names the file.
  const std::filesystem::path tmp = rtmanip::test::fresh_test_dir() / "bad_arm.urdf";
  {
    std::ofstream out(tmp);
    out << robot(link("base") + link("a", inertial(-1.0)) + joint("j1", "revolute", "base", "a"));
  }
  try {
    (void)io::load_urdf(tmp);
    FAIL();
  } catch (const UrdfError& e) {
    // Line 4: the XML declaration, <robot>, base, then a.
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(std::string(e.what()),
              tmp.string() + ":4: link 'a': link mass must be finite and >= 0");
  }
  std::filesystem::remove(tmp);
}

}  // namespace
