#pragma once
// Test data of the serial-arm tests: the published DH tables of the shipped arms
// (config/serial_arm/ur5.urdf, panda.urdf; sources in the files' comments), written
// independently of the URDFs so that DH and URDF can be compared, and helpers.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "rtmanip/models/contact.hpp"
#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_description.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"
#include "rtmanip/io/urdf.hpp"

namespace rtmanip::test {

inline constexpr double kHalfPi = std::numbers::pi / 2;

inline std::string arm_file(const std::string& name) {
  return std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/" + name;
}

/// UR5 (CB3), standard DH. Centres of mass in DH frame i; inertia about the centre of mass
/// in DH-frame-i axes (cylinder approximations, principal axes y1, x2, x3, y4, y5, z6).
inline std::array<DhRow<double>, 6> ur5_dh_rows() {
  const double d[6] = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823};
  const double a[6] = {0, -0.425, -0.39225, 0, 0, 0};
  const double alpha[6] = {kHalfPi, 0, 0, kHalfPi, -kHalfPi, 0};
  const double m[6] = {3.7, 8.393, 2.33, 1.219, 1.219, 0.1879};
  const Eigen::Vector3d c[6] = {{0, -0.02561, 0.00193}, {0.2125, 0, 0.11336}, {0.15, 0, 0.0265},
                                {0, -0.0018, 0.01634},  {0, 0.0018, 0.01634}, {0, 0, -0.001159}};
  const Eigen::Vector3d I[6] = {{0.014972358333333331, 0.01040625, 0.014972358333333331},
                                {0.0151074, 0.13388583541666665, 0.13388583541666665},
                                {0.004095, 0.031216803515624995, 0.031216803515624995},
                                {0.002013889583333333, 0.0021942, 0.002013889583333333},
                                {0.0018310395833333333, 0.0021942, 0.0018310395833333333},
                                {8.062475833333332e-05, 8.062475833333332e-05, 0.0001321171875}};
  const double effort[6] = {150, 150, 150, 28, 28, 28};
  std::array<DhRow<double>, 6> rows{};
  for (std::size_t i = 0; i < 6; ++i) {
    rows[i].a = a[i];
    rows[i].alpha = alpha[i];
    rows[i].d = d[i];
    rows[i].link = LinkInertia<double>{m[i], c[i], I[i].asDiagonal()};
    rows[i].limits = JointLimits<double>{effort[i], std::numbers::pi, -2 * std::numbers::pi,
                                         2 * std::numbers::pi};
  }
  return rows;
}

/// The UR5 in modified DH, written out: (a_{i-1}, alpha_{i-1}, d_i, theta_i) with
/// a_{i-1} = 0, 0, -0.425, -0.39225, 0, 0 and alpha_{i-1} = 0, pi/2, 0, 0, pi/2, -pi/2;
/// the inertias moved to the frames on the joint axes; tool = Tx(a_6) Rx(alpha_6) = I.
inline std::array<DhRow<double>, 6> ur5_modified_dh_rows() {
  auto rows = ur5_dh_rows();
  const double a_prev[6] = {0, 0, -0.425, -0.39225, 0, 0};
  const double alpha_prev[6] = {0, kHalfPi, 0, 0, kHalfPi, -kHalfPi};
  for (std::size_t i = 0; i < 6; ++i) {
    // Standard frame i = modified frame i * Tx(a_i) Rx(alpha_i).
    const Placement<double> distal{rotation_about_x(rows[i].alpha),
                                   Eigen::Vector3d(rows[i].a, 0, 0)};
    rows[i].link = rows[i].link.transformed(distal);
    rows[i].a = a_prev[i];
    rows[i].alpha = alpha_prev[i];
  }
  return rows;
}

/// Franka Emika Panda, modified DH, with the inertial parameters of Gaz et al. (RA-L 2019)
/// in the DH link frames; the flange is Tz(0.107) after link 7.
inline std::array<DhRow<double>, 7> panda_dh_rows() {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -kHalfPi, kHalfPi, kHalfPi, -kHalfPi, kHalfPi, kHalfPi};
  const double m[7] = {4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522};
  const Eigen::Vector3d c[7] = {{0.003875, 0.002081, 0},          {-0.003141, -0.02872, 0.003495},
                                {0.027518, 0.039252, -0.066502},  {-0.05317, 0.104419, 0.027454},
                                {-0.011953, 0.041065, -0.038437}, {0.060149, -0.014117, -0.010517},
                                {0.010517, -0.004252, 0.061597}};
  // Ixx, Ixy, Ixz, Iyy, Iyz, Izz about the centre of mass.
  const double I[7][6] = {{0.70337, -0.000139, 0.006772, 0.70661, 0.019169, 0.009117},
                          {0.007962, -0.003925, 0.010254, 0.02811, 0.000704, 0.025995},
                          {0.037242, -0.004761, -0.011396, 0.036155, -0.012805, 0.01083},
                          {0.025853, 0.007796, -0.001332, 0.019552, 0.008641, 0.028323},
                          {0.035549, -0.002117, -0.004037, 0.029474, 0.000229, 0.008627},
                          {0.001964, 0.000109, -0.001158, 0.004354, 0.000341, 0.005433},
                          {0.012516, -0.000428, -0.001196, 0.010027, -0.000741, 0.004815}};
  const double lo[7] = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  const double hi[7] = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  const double vel[7] = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
  const double eff[7] = {87, 87, 87, 87, 12, 12, 12};
  std::array<DhRow<double>, 7> rows{};
  for (std::size_t i = 0; i < 7; ++i) {
    rows[i].a = a[i];
    rows[i].alpha = alpha[i];
    rows[i].d = d[i];
    Eigen::Matrix3d t;
    t << I[i][0], I[i][1], I[i][2], I[i][1], I[i][3], I[i][4], I[i][2], I[i][4], I[i][5];
    rows[i].link = LinkInertia<double>{m[i], c[i], t};
    rows[i].limits = JointLimits<double>{eff[i], vel[i], lo[i], hi[i]};
  }
  return rows;
}
inline Placement<double> panda_flange() {
  return Placement<double>{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.107)};
}

template <int N>
SerialArmModel<N> checked(const SerialArmModelResult<N, double>& r) {
  if (!r.ok) throw std::runtime_error(std::string("model: ") + r.error);
  return r.model;
}
template <int N>
SerialArmModel<N> checked(const SerialArmFromDescription<N, double>& r) {
  if (!r.ok) throw std::runtime_error("model: " + r.error);
  return r.model;
}

inline SerialArmModel<6> ur5_from_dh() {
  return checked(make_serial_arm_model_from_dh<6, double>(ur5_dh_rows(), DhConvention::standard));
}
inline SerialArmModel<7> panda_from_dh() {
  return checked(make_serial_arm_model_from_dh<7, double>(
      panda_dh_rows(), DhConvention::modified, Eigen::Vector3d(0, 0, -9.80665), panda_flange()));
}
inline SerialArmModel<6> ur5_from_urdf() {
  return checked(make_serial_arm_model<6>(io::load_urdf(arm_file("ur5.urdf"))));
}
inline SerialArmModel<7> panda_from_urdf() {
  return checked(make_serial_arm_model<7>(io::load_urdf(arm_file("panda.urdf"))));
}

inline constexpr double kPlanarL1 = 0.7;

/// A planar two-link arm: two revolute joints about z, link 2's joint kPlanarL1 along link
/// 1's x; gravity (0, -g, 0) in its plane of motion (or none).
inline SerialArmModel<2> planar_two_link(double g, double armature, double friction) {
  SerialArmSpec<2> s;
  for (int i = 0; i < 2; ++i) {
    auto& j = s.joints[static_cast<std::size_t>(i)];
    j.axis = Eigen::Vector3d::UnitZ();
    j.placement = Placement<double>::identity();
    j.link.mass = 1.5 + i;
    j.link.com = Eigen::Vector3d(0.3 - 0.1 * i, 0.04, 0.02);
    j.link.inertia = Eigen::Vector3d(0.02, 0.03, 0.04 + 0.01 * i).asDiagonal();
    j.link.inertia(0, 1) = j.link.inertia(1, 0) = 0.002;
    j.armature = armature;
    j.friction.viscous = friction;
    j.friction.coulomb = friction;
  }
  s.joints[1].placement.p = Eigen::Vector3d(kPlanarL1, 0.0, 0.0);
  s.gravity = Eigen::Vector3d(0.0, -g, 0.0);
  return SerialArmModel<2>(s);
}

/// A test arm with every feature: revolute and prismatic joints about odd axes (not along
/// z), rotated placements, full inertia tensors, armature and friction.
inline SerialArmModel<5> mixed_arm() {
  SerialArmSpec<5> s;
  const Eigen::Vector3d axes[5] = {
      {0, 0, 1}, {0.3, -0.9, 0.2}, {1, 0, 0}, {0.2, 0.5, -0.8}, {0, -1, 0}};
  const JointType types[5] = {JointType::revolute, JointType::prismatic, JointType::revolute,
                              JointType::revolute, JointType::prismatic};
  for (std::size_t i = 0; i < 5; ++i) {
    auto& j = s.joints[i];
    const double k = static_cast<double>(i + 1);
    j.type = types[i];
    j.axis = axes[i];
    j.placement = placement_xyz_rpy<double>(Eigen::Vector3d(0.1 * k, -0.05 * k, 0.2),
                                            Eigen::Vector3d(0.3 * k, -0.2, 0.1 * k));
    Eigen::Matrix3d I;
    I << 0.05 + 0.004 * k, 0.004, -0.003, 0.004, 0.04 + 0.01 * k, 0.002, -0.003, 0.002,
        0.03 + 0.005 * k;
    j.link = LinkInertia<double>{1.0 + 0.5 * k, Eigen::Vector3d(0.05 * k, 0.02, -0.03 * k), I};
    j.armature = 0.01 * k;
    j.friction = JointFriction<double>{0.1 * k, 0.2, 0.05};
  }
  s.gravity = Eigen::Vector3d(0.5, -0.3, -9.7);
  s.tip = placement_xyz_rpy<double>(Eigen::Vector3d(0.1, 0.0, 0.05), Eigen::Vector3d(0.2, 0.1, 0));
  return checked(make_serial_arm_model(s));
}

/// Reproducible random joint vectors.
template <int N>
struct Random {
  std::mt19937 gen{12345};
  std::uniform_real_distribution<double> u{-1.0, 1.0};
  Vector<double, N> operator()(double scale = 1.0) {
    Vector<double, N> v;
    for (int i = 0; i < N; ++i) v(i) = scale * u(gen);
    return v;
  }
};

/// A joint vector drawn within the model's limits less `margin` and within +-range.
template <int N>
Vector<double, N> random_within(const SerialArmModel<N>& m, std::mt19937& gen, double margin,
                                double range) {
  Vector<double, N> q;
  for (int j = 0; j < N; ++j) {
    const double lo = std::max(m.position_lower()(j) + margin, -range);
    const double hi = std::min(m.position_upper()(j) - margin, range);
    q(j) = std::uniform_real_distribution<double>(lo, hi)(gen);
  }
  return q;
}

/// A horizontal plane at height z (normal +z): stiffness k, damping d, friction mu.
inline ContactPlane<double> table(double k, double d, double mu, double z = 0.0) {
  ContactPlane<double> p;
  p.point = Eigen::Vector3d(0, 0, z);
  p.normal = Eigen::Vector3d::UnitZ();
  p.stiffness = k;
  p.damping = d;
  p.friction = mu;
  return p;
}

}  // namespace rtmanip::test
