// Inverse kinematics by SLSQP (rtmanip/solvers/inverse_kinematics.hpp), against the
// header-only Levenberg-Marquardt and closed forms:
//   - round trips: on the UR5 and the Panda, from seeds 0.3 rad off poses the arms reached,
//     SLSQP reaches the pose to its tolerance and inside the limits; on the UR5 (six joints,
//     a finite set of solutions) it lands on the Levenberg-Marquardt's solution, to within
//     what the two residuals allow through J's smallest singular value;
//   - limits are bounds: the planar arm with its elbow limited to [0.5, 1.5] and a target
//     only reachable at 0.2 ends on the limit, at the closest pose in closed form
//     (r(0.2) - r(0.5) short), never past it;
//   - an unreachable target: the arm stretched towards it, 3 - (l1 + l2) short;
//   - the evaluation budget is kept; invalid input is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/SVD>

#include "../serial_arm/arms.hpp"
#include "rtmanip/models/serial_arm_inverse_kinematics.hpp"
#include "rtmanip/solvers/inverse_kinematics.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
constexpr double kPi = std::numbers::pi;

/// Returns how many of 20 own poses SLSQP reached; checks each reached one independently.
template <int N>
int round_trips(const SerialArmModel<N>& model, bool compare_with_lm, const char* what) {
  SerialArmData<N> d;
  std::mt19937 gen(7);
  InverseKinematicsOptions<N> opt;
  opt.max_iterations = 500;
  int reached = 0;
  for (int k = 0; k < 20; ++k) {
    const Vector<double, N> q_star = random_within(model, gen, 0.4, 2.5);
    forward_kinematics(model, d, q_star);
    const Placement<double> target = d.tip_frame;
    Vector<double, N> q0 = q_star;
    for (int j = 0; j < N; ++j) q0(j) += std::uniform_real_distribution<double>(-0.3, 0.3)(gen);
    q0 = q0.cwiseMax(model.position_lower()).cwiseMin(model.position_upper());
    const auto r = solvers::inverse_kinematics_slsqp(model, target, q0, opt);
    EXPECT_TRUE(r.q.allFinite());
    EXPECT_LE(r.iterations, opt.max_iterations);
    EXPECT_TRUE((r.q.array() >= model.position_lower().array()).all() &&
                (r.q.array() <= model.position_upper().array()).all())
        << what;
    EXPECT_EQ(r.status, InverseKinematicsStatus::converged)
        << what << " target " << k << ": residual " << r.residual << " after " << r.iterations
        << " evaluations";
    if (!r.converged()) continue;
    ++reached;
    forward_kinematics(model, d, r.q);
    EXPECT_LE(pose_error(d.tip_frame, target).norm(), opt.tolerance) << what;
    if (compare_with_lm) {
      const auto lm = inverse_kinematics(model, d, target, q0, opt);
      EXPECT_TRUE(lm.converged());
      // Both stop on the pose error, so they agree in q to first order within the sum of
      // their residuals over J's smallest singular value (1 % for the second order).
      forward_kinematics(model, d, lm.q);
      const Matrix<double, 6, N> J = tip_jacobian(model, d);
      const double sigma_min = Eigen::JacobiSVD<Matrix<double, 6, N>>(J).singularValues()(N - 1);
      EXPECT_LE((r.q - lm.q).norm(), 1.01 * (r.residual + lm.residual) / sigma_min)
          << what << " target " << k;
    }
  }
  return reached;
}

TEST(InverseKinematicsSlsqp, ReachesPosesTheArmsThemselvesReached) {
  EXPECT_EQ(round_trips(ur5_from_urdf(), true, "UR5"), 20);
  EXPECT_EQ(round_trips(panda_from_urdf(), false, "Panda"), 20);
}

/// The planar two-link arm (standard DH), joint 2 limited to [lo2, hi2].
SerialArmModel<2> planar_arm(double l1, double l2, double lo2, double hi2) {
  std::array<DhRow<double>, 2> rows{};
  rows[0].a = l1;
  rows[1].a = l2;
  for (auto& row : rows) row.link = LinkInertia<double>{1.0, Vec3::Zero(), Mat3::Identity() * 1e-3};
  rows[0].limits = JointLimits<double>{100.0, 10.0, -kPi, kPi};
  rows[1].limits = JointLimits<double>{100.0, 10.0, lo2, hi2};
  return checked(make_serial_arm_model_from_dh<2, double>(rows, DhConvention::standard));
}

TEST(InverseKinematicsSlsqp, TheLimitsAreBoundsAndTheClosestPoseIsTheClosedForms) {
  // As the Levenberg-Marquardt's test: the target is the tip at q = (0.3, 0.2), q2 is held
  // within [0.5, 1.5]; on the limit the tip lies on the circle of radius r(0.5), so the
  // closest pose leaves r(0.2) - r(0.5).
  const double l1 = 1.0, l2 = 0.8;
  const SerialArmModel<2> free_arm = planar_arm(l1, l2, -2 * kPi, 2 * kPi);
  const SerialArmModel<2> arm = planar_arm(l1, l2, 0.5, 1.5);
  SerialArmData<2> d;
  forward_kinematics(free_arm, d, Vector<double, 2>(0.3, 0.2));
  const Placement<double> target = d.tip_frame;
  InverseKinematicsOptions<2> opt;
  opt.weights << 1, 1, 1, 0, 0, 0;
  opt.max_iterations = 500;
  const auto r = solvers::inverse_kinematics_slsqp(arm, target, Vector<double, 2>(0.0, 1.0), opt);
  auto radius = [&](double q2) { return std::hypot(l1 + l2 * std::cos(q2), l2 * std::sin(q2)); };
  EXPECT_NE(r.status, InverseKinematicsStatus::converged);
  EXPECT_TRUE(r.at_limit);
  EXPECT_EQ(r.q(1), 0.5);
  EXPECT_NEAR(r.position_error, radius(0.2) - radius(0.5), 1e-7);
  // And the free arm reaches it.
  const auto f =
      solvers::inverse_kinematics_slsqp(free_arm, target, Vector<double, 2>(0.0, 1.0), opt);
  EXPECT_TRUE(f.converged()) << f.residual;
}

TEST(InverseKinematicsSlsqp, AnUnreachableTargetGivesTheStretchedArm) {
  const double l1 = 1.0, l2 = 0.8;
  const SerialArmModel<2> arm = planar_arm(l1, l2, -2 * kPi, 2 * kPi);
  InverseKinematicsOptions<2> opt;
  opt.weights << 1, 1, 1, 0, 0, 0;
  opt.max_iterations = 500;
  const Placement<double> target{Mat3::Identity(),
                                 Vec3(3.0 * std::cos(0.3), 3.0 * std::sin(0.3), 0)};
  const auto r = solvers::inverse_kinematics_slsqp(arm, target, Vector<double, 2>(-0.5, 1.0), opt);
  EXPECT_NE(r.status, InverseKinematicsStatus::converged);
  EXPECT_NEAR(r.position_error, 3.0 - (l1 + l2), 1e-7);
  EXPECT_NEAR(std::remainder(r.q(0) - 0.3, 2 * kPi), 0.0, 1e-3);
  EXPECT_NEAR(std::remainder(r.q(1), 2 * kPi), 0.0, 1e-3);
}

TEST(InverseKinematicsSlsqp, KeepsItsBudgetAndRefusesInvalidInput) {
  const SerialArmModel<6> ur5 = ur5_from_urdf();
  SerialArmData<6> d;
  forward_kinematics(ur5, d, Vector<double, 6>(0.3, -1.2, 1.4, -1.7, -1.4, 0.2));
  const Placement<double> target = d.tip_frame;
  InverseKinematicsOptions<6> opt;
  opt.max_iterations = 3;
  const auto r = solvers::inverse_kinematics_slsqp(ur5, target, Vector<double, 6>::Zero(), opt);
  EXPECT_LE(r.iterations, 3);
  EXPECT_EQ(r.status, InverseKinematicsStatus::max_iterations);
  Placement<double> bad = target;
  bad.p.x() = std::nan("");
  const auto b = solvers::inverse_kinematics_slsqp(ur5, bad, Vector<double, 6>::Zero());
  EXPECT_EQ(b.status, InverseKinematicsStatus::invalid_input);
  EXPECT_TRUE(b.q.allFinite());
}

}  // namespace
