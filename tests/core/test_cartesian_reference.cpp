// Cartesian references (core/cartesian_reference.hpp) against what they must be: the line
// starts and ends at its poses at rest; its position stays on the straight segment and its
// rotation on the geodesic (the angle to each end in proportion to the minimum-jerk s(t));
// the twist is the rate of the pose and the acceleration the rate of the twist (central
// differences, the rotation's rate through the log of R(t+h) R(t-h)^T); the profile's
// closed form at the midpoint; a path through via-poses stops at each of them; float.
#include <gtest/gtest.h>

#include <cmath>

#include "rtmanip/core/cartesian_reference.hpp"

namespace {

using namespace rtmanip;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Vector<double, 6>;

const Placement<double> kA{rotation_rpy(0.2, -0.3, 0.5), Vec3(0.4, -0.1, 0.6)};
const Placement<double> kB{rotation_rpy(-0.7, 0.4, 2.1), Vec3(0.1, 0.5, 0.3)};

double angle_between(const Mat3& a, const Mat3& b) {
  return rotation_log(Mat3(a.transpose() * b)).norm();
}

/// The minimum-jerk s(tau) of the header, written out.
double min_jerk(double tau) {
  return 10 * std::pow(tau, 3) - 15 * std::pow(tau, 4) + 6 * std::pow(tau, 5);
}

TEST(CartesianLine, StartsAndEndsAtItsPosesAtRest) {
  const CartesianLine<double> line(kA, kB, 1.0, 2.0);
  ASSERT_TRUE(line.validate().ok);
  for (double t : {0.0, 1.0}) {
    const auto s = line.at(t);
    EXPECT_LT((s.pose.R - kA.R).norm() + (s.pose.p - kA.p).norm(), 1e-15);
    EXPECT_EQ(s.velocity, Vec6::Zero());
    EXPECT_EQ(s.acceleration, Vec6::Zero());
  }
  for (double t : {3.0, 5.0}) {
    const auto s = line.at(t);
    EXPECT_LT((s.pose.R - kB.R).norm() + (s.pose.p - kB.p).norm(), 1e-14);
    EXPECT_EQ(s.velocity, Vec6::Zero());
  }
  // Just inside the ends the profile is at rest to second order.
  EXPECT_LT(line.at(1.0 + 1e-6).velocity.norm(), 1e-9);
  EXPECT_LT(line.at(3.0 - 1e-6).velocity.norm(), 1e-9);
}

TEST(CartesianLine, FollowsTheStraightSegmentAndTheGeodesicInMinimumJerkTime) {
  const CartesianLine<double> line(kA, kB, 0.0, 1.5);
  const double total = angle_between(kA.R, kB.R);
  for (double t : {0.1, 0.4, 0.75, 1.2}) {
    const double s = min_jerk(t / 1.5);
    const auto x = line.at(t);
    EXPECT_LT((x.pose.p - (kA.p + s * (kB.p - kA.p))).norm(), 1e-15);
    EXPECT_NEAR(angle_between(kA.R, x.pose.R), s * total, 1e-13);
    EXPECT_NEAR(angle_between(x.pose.R, kB.R), (1 - s) * total, 1e-13);
  }
  // The midpoint: s = 1/2, s' = 30/16 / T (the profile's peak speed), s'' = 0.
  const auto mid = line.at(0.75);
  EXPECT_NEAR(mid.velocity.head<3>().norm(), 30.0 / 16.0 / 1.5 * (kB.p - kA.p).norm(), 1e-14);
  EXPECT_NEAR(mid.velocity.tail<3>().norm(), 30.0 / 16.0 / 1.5 * total, 1e-13);
  EXPECT_LT(mid.acceleration.norm(), 1e-13);
}

TEST(CartesianLine, ItsTwistAndAccelerationAreTheRatesOfPoseAndTwist) {
  const CartesianLine<double> line(kA, kB, 0.5, 2.0);
  const double h = 1e-5;
  for (double t : {0.7, 1.1, 1.5, 2.2}) {
    const auto before = line.at(t - h), now = line.at(t), after = line.at(t + h);
    Vec6 rate;
    rate << (after.pose.p - before.pose.p) / (2 * h),
        rotation_log(Mat3(after.pose.R * before.pose.R.transpose())) / (2 * h);
    EXPECT_LT((rate - now.velocity).norm(), 1e-8) << t;
    EXPECT_LT(((after.velocity - before.velocity) / (2 * h) - now.acceleration).norm(), 1e-7) << t;
  }
}

TEST(CartesianLine, RefusesADurationThatIsNotPositive) {
  EXPECT_FALSE(CartesianLine<double>(kA, kB, 0.0, 0.0).validate().ok);
  EXPECT_STREQ(CartesianLine<double>(kA, kB, 0.0, -1.0).validate().key, "duration_s");
}

TEST(CartesianPath, StopsAtEveryViaPose) {
  const Placement<double> c{rotation_rpy(0.0, 0.0, -1.0), Vec3(-0.2, 0.2, 0.5)};
  CartesianPath<double, 4> path;
  path.reset(kA, 0.0);
  ASSERT_TRUE(path.append(kB, 1.0));
  ASSERT_TRUE(path.append(c, 2.0));
  ASSERT_TRUE(path.append(kA, 0.5));
  EXPECT_FALSE(path.append(kB, 1.0));  // full: 4 poses
  CartesianPath<double, 4> empty;      // not reset: no start pose
  EXPECT_FALSE(empty.append(kB, 1.0));
  EXPECT_EQ(path.segments(), 3);
  EXPECT_DOUBLE_EQ(path.end_time(), 3.5);
  EXPECT_LT((path.at(1.0).pose.p - kB.p).norm(), 1e-15);
  EXPECT_LT(path.at(1.0).velocity.norm(), 1e-15);
  EXPECT_LT((path.at(3.0).pose.p - c.p).norm(), 1e-15);
  EXPECT_LT((path.at(3.0).pose.R - c.R).norm(), 1e-14);
  EXPECT_LT((path.at(10.0).pose.p - kA.p).norm(), 1e-15);
  // Inside a segment the path is that segment's line.
  const CartesianLine<double> second(kB, c, 1.0, 2.0);
  EXPECT_LT((path.at(2.2).pose.p - second.at(2.2).pose.p).norm(), 1e-15);
  CartesianPath<double, 4> bad;
  bad.reset(kA, 0.0);
  EXPECT_FALSE(bad.append(kB, 0.0));
  EXPECT_EQ(bad.segments(), 0);
}

TEST(CartesianLine, RunsInFloat) {
  const CartesianLine<float> line(kA.cast<float>(), kB.cast<float>(), 0.0f, 1.0f);
  const auto s = line.at(0.5f);
  const auto d = CartesianLine<double>(kA, kB, 0.0, 1.0).at(0.5);
  EXPECT_LT((s.pose.p.cast<double>() - d.pose.p).norm(), 1e-6);
  EXPECT_LT((s.velocity.cast<double>() - d.velocity).norm(), 1e-5);
}

}  // namespace
