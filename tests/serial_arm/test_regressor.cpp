// The joint torque regressor (models/serial_arm_regressor.hpp), against what it must be:
//   - Y(q, q', q'') pi(model) = rnea + joint_friction at random states of the mixed arm
//     (revolute and prismatic joints about odd axes, rotated placements, full tensors,
//     armature and friction), the UR5 and the Panda, to 1e-12 of the torques;
//   - Y does not depend on the parameters: with the links' masses, centres of mass and
//     tensors changed (and the armature and friction), Y of the first model times pi of the
//     second is the second model's rnea + friction; so every column is right, not only
//     their sum;
//   - each column is the torque of its parameter alone: a model whose only mass is one
//     link's point mass m at its origin gives m times that link's m column;
//   - spec_with_standard_parameters inverts standard_parameters: the model's own pi gives
//     the same dynamics back, and the pi of a changed arm gives that arm's pi;
//   - no allocation; float.
// The columns against Pinocchio's computeJointTorqueRegressor on the published arms are in
// test_real_robots.cpp.
#include <gtest/gtest.h>

#include <random>

#include "alloc_counter.hpp"
#include "arms.hpp"
#include "rtmanip/models/serial_arm_regressor.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;

template <int N>
void expect_regressor_gives_the_torques(const SerialArmModel<N>& model) {
  SerialArmData<N> data;
  Random<N> rnd;
  const Vector<double, kRegressorColumns<N>> pi = standard_parameters(model);
  for (int k = 0; k < 20; ++k) {
    const Vector<double, N> q = rnd(2.0), qd = rnd(1.5), qdd = rnd(3.0);
    const Vector<double, N> Ypi = joint_torque_regressor(model, data, q, qd, qdd) * pi;
    const Vector<double, N> tau = rnea(model, data, q, qd, qdd) + joint_friction(model, qd);
    EXPECT_LT((Ypi - tau).cwiseAbs().maxCoeff(), 1e-12 * tau.cwiseAbs().maxCoeff())
        << "q = " << q.transpose();
  }
}

TEST(Regressor, TimesTheParametersGivesRneaAndFriction) {
  expect_regressor_gives_the_torques(mixed_arm());
  expect_regressor_gives_the_torques(ur5_from_urdf());
  expect_regressor_gives_the_torques(panda_from_urdf());
}

TEST(Regressor, DoesNotDependOnTheParameters) {
  const SerialArmModel<5> a = mixed_arm();
  SerialArmSpec<5> spec = a.spec();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  for (auto& j : spec.joints) {
    j.link.mass *= u(gen);
    j.link.com = j.link.com.cwiseProduct(Eigen::Vector3d(u(gen), u(gen), u(gen))) +
                 Eigen::Vector3d(0.01, -0.02, 0.03);
    j.link.inertia *= u(gen);
    j.link.inertia(0, 0) += 0.01;  // stays positive definite: a diagonal added
    j.armature = 0.02 * u(gen);
    j.friction.viscous = 0.3 * u(gen);
    j.friction.coulomb = 0.5 * u(gen);
  }
  const SerialArmModel<5> b(spec);
  SerialArmData<5> data;
  Random<5> rnd;
  const Vector<double, kRegressorColumns<5>> pi_b = standard_parameters(b);
  for (int k = 0; k < 10; ++k) {
    const Vector<double, 5> q = rnd(2.0), qd = rnd(1.5), qdd = rnd(3.0);
    const Vector<double, 5> Ypi = joint_torque_regressor(a, data, q, qd, qdd) * pi_b;
    const Vector<double, 5> tau = rnea(b, data, q, qd, qdd) + joint_friction(b, qd);
    EXPECT_LT((Ypi - tau).cwiseAbs().maxCoeff(), 1e-12 * tau.cwiseAbs().maxCoeff());
  }
}

TEST(Regressor, SpecWithStandardParametersInvertsThem) {
  const SerialArmModel<5> a = mixed_arm();
  const SerialArmModel<5> same(spec_with_standard_parameters(a, standard_parameters(a)));
  SerialArmData<5> da, ds;
  Random<5> rnd;
  for (int k = 0; k < 10; ++k) {
    const Vector<double, 5> q = rnd(2.0), qd = rnd(1.5), qdd = rnd(3.0);
    const Vector<double, 5> tau = rnea(a, da, q, qd, qdd);
    EXPECT_LT((rnea(same, ds, q, qd, qdd) - tau).cwiseAbs().maxCoeff(),
              1e-13 * tau.cwiseAbs().maxCoeff());
    forward_kinematics(a, da, q);
    forward_kinematics(same, ds, q);
    // The joints and the tip untouched (the axes normalised again: rounding only).
    EXPECT_LT((ds.tip_frame.p - da.tip_frame.p).cwiseAbs().maxCoeff(), 1e-14);
  }
  // Another arm's parameters (masses, centres of mass, tensors, armature and friction
  // changed) put on a's joints: standard_parameters reads them back.
  SerialArmSpec<5> spec = a.spec();
  for (std::size_t i = 0; i < spec.joints.size(); ++i) {
    auto& j = spec.joints[i];
    const double s = 0.7 + 0.15 * static_cast<double>(i);
    j.link.mass *= s;
    j.link.com += Eigen::Vector3d(0.02, -0.01, 0.03) * s;
    j.link.inertia *= s;
    j.armature = 0.01 * s;
    j.friction.viscous = 0.2 * s;
    j.friction.coulomb = 0.4 * s;
  }
  const Vector<double, kRegressorColumns<5>> pi = standard_parameters(SerialArmModel<5>(spec));
  const Vector<double, kRegressorColumns<5>> back =
      standard_parameters(SerialArmModel<5>(spec_with_standard_parameters(a, pi)));
  EXPECT_LT((back - pi).cwiseAbs().maxCoeff(), 1e-14 * pi.cwiseAbs().maxCoeff());
}

TEST(Regressor, AColumnIsTheTorqueOfItsParameterAlone) {
  // A point mass m at the origin of link 2 of the mixed arm, and nothing else: pi is m in
  // that link's m column only.
  SerialArmSpec<5> spec = mixed_arm().spec();
  for (auto& j : spec.joints) {
    j.link = LinkInertia<double>{0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()};
    j.armature = 0.0;
    j.friction = JointFriction<double>{};
  }
  spec.joints[2].link.mass = 1.7;
  const SerialArmModel<5> point(spec);
  SerialArmData<5> data;
  Random<5> rnd;
  for (int k = 0; k < 5; ++k) {
    const Vector<double, 5> q = rnd(2.0), qd = rnd(1.5), qdd = rnd(3.0);
    const Matrix<double, 5, kRegressorColumns<5>> Y =
        joint_torque_regressor(mixed_arm(), data, q, qd, qdd);
    const Vector<double, 5> tau = rnea(point, data, q, qd, qdd);
    EXPECT_LT((1.7 * Y.col(20) - tau).cwiseAbs().maxCoeff(), 1e-12 * tau.cwiseAbs().maxCoeff());
    // Joints beyond link 2 carry none of its wrench.
    EXPECT_EQ(Y(3, 20), 0.0);
    EXPECT_EQ(Y(4, 20), 0.0);
  }
}

TEST(Regressor, AllocatesNothingAndRunsInFloat) {
  const SerialArmModel<7> panda = panda_from_urdf();
  SerialArmData<7> data;
  const Vector<double, 7> q = Vector<double, 7>::Constant(0.3),
                          qd = Vector<double, 7>::Constant(0.2);
  Matrix<double, 7, kRegressorColumns<7>> Y;
  {
    AllocationCounter counter;
    Y = joint_torque_regressor(panda, data, q, qd, qd);
    EXPECT_EQ(counter.count(), 0u);
  }
  const SerialArmModel<7, float> pf = panda.cast<float>();
  SerialArmData<7, float> df;
  const Matrix<float, 7, kRegressorColumns<7>> Yf = joint_torque_regressor(
      pf, df, q.cast<float>().eval(), qd.cast<float>().eval(), qd.cast<float>().eval());
  EXPECT_LT((Yf.cast<double>() - Y).cwiseAbs().maxCoeff(), 1e-4 * Y.cwiseAbs().maxCoeff());
}

}  // namespace
