// The two-link elastic-joint arm (rtmanip/models/elastic_joint_arm.hpp) against what it must
// be:
//   - its links are the planar two-link arm: M(q), g(q) and C q' + g equal those of the
//     serial-arm library's arm built from the same links as a standard DH table (RNEA and
//     CRBA against the closed form written in the header), to 1e-12 relative;
//   - power balance: dE/dt along the flow is theta'^T (u - B theta'), the work of the motor
//     torques less the motor damping (E = T + V of the header), at random states;
//   - the equilibrium it reports is a rest state under its holding input;
//   - the projections JointState and MotorState (core/adapters.hpp) read the links and the
//     motors out of the state layout [q, theta, q', theta'];
//   - with stiffer springs the links follow the rigid arm with the rotors on the joints
//     (M + J): the gap at 0.5 s shrinks as the stiffness grows (singular perturbation:
//     the elastic deflection is of order 1/k).
// Energy conservation and the input Jacobian are in tests/conformance/test_models.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "rtmanip/core/adapters.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/elastic_joint_arm.hpp"
#include "test_arm.hpp"
#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"

namespace {

using namespace rtmanip;
using Arm = ElasticJointArm<double>;
using Joint = Vector<double, 2>;

ElasticJointArmParams<double> params() { return test::elastic_joint_test_arm(); }

/// The same links as a planar standard-DH arm: a_i = l_i, alpha_i = 0, the centre of mass
/// at lc_i - l_i along x of DH frame i (the link's distal end), I_i about the z axes;
/// gravity along -y of the base, so q1 is measured from the horizontal. With `rotors`
/// the rotor inertias sit on the joints as armature (the rigid limit: theta = q).
SerialArmModel<2> serial_arm(const ElasticJointArmParams<double>& p, bool rotors) {
  std::array<DhRow<double>, 2> rows{};
  for (std::size_t i = 0; i < 2; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    rows[i].a = p.length(k);
    rows[i].link = LinkInertia<double>{
        p.mass(k), Eigen::Vector3d(p.com(k) - p.length(k), 0.0, 0.0),
        Eigen::Matrix3d(Eigen::Vector3d(p.inertia(k), p.inertia(k), p.inertia(k)).asDiagonal())};
    if (rotors) rows[i].armature = p.rotor_inertia(k);
  }
  const auto r = make_serial_arm_model_from_dh<2, double>(rows, DhConvention::standard,
                                                          Eigen::Vector3d(0.0, -p.g, 0.0));
  EXPECT_TRUE(r.ok) << (r.error ? r.error : "");
  return r.model;
}

TEST(ElasticJointArm, ItsLinksAreThePlanarTwoLinkArmOfTheSerialArmLibrary) {
  const Arm arm(params());
  const SerialArmPlant<2> rigid(serial_arm(params(), false));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-4.0, 4.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Joint q(angle(rng), angle(rng)), qd(rate(rng), rate(rng));
    const auto M = arm.mass_matrix(q);
    const auto Ms = rigid.mass_matrix(q);
    EXPECT_LT((M - Ms).cwiseAbs().maxCoeff(), 1e-12 * Ms.cwiseAbs().maxCoeff()) << M << "\n" << Ms;
    const Joint g = arm.gravity(q), gs = rigid.gravity(q);
    EXPECT_LT((g - gs).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + gs.cwiseAbs().maxCoeff()));
    const Joint b = arm.bias(q, qd), bs = rigid.bias(q, qd);
    EXPECT_LT((b - bs).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + bs.cwiseAbs().maxCoeff()));
  }
}

TEST(ElasticJointArm, TheMotorsWorkIsTheRateOfChangeOfItsEnergy) {
  const Arm arm(params());
  const auto& p = arm.params();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> s(-1.5, 1.5), torque(-5.0, 5.0);
  for (int trial = 0; trial < 20; ++trial) {
    Arm::State x;
    for (int i = 0; i < 8; ++i) x(i) = s(rng);
    const Arm::Input u(torque(rng), torque(rng));
    const Arm::State dx = arm.derivative(0.0, x, u);
    // dE/dt = grad E . dx, by central differences along dx with Richardson's step (the
    // h^2 term cancels): a displacement of 1e-3 in the largest coordinate leaves a
    // truncation of order (1e-3)^4 |E^(5)| |dx| and a round-off of order
    // 1e-16 |E| |dx| / 1e-3, both below 1e-8 of the rate here.
    const double eps = 1e-3 / std::max(1.0, dx.cwiseAbs().maxCoeff());
    const auto central = [&](double e) {
      return (arm.energy(x + e * dx) - arm.energy(x - e * dx)) / (2.0 * e);
    };
    const double rate = (4.0 * central(eps / 2.0) - central(eps)) / 3.0;
    const Joint thd = x.segment<2>(6);
    const double power = thd.dot(u - p.motor_damping.cwiseProduct(thd));
    EXPECT_NEAR(rate, power, 1e-8 * (1.0 + std::abs(power) + std::abs(arm.energy(x))));
  }
}

TEST(ElasticJointArm, TheProjectionsReadTheLinksAndTheMotorsOfItsStateLayout) {
  const Arm arm(params());
  Arm::State x;
  x << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0;  // [q1 q2 theta1 theta2 q1' q2' theta1' theta2']
  const Vector<double, 4> links(1.0, 2.0, 5.0, 6.0), motors_expected(3.0, 4.0, 7.0, 8.0);
  EXPECT_EQ(JointState{}(arm, 0.0, x), links);
  EXPECT_EQ(MotorState{}(arm, 0.0, x), motors_expected);
  static_assert(MotorState::outputs<Arm> == 4);
  const ProjectedPlant<Arm, MotorState> motors(arm, MotorState{});
  EXPECT_EQ(motors.output(0.0, x), motors_expected);
}

TEST(ElasticJointArm, ItsEquilibriumIsARestState) {
  const Arm arm(params());
  const Joint q(0.4, -1.1);
  const auto e = arm.equilibrium(q);
  ASSERT_TRUE(e.ok);
  EXPECT_LT(arm.derivative(0.0, e.x, e.u).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(e.u, arm.gravity(q));  // the springs carry g(q)
  EXPECT_LT((arm.params().stiffness.cwiseProduct(e.x.segment<2>(2) - q) - e.u).norm(), 1e-12);
  EXPECT_FALSE(arm.equilibrium(Joint(std::numeric_limits<double>::quiet_NaN(), 0.0)).ok);
}

TEST(ElasticJointArm, StifferSpringsFollowTheRigidArmWithItsRotorsOnTheJoints) {
  const auto base = params();
  const SerialArmPlant<2> rigid(serial_arm(base, true));
  const Joint q0(0.3, 0.5), u(6.0, 1.5);
  const double h = 5e-5, span = 0.5;  // omega h <= 0.05 for the stiffest spring (k = 1e5)
  const int n = static_cast<int>(std::lround(span / h));
  SerialArmPlant<2>::State xr;
  xr << q0, Joint::Zero();
  for (int k = 0; k < n; ++k) xr = Rk4::step(rigid, k * h, xr, u, h);
  const auto gap = [&](double stiffness) {
    auto p = base;
    p.stiffness = Joint::Constant(stiffness);
    p.motor_damping.setZero();  // the rigid arm has no motor damping either
    const Arm arm(p);
    // Start with the springs carrying the links' gravity, as the rigid arm's joints do.
    Arm::State x = Arm::State::Zero();
    x.segment<2>(0) = q0;
    x.segment<2>(2) = q0 + arm.gravity(q0).cwiseQuotient(p.stiffness);
    for (int k = 0; k < n; ++k) x = Rk4::step(arm, k * h, x, u, h);
    return (x.segment<2>(0) - xr.head<2>()).norm();
  };
  const double g1 = gap(1e3), g2 = gap(1e4), g3 = gap(1e5);
  // The deflection and the fast oscillation it excites scale like 1/k: each tenfold
  // stiffening shrinks the gap by well over half an order.
  EXPECT_LT(g2, g1 / 3.0) << g1 << " " << g2;
  EXPECT_LT(g3, g2 / 3.0) << g2 << " " << g3;
  EXPECT_LT(g3, 1e-3);
}

TEST(ElasticJointArm, ParametersAreValidated) {
  auto p = params();
  EXPECT_TRUE(p.validate().ok);
  p.stiffness(1) = 0.0;
  EXPECT_FALSE(p.validate().ok);
  EXPECT_STREQ(p.validate().key, "stiffness");
  p = params();
  p.rotor_inertia(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_STREQ(p.validate().key, "rotor_inertia");
}

}  // namespace
