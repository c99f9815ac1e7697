#pragma once
// Seed 003's three-link arm and its cases A-C (Table 1), shared by the controller tests.
#include <cmath>

#include <Eigen/Core>

#include "rtmanip/models/dh_arm.hpp"

namespace rtmanip::test::seed003 {

using Arm = DhArm<3>;
using X = Eigen::Matrix<double, 6, 1>;
inline constexpr double kDeg = M_PI / 180.0;

// Table 1 of the paper: [theta, theta_dot] in deg and deg/s.
struct Case {
  char name;
  double x0[6];
  double qf[3];
};
inline constexpr Case kCases[3] = {
    {'A', {-7.7, -24.8, 73.55, 2.03, 314.55, 1.41}, {0, 0, 90}},
    {'B', {-10.62, -41.63, 81.16, 0.88, -98.41, 0.35}, {0, -90, 180}},
    {'C', {-52.17, -71.55, 12.40, 0.56, 4.48, -35.8}, {0, -90, 90}},
};

inline X initial_state(const Case& c) {
  X x;
  for (int i = 0; i < 6; ++i) x(i) = c.x0[i] * kDeg;
  return x;
}
inline Eigen::Vector3d target(const Case& c) {
  return Eigen::Vector3d(c.qf[0], c.qf[1], c.qf[2]) * kDeg;
}
/// The torque limits (N m): 2000, 2000 and 1000 lbf in.
inline Eigen::Vector3d paper_u_max() { return Eigen::Vector3d(225.96, 225.96, 112.98); }
inline const Arm& paper_arm() {
  static const Arm arm(paper_three_link_params<double>());
  return arm;
}

}  // namespace rtmanip::test::seed003
