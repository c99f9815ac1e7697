// A non-planar reference arm derived by hand: three joints on twisted axes with full inertia
// tensors, built once from a SerialArmSpec and once from a URDF string, against closed forms
// of its kinematics and dynamics written here without the library's kinematics. The planar
// and cylindrical closed forms are in test_algorithms.cpp; there only I_zz, or only the moment
// about one fixed axis, enters, and a misread placement, axis or inertia-frame convention
// would go unseen.
//
// ---- The arm ------------------------------------------------------------------------------
// Elementary rotations, written out below (rx, ry, rz), and the rotation by t about a unit
// axis a (Rodrigues), with [a]x the cross-product matrix ([a]x u = a x u):
//   Rot(a, t) = I + sin t [a]x + (1 - cos t) [a]x^2,   d/dt Rot(a, t) = [a]x Rot(a, t),
//   Rot(a, t) a = a.
// A URDF <origin xyz="p" rpy="r p y"/> is the placement (E(rpy), p) with
//   E(roll, pitch, yaw) = Rz(yaw) Ry(pitch) Rx(roll)   (fixed axes x, then y, then z),
// x_parent = E x_child + p. Joint k has the placement (Q_k, p_k) = (E(rpy_k), xyz_k) of
// link k's frame in link k-1's (the base for k = 1) at q_k = 0, and the unit axis a_k in
// link k's frame (given unnormalised: the model and the URDF loader normalise it). Link k
// has mass m_k, centre of mass r_k (link frame) and the tensor I'_k about the centre of
// mass in the axes of its inertial frame <inertial><origin rpy="eps_k"/>, so in link-k axes
//   I_k = E(eps_k) I'_k E(eps_k)^T.
// The numbers (TwistedArm below): joint 1 revolute about a_1 = z with a tilted, offset
// placement; joint 2 revolute about a_2 = (0.9, 1.2, 2.0) / 2.5 = (0.36, 0.48, 0.8) behind
// a placement with all three rpy angles non-zero (0.7 rad, not a right angle, about x);
// joint 3 along (RRP) or about (RRR) a_3 = (2, -1, 2) / 3, behind another such placement;
// every offset has three non-zero coordinates, every centre of mass is off every axis,
// every I'_k has non-zero products of inertia and is turned again by its own eps_k.
//
// ---- Kinematics (URDF: child = parent * origin * joint motion) ----------------------------
//   R_1 = Q_1 Rz(q_1),                  o_1 = p_1,
//   R_2 = R_1 Q_2 Rot(a_2, q_2),        o_2 = o_1 + R_1 p_2,
//   RRP: R_3 = R_2 Q_3,                 o_3 = o_2 + R_2 (p_3 + q_3 Q_3 a_3),
//   RRR: R_3 = R_2 Q_3 Rot(a_3, q_3),   o_3 = o_2 + R_2 p_3,
//   tip: R_t = R_3 Q_t,                 o_t = o_3 + R_3 p_t,
// centres of mass c_k = o_k + R_k r_k, joint axes in the base (Rot(a, t) a = a)
//   z_1 = Q_1 e_z,  z_2 = R_1 Q_2 a_2,  z_3 = R_2 Q_3 a_3.
// Jacobians. For a revolute joint j, R_k (k >= j) is A Rot(a_j, q_j) B with A = R_{j-1} Q_j,
// so dR_k/dq_j = A [a_j]x Rot B = [A a_j]x R_k = [z_j]x R_k (A [a]x A^T = [A a]x for a
// rotation A); o_j does not depend on q_j and every point x of links >= j has
// d(x - o_j)/dq_j = z_j x (x - o_j). For the prismatic joint 3, do_3/dq_3 = R_2 Q_3 a_3 = z_3
// and no rotation changes. Hence, for j <= k (columns j > k are zero),
//   J_v,k e_j = z_j x (c_k - o_j)  (revolute j),   z_j  (prismatic j),
//   J_w,k e_j = z_j                (revolute j),   0    (prismatic j),
// with c_k' = J_v,k q', w_k = J_w,k q', and likewise for the tip origin o_t (J_t).
//
// ---- Dynamics ------------------------------------------------------------------------------
//   T = 1/2 sum_k (m_k |c_k'|^2 + w_k^T W_k w_k),  W_k = R_k I_k R_k^T,
//   M(q) = sum_k (m_k J_v,k^T J_v,k + J_w,k^T W_k J_w,k),
//   V(q) = -sum_k m_k g^T c_k,   g(q) = dV/dq = -sum_k m_k J_v,k^T g   (dc_k/dq = J_v,k).
// dM/dq_l, analytically. Under a revolute q_l every link i >= l turns rigidly about z_l, so
// a vector u made of directions fixed in links >= l and differences of points fixed in links
// >= l has du/dq_l = z_l x u; under the prismatic q_3 directions do not change and points of
// link 3 move by z_3. z_j and o_j (revolute j) are fixed in link j-1. So, for j <= k:
//   revolute column u = z_j x (c_k - o_j):
//     du/dq_l = z_l x u                  for l < j (joints 1, 2: revolute),
//             = z_j x (J_v,k e_l)        for j <= l <= k (z_j, o_j fixed, dc_k/dq_l),
//             = 0                        for l > k;
//   prismatic column u = z_j, and every J_w column z_j:
//     du/dq_l = z_l x z_j for a revolute l < j, else 0;
//   dW_k/dq_l = [z_l]x W_k - W_k [z_l]x for a revolute l <= k, else 0;
//   dM/dq_l = sum_k m_k (dJ_v^T J_v + J_v^T dJ_v) + dJ_w^T W J_w + J_w^T dW J_w
//             + J_w^T W dJ_w.
// Christoffel symbols and the Coriolis terms:
//   G_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i),  C_ij = sum_k G_ijk q'_k,
//   tau = M q'' + C q' + g(q).
// The derivative is checked against a five-point difference of the closed-form M below
// (a check of this derivation, independent of the library).
//
// ---- Tolerances ----------------------------------------------------------------------------
// Each side evaluates an entry with at most a few hundred floating-point operations on
// numbers no larger than the entry's scale, so its round-off is below ~300 eps scale
// = 7e-14 scale (eps = 2.2e-16); the checks require 1e-12 scale. The scales are the sums
// of the magnitudes of the closed form's terms: for M, max_ij of
// sum_k (m_k |J_v,k|^T |J_v,k| + |J_w,k|^T |W_k| |J_w,k|) (entrywise absolute values); for
// C, max_ij of 1/2 sum_k (|dM_ij/dq_k| + |dM_ik/dq_j| + |dM_jk/dq_i|) |q'_k|; for g, max_j
// of sum_k m_k |J_v,k|^T |g|; for C q' + g and tau, max_i of the summed magnitudes
// (S_M |q''| + S_C |q'| + S_g)_i; for T, 1/2 |q'|^T S_M |q'|. Points (link frames, tip, V)
// are bounded by the reach rho = |p_1| + |p_2| + |p_3| + |p_t| + max_k |r_k| (+ |q_3| for
// the prismatic joint): positions and the linear rows of J_t are compared relative to rho,
// V relative to |g| rho sum_k m_k, rotations and the angular rows (entries <= 1) absolutely.
// aba solves M q'' = tau - C q' - g: a backward error of 1e-12 s_tau in tau (as for rnea)
// moves q'' by at most |M^-1|_2 sqrt(3) 1e-12 s_tau in the max norm, |M^-1|_2 = 1/lambda_min.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "arms.hpp"
#include "rtmanip/io/format.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// ---- elementary rotations ------------------------------------------------------------------
Mat3 rx(double t) {
  const double c = std::cos(t), s = std::sin(t);
  Mat3 r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}
Mat3 ry(double t) {
  const double c = std::cos(t), s = std::sin(t);
  Mat3 r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}
Mat3 rz(double t) {
  const double c = std::cos(t), s = std::sin(t);
  Mat3 r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}
Mat3 skew(const Vec3& a) {
  Mat3 k;
  k << 0, -a(2), a(1), a(2), 0, -a(0), -a(1), a(0), 0;
  return k;
}
/// Rot(a, t) = I + sin t [a]x + (1 - cos t) [a]x^2 (a unit).
Mat3 rot(const Vec3& a, double t) {
  const Mat3 k = skew(a);
  return Mat3::Identity() + std::sin(t) * k + (1.0 - std::cos(t)) * k * k;
}
/// E(roll, pitch, yaw) = Rz(yaw) Ry(pitch) Rx(roll).
Mat3 rpy(const Vec3& e) { return rz(e(2)) * ry(e(1)) * rx(e(0)); }

// ---- the arm's data --------------------------------------------------------------------------
struct JointData {
  Vec3 xyz, rpy, axis;  // placement <origin>, axis as given (not unit)
};
struct LinkData {
  double mass;
  Vec3 com, rpy;  // <inertial><origin xyz rpy>
  Mat3 tensor;    // about the centre of mass, inertial-frame axes
};
Mat3 sym(double xx, double xy, double xz, double yy, double yz, double zz) {
  Mat3 m;
  m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return m;
}
struct TwistedArm {
  bool revolute3 = false;  // RRR, else RRP
  std::array<JointData, 3> joints{{
      {Vec3(0.03, -0.02, 0.30), Vec3(0.05, -0.1, 0.3), Vec3(0, 0, 1)},
      {Vec3(0.12, 0.05, 0.08), Vec3(0.7, 0.25, -0.4), Vec3(0.9, 1.2, 2.0)},
      {Vec3(0.25, -0.04, 0.06), Vec3(-0.35, 0.5, 0.9), Vec3(2, -1, 2)},
  }};
  std::array<LinkData, 3> links{{
      {3.2, Vec3(0.04, -0.03, 0.12), Vec3(0.3, -0.2, 0.6),
       sym(0.030, -0.004, 0.003, 0.025, 0.002, 0.018)},
      {2.1, Vec3(0.15, 0.06, -0.04), Vec3(-0.5, 0.35, 0.15),
       sym(0.012, 0.002, -0.003, 0.040, 0.0015, 0.037)},
      {1.3, Vec3(-0.05, 0.08, 0.11), Vec3(0.4, 0.1, -0.7),
       sym(0.009, -0.001, 0.0012, 0.011, -0.002, 0.006)},
  }};
  Vec3 tip_xyz = Vec3(0.07, 0.02, -0.05), tip_rpy = Vec3(0.2, -0.6, 0.45);
  Vec3 gravity = Vec3(0, 0, -9.80665);
  /// The states drawn: q_1, q_2 in [-pi, pi], q_3 in [-pi, pi] rad or [-0.3, 0.3] m.
  [[nodiscard]] Vec3 q_range() const {
    return Vec3(std::numbers::pi, std::numbers::pi, revolute3 ? std::numbers::pi : 0.3);
  }
};
TwistedArm rrp() { return TwistedArm{}; }
TwistedArm rrr() {
  TwistedArm a;
  a.revolute3 = true;
  return a;
}

// ---- the closed form -------------------------------------------------------------------------
struct Kinematics {
  std::array<Mat3, 3> R, W;     // link frames, rotated inertias R I R^T
  std::array<Vec3, 3> o, z, c;  // origins, joint axes, centres of mass (base)
  std::array<Mat3, 3> Jv, Jw;   // link Jacobians at the centres of mass (columns: joints)
  Mat3 Rt;                      // tip frame
  Vec3 ot;
  Mat3 Jt_v, Jt_w;  // tip-origin Jacobian
};

class ClosedForm {
 public:
  explicit ClosedForm(const TwistedArm& a) : revolute3_(a.revolute3), g_(a.gravity) {
    for (std::size_t k = 0; k < 3; ++k) {
      Q_[k] = rpy(a.joints[k].rpy);
      p_[k] = a.joints[k].xyz;
      a_[k] = a.joints[k].axis / a.joints[k].axis.norm();
      m_[k] = a.links[k].mass;
      r_[k] = a.links[k].com;
      const Mat3 E = rpy(a.links[k].rpy);
      I_[k] = E * a.links[k].tensor * E.transpose();
    }
    Qt_ = rpy(a.tip_rpy);
    pt_ = a.tip_xyz;
    double r_max = 0.0;
    for (const auto& r : r_) r_max = std::max(r_max, r.norm());
    reach_ = p_[0].norm() + p_[1].norm() + p_[2].norm() + pt_.norm() + r_max;
  }

  [[nodiscard]] bool revolute(Eigen::Index j) const { return j < 2 || revolute3_; }
  [[nodiscard]] const Mat3& link_inertia(std::size_t k) const { return I_[k]; }
  [[nodiscard]] double mass(std::size_t k) const { return m_[k]; }
  [[nodiscard]] const Vec3& gravity() const { return g_; }
  [[nodiscard]] double total_mass() const { return m_[0] + m_[1] + m_[2]; }
  /// A bound on |x| for every point x of the arm at q.
  [[nodiscard]] double reach(const Vec3& q) const {
    return reach_ + (revolute3_ ? 0.0 : std::abs(q(2)));
  }

  [[nodiscard]] Kinematics kinematics(const Vec3& q) const {
    Kinematics k;
    k.R[0] = Q_[0] * rz(q(0));
    k.o[0] = p_[0];
    k.R[1] = k.R[0] * Q_[1] * rot(a_[1], q(1));
    k.o[1] = k.o[0] + k.R[0] * p_[1];
    if (revolute3_) {
      k.R[2] = k.R[1] * Q_[2] * rot(a_[2], q(2));
      k.o[2] = k.o[1] + k.R[1] * p_[2];
    } else {
      k.R[2] = k.R[1] * Q_[2];
      k.o[2] = k.o[1] + k.R[1] * (p_[2] + q(2) * (Q_[2] * a_[2]));
    }
    k.Rt = k.R[2] * Qt_;
    k.ot = k.o[2] + k.R[2] * pt_;
    k.z[0] = Q_[0] * Vec3::UnitZ();
    k.z[1] = k.R[0] * Q_[1] * a_[1];
    k.z[2] = k.R[1] * Q_[2] * a_[2];
    for (std::size_t i = 0; i < 3; ++i) {
      k.c[i] = k.o[i] + k.R[i] * r_[i];
      k.W[i] = k.R[i] * I_[i] * k.R[i].transpose();
      k.Jv[i] = point_jacobian(k, i, k.c[i]);
      k.Jw[i] = angular_jacobian(k, i);
    }
    k.Jt_v = point_jacobian(k, 2, k.ot);
    k.Jt_w = angular_jacobian(k, 2);
    return k;
  }

  [[nodiscard]] Mat3 mass_matrix(const Kinematics& k) const {
    Mat3 M = Mat3::Zero();
    for (std::size_t i = 0; i < 3; ++i)
      M += m_[i] * k.Jv[i].transpose() * k.Jv[i] + k.Jw[i].transpose() * k.W[i] * k.Jw[i];
    return M;
  }
  /// The magnitude companion of M: the same sum over the terms' absolute values.
  [[nodiscard]] Mat3 mass_matrix_scale(const Kinematics& k) const {
    Mat3 S = Mat3::Zero();
    for (std::size_t i = 0; i < 3; ++i) {
      const Mat3 av = k.Jv[i].cwiseAbs(), aw = k.Jw[i].cwiseAbs();
      S += m_[i] * av.transpose() * av + aw.transpose() * k.W[i].cwiseAbs() * aw;
    }
    return S;
  }

  /// dM/dq_l, l = 0, 1, 2, by the rules of the file's comment.
  [[nodiscard]] std::array<Mat3, 3> mass_matrix_derivative(const Kinematics& k) const {
    std::array<Mat3, 3> dM;
    for (Eigen::Index l = 0; l < 3; ++l) {
      Mat3 d = Mat3::Zero();
      const auto lu = static_cast<std::size_t>(l);
      for (std::size_t i = 0; i < 3; ++i) {
        const auto ei = static_cast<Eigen::Index>(i);
        Mat3 dJv = Mat3::Zero(), dJw = Mat3::Zero();
        for (Eigen::Index j = 0; j <= ei; ++j) {
          const auto ju = static_cast<std::size_t>(j);
          const bool turns = l < j && revolute(l);  // joint l turns z_j (and o_j)
          if (revolute(j)) {
            if (l < j) {
              if (revolute(l)) dJv.col(j) = k.z[lu].cross(Vec3(k.Jv[i].col(j)));
            } else if (l <= ei) {
              dJv.col(j) = k.z[ju].cross(Vec3(k.Jv[i].col(l)));
            }
            if (turns) dJw.col(j) = k.z[lu].cross(k.z[ju]);
          } else if (turns) {
            dJv.col(j) = k.z[lu].cross(k.z[ju]);
          }
        }
        Mat3 dW = Mat3::Zero();
        if (l <= ei && revolute(l)) {
          const Mat3 Z = skew(k.z[lu]);
          dW = Z * k.W[i] - k.W[i] * Z;
        }
        d += m_[i] * (dJv.transpose() * k.Jv[i] + k.Jv[i].transpose() * dJv) +
             dJw.transpose() * k.W[i] * k.Jw[i] + k.Jw[i].transpose() * dW * k.Jw[i] +
             k.Jw[i].transpose() * k.W[i] * dJw;
      }
      dM[lu] = d;
    }
    return dM;
  }

  /// C_ij = sum_k G_ijk q'_k, G_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i); with
  /// `magnitudes` the same sum over absolute values.
  [[nodiscard]] static Mat3 coriolis(const std::array<Mat3, 3>& dM, const Vec3& qd,
                                     bool magnitudes = false) {
    Mat3 C = Mat3::Zero();
    for (Eigen::Index i = 0; i < 3; ++i)
      for (Eigen::Index j = 0; j < 3; ++j)
        for (Eigen::Index k = 0; k < 3; ++k) {
          const double a = dM[static_cast<std::size_t>(k)](i, j);
          const double b = dM[static_cast<std::size_t>(j)](i, k);
          const double c = dM[static_cast<std::size_t>(i)](j, k);
          C(i, j) += magnitudes ? 0.5 * (std::abs(a) + std::abs(b) + std::abs(c)) * std::abs(qd(k))
                                : 0.5 * (a + b - c) * qd(k);
        }
    return C;
  }

  /// g(q) = -sum_k m_k J_v,k^T g, and its magnitude companion.
  [[nodiscard]] Vec3 gravity_torque(const Kinematics& k) const {
    Vec3 t = Vec3::Zero();
    for (std::size_t i = 0; i < 3; ++i) t -= m_[i] * k.Jv[i].transpose() * g_;
    return t;
  }
  [[nodiscard]] Vec3 gravity_scale(const Kinematics& k) const {
    Vec3 t = Vec3::Zero();
    for (std::size_t i = 0; i < 3; ++i) t += m_[i] * k.Jv[i].cwiseAbs().transpose() * g_.cwiseAbs();
    return t;
  }
  [[nodiscard]] double potential(const Kinematics& k) const {
    double v = 0.0;
    for (std::size_t i = 0; i < 3; ++i) v -= m_[i] * g_.dot(k.c[i]);
    return v;
  }
  /// 1/2 sum_k (m_k |c_k'|^2 + w_k^T W_k w_k), from the velocities (not through M).
  [[nodiscard]] double kinetic(const Kinematics& k, const Vec3& qd) const {
    double t = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      const Vec3 v = k.Jv[i] * qd, w = k.Jw[i] * qd;
      t += m_[i] * v.squaredNorm() + w.dot(k.W[i] * w);
    }
    return 0.5 * t;
  }

 private:
  /// J_v e_j = z_j x (x - o_j) (revolute), z_j (prismatic), for joints j <= link.
  [[nodiscard]] Mat3 point_jacobian(const Kinematics& k, std::size_t link, const Vec3& x) const {
    Mat3 J = Mat3::Zero();
    for (std::size_t j = 0; j <= link; ++j) {
      const auto ej = static_cast<Eigen::Index>(j);
      J.col(ej) = revolute(ej) ? Vec3(k.z[j].cross(x - k.o[j])) : k.z[j];
    }
    return J;
  }
  [[nodiscard]] Mat3 angular_jacobian(const Kinematics& k, std::size_t link) const {
    Mat3 J = Mat3::Zero();
    for (std::size_t j = 0; j <= link; ++j)
      if (revolute(static_cast<Eigen::Index>(j))) J.col(static_cast<Eigen::Index>(j)) = k.z[j];
    return J;
  }

  bool revolute3_;
  Vec3 g_;
  std::array<Mat3, 3> Q_, I_;
  std::array<Vec3, 3> p_, a_, r_;
  std::array<double, 3> m_{};
  Mat3 Qt_;
  Vec3 pt_;
  double reach_ = 0.0;
};

// ---- the two ways of building the arm ------------------------------------------------------
SerialArmModel<3> from_spec(const TwistedArm& a) {
  SerialArmSpec<3> s;
  for (std::size_t k = 0; k < 3; ++k) {
    auto& j = s.joints[k];
    j.type = (k < 2 || a.revolute3) ? JointType::revolute : JointType::prismatic;
    j.axis = a.joints[k].axis;
    j.placement = Placement<double>{rpy(a.joints[k].rpy), a.joints[k].xyz};
    const LinkData& l = a.links[k];
    const Mat3 E = rpy(l.rpy);
    j.link = LinkInertia<double>{l.mass, l.com, E * l.tensor * E.transpose()};
  }
  s.gravity = a.gravity;
  s.tip = Placement<double>{rpy(a.tip_rpy), a.tip_xyz};
  return checked(make_serial_arm_model(s));
}

std::string num(double v) { return rtmanip::io::format_number(v, 17); }
std::string triple(const Vec3& v) { return num(v(0)) + " " + num(v(1)) + " " + num(v(2)); }
std::string origin(const Vec3& xyz, const Vec3& e) {
  return "<origin xyz=\"" + triple(xyz) + "\" rpy=\"" + triple(e) + "\"/>";
}

/// base -> link1 -> link2 -> link3 -fixed-> tool, every number printed to round trip.
std::string urdf_of(const TwistedArm& a) {
  std::string s = "<?xml version=\"1.0\"?>\n<robot name=\"twisted\">\n  <link name=\"base\"/>\n";
  for (std::size_t k = 0; k < 3; ++k) {
    const LinkData& l = a.links[k];
    const Mat3& t = l.tensor;
    const std::string name = "link" + std::to_string(k + 1);
    s += "  <link name=\"" + name + "\"><inertial>" + origin(l.com, l.rpy) + "<mass value=\"" +
         num(l.mass) + "\"/><inertia ixx=\"" + num(t(0, 0)) + "\" ixy=\"" + num(t(0, 1)) +
         "\" ixz=\"" + num(t(0, 2)) + "\" iyy=\"" + num(t(1, 1)) + "\" iyz=\"" + num(t(1, 2)) +
         "\" izz=\"" + num(t(2, 2)) + "\"/></inertial></link>\n";
    const bool prismatic = k == 2 && !a.revolute3;
    s += "  <joint name=\"j" + std::to_string(k + 1) + "\" type=\"" +
         (prismatic ? "prismatic" : "continuous") + "\"><parent link=\"" +
         (k == 0 ? std::string("base") : "link" + std::to_string(k)) + "\"/><child link=\"" + name +
         "\"/>" + origin(a.joints[k].xyz, a.joints[k].rpy) + "<axis xyz=\"" +
         triple(a.joints[k].axis) + "\"/>" +
         (prismatic ? "<limit lower=\"-1\" upper=\"1\" effort=\"100\" velocity=\"2\"/>" : "") +
         "</joint>\n";
  }
  s += "  <link name=\"tool\"/>\n  <joint name=\"tool_mount\" type=\"fixed\"><parent "
       "link=\"link3\"/><child link=\"tool\"/>" +
       origin(a.tip_xyz, a.tip_rpy) + "</joint>\n</robot>\n";
  return s;
}

SerialArmModel<3> from_urdf(const TwistedArm& a) {
  io::UrdfOptions opt;
  opt.tip_link = "tool";
  opt.gravity = a.gravity;
  const SerialArmDescription desc = io::parse_urdf(urdf_of(a), "twisted.urdf", opt);
  EXPECT_EQ(desc.dof(), 3);
  EXPECT_EQ(desc.tip_link, "tool");
  return checked(make_serial_arm_model<3>(desc));
}

// ---- the comparison ----------------------------------------------------------------------------
double max_abs(const Eigen::Ref<const Eigen::MatrixXd>& x) { return x.cwiseAbs().maxCoeff(); }

/// The largest relative difference of each quantity over the states.
struct Worst {
  static constexpr int kCount = 13;
  static constexpr std::array<const char*, kCount> kNames = {
      "crba",         "gravity",    "coriolis_matrix", "bias",           "rnea",
      "aba",          "kinetic",    "potential",       "link rotations", "link origins",
      "tip rotation", "tip origin", "tip_jacobian"};
  std::array<double, kCount> value{};
  void note(int i, double rel) {
    auto& v = value[static_cast<std::size_t>(i)];
    v = std::max(v, rel);
  }
};

void check_against_closed_form(const SerialArmModel<3>& model, const TwistedArm& arm,
                               const char* name) {
  SCOPED_TRACE(name);
  const ClosedForm cf(arm);
  SerialArmData<3> d;
  Random<3> rnd;
  Worst worst;
  const double gscale_v = arm.gravity.norm() * cf.total_mass();
  for (int n = 0; n < 400; ++n) {
    const Vec3 q = rnd(1.0).cwiseProduct(arm.q_range());
    const Vec3 qd = rnd(2.0), qdd = rnd(5.0);
    const Kinematics k = cf.kinematics(q);
    const Mat3 M = cf.mass_matrix(k);
    const Mat3 S_M = cf.mass_matrix_scale(k);
    const std::array<Mat3, 3> dM = cf.mass_matrix_derivative(k);
    const Mat3 C = ClosedForm::coriolis(dM, qd);
    const Mat3 S_C = ClosedForm::coriolis(dM, qd, true);
    const Vec3 G = cf.gravity_torque(k);
    const Vec3 S_G = cf.gravity_scale(k);
    const Vec3 tau = M * qdd + C * qd + G;
    const double s_M = S_M.maxCoeff(), s_C = S_C.maxCoeff(), s_G = S_G.maxCoeff();
    const double s_b = (S_C * qd.cwiseAbs() + S_G).maxCoeff();
    const double s_tau = (S_M * qdd.cwiseAbs() + S_C * qd.cwiseAbs() + S_G).maxCoeff();
    const double rho = cf.reach(q);

    worst.note(0, max_abs(crba(model, d, q) - M) / s_M);
    worst.note(1, max_abs(gravity(model, d, q) - G) / s_G);
    worst.note(2, max_abs(coriolis_matrix(model, d, q, qd) - C) / s_C);
    worst.note(3, max_abs(bias(model, d, q, qd) - (C * qd + G)) / s_b);
    worst.note(4, max_abs(rnea(model, d, q, qd, qdd) - tau) / s_tau);
    const double lambda_min = Eigen::SelfAdjointEigenSolver<Mat3>(M).eigenvalues()(0);
    worst.note(5, max_abs(aba(model, d, q, qd, tau) - qdd) * lambda_min / (std::sqrt(3.0) * s_tau));
    worst.note(6, std::abs(kinetic_energy(model, d, q, qd) - cf.kinetic(k, qd)) /
                      (0.5 * qd.cwiseAbs().dot(S_M * qd.cwiseAbs())));
    worst.note(7, std::abs(potential_energy(model, d, q) - cf.potential(k)) / (gscale_v * rho));
    forward_kinematics(model, d, q);
    for (std::size_t i = 0; i < 3; ++i) {
      worst.note(8, max_abs(d.link_frames[i].R - k.R[i]));
      worst.note(9, max_abs(d.link_frames[i].p - k.o[i]) / rho);
    }
    worst.note(10, max_abs(d.tip_frame.R - k.Rt));
    worst.note(11, max_abs(d.tip_frame.p - k.ot) / rho);
    const Matrix<double, 6, 3> J = tip_jacobian(model, d);
    worst.note(
        12, std::max(max_abs(J.topRows<3>() - k.Jt_v) / rho, max_abs(J.bottomRows<3>() - k.Jt_w)));
  }
  std::printf("%s, largest relative differences over 400 states:\n", name);
  for (int i = 0; i < Worst::kCount; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    std::printf("  %-16s %.2e\n", Worst::kNames[iu], worst.value[iu]);
    EXPECT_LT(worst.value[iu], 1e-12) << Worst::kNames[iu];
  }
}

// The analytic dM/dq of the closed form against a five-point difference of the closed-form
// M (step h = 1e-3 rad or m). Truncation h^4/30 |d^5 M/dq^5|: M is a trigonometric
// polynomial of frequency at most 2 in each angle (R_k enters twice) and a quadratic in the
// prismatic q_3, so |d^5 M| <= 2^5 S_M and the truncation is below 1.1e-12 S_M; round-off
// (18/12) 300 eps S_M / h = 1.0e-10 S_M. Required: 2e-10 S_M.
TEST(SerialArmTwistedClosedForm, MassMatrixDerivativeMatchesDifferencesOfTheClosedForm) {
  for (const TwistedArm& arm : {rrp(), rrr()}) {
    const ClosedForm cf(arm);
    Random<3> rnd;
    double worst = 0.0;
    for (int n = 0; n < 100; ++n) {
      const Vec3 q = rnd(1.0).cwiseProduct(arm.q_range());
      const Kinematics k = cf.kinematics(q);
      const std::array<Mat3, 3> dM = cf.mass_matrix_derivative(k);
      const double s_M = cf.mass_matrix_scale(k).maxCoeff();
      const double h = 1e-3;
      for (Eigen::Index l = 0; l < 3; ++l) {
        const auto M = [&](double step) {
          return cf.mass_matrix(cf.kinematics(Vec3(q + step * Vec3::Unit(l))));
        };
        const Mat3 fd = (-M(2 * h) + 8 * M(h) - 8 * M(-h) + M(-2 * h)) / (12 * h);
        worst = std::max(worst, max_abs(fd - dM[static_cast<std::size_t>(l)]) / s_M);
      }
    }
    std::printf("%s: dM/dq against five-point differences, largest relative difference %.2e\n",
                arm.revolute3 ? "RRR" : "RRP", worst);
    EXPECT_LT(worst, 2e-10);
  }
}

TEST(SerialArmTwistedClosedForm, RrpArmFromSpec) {
  check_against_closed_form(from_spec(rrp()), rrp(), "RRP arm from SerialArmSpec");
}
TEST(SerialArmTwistedClosedForm, RrpArmFromUrdf) {
  check_against_closed_form(from_urdf(rrp()), rrp(), "RRP arm from URDF");
}
TEST(SerialArmTwistedClosedForm, RrrArmFromSpec) {
  check_against_closed_form(from_spec(rrr()), rrr(), "RRR arm from SerialArmSpec");
}
TEST(SerialArmTwistedClosedForm, RrrArmFromUrdf) {
  check_against_closed_form(from_urdf(rrr()), rrr(), "RRR arm from URDF");
}

}  // namespace
