// Task space of the serial arm: poses and rotations (core/pose.hpp), the frame's bias
// acceleration J' q' (models/serial_arm_kinematics.hpp) and inverse kinematics
// (models/serial_arm_inverse_kinematics.hpp), against what they must be:
//   - exp and log of SO(3) invert each other at every angle (near 0 and near pi too), and
//     give the axis rotations of the URDF conventions; roll, pitch and yaw read back the
//     rotation they come from (at the gimbal-lock pitches too);
//   - J_r^-1 and the pose error's rate map match central differences;
//   - J' q' is the rate of J(q(t)) q' along q(t) = q + t q' (central differences, the
//     mixed arm with prismatic joints and odd axes, UR5, Panda), and the planar two-link
//     arm's tip acceleration at rest joints in closed form;
//   - inverse kinematics puts the frame on poses the arm itself reached (UR5 and Panda from
//     their URDFs, full pose and position only), returns the closest pose where the target
//     is out of reach or behind a joint limit (the planar arm, in closed form), moves a
//     redundant arm towards a posture only in the task's null space, refuses non-finite
//     input without NaN, keeps to its iteration budget, allocates nothing and runs in float;
//   - Cartesian impedance (control/cartesian_impedance.hpp): one step on the planar arm
//     computed by hand (J^T K e + g), the holding torque g(q) at the target, a null-space
//     torque that gives the Panda's tip no acceleration (J M^-1 tau = 0), the closed loop on
//     the UR5 (RK4 at 1 ms) settling on the target pose, faults, no allocation, float.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "alloc_counter.hpp"
#include "arms.hpp"
#include "rtmanip/control/cartesian_impedance.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/serial_arm_inverse_kinematics.hpp"
#include "rtmanip/models/serial_arm_kinematics.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Vector<double, 6>;
constexpr double kPi = std::numbers::pi;

Vec3 random_unit(std::mt19937& gen) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3(n(gen), n(gen), n(gen)).normalized();
}

/// The angle between two rotations.
double angle_between(const Mat3& a, const Mat3& b) {
  return rotation_log(Mat3(a.transpose() * b)).norm();
}

// ---------------------------------------------------------------------------------------
// SO(3)

TEST(Rotation, ExpAndLogInvertEachOtherAtEveryAngle) {
  std::mt19937 gen(7);
  const double angles[] = {0.0, 1e-12, 1e-9, 1e-5, 1e-4,       0.3,        1.0,        2.0,
                           2.9, 3.0,   3.05, 3.1,  kPi - 1e-4, kPi - 1e-7, kPi - 1e-10};
  for (double t : angles) {
    for (int k = 0; k < 20; ++k) {
      const Vec3 w = t * random_unit(gen);
      const Mat3 R = rotation_exp(w);
      EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-14) << t;
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
      const Vec3 back = rotation_log(R);
      // The vector itself below pi (the log is unique there), and R from it always.
      EXPECT_LT((back - w).norm(), 1e-13) << "angle " << t;  // round-off of exp and log
      EXPECT_LT((rotation_exp(back) - R).norm(), 1e-14) << "angle " << t;
    }
  }
  // Exactly pi: either sign of the axis, the same rotation.
  for (const Vec3& axis :
       {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(Vec3(1, 1, 1).normalized())}) {
    const Mat3 R = rotation_exp(Vec3(kPi * axis));
    const Vec3 w = rotation_log(R);
    EXPECT_NEAR(w.norm(), kPi, 1e-12);
    EXPECT_LT(std::abs(std::abs(w.normalized().dot(axis)) - 1.0), 1e-12);
    EXPECT_LT((rotation_exp(w) - R).norm(), 1e-14);
  }
}

TEST(Rotation, ExpGivesTheAxisRotations) {
  EXPECT_LT((rotation_exp(Vec3(0.7, 0, 0)) - rotation_about_x(0.7)).norm(), 1e-15);
  EXPECT_LT((rotation_exp(Vec3(0, -1.2, 0)) - rotation_about_y(-1.2)).norm(), 1e-15);
  EXPECT_LT((rotation_exp(Vec3(0, 0, kPi / 2)) - rotation_about_z(kPi / 2)).norm(), 1e-15);
  EXPECT_LT((rotation_log(rotation_about_z(2.5)) - Vec3(0, 0, 2.5)).norm(), 1e-14);
  EXPECT_EQ(rotation_log(Mat3(Mat3::Identity())), Vec3::Zero());
}

TEST(Rotation, RollPitchYawOfARotationGiveItBack) {
  // Random rotations (exp of random vectors up to pi), and the two gimbal-lock pitches,
  // where only yaw -+ roll is defined: rotation_rpy(rpy_of(R)) = R either way.
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Vec3 w = Vec3(u(gen), u(gen), u(gen)).normalized() * kPi * std::abs(u(gen));
    const Mat3 R = rotation_exp(w);
    const Vec3 rpy = rpy_of(R);
    EXPECT_LT((rotation_rpy(rpy(0), rpy(1), rpy(2)) - R).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE(std::abs(rpy(1)), kPi / 2);
  }
  const Vec3 a = rpy_of(rotation_rpy(0.2, -0.3, 0.5));  // inside the range: the same angles
  EXPECT_LT((a - Vec3(0.2, -0.3, 0.5)).cwiseAbs().maxCoeff(), 1e-15);
  for (const double pitch : {kPi / 2, -kPi / 2}) {
    const Mat3 R = rotation_rpy(0.4, pitch, 1.1);
    const Vec3 rpy = rpy_of(R);
    EXPECT_EQ(rpy(0), 0.0);
    EXPECT_LT((rotation_rpy(rpy(0), rpy(1), rpy(2)) - R).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(Rotation, InverseRightJacobianMatchesCentralDifferences) {
  std::mt19937 gen(11);
  const double h = 1e-6;
  for (double t : {1e-6, 0.2, 1.0, 2.0, 2.8, 3.1}) {
    const Vec3 w = t * random_unit(gen);
    const Mat3 J = rotation_log_jacobian_inverse(w);
    Mat3 fd;
    for (int i = 0; i < 3; ++i) {
      const Vec3 d = h * Vec3::Unit(i);
      fd.col(i) = (rotation_log(Mat3(rotation_exp(w) * rotation_exp(d))) -
                   rotation_log(Mat3(rotation_exp(w) * rotation_exp(Vec3(-d))))) /
                  (2 * h);
    }
    EXPECT_LT((J - fd).norm(), 1e-8 * (1.0 + J.norm())) << "angle " << t;
  }
}

TEST(Pose, ErrorRateIsMinusTheRateMapTimesTheTwist) {
  std::mt19937 gen(3);
  const double h = 1e-6;
  for (int k = 0; k < 10; ++k) {
    const Placement<double> target{rotation_exp(Vec3(2.0 * random_unit(gen))),
                                   Vec3(0.3, -0.2, 0.5)};
    const Placement<double> pose{rotation_exp(Vec3(1.5 * random_unit(gen))), Vec3(-0.1, 0.4, 0)};
    const Vec3 v = random_unit(gen), w = 0.7 * random_unit(gen);
    auto at = [&](double t) {
      const Placement<double> p{Mat3(rotation_exp(Vec3(t * w)) * pose.R), Vec3(pose.p + t * v)};
      return pose_error(p, target);
    };
    const Vec6 fd = (at(h) - at(-h)) / (2 * h);
    Vec6 twist;
    twist << v, w;
    const Vec6 e = pose_error(pose, target);
    EXPECT_LT((fd + pose_error_rate_map(e) * twist).norm(), 1e-7);
    EXPECT_NEAR(e.tail<3>().norm(), angle_between(pose.R, target.R), 1e-12);
  }
}

TEST(Pose, InterpolationFollowsTheGeodesic) {
  const Placement<double> a{rotation_rpy(0.1, -0.4, 0.9), Vec3(0.2, 0.0, 0.5)};
  const Placement<double> b{rotation_rpy(-0.8, 0.3, 2.0), Vec3(-0.4, 0.6, 0.1)};
  const Placement<double> s0 = interpolate(a, b, 0.0), s1 = interpolate(a, b, 1.0);
  EXPECT_LT((s0.R - a.R).norm() + (s0.p - a.p).norm(), 1e-14);
  EXPECT_LT((s1.R - b.R).norm() + (s1.p - b.p).norm(), 1e-14);
  const double total = angle_between(a.R, b.R);
  for (double s : {0.25, 0.5, 0.8}) {
    const Placement<double> m = interpolate(a, b, s);
    EXPECT_NEAR(angle_between(a.R, m.R), s * total, 1e-13);
    EXPECT_NEAR(angle_between(m.R, b.R), (1 - s) * total, 1e-13);
    EXPECT_LT((m.p - (a.p + s * (b.p - a.p))).norm(), 1e-15);
  }
}

// ---------------------------------------------------------------------------------------
// J' q'

/// The planar two-link arm (standard DH: a_i = l_i, alpha_i = 0) with unit point masses.
SerialArmModel<2> planar_arm(double l1, double l2, double lower = -2 * kPi,
                             double upper = 2 * kPi) {
  std::array<DhRow<double>, 2> rows{};
  rows[0].a = l1;
  rows[1].a = l2;
  for (auto& r : rows) {
    r.link = LinkInertia<double>{1.0, Vec3::Zero(), Mat3::Identity() * 1e-3};
    r.limits = JointLimits<double>{100.0, 10.0, lower, upper};
  }
  return checked(make_serial_arm_model_from_dh<2, double>(rows, DhConvention::standard));
}

template <int N>
void expect_bias_acceleration_is_jacobian_rate(const SerialArmModel<N>& model,
                                               const ArmFrame<double>& frame) {
  SerialArmData<N> d;
  Random<N> rnd;
  const double h = 1e-6;
  for (int k = 0; k < 5; ++k) {
    const Vector<double, N> q = rnd(1.0), qd = rnd(2.0);
    auto jq = [&](double t) {
      forward_kinematics(model, d, Vector<double, N>(q + t * qd));
      return Vec6(frame_jacobian(model, d, frame) * qd);
    };
    const Vec6 fd = (jq(h) - jq(-h)) / (2 * h);
    forward_kinematics(model, d, q);
    const Vec6 a = frame_bias_acceleration(model, d, frame, qd);
    EXPECT_LT((a - fd).norm(), 1e-7 * (1.0 + fd.norm())) << "sample " << k;
  }
}

TEST(FrameBiasAcceleration, IsTheRateOfTheJacobianAlongTheMotion) {
  const ArmFrame<double> offset{
      2, placement_xyz_rpy<double>(Vec3(0.05, -0.1, 0.2), Vec3(0.3, -0.5, 1.0))};
  expect_bias_acceleration_is_jacobian_rate(mixed_arm(), offset);
  SerialArmData<5> d5;
  const SerialArmModel<5> mixed = mixed_arm();
  forward_kinematics(mixed, d5, Vector<double, 5>::Zero().eval());
  expect_bias_acceleration_is_jacobian_rate(mixed, tip_frame(mixed, d5));
  const SerialArmModel<6> ur5 = ur5_from_urdf();
  SerialArmData<6> d6;
  forward_kinematics(ur5, d6, Vector<double, 6>::Zero().eval());
  expect_bias_acceleration_is_jacobian_rate(ur5, tip_frame(ur5, d6));
  const SerialArmModel<7> panda = panda_from_urdf();
  SerialArmData<7> d7;
  forward_kinematics(panda, d7, Vector<double, 7>::Zero().eval());
  expect_bias_acceleration_is_jacobian_rate(panda, tip_frame(panda, d7));
}

TEST(FrameBiasAcceleration, IsThePlanarArmsCentripetalAccelerationInClosedForm) {
  const double l1 = 0.9, l2 = 0.6;
  const SerialArmModel<2> arm = planar_arm(l1, l2);
  SerialArmData<2> d;
  const Vector<double, 2> q(0.4, -1.1), qd(1.3, -0.7);
  forward_kinematics(arm, d, q);
  const ArmFrame<double> tip = tip_frame(arm, d);
  const double c1 = std::cos(q(0)), s1 = std::sin(q(0));
  const double c12 = std::cos(q(0) + q(1)), s12 = std::sin(q(0) + q(1));
  // The tip is at l1 (c1, s1) + l2 (c12, s12); with q'' = 0 it accelerates towards the joints:
  // a = -l1 q1'^2 (c1, s1) - l2 (q1' + q2')^2 (c12, s12), and the link does not accelerate
  // angularly.
  EXPECT_LT((frame_placement(d, tip).p - Vec3(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0)).norm(),
            1e-15);
  const double w1 = qd(0), w12 = qd(0) + qd(1);
  const Vec3 a(-l1 * w1 * w1 * c1 - l2 * w12 * w12 * c12, -l1 * w1 * w1 * s1 - l2 * w12 * w12 * s12,
               0.0);
  const Vec6 b = frame_bias_acceleration(arm, d, tip, qd);
  EXPECT_LT((b.head<3>() - a).norm(), 1e-14);
  EXPECT_LT(b.tail<3>().norm(), 1e-15);
}

// ---------------------------------------------------------------------------------------
// Inverse kinematics

/// A random q within the model's limits, `margin` inside them (and within +-range).

template <int N>
void expect_reaches_its_own_poses(const SerialArmModel<N>& model, const Vec6& weights,
                                  const char* what) {
  SerialArmData<N> d;
  std::mt19937 gen(2024);
  InverseKinematicsOptions<N> opt;
  opt.weights = weights;
  int converged = 0;
  for (int k = 0; k < 20; ++k) {
    const Vector<double, N> q_star = random_within(model, gen, 0.4, 2.5);
    forward_kinematics(model, d, q_star);
    const Placement<double> target = d.tip_frame;
    Vector<double, N> q0 = q_star;
    for (int j = 0; j < N; ++j) q0(j) += std::uniform_real_distribution<double>(-0.3, 0.3)(gen);
    const auto r = inverse_kinematics(model, d, target, q0, opt);
    ASSERT_TRUE(r.q.allFinite());
    EXPECT_EQ(r.status, InverseKinematicsStatus::converged)
        << what << " target " << k << ": status " << static_cast<int>(r.status) << ", residual "
        << r.residual << ", " << r.iterations << " iterations, at a limit " << r.at_limit;
    if (!r.converged()) continue;
    ++converged;
    EXPECT_LE(r.residual, opt.tolerance);
    // The frame really is there: FK of the result against the target, independently.
    forward_kinematics(model, d, r.q);
    const Vec6 e = pose_error(d.tip_frame, target);
    EXPECT_LT(std::sqrt(e.dot(weights.cwiseProduct(e))), 1e-10) << what;
    EXPECT_TRUE((r.q.array() >= model.position_lower().array()).all() &&
                (r.q.array() <= model.position_upper().array()).all());
  }
  EXPECT_EQ(converged, 20) << what;
}

TEST(InverseKinematics, ReachesPosesTheArmItselfReached) {
  Vec6 full = Vec6::Ones(), position = Vec6::Zero();
  position.head<3>().setOnes();
  expect_reaches_its_own_poses(ur5_from_urdf(), full, "UR5, full pose");
  expect_reaches_its_own_poses(panda_from_urdf(), full, "Panda, full pose");
  expect_reaches_its_own_poses(panda_from_urdf(), position, "Panda, position only");
  expect_reaches_its_own_poses(mixed_arm(), full, "mixed arm (prismatic joints), full pose");
}

TEST(InverseKinematics, AnUnreachableTargetGivesTheClosestPoseAndSaysSo) {
  // The planar arm reaches at most l1 + l2 from its base: a target at distance 3 is
  // closest with the arm stretched towards it, |e| = 3 - (l1 + l2).
  const double l1 = 1.0, l2 = 0.8;
  const SerialArmModel<2> arm = planar_arm(l1, l2);
  SerialArmData<2> d;
  InverseKinematicsOptions<2> opt;
  opt.weights << 1, 1, 1, 0, 0, 0;
  opt.max_iterations = 500;
  const Placement<double> target{Mat3::Identity(),
                                 Vec3(3.0 * std::cos(0.3), 3.0 * std::sin(0.3), 0)};
  const auto r = inverse_kinematics(arm, d, target, Vector<double, 2>(-0.5, 1.0), opt);
  EXPECT_EQ(r.status, InverseKinematicsStatus::stalled);
  ASSERT_TRUE(r.q.allFinite());
  EXPECT_NEAR(r.position_error, 3.0 - (l1 + l2), 1e-9);
  EXPECT_NEAR(std::remainder(r.q(0) - 0.3, 2 * kPi), 0.0, 1e-4);
  EXPECT_NEAR(std::remainder(r.q(1), 2 * kPi), 0.0, 1e-4);
}

TEST(InverseKinematics, AJointLimitGivesTheClosestPoseWithinIt) {
  // q2 in [0.5, 1.5]; the target is the arm's own tip at q = (0.3, 0.2). With q2 held at its
  // limit the tip lies on the circle of radius r(0.5) = |l1 + l2 e^(0.5 i)|, so the closest
  // pose leaves r(0.2) - r(0.5).
  const double l1 = 1.0, l2 = 0.8;
  const SerialArmModel<2> free_arm = planar_arm(l1, l2);
  std::array<DhRow<double>, 2> rows{};
  rows[0].a = l1;
  rows[1].a = l2;
  for (auto& row : rows) row.link = LinkInertia<double>{1.0, Vec3::Zero(), Mat3::Identity() * 1e-3};
  rows[0].limits = JointLimits<double>{100.0, 10.0, -kPi, kPi};
  rows[1].limits = JointLimits<double>{100.0, 10.0, 0.5, 1.5};
  const SerialArmModel<2> arm =
      checked(make_serial_arm_model_from_dh<2, double>(rows, DhConvention::standard));
  SerialArmData<2> d;
  forward_kinematics(free_arm, d, Vector<double, 2>(0.3, 0.2));
  const Placement<double> target = d.tip_frame;
  InverseKinematicsOptions<2> opt;
  opt.weights << 1, 1, 1, 0, 0, 0;
  opt.max_iterations = 500;
  const auto r = inverse_kinematics(arm, d, target, Vector<double, 2>(0.0, 1.0), opt);
  auto radius = [&](double q2) { return std::hypot(l1 + l2 * std::cos(q2), l2 * std::sin(q2)); };
  EXPECT_EQ(r.status, InverseKinematicsStatus::stalled);
  EXPECT_TRUE(r.at_limit);
  EXPECT_EQ(r.q(1), 0.5);
  EXPECT_NEAR(r.position_error, radius(0.2) - radius(0.5), 1e-9);
}

TEST(InverseKinematics, APostureMovesARedundantArmOnlyInTheTasksNullSpace) {
  const SerialArmModel<7> panda = panda_from_urdf();
  SerialArmData<7> d;
  std::mt19937 gen(99);
  const Vector<double, 7> q_star = random_within(panda, gen, 0.5, 2.0);
  forward_kinematics(panda, d, q_star);
  const Placement<double> target = d.tip_frame;
  Vector<double, 7> posture = q_star;
  posture(2) += 0.4;  // joint 3 turns the elbow about the shoulder-wrist line
  posture(0) -= 0.3;
  InverseKinematicsOptions<7> plain;
  InverseKinematicsOptions<7> with = plain;
  with.posture = posture;
  with.posture_gain = 0.5;
  with.max_iterations = 300;
  const Vector<double, 7> q0 = q_star + 0.05 * Vector<double, 7>::Ones();
  const auto a = inverse_kinematics(panda, d, target, q0, plain);
  const auto b = inverse_kinematics(panda, d, target, q0, with);
  ASSERT_TRUE(a.converged());
  ASSERT_EQ(b.status, InverseKinematicsStatus::converged);
  EXPECT_LE(b.residual, with.tolerance);
  EXPECT_LT((b.q - posture).norm(), (a.q - posture).norm());
  // At the posture's fixed point, q_posture - q has no component in the null space of J.
  forward_kinematics(panda, d, b.q);
  const Matrix<double, 6, 7> J = frame_jacobian(panda, d, tip_frame(panda, d));
  const Eigen::JacobiSVD<Matrix<double, 6, 7>> svd(J, Eigen::ComputeFullV);
  const Vector<double, 7> null_direction = svd.matrixV().col(6);
  // Converged means the projected posture step k P (q_posture - q) is within
  // posture_tolerance, so its component along the null direction is at most that over k.
  EXPECT_LE(std::abs(null_direction.dot(posture - b.q)),
            with.posture_tolerance / with.posture_gain * (1.0 + 1e-6));
  EXPECT_GT(std::abs(null_direction.dot(posture - a.q)), 1e-3);  // without it, it had one
}

TEST(InverseKinematics, RefusesNonFiniteInputWithoutNaN) {
  const SerialArmModel<6> ur5 = ur5_from_urdf();
  SerialArmData<6> d;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Placement<double> bad{Mat3::Identity(), Vec3(nan, 0, 0)};
  const Vector<double, 6> q0 = Vector<double, 6>::Constant(0.2);
  const auto r = inverse_kinematics(ur5, d, bad, q0);
  EXPECT_EQ(r.status, InverseKinematicsStatus::invalid_input);
  EXPECT_EQ(r.q, q0);
  const Placement<double> good{Mat3::Identity(), Vec3(0.3, 0.2, 0.4)};
  Vector<double, 6> q_nan = q0;
  q_nan(3) = nan;
  const auto s = inverse_kinematics(ur5, d, good, q_nan);
  EXPECT_EQ(s.status, InverseKinematicsStatus::invalid_input);
  EXPECT_TRUE(s.q.allFinite());
  InverseKinematicsOptions<6> opt;
  opt.weights.setZero();
  EXPECT_FALSE(opt.validate().ok);
  EXPECT_STREQ(opt.validate().key, "weights");
  EXPECT_EQ(inverse_kinematics(ur5, d, good, q0, opt).status,
            InverseKinematicsStatus::invalid_input);
}

TEST(InverseKinematics, KeepsToItsIterationBudget) {
  const SerialArmModel<6> ur5 = ur5_from_urdf();
  SerialArmData<6> d;
  forward_kinematics(ur5, d, Vector<double, 6>(0.5, -1.0, 1.2, -0.4, 0.9, 0.3));
  const Placement<double> target = d.tip_frame;
  InverseKinematicsOptions<6> opt;
  opt.max_iterations = 3;
  const auto r = inverse_kinematics(ur5, d, target, Vector<double, 6>::Zero(), opt);
  EXPECT_EQ(r.status, InverseKinematicsStatus::max_iterations);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_TRUE(r.q.allFinite());
}

TEST(InverseKinematics, AllocatesNothing) {
  const SerialArmModel<7> panda = panda_from_urdf();
  SerialArmData<7> d;
  forward_kinematics(panda, d, Vector<double, 7>(0.1, -0.5, 0.2, -2.0, 0.3, 1.6, 0.4));
  const Placement<double> target = d.tip_frame;
  const ArmFrame<double> tip = tip_frame(panda, d);
  InverseKinematicsOptions<7> opt;
  opt.posture_gain = 0.3;
  const Vector<double, 7> q0 = Vector<double, 7>(0.0, -0.4, 0.0, -1.8, 0.0, 1.5, 0.5);
  InverseKinematicsResult<7> r;
  Vec6 b;
  {
    const AllocationCounter counter;
    r = inverse_kinematics(panda, d, target, q0, opt);
    b = frame_bias_acceleration(panda, d, tip, q0);
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_TRUE(r.q.allFinite() && b.allFinite());
  static_assert(noexcept(inverse_kinematics(panda, d, target, q0, opt)));
  static_assert(noexcept(frame_bias_acceleration(panda, d, tip, q0)));
}

TEST(InverseKinematics, RunsInFloat) {
  const SerialArmModel<6, float> ur5 = ur5_from_urdf().template cast<float>();
  SerialArmData<6, float> d;
  forward_kinematics(ur5, d, Vector<float, 6>(0.5f, -1.0f, 1.2f, -0.4f, 0.9f, 0.3f));
  const Placement<float> target = d.tip_frame;
  InverseKinematicsOptions<6, float> opt;
  opt.tolerance = 1e-4f;
  const auto r = inverse_kinematics(ur5, d, target,
                                    Vector<float, 6>(0.4f, -0.9f, 1.0f, -0.3f, 1.0f, 0.2f), opt);
  EXPECT_EQ(r.status, InverseKinematicsStatus::converged);
  EXPECT_LE(r.residual, 1e-4f);
}

// ---------------------------------------------------------------------------------------
// Cartesian impedance

template <int N>
Vector<double, 2 * N> at_rest(const Vector<double, N>& q) {
  Vector<double, 2 * N> y;
  y << q, Vector<double, N>::Zero();
  return y;
}

Vector<double, 12> hold_reference(const Placement<double>& pose) {
  return cartesian_impedance_reference(cartesian_hold(pose));
}

TEST(CartesianImpedance, OneStepOnThePlanarArmIsJTransposeKePlusGravity) {
  const double l1 = 0.9, l2 = 0.6;
  const SerialArmPlant<2> plant(planar_arm(l1, l2));
  const Vector<double, 2> q(0.4, 0.9);
  const Placement<double> here = plant.task_frame(q).pose;
  // The target 1 cm along x and -2 cm along y of the tip, same orientation.
  const Placement<double> target{here.R, Vec3(here.p + Vec3(0.01, -0.02, 0.0))};
  CartesianImpedanceGains<double, 2> g;
  g.stiffness << 500, 300, 100, 20, 20, 20;
  const CartesianImpedance<double, 2, SerialArmPlant<2>> ctl(g, 1e-3, plant);
  auto c = ctl;
  const Vector<double, 2> u = c.step(at_rest<2>(q), hold_reference(target));
  // By hand: J_v = [-l1 s1 - l2 s12, -l2 s12; l1 c1 + l2 c12, l2 c12], F = (5, -6) N,
  // tau = J_v^T F + g(q) (at rest the damping term is zero).
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
  const double s12 = std::sin(q(0) + q(1)), c12 = std::cos(q(0) + q(1));
  const double fx = 500 * 0.01, fy = 300 * -0.02;
  const Vector<double, 2> by_hand((-l1 * s1 - l2 * s12) * fx + (l1 * c1 + l2 * c12) * fy,
                                  -l2 * s12 * fx + l2 * c12 * fy);
  EXPECT_LT((u - (by_hand + plant.gravity(q))).norm(), 1e-12);
  EXPECT_FALSE(any(c.faults().last));
}

TEST(CartesianImpedance, AtTheTargetAtRestItHoldsTheArmAgainstGravity) {
  const SerialArmPlant<6> ur5(ur5_from_urdf());
  const Vector<double, 6> q(0.3, -1.2, 1.4, -0.5, 1.1, 0.2);
  CartesianImpedanceGains<double, 6> g;
  g.stiffness << 800, 800, 800, 40, 40, 40;
  g.nullspace_stiffness.setConstant(5.0);
  g.posture = q;
  CartesianImpedance<double, 6, SerialArmPlant<6>> ctl(g, 1e-3, ur5);
  const Vector<double, 6> u = ctl.step(at_rest<6>(q), hold_reference(ur5.task_frame(q).pose));
  EXPECT_LT((u - ur5.gravity(q)).norm(), 1e-9 * ur5.gravity(q).norm());
}

TEST(CartesianImpedance, ItsNullSpaceTorqueGivesTheTipNoAcceleration) {
  const SerialArmPlant<7> panda(panda_from_urdf());
  const Vector<double, 7> q(0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.6);
  CartesianImpedanceGains<double, 7> g;  // no task stiffness: the null-space term alone
  g.nullspace_stiffness.setConstant(10.0);
  g.posture = q + Vector<double, 7>(0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.3);
  CartesianImpedance<double, 7, SerialArmPlant<7>> ctl(g, 1e-3, panda);
  const Vector<double, 7> tau =
      ctl.step(at_rest<7>(q), hold_reference(panda.task_frame(q).pose)) - panda.gravity(q);
  const Matrix<double, 6, 7> J = panda.task_frame(q).jacobian;
  const Vector<double, 7> qdd = panda.mass_matrix(q).ldlt().solve(tau);
  EXPECT_GT(tau.norm(), 1.0);  // it does push the arm
  EXPECT_GT(qdd.norm(), 1e-2);
  EXPECT_LT((J * qdd).norm(), 1e-9 * qdd.norm());  // but not its tip
}

TEST(CartesianImpedance, ItsDampingMakesEveryModeCriticallyDamped) {
  // Lambda e'' + D e' + K e = 0 has every mode critically damped at zeta = 1 exactly when
  // (Lambda^-1/2 D Lambda^-1/2)^2 = 4 zeta^2 Lambda^-1/2 K Lambda^-1/2, i.e.
  // D Lambda^-1 D = 4 zeta^2 K, with Lambda^-1 = J M^-1 J^T computed here.
  const SerialArmPlant<7> panda(panda_from_urdf());
  const Vector<double, 7> q(0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.6);
  CartesianImpedanceGains<double, 7> g;
  g.stiffness << 900, 600, 300, 50, 30, 20;
  g.damping_ratio = 0.7;
  CartesianImpedance<double, 7, SerialArmPlant<7>> ctl(g, 1e-3, panda);
  (void)ctl.step(at_rest<7>(q), hold_reference(panda.task_frame(q).pose));
  const Matrix<double, 6, 7> J = panda.task_frame(q).jacobian;
  const Eigen::Matrix<double, 6, 6> lambda_inv =
      J * panda.mass_matrix(q).ldlt().solve(Matrix<double, 7, 6>(J.transpose()));
  const Eigen::Matrix<double, 6, 6>& D = ctl.damping_used();
  const Eigen::Matrix<double, 6, 6> K = g.stiffness.asDiagonal();
  EXPECT_LT((D * lambda_inv * D - 4 * 0.49 * K).norm(), 1e-9 * K.norm());
  EXPECT_LT((D - D.transpose()).norm(), 1e-9 * D.norm());
  EXPECT_FALSE(ctl.singular());
}

TEST(CartesianImpedance, TheClosedLoopSettlesOnTheTargetPose) {
  const SerialArmPlant<6> ur5(ur5_from_urdf());
  const Vector<double, 6> q0(0.3, -1.2, 1.4, -0.5, 1.1, 0.2);
  const Vector<double, 6> q_goal = q0 + Vector<double, 6>(0.15, -0.1, 0.12, 0.1, -0.1, 0.2);
  const Placement<double> target = ur5.task_frame(q_goal).pose;
  CartesianImpedanceGains<double, 6> g;
  g.stiffness << 1500, 1500, 1500, 80, 80, 80;
  g.coriolis = true;
  g.nullspace_damping.setConstant(0.5);  // the UR5 has no null space at a full pose; harmless
  CartesianImpedance<double, 6, SerialArmPlant<6>> ctl(g, 1e-3, ur5);
  const Vector<double, 12> r = hold_reference(target);
  const auto x = simulate(
      ur5, ctl, [&](double) { return r; }, FixedStep<Rk4>{1}, 1e-3, at_rest<6>(q0), 4000,
      NullSink{});
  const Vec6 e = pose_error(ur5.task_frame(Vector<double, 6>(x.head<6>())).pose, target);
  const double start_error = pose_error(ur5.task_frame(q0).pose, target).norm();
  EXPECT_GT(start_error, 0.1);
  EXPECT_LT(e.norm(), 1e-6 * start_error) << "pose error after 4 s: " << e.transpose();
  EXPECT_LT(x.tail<6>().norm(), 1e-5);
  EXPECT_FALSE(any(ctl.faults().last));
}

TEST(CartesianImpedance, HoldsOnBadInputAndRefusesBadGains) {
  const SerialArmPlant<6> ur5(ur5_from_urdf());
  const Vector<double, 6> q(0.3, -1.2, 1.4, -0.5, 1.1, 0.2);
  CartesianImpedanceGains<double, 6> g;
  g.stiffness.setConstant(100.0);
  CartesianImpedance<double, 6, SerialArmPlant<6>> ctl(g, 1e-3, ur5);
  const Vector<double, 12> r = hold_reference(ur5.task_frame(q).pose);
  const Vector<double, 6> u = ctl.step(at_rest<6>(q), r);
  Vector<double, 12> bad = r;
  bad(4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ctl.step(at_rest<6>(q), bad), u);
  EXPECT_TRUE(any(ctl.faults().last & Fault::non_finite_input));
  EXPECT_EQ(ctl.step(at_rest<6>(q), r, 0.0), u);
  EXPECT_TRUE(any(ctl.faults().last & Fault::bad_sample_time));
  g.stiffness(2) = -1.0;
  EXPECT_STREQ(g.validate().key, "stiffness");
  CartesianImpedance<double, 6, SerialArmPlant<6>> refused(g, 1e-3, ur5);
  const Vector<double, 6> zero = Vector<double, 6>::Zero();
  EXPECT_EQ(refused.step(at_rest<6>(q), r), zero);
  EXPECT_TRUE(any(refused.faults().last & Fault::invalid_parameters));
}

TEST(CartesianImpedance, AllocatesNothingAndRunsInFloat) {
  const SerialArmPlant<7> panda(panda_from_urdf());
  const Vector<double, 7> q(0.1, -0.4, 0.3, -2.0, 0.2, 1.7, 0.6);
  CartesianImpedanceGains<double, 7> g;
  g.stiffness << 600, 600, 600, 30, 30, 30;
  g.nullspace_stiffness.setConstant(2.0);
  g.coriolis = true;
  CartesianImpedance<double, 7, SerialArmPlant<7>> ctl(g, 1e-3, panda);
  Vector<double, 14> y;
  y << q, Vector<double, 7>::Constant(0.1);
  const Vector<double, 12> r = hold_reference(panda.task_frame(Vector<double, 7>::Zero()).pose);
  Vector<double, 7> u;
  {
    const AllocationCounter counter;
    u = ctl.step(y, r);
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_TRUE(u.allFinite());
  static_assert(noexcept(ctl.step(y, r)));
  const SerialArmPlant<7, float> pf(panda_from_urdf().template cast<float>());
  CartesianImpedanceGains<float, 7> gf;
  gf.stiffness = g.stiffness.cast<float>();
  gf.nullspace_stiffness = g.nullspace_stiffness.cast<float>();
  gf.coriolis = true;
  CartesianImpedance<float, 7, SerialArmPlant<7, float>> cf(gf, 1e-3f, pf);
  const Vector<float, 7> uf = cf.step(y.cast<float>(), r.cast<float>());
  EXPECT_LT((uf.cast<double>() - u).norm(), 1e-3 * (1.0 + u.norm()));
}

}  // namespace
