// The UR5's inverse kinematics (models/serial_arm_inverse_kinematics.hpp, Levenberg-Marquardt)
// against the arm's closed-form solution: K. P. Hawkins, "Analytic Inverse Kinematics for the
// Universal Robots UR-5/UR-10 Arms", Georgia Institute of Technology, 2013. The closed form is
// derived and written out below from the standard DH table of tests/serial_arm/arms.hpp; it
// gives up to eight joint vectors per tool pose (shoulder left/right x wrist up/down x elbow
// up/down). The tests check:
//   - the model's tip (ur5_from_dh()) is the DH frame 6, the product A_1 ... A_6 written out
//     here, so that the closed form and the library speak of the same frame;
//   - the closed form is right: on poses the arm reached at random joint vectors away from
//     its singularities, each of its solutions puts the tip on the pose (library FK) and one
//     of them is the joint vector the pose came from (a pose has fewer than eight where the
//     planar 2R problem of joints 2 and 3 is out of reach on some shoulder-wrist branch);
//   - the library's inverse kinematics, started next to any of the eight solutions, converges
//     onto that solution (not onto another branch), to within what its pose tolerance allows
//     through the Jacobian's smallest singular value;
//   - over all poses and solutions, every run converges;
//   - the closed form misses no solution: from random starts, whatever the library's IK
//     converges to is one of the closed-form solutions.
//
// ---- Standard DH ---------------------------------------------------------------------------
//   A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),  T_06 = A_1 A_2 ... A_6,
// with the UR5's a = (0, a2, a3, 0, 0, 0), d = (d1, 0, 0, d4, d5, d6),
// alpha = (pi/2, 0, 0, pi/2, -pi/2, 0) and no theta offsets. Joints 2, 3, 4 turn about
// parallel axes (alpha_2 = alpha_3 = 0): z_1 = z_2 = z_3 in direction.
//
// ---- The closed form (the target T_06 = (R, p), R = [x6 y6 z6]) ------------------------------
// theta1. Frame 6 is frame 5 moved by d6 along z_5 = z_6 (alpha_6 = 0), so the wrist centre is
//   p05 = p - d6 z6.
// Seen from frame 1, the origin of frame 5 lies d4 along z_1 (A_4's Tz(d4); A_2 and A_3 move
// only in the x_1-y_1 plane and A_5's d5 lies along z_4, which is perpendicular to z_3 = z_1).
// z_1 = Rz(theta1) Rx(pi/2) e_z = (sin theta1, -cos theta1, 0) is horizontal and frame 1's
// origin is (0, 0, d1), so
//   p05_x sin theta1 - p05_y cos theta1 = d4.
// With p05_x = r cos psi, p05_y = r sin psi this is r sin(theta1 - psi) = d4:
//   theta1 = psi + pi/2 +- acos(d4 / r)        (shoulder right / left; needs r >= d4).
// The horizontal distance of the wrist centre from the plane of z_0 and z_1 is
//   rho = sqrt(r^2 - d4^2) (its x_1 coordinate, +-rho for the two shoulders);
// at rho = 0 the two shoulder solutions merge: the shoulder singularity.
// theta5. z_1 in frame 6's axes is the last row of R_16 = Rz(theta2+theta3+theta4) Rx(pi/2)
// Rz(theta5) Rx(-pi/2) Rz(theta6), which does not depend on theta2..theta4:
//   (x6 . z_1, y6 . z_1, z6 . z_1) = (sin theta5 cos theta6, -sin theta5 sin theta6, cos theta5),
// so cos theta5 = z6 . z_1, |sin theta5| = |(x6 . z_1, y6 . z_1)| and
//   theta5 = +- atan2(|(x6 . z_1, y6 . z_1)|, z6 . z_1)     (wrist up / down).
// At sin theta5 = 0 the axes of joints 4 and 6 align: the wrist singularity.
// theta6. From the same vector, for sin theta5 != 0:
//   theta6 = atan2(-(y6 . z_1) / sin theta5, (x6 . z_1) / sin theta5).
// theta3. With theta1, theta5, theta6 known, T_14 = A_1^-1 T_06 A_6^-1 A_5^-1
//   = Rz(theta2) Tx(a2) Rz(theta3) Tx(a3) Rz(theta4) Tz(d4) Rx(pi/2),
// whose origin is (a2 c2 + a3 c23, a2 s2 + a3 s23, d4) (c23 = cos(theta2 + theta3), ...):
// a planar 2R arm of links a2, a3 reaching (px, py). The law of cosines,
//   px^2 + py^2 = a2^2 + a3^2 + 2 a2 a3 cos theta3,
// gives cos theta3 and theta3 = +- acos(cos theta3)   (elbow up / down; none if |cos| > 1).
// At sin theta3 = 0 the elbow is straight or folded: the elbow singularity.
// theta2. (px, py) is (a2 + a3 c3, a3 s3) turned by theta2:
//   theta2 = atan2(py, px) - atan2(a3 sin theta3, a2 + a3 cos theta3).
// theta4. The x axis of T_14 is Rz(theta2 + theta3 + theta4) e_x (Rx(pi/2) keeps e_x):
//   theta4 = atan2(T_14(1,0), T_14(0,0)) - theta2 - theta3.
// The three singularities are the only ones: the UR's Jacobian determinant is proportional to
// a2 a3 sin theta3 sin theta5 (a2 c2 + a3 c23 + d5 s234), the last factor being the wrist
// centre's x_1 coordinate, +-rho.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/SVD>

#include "arms.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/models/serial_arm_inverse_kinematics.hpp"
#include "rtmanip/models/serial_arm_kinematics.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;
using Vec3 = Eigen::Vector3d;
using Vec6 = Vector<double, 6>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
constexpr double kPi = std::numbers::pi;

// ---- DH, written out --------------------------------------------------------------------

/// A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha) as a 4 x 4 homogeneous matrix.
Mat4 dh_matrix(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Mat4 m;
  m << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,   //
      0, sa, ca, d,                    //
      0, 0, 0, 1;
  return m;
}

/// The inverse of a rigid homogeneous matrix.
Mat4 rigid_inverse(const Mat4& m) {
  Mat4 inv = Mat4::Identity();
  inv.topLeftCorner<3, 3>() = m.topLeftCorner<3, 3>().transpose();
  inv.topRightCorner<3, 1>() = -(m.topLeftCorner<3, 3>().transpose() * m.topRightCorner<3, 1>());
  return inv;
}

/// T_06 = A_1 ... A_6 of the rows at q (theta_i = theta offset_i + q_i).
Mat4 dh_product(const std::array<DhRow<double>, 6>& rows, const Vec6& q) {
  Mat4 t = Mat4::Identity();
  for (std::size_t i = 0; i < 6; ++i) {
    const DhRow<double>& r = rows[i];
    t = t * dh_matrix(r.theta + q(static_cast<Eigen::Index>(i)), r.d, r.a, r.alpha);
  }
  return t;
}

double wrap(double angle) { return std::remainder(angle, 2 * kPi); }

/// max_j |q_j - p_j| with each difference taken mod 2 pi, in [-pi, pi].
double angular_distance(const Vec6& q, const Vec6& p) {
  double m = 0;
  for (int j = 0; j < 6; ++j) m = std::max(m, std::abs(wrap(q(j) - p(j))));
  return m;
}

// ---- The closed form (derivation in the header comment) ---------------------------------

struct Ur5Lengths {
  double d1, a2, a3, d4, d5, d6;
};

Ur5Lengths ur5_lengths(const std::array<DhRow<double>, 6>& rows) {
  return Ur5Lengths{rows[0].d, rows[1].a, rows[2].a, rows[3].d, rows[4].d, rows[5].d};
}

/// The solutions, indexed 4 shoulder + 2 wrist + elbow (each 0 for the + sign above, 1 for
/// the -), and how far the pose is from each singularity over the branches that exist.
struct Ur5ClosedForm {
  std::array<Vec6, 8> q{};
  std::array<bool, 8> exists{};
  int count = 0;
  double rho = 0;               ///< shoulder: the wrist centre from the plane of z_0, z_1 (m)
  double min_sin_theta5 = 2;    ///< wrist: the smallest |sin theta5| of the two shoulders
  double min_elbow_margin = 2;  ///< elbow: the smallest ||cos theta3| - 1| of the four
                                ///< shoulder-wrist branches (also where |cos theta3| > 1)
};

Ur5ClosedForm ur5_closed_form(const Ur5Lengths& l, const Mat4& t06) {
  Ur5ClosedForm out;
  const Vec3 x6 = t06.block<3, 1>(0, 0), y6 = t06.block<3, 1>(0, 1), z6 = t06.block<3, 1>(0, 2);
  const Vec3 p = t06.block<3, 1>(0, 3);
  // theta1 from the wrist centre p05.
  const Vec3 p05 = p - l.d6 * z6;
  const double r = std::hypot(p05.x(), p05.y());
  if (!(r >= std::abs(l.d4))) return out;
  out.rho = std::sqrt(r * r - l.d4 * l.d4);
  const double psi = std::atan2(p05.y(), p05.x());
  const double phi = std::acos(l.d4 / r);
  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double theta1 = psi + kPi / 2 + (shoulder == 0 ? phi : -phi);
    const Vec3 z1(std::sin(theta1), -std::cos(theta1), 0);
    // theta5 from the tool's z axis, theta6 from its x and y axes.
    const double xz = x6.dot(z1), yz = y6.dot(z1), zz = z6.dot(z1);
    const double sin5_abs = std::hypot(xz, yz);
    out.min_sin_theta5 = std::min(out.min_sin_theta5, sin5_abs);
    for (int wrist = 0; wrist < 2; ++wrist) {
      const double theta5 = (wrist == 0 ? 1.0 : -1.0) * std::atan2(sin5_abs, zz);
      const double s5 = std::sin(theta5);
      const double theta6 = std::atan2(-yz / s5, xz / s5);
      // The planar 2R problem of joints 2 and 3 in frame 1.
      const Mat4 t14 = rigid_inverse(dh_matrix(theta1, l.d1, 0, kPi / 2)) * t06 *
                       rigid_inverse(dh_matrix(theta6, l.d6, 0, 0)) *
                       rigid_inverse(dh_matrix(theta5, l.d5, 0, -kPi / 2));
      const double px = t14(0, 3), py = t14(1, 3);
      const double c3 = (px * px + py * py - l.a2 * l.a2 - l.a3 * l.a3) / (2 * l.a2 * l.a3);
      out.min_elbow_margin = std::min(out.min_elbow_margin, std::abs(std::abs(c3) - 1));
      if (!(std::abs(c3) <= 1)) continue;  // out of the 2R arm's reach on this branch
      for (int elbow = 0; elbow < 2; ++elbow) {
        // theta3 by the law of cosines, then theta2 and theta4.
        const double theta3 = (elbow == 0 ? 1.0 : -1.0) * std::acos(c3);
        const double theta2 = std::atan2(py, px) -
                              std::atan2(l.a3 * std::sin(theta3), l.a2 + l.a3 * std::cos(theta3));
        const double theta4 = std::atan2(t14(1, 0), t14(0, 0)) - theta2 - theta3;
        const int k = 4 * shoulder + 2 * wrist + elbow;
        const auto ku = static_cast<std::size_t>(k);
        out.q[ku] << wrap(theta1), wrap(theta2), wrap(theta3), wrap(theta4), wrap(theta5),
            wrap(theta6);
        out.exists[ku] = true;
        ++out.count;
      }
    }
  }
  return out;
}

// ---- The tested poses ----------------------------------------------------------------------

// Margins from the singularities (see the header comment), over every branch of a pose:
// rho >= 5 cm (shoulder), |sin theta5| >= 0.1 (wrist), ||cos theta3| - 1| >= 0.005 (elbow:
// |sin theta3| >= 0.0998 where the branch exists; a branch just out of reach is skipped too).
// The wrist centre never comes nearer the base's z axis than d4 (r >= d4); the UR's shoulder
// singularity is rho = 0, the wrist centre in the plane of z_0 and z_1.
constexpr double kShoulderMargin = 0.05;
constexpr double kWristMargin = 0.1;
constexpr double kElbowMargin = 0.005;
constexpr int kPoses = 40;

struct TestedPose {
  Vec6 q;                    ///< the joint vector the pose came from
  Placement<double> target;  ///< the tip at q (library FK)
  Ur5ClosedForm closed_form;
};

/// Poses the arm reaches at joint vectors uniform in (-pi, pi)^6 (fixed seed), skipping those
/// within the margins of a singularity.
std::vector<TestedPose> tested_poses(int* drawn = nullptr) {
  const auto rows = ur5_dh_rows();
  const Ur5Lengths lengths = ur5_lengths(rows);
  const SerialArmModel<6> model = ur5_from_dh();
  SerialArmData<6> data;
  std::mt19937 gen(20130501);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::vector<TestedPose> poses;
  int n = 0;
  while (static_cast<int>(poses.size()) < kPoses && n < 1000) {
    ++n;
    Vec6 q;
    for (int j = 0; j < 6; ++j) q(j) = angle(gen);
    forward_kinematics(model, data, q);
    Mat4 t06 = Mat4::Identity();
    t06.topLeftCorner<3, 3>() = data.tip_frame.R;
    t06.topRightCorner<3, 1>() = data.tip_frame.p;
    const Ur5ClosedForm cf = ur5_closed_form(lengths, t06);
    if (cf.rho < kShoulderMargin || cf.min_sin_theta5 < kWristMargin ||
        cf.min_elbow_margin < kElbowMargin)
      continue;
    poses.push_back(TestedPose{q, data.tip_frame, cf});
  }
  if (drawn != nullptr) *drawn = n;
  return poses;
}

/// Position (m) and rotation (rad, |log(R_target^T R)|) errors of the tip at q.
std::pair<double, double> tip_errors(const SerialArmModel<6>& model, SerialArmData<6>& data,
                                     const Vec6& q, const Placement<double>& target) {
  forward_kinematics(model, data, q);
  const double dp = (data.tip_frame.p - target.p).norm();
  const double dr = rotation_log(Mat3(target.R.transpose() * data.tip_frame.R)).norm();
  return {dp, dr};
}

TEST(Ur5AnalyticIk, TheModelsTipIsTheDhFrameSix) {
  const auto rows = ur5_dh_rows();
  // The closed form assumes the UR's table: these zeros, twists and no offsets.
  const double alpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(rows[i].type, JointType::revolute);
    EXPECT_EQ(rows[i].theta, 0.0);
    EXPECT_NEAR(rows[i].alpha, alpha[i], 1e-15);
  }
  EXPECT_EQ(rows[0].a, 0.0);
  EXPECT_EQ(rows[3].a, 0.0);
  EXPECT_EQ(rows[4].a, 0.0);
  EXPECT_EQ(rows[5].a, 0.0);
  EXPECT_EQ(rows[1].d, 0.0);
  EXPECT_EQ(rows[2].d, 0.0);

  const SerialArmModel<6> model = ur5_from_dh();
  SerialArmData<6> data;
  std::mt19937 gen(6);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int k = 0; k < 50; ++k) {
    Vec6 q;
    for (int j = 0; j < 6; ++j) q(j) = k == 0 ? 0.0 : angle(gen);
    forward_kinematics(model, data, q);
    const Mat4 t = dh_product(rows, q);
    EXPECT_LT((data.tip_frame.R - t.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-12)
        << "q = " << q.transpose();
    EXPECT_LT((data.tip_frame.p - t.topRightCorner<3, 1>()).cwiseAbs().maxCoeff(), 1e-12)
        << "q = " << q.transpose();
  }
}

TEST(Ur5AnalyticIk, TheClosedFormGivesEverySolutionAndTheOriginal) {
  int drawn = 0;
  const std::vector<TestedPose> poses = tested_poses(&drawn);
  ASSERT_EQ(static_cast<int>(poses.size()), kPoses) << "too many poses near a singularity";
  const SerialArmModel<6> model = ur5_from_dh();
  SerialArmData<6> data;
  int fewer = 0, solutions = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const TestedPose& pose = poses[k];
    const Ur5ClosedForm& cf = pose.closed_form;
    if (cf.count < 8) ++fewer;
    solutions += cf.count;
    // Out-of-reach branches come in elbow pairs (the 2R arm reaches both or neither).
    EXPECT_EQ(cf.count % 2, 0);
    double closest = kPi;
    for (std::size_t s = 0; s < 8; ++s) {
      if (!cf.exists[s]) continue;
      const auto [dp, dr] = tip_errors(model, data, cf.q[s], pose.target);
      EXPECT_LT(dp, 1e-10) << "pose " << k << ", solution " << s;
      EXPECT_LT(dr, 1e-10) << "pose " << k << ", solution " << s;
      closest = std::min(closest, angular_distance(cf.q[s], pose.q));
      // The solutions are distinct (distinct branches of a pose away from singularities).
      for (std::size_t u = 0; u < s; ++u)
        if (cf.exists[u]) EXPECT_GT(angular_distance(cf.q[s], cf.q[u]), 1e-3);
    }
    EXPECT_LT(closest, 1e-9) << "pose " << k << ": q = " << pose.q.transpose();
  }
  std::printf("[          ] %d poses (of %d drawn), %d solutions; %d poses with fewer than 8\n",
              kPoses, drawn, solutions, fewer);
}

// ---- The library's inverse kinematics from next to each solution ---------------------------

constexpr double kPerturbation = 0.05;  // rad, on every joint, the signs drawn from the seed
constexpr double kTolerance = 1e-12;    // the IK's tolerance on |e| (m and rad)

struct IkRun {
  int pose = 0, solution = 0;
  Vec6 q_star;
  InverseKinematicsResult<6> result;
  double joint_error = 0;  ///< max_j |q_j - q*_j| (mod 2 pi)
  double sigma_min = 0;    ///< the tip Jacobian's smallest singular value at q*
};

std::vector<IkRun> ik_from_next_to_each_solution() {
  const std::vector<TestedPose> poses = tested_poses();
  const SerialArmModel<6> model = ur5_from_dh();
  SerialArmData<6> data;
  InverseKinematicsOptions<6> opt;
  opt.tolerance = kTolerance;
  // ur5_from_dh()'s limits are [-2 pi, 2 pi] on every joint: the solutions lie in (-pi, pi],
  // so q* and the start q* +- 0.05 lie well inside, and the limits stay on.
  std::mt19937 gen(5);
  std::bernoulli_distribution sign(0.5);
  std::vector<IkRun> runs;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    for (std::size_t s = 0; s < 8; ++s) {
      if (!poses[k].closed_form.exists[s]) continue;
      IkRun run;
      run.pose = static_cast<int>(k);
      run.solution = static_cast<int>(s);
      run.q_star = poses[k].closed_form.q[s];
      Vec6 q0 = run.q_star;
      for (int j = 0; j < 6; ++j) q0(j) += sign(gen) ? kPerturbation : -kPerturbation;
      run.result = inverse_kinematics(model, data, poses[k].target, q0, opt);
      run.joint_error = angular_distance(run.result.q, run.q_star);
      forward_kinematics(model, data, run.q_star);
      const Matrix<double, 6, 6> J = frame_jacobian(model, data, tip_frame(model, data));
      run.sigma_min = Eigen::JacobiSVD<Matrix<double, 6, 6>>(J).singularValues()(5);
      runs.push_back(run);
    }
  }
  return runs;
}

TEST(Ur5AnalyticIk, TheLibrarysIkLandsOnTheSolutionNextToItsStart) {
  const std::vector<IkRun> runs = ik_from_next_to_each_solution();
  ASSERT_GE(static_cast<int>(runs.size()), kPoses);
  double worst_ratio = 0, smallest_sigma = 1e300;
  for (const IkRun& run : runs) {
    const auto& r = run.result;
    ASSERT_TRUE(r.q.allFinite());
    EXPECT_EQ(r.status, InverseKinematicsStatus::converged)
        << "pose " << run.pose << ", solution " << run.solution << ": residual " << r.residual
        << ", " << r.iterations << " iterations";
    EXPECT_LE(r.residual, kTolerance);
    EXPECT_FALSE(r.at_limit);
    // The IK stops on the pose error |e| <= tolerance, not on q. Near q*, e = -G J (q - q*)
    // to first order, with G = I + O(|e|) (pose_error_rate_map) and the second-order term
    // O(|q - q*|^2) ~ 1e-22, so |q - q*| <= |e| / sigma_min(J(q*)): the joint error may be
    // the residual over the smallest singular value (a 1 % allowance for G and J(q) - J(q*),
    // and 1e-13 rad for round-off), at most tolerance / sigma_min. The margins keep
    // sigma_min away from zero, and both this bound and 1e-10 are required.
    const double bound = r.residual / run.sigma_min * 1.01 + 1e-13;
    EXPECT_LE(run.joint_error, 1e-10)
        << "pose " << run.pose << ", solution " << run.solution << ": sigma_min " << run.sigma_min
        << ", residual " << r.residual;
    EXPECT_LE(run.joint_error, bound)
        << "pose " << run.pose << ", solution " << run.solution << ": sigma_min " << run.sigma_min
        << ", residual " << r.residual;
    worst_ratio = std::max(worst_ratio, run.joint_error / bound);
    smallest_sigma = std::min(smallest_sigma, run.sigma_min);
  }
  std::printf("[          ] smallest sigma_min(J) %.3g; largest joint error / bound %.3g\n",
              smallest_sigma, worst_ratio);
}

TEST(Ur5AnalyticIk, EveryRunConverges) {
  const std::vector<IkRun> runs = ik_from_next_to_each_solution();
  int converged = 0, landed = 0, iterations = 0;
  for (const IkRun& run : runs) {
    if (!run.result.converged()) continue;
    ++converged;
    iterations = std::max(iterations, run.result.iterations);
    if (run.joint_error <= 1e-10) ++landed;
  }
  std::printf(
      "[          ] %d of %zu runs converged, %d onto their solution (1e-10); at most %d "
      "iterations\n",
      converged, runs.size(), landed, iterations);
  EXPECT_EQ(converged, static_cast<int>(runs.size()));
  EXPECT_EQ(landed, static_cast<int>(runs.size()));
}

TEST(Ur5AnalyticIk, FromAnywhereTheIkFindsOnlyClosedFormSolutions) {
  // The closed form is complete: started from random joint vectors, whatever the library's
  // IK converges to is one of the pose's closed-form solutions (mod 2 pi), also on the poses
  // with fewer than eight, where a solution the closed form missed would show.
  const std::vector<TestedPose> poses = tested_poses();
  const SerialArmModel<6> model = ur5_from_dh();
  SerialArmData<6> data;
  InverseKinematicsOptions<6> opt;
  opt.tolerance = kTolerance;
  opt.max_iterations = 500;
  std::mt19937 gen(8);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  constexpr int kStarts = 30;
  int converged = 0, found = 0, solutions = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Ur5ClosedForm& cf = poses[k].closed_form;
    std::array<bool, 8> hit{};
    for (int n = 0; n < kStarts; ++n) {
      Vec6 q0;
      for (int j = 0; j < 6; ++j) q0(j) = angle(gen);
      const auto r = inverse_kinematics(model, data, poses[k].target, q0, opt);
      if (!r.converged()) continue;
      ++converged;
      double closest = kPi;
      std::size_t which = 0;
      for (std::size_t s = 0; s < 8; ++s) {
        if (!cf.exists[s]) continue;
        const double dist = angular_distance(r.q, cf.q[s]);
        if (dist < closest) {
          closest = dist;
          which = s;
        }
      }
      // As above: within residual / sigma_min, here below 1e-9 with sigma_min >= 0.02.
      EXPECT_LT(closest, 1e-9) << "pose " << k << " (" << cf.count
                               << " closed-form solutions): IK at " << r.q.transpose();
      if (closest < 1e-9) hit[which] = true;
    }
    for (std::size_t s = 0; s < 8; ++s) found += hit[s] ? 1 : 0;
    solutions += cf.count;
  }
  std::printf(
      "[          ] %d of %d random starts converged; they found %d of the %d "
      "closed-form solutions\n",
      converged, kPoses * kStarts, found, solutions);
  EXPECT_GT(converged, kPoses * kStarts / 2);
}

}  // namespace
