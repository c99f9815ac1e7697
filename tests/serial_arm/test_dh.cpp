// Serial arms from DH tables: the seed 003 arm reproduces DhArm<3> (dynamics to 1e-12 and
// the Table 3 near-minimum-time closed loop to 1e-9 ms), standard and modified DH tables of
// the same arm build the same model, and the seed 003 arm described three ways (DH rows, a
// URDF of it, DhArm) agrees to 1e-12.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "arms.hpp"
#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/io/format.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;
using Arm3 = DhArm<3>;
using Plant3 = SerialArmPlant<3>;
using V3 = Eigen::Vector3d;

SerialArmModel<3> seed003_model(GyrationAbout about = GyrationAbout::link_origin) {
  return checked(
      make_serial_arm_model(serial_arm_spec_from_dh_arm(paper_three_link_params<double>(about))));
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}

TEST(SerialArmDh, Seed003ArmReproducesDhArm) {
  for (GyrationAbout about : {GyrationAbout::link_origin, GyrationAbout::com}) {
    const Arm3 arm(paper_three_link_params<double>(about));
    const SerialArmModel<3> model = seed003_model(about);
    const Plant3 plant(model);
    SerialArmData<3> d;
    Random<3> rnd;
    for (int k = 0; k < 50; ++k) {
      const V3 q = rnd(3.0), qd = rnd(3.0), qdd = rnd(10.0), u = rnd(200.0);
      // Relative to the size of each quantity (1 + max |entry|).
      EXPECT_LT(rel(crba(model, d, q), arm.mass_matrix(q)), 1e-12);
      EXPECT_LT(rel(rnea(model, d, q, qd, qdd), arm.inverse_dynamics(q, qd, qdd)), 1e-12);
      EXPECT_LT(rel(gravity(model, d, q), arm.gravity(q)), 1e-12);
      EXPECT_LT(rel(bias(model, d, q, qd), arm.bias(q, qd)), 1e-12);
      EXPECT_LT(rel(coriolis_matrix(model, d, q, qd), arm.coriolis_matrix(q, qd)), 1e-12);
      EXPECT_LT(rel(aba(model, d, q, qd, u), arm.forward_dynamics(q, qd, u)), 1e-12);
      EXPECT_LT(rel(forward_dynamics_crba(model, d, q, qd, u), arm.forward_dynamics(q, qd, u)),
                1e-12);
      Arm3::State x;
      x << q, qd;
      EXPECT_LT(rel(plant.derivative(0.0, x, u), arm.derivative(0.0, x, u)), 1e-12);
      EXPECT_NEAR(plant.energy(x), arm.energy(x), 1e-12 * (1.0 + std::abs(arm.energy(x))));
      forward_kinematics(model, d, q);
      const auto f = arm.forward_kinematics(q);
      EXPECT_LT((d.tip_frame.p - f[2].p).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_LT((d.tip_frame.R - f[2].R).cwiseAbs().maxCoeff(), 1e-15);
    }
  }
}

// ---- Table 3: the near-minimum-time closed loop (tests/near_min_time/) on both models ----

struct Case {
  char name;
  double x0[6];
  double qf[3];
};
const Case kCases[3] = {
    {'A', {-7.7, -24.8, 73.55, 2.03, 314.55, 1.41}, {0, 0, 90}},
    {'B', {-10.62, -41.63, 81.16, 0.88, -98.41, 0.35}, {0, -90, 180}},
    {'C', {-52.17, -71.55, 12.40, 0.56, 4.48, -35.8}, {0, -90, 90}},
};
constexpr double kDeg = M_PI / 180.0;

struct LoopRun {
  double rise_time = 0;
  long saturated = 0;
  Eigen::Matrix<double, 6, 1> x_end;
};

NearMinTimeParams<double, 3> paper_params() {
  NearMinTimeParams<double, 3> params;
  params.u_max << 225.96, 225.96, 112.98;
  return params;
}
V3 target(const Case& c) { return V3(c.qf[0], c.qf[1], c.qf[2]) * kDeg; }

/// The design of seed 003 section 4 for `plant`: linearisation at X_f = [q_f, 0] under
/// U_f = g(q_f) by the library's finite differences, ZOH at T, deadbeat family.
template <class P>
NearMinTimeDesign<double, 3> design_for(const P& plant, const Case& c, double T) {
  Eigen::Matrix<double, 6, 1> xf;
  xf << target(c), V3::Zero();
  return design_near_min_time(plant, xf, plant.gravity(target(c)), T);
}

/// Case c under the controller of `design` on `plant`, RK4 with 10 sub-steps, 2 s.
template <class P>
LoopRun run_case(const P& plant, const NearMinTimeDesign<double, 3>& design, const Case& c) {
  EXPECT_TRUE(design.ok) << design.error;
  const double T = design.sample_time;
  Eigen::Matrix<double, 6, 1> x0;
  for (int i = 0; i < 6; ++i) x0(i) = c.x0[i] * kDeg;
  NearMinTimeController<double, 3> ctl(design, paper_params());
  std::vector<double> t;
  std::vector<V3> q;
  auto sink = [&](const auto& s) {
    t.push_back(s.t);
    q.push_back(s.x.template head<3>());
  };
  LoopRun r;
  const auto xf = design.x_f;
  r.x_end = simulate(
      plant, ctl, [&](double) { return xf; }, FixedStep<Rk4>{10}, T, x0, sample_count(2.0, T),
      sink);
  r.saturated = ctl.saturated_samples();
  r.rise_time = near_min_time_rise_time<double, 3>(std::span<const double>(t), q, V3(x0.head<3>()),
                                                   target(c));
  return r;
}

// The closed loop on the serial-arm plant and on DhArm<3>, under the same controller design:
// the plants agree to round-off, and so do the rise times (to 1e-9 ms).
TEST(SerialArmDh, Table3RiseTimesMatchDhArm) {
  const Arm3 arm(paper_three_link_params<double>());
  const Plant3 plant(seed003_model());
  for (const Case& c : kCases) {
    for (double T : {0.010, 0.015, 0.020}) {
      const auto design = design_for(arm, c, T);
      const LoopRun a = run_case(arm, design, c);
      const LoopRun b = run_case(plant, design, c);
      std::printf(
          "case %c, T = %2.0f ms: rise time DhArm %.12f ms, serial arm %.12f ms (diff %.1e ms)\n",
          c.name, T * 1e3, a.rise_time * 1e3, b.rise_time * 1e3, (b.rise_time - a.rise_time) * 1e3);
      EXPECT_TRUE(std::isfinite(a.rise_time));
      EXPECT_NEAR(b.rise_time * 1e3, a.rise_time * 1e3, 1e-9) << c.name << " T " << T;
      EXPECT_EQ(a.saturated, b.saturated);
      EXPECT_LT((a.x_end - b.x_end).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// Each model with its own design. design_near_min_time linearises by central differences
// (relative step 1e-6), so the round-off of each implementation, eps |f| / h ~ 1e-10 of the
// entries, enters A and B; the designs agree to that level and the rise times to about
// 1e-7 ms (measured at most 6e-8 ms), not to round-off. Bound asserted: 1e-6 ms.
TEST(SerialArmDh, Table3RiseTimesWithEachModelsOwnDesign) {
  const Arm3 arm(paper_three_link_params<double>());
  const Plant3 plant(seed003_model());
  for (const Case& c : kCases) {
    for (double T : {0.010, 0.015, 0.020}) {
      const auto da = design_for(arm, c, T);
      const auto db = design_for(plant, c, T);
      EXPECT_LT(rel(db.A, da.A), 1e-8);
      EXPECT_LT(rel(db.B, da.B), 1e-8);
      EXPECT_LT(rel(db.Phi, da.Phi), 1e-8);
      EXPECT_LT(rel(db.Gamma, da.Gamma), 1e-8);
      const LoopRun a = run_case(arm, da, c);
      const LoopRun b = run_case(plant, db, c);
      std::printf(
          "case %c, T = %2.0f ms, own designs: rise time DhArm %.12f ms, serial arm %.12f ms "
          "(diff %.1e ms; design |A| diff %.1e)\n",
          c.name, T * 1e3, a.rise_time * 1e3, b.rise_time * 1e3, (b.rise_time - a.rise_time) * 1e3,
          rel(db.A, da.A));
      EXPECT_NEAR(b.rise_time * 1e3, a.rise_time * 1e3, 1e-6) << c.name << " T " << T;
      EXPECT_EQ(a.saturated, b.saturated);
    }
  }
}

// ---- standard vs modified DH ----------------------------------------------------------

template <int N>
void expect_same_model(const SerialArmModel<N>& a, const SerialArmModel<N>& b, double tol) {
  SerialArmData<N> da, db;
  Random<N> rnd;
  for (int k = 0; k < 20; ++k) {
    const Vector<double, N> q = rnd(3.0), qd = rnd(2.0), qdd = rnd(5.0);
    EXPECT_LT(rel(crba(a, da, q), crba(b, db, q)), tol);
    EXPECT_LT(rel(rnea(a, da, q, qd, qdd), rnea(b, db, q, qd, qdd)), tol);
    EXPECT_LT(rel(gravity(a, da, q), gravity(b, db, q)), tol);
    EXPECT_LT(rel(aba(a, da, q, qd, qdd), aba(b, db, q, qd, qdd)), tol);
    forward_kinematics(a, da, q);
    forward_kinematics(b, db, q);
    EXPECT_LT((da.tip_frame.p - db.tip_frame.p).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT((da.tip_frame.R - db.tip_frame.R).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT(rel(tip_jacobian(a, da), tip_jacobian(b, db)), tol);
  }
}

TEST(SerialArmDh, StandardAndModifiedTablesBuildTheSameUr5) {
  const SerialArmModel<6> std_model = ur5_from_dh();
  const SerialArmModel<6> mod_model = checked(
      make_serial_arm_model_from_dh<6, double>(ur5_modified_dh_rows(), DhConvention::modified));
  expect_same_model<6>(std_model, mod_model, 1e-12);
}

TEST(SerialArmDh, StandardAndModifiedTablesWithPrismaticJointsAndOffsets) {
  // A four-joint arm with two prismatic joints, joint offsets and twists; the modified
  // table comes from standard_to_modified_dh.
  std::array<DhRow<double>, 4> rows{};
  const JointType types[4] = {JointType::revolute, JointType::prismatic, JointType::revolute,
                              JointType::prismatic};
  for (std::size_t i = 0; i < 4; ++i) {
    const double k = static_cast<double>(i + 1);
    rows[i].type = types[i];
    rows[i].a = 0.1 * k;
    rows[i].alpha = 0.4 * k - 0.7;
    rows[i].d = 0.05 * k;
    rows[i].theta = 0.3 - 0.2 * k;
    Eigen::Matrix3d I;
    I << 0.04, 0.003, -0.002, 0.003, 0.05, 0.001, -0.002, 0.001, 0.03;
    rows[i].link = LinkInertia<double>{1.0 + k, Eigen::Vector3d(-0.05 * k, 0.02, 0.03), I};
  }
  Placement<double> tool;
  const auto mod = standard_to_modified_dh<4, double>(rows, &tool);
  const auto a = checked(make_serial_arm_model_from_dh<4, double>(rows, DhConvention::standard));
  const auto b = checked(make_serial_arm_model_from_dh<4, double>(
      mod, DhConvention::modified, Eigen::Vector3d(0, 0, -9.80665), tool));
  expect_same_model<4>(a, b, 1e-12);
}

// ---- the seed 003 arm three ways --------------------------------------------------------

std::string num(double v) { return rtmanip::io::format_number(v, 17); }

/// A URDF of a standard-DH arm (revolute joints), written the way config/serial_arm/ur5.urdf
/// is: link i's frame is DH frame i-1 turned by q_i; joint i+1's origin is
/// Tz(d_i) Tx(a_i) Rx(alpha_i); link i's inertial frame is DH frame i moved to the centre of
/// mass (xyz = (a_i, 0, d_i) + Rx(alpha_i) c_i, rpy = (alpha_i, 0, 0)).
std::string urdf_of(const DhArmParams<3>& p) {
  std::string s = "<?xml version=\"1.0\"?>\n<robot name=\"kahn_roth\">\n  <link name=\"base\"/>\n";
  std::string parent = "base", xyz = "0 0 0", rpy = "0 0 0";
  for (int i = 0; i < 3; ++i) {
    const auto& l = p.links[static_cast<std::size_t>(i)];
    const std::string link = "link" + std::to_string(i + 1);
    s += "  <joint name=\"joint" + std::to_string(i + 1) +
         "\" type=\"continuous\">\n    <parent link=\"" + parent + "\"/>\n    <child link=\"" +
         link + "\"/>\n    <origin xyz=\"" + xyz + "\" rpy=\"" + rpy +
         "\"/>\n    <axis xyz=\"0 0 1\"/>\n  </joint>\n";
    const Eigen::Vector3d c = Eigen::Vector3d(l.a, 0, l.d) + rotation_about_x(l.alpha) * l.com;
    const Eigen::Matrix3d& I = l.inertia_com;
    s += "  <link name=\"" + link + "\">\n    <inertial>\n      <origin xyz=\"" + num(c(0)) + " " +
         num(c(1)) + " " + num(c(2)) + "\" rpy=\"" + num(l.alpha) +
         " 0 0\"/>\n      <mass value=\"" + num(l.mass) + "\"/>\n      <inertia ixx=\"" +
         num(I(0, 0)) + "\" ixy=\"" + num(I(0, 1)) + "\" ixz=\"" + num(I(0, 2)) + "\" iyy=\"" +
         num(I(1, 1)) + "\" iyz=\"" + num(I(1, 2)) + "\" izz=\"" + num(I(2, 2)) +
         "\"/>\n    </inertial>\n  </link>\n";
    parent = link;
    xyz = num(l.a) + " 0 " + num(l.d);
    rpy = num(l.alpha) + " 0 0";
  }
  s += "  <joint name=\"flange\" type=\"fixed\">\n    <parent link=\"link3\"/>\n    <child "
       "link=\"tool\"/>\n"
       "    <origin xyz=\"" +
       xyz + "\" rpy=\"" + rpy + "\"/>\n  </joint>\n  <link name=\"tool\"/>\n</robot>\n";
  return s;
}

TEST(SerialArmDh, Seed003ArmThreeWaysAgree) {
  const DhArmParams<3> p = paper_three_link_params<double>();
  const Arm3 arm(p);
  // 1. DH rows.
  std::array<DhRow<double>, 3> rows{};
  const double a[3] = {0.1568, 0.4443, 0}, alpha[3] = {kHalfPi, 0, kHalfPi};
  for (std::size_t i = 0; i < 3; ++i) {
    rows[i].a = a[i];
    rows[i].alpha = alpha[i];
    rows[i].link = LinkInertia<double>{p.links[i].mass, p.links[i].com, p.links[i].inertia_com};
  }
  const auto from_dh =
      checked(make_serial_arm_model_from_dh<3, double>(rows, DhConvention::standard));
  // 2. A URDF of it (tip at the flange, the DH frame 3).
  io::UrdfOptions opt;
  opt.tip_link = "tool";
  const SerialArmDescription desc = io::parse_urdf(urdf_of(p), "kahn_roth.urdf", opt);
  ASSERT_EQ(desc.dof(), 3);
  EXPECT_EQ(desc.joint_names(), (std::vector<std::string>{"joint1", "joint2", "joint3"}));
  const auto from_urdf = checked(make_serial_arm_model<3>(desc));
  expect_same_model<3>(from_dh, from_urdf, 1e-12);
  // 3. DhArm.
  SerialArmData<3> d1, d2;
  Random<3> rnd;
  for (int k = 0; k < 20; ++k) {
    const V3 q = rnd(3.0), qd = rnd(2.0), qdd = rnd(5.0);
    for (const SerialArmModel<3>* m : {&from_dh, &from_urdf}) {
      EXPECT_LT(rel(crba(*m, d1, q), arm.mass_matrix(q)), 1e-12);
      EXPECT_LT(rel(rnea(*m, d1, q, qd, qdd), arm.inverse_dynamics(q, qd, qdd)), 1e-12);
      EXPECT_LT(rel(gravity(*m, d1, q), arm.gravity(q)), 1e-12);
      EXPECT_LT(rel(aba(*m, d1, q, qd, qdd), arm.forward_dynamics(q, qd, qdd)), 1e-12);
      forward_kinematics(*m, d2, q);
      EXPECT_LT((d2.tip_frame.p - arm.end_effector(q)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

}  // namespace
