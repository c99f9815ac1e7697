// Tomei's PD with gravity compensation on an elastic-joint arm
// (rtmanip/control/elastic_joint_pd.hpp):
//   - one step computed by hand, in double and float;
//   - at the equilibrium of the set-point (links at q_d, motors at theta_d, at rest) the
//     command is the holding torque g(q_d) the model reports;
//   - Tomei's Lyapunov function W = E + 1/2 (theta_d - theta)^T Kp (theta_d - theta)
//     - theta^T g(q_d) (E the arm's energy) never grows along the continuous closed loop:
//     dW/dt = -theta'^T (Kd + B) theta' (derived below), for gains inside Tomei's
//     condition, which the test checks for them;
//   - the sampled law at 1 ms brings the links to the set-point.
// The hold-and-fault behaviour and allocation are in tests/conformance/test_controllers.cpp.
//
// dW/dt: with M q'' + C q' + g(q) = K (theta - q) and
// J theta'' + B theta' + K (theta - q) = Kp (theta_d - theta) - Kd theta' + g(q_d),
//   dE/dt = theta'^T (u - B theta')                  (the motors' work; E = T + V)
//   d/dt [1/2 (theta_d - theta)^T Kp (theta_d - theta) - theta^T g(q_d)]
//         = -theta'^T Kp (theta_d - theta) - theta'^T g(q_d),
// and u = Kp (theta_d - theta) - Kd theta' + g(q_d), so dW/dt = -theta'^T (Kd + B) theta'.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "rtmanip/control/elastic_joint_pd.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/models/elastic_joint_arm.hpp"
#include "test_arm.hpp"

namespace {

using namespace rtmanip;

/// A model with a gravity torque simple enough to compute by hand.
template <class S>
struct HandModel {
  [[nodiscard]] Vector<S, 2> gravity(const Vector<S, 2>& q) const noexcept {
    return Vector<S, 2>(S(2) + q(0), S(3));
  }
  [[nodiscard]] Vector<S, 2> joint_stiffness() const noexcept { return Vector<S, 2>(S(10), S(20)); }
};

template <class S>
void hand_step(double tol) {
  ElasticJointPdGains<S, 2> g;
  g.kp << S(100), S(50);
  g.kd << S(5), S(2);
  ElasticJointPd<S, 2, HandModel<S>> c(g, S(1e-3), HandModel<S>{});
  // q_d = (0.5, -0.2): g(q_d) = (2.5, 3), theta_d = q_d + g / K = (0.75, -0.05).
  // theta = (0.7, 0), theta' = (0.1, -0.2):
  //   u1 = 100 (0.75 - 0.7) - 5 (0.1) + 2.5 = 7.0
  //   u2 = 50 (-0.05 - 0) - 2 (-0.2) + 3 = 0.9
  const Vector<S, 4> y(S(0.7), S(0.0), S(0.1), S(-0.2));
  const Vector<S, 2> u = c.step(y, Vector<S, 2>(S(0.5), S(-0.2)));
  EXPECT_NEAR(u(0), 7.0, tol);
  EXPECT_NEAR(u(1), 0.9, tol);
  EXPECT_FALSE(any(c.faults().last));
}

TEST(ElasticJointPd, OneStepByHand) {
  hand_step<double>(1e-12);
  hand_step<float>(1e-5);
}

ElasticJointArmParams<double> arm_params() { return test::elastic_joint_test_arm(); }

ElasticJointPdGains<double, 2> gains() {
  ElasticJointPdGains<double, 2> g;
  g.kp << 60.0, 30.0;
  g.kd << 8.0, 4.0;
  return g;
}

/// Tomei's condition for these gains: lambda_min([[K, -K], [-K, K + Kp]]) > alpha, with
/// alpha >= |dg/dq|_2 bounded by the Frobenius norm of
/// dg/dq = -g0 [[a s1 + b s12, b s12], [b s12, b s12]], a = m1 lc1 + m2 l1, b = m2 lc2:
/// |dg/dq|_F <= g0 sqrt((a + b)^2 + 3 b^2).
TEST(ElasticJointPd, TheTestGainsMeetTomeisCondition) {
  const auto p = arm_params();
  const auto g = gains();
  Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
  const Eigen::Matrix2d K = p.stiffness.asDiagonal(), Kp = g.kp.asDiagonal();
  H << K, -K, -K, K + Kp;
  const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(H).eigenvalues().minCoeff();
  const double a = p.mass(0) * p.com(0) + p.mass(1) * p.length(0), b = p.mass(1) * p.com(1);
  const double alpha = p.g * std::sqrt((a + b) * (a + b) + 3.0 * b * b);
  EXPECT_GT(lambda, alpha) << "lambda_min " << lambda << ", alpha " << alpha;
}

TEST(ElasticJointPd, AtTheSetPointsEquilibriumItCommandsTheHoldingTorque) {
  const ElasticJointArm<double> arm(arm_params());
  const ElasticJointPd<double, 2, ElasticJointArm<double>> proto(gains(), 1e-3, arm);
  auto c = proto;
  const Vector<double, 2> q_d(0.4, -0.9);
  const auto e = arm.equilibrium(q_d);
  ASSERT_TRUE(e.ok);
  EXPECT_LT((c.motor_setpoint(q_d) - e.x.segment<2>(2)).norm(), 1e-15);
  const Vector<double, 2> u = c.step(arm.motor_state(e.x), q_d);
  EXPECT_LT((u - e.u).norm(), 1e-12);
}

/// The arm under the law applied continuously (inside the right-hand side).
struct AnalogLoop : PlantTypes<double, 8, 0, 8> {
  ElasticJointArm<double> arm;
  ElasticJointPd<double, 2, ElasticJointArm<double>> law;
  Vector<double, 2> q_d;
  [[nodiscard]] State derivative(double t, const State& x, const Input&) const noexcept {
    auto c = law;  // the law has no memory beyond its last command
    return arm.derivative(t, x, c.step(arm.motor_state(x), q_d));
  }
  [[nodiscard]] Output output(double, const State& x) const noexcept { return x; }
};

TEST(ElasticJointPd, TomeisLyapunovFunctionNeverGrowsAndTheLinksReachTheSetPoint) {
  const ElasticJointArm<double> arm(arm_params());
  const ElasticJointPd<double, 2, ElasticJointArm<double>> law(gains(), 1e-3, arm);
  const Vector<double, 2> q_d(0.8, -0.6);
  const AnalogLoop loop{{}, arm, law, q_d};
  const Vector<double, 2> theta_d = law.motor_setpoint(q_d), g_d = arm.gravity(q_d);
  const auto W = [&](const ElasticJointArm<double>::State& x) {
    const Vector<double, 2> th = x.segment<2>(2);
    return arm.energy(x) + 0.5 * (theta_d - th).dot(gains().kp.cwiseProduct(theta_d - th)) -
           th.dot(g_d);
  };
  AnalogLoop::State x = AnalogLoop::State::Zero();
  x.segment<2>(0) = Vector<double, 2>(-0.3, 0.4);  // links and motors at rest, far off
  x.segment<2>(2) = Vector<double, 2>(-0.3, 0.4);
  const double h = 1e-3;
  double w = W(x), worst_rise = 0.0;
  const double w0 = std::abs(w);
  for (int k = 0; k < 15000; ++k) {
    x = Rk4::step(loop, k * h, x, AnalogLoop::Input{}, h);
    const double next = W(x);
    worst_rise = std::max(worst_rise, next - w);
    w = next;
  }
  // RK4's local error at h = 1 ms (omega h ~ 0.03) is far below 1e-9 of W.
  EXPECT_LT(worst_rise, 1e-9 * w0) << "W rose by " << worst_rise;
  EXPECT_LT((x.segment<2>(0) - q_d).norm(), 1e-6) << x.transpose();
  EXPECT_LT((x.segment<2>(2) - theta_d).norm(), 1e-6);
}

TEST(ElasticJointPd, SampledAtOneMillisecondItBringsTheLinksToTheSetPoint) {
  const ElasticJointArm<double> arm(arm_params());
  ElasticJointPd<double, 2, ElasticJointArm<double>> c(gains(), 1e-3, arm);
  const Vector<double, 2> q_d(0.8, -0.6);
  ElasticJointArm<double>::State x = ElasticJointArm<double>::State::Zero();
  x.segment<2>(0) = x.segment<2>(2) = Vector<double, 2>(-0.3, 0.4);
  const double h = 1e-3;
  for (int k = 0; k < 15000; ++k) {
    const Vector<double, 2> u = c.step(arm.motor_state(x), q_d);
    x = Rk4::step(arm, k * h, x, u, h);  // the command held over the sample
  }
  EXPECT_LT((x.segment<2>(0) - q_d).norm(), 1e-6) << x.transpose();
  EXPECT_FALSE(any(c.faults().latched));
}

}  // namespace
