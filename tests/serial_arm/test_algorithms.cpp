// Serial-arm algorithms: RNEA against M a + bias, forward dynamics inverting RNEA, M
// symmetric positive definite, M' - 2C skew, gravity as the gradient of the potential,
// energy conservation under RK4 with the h^4 error of the method, Jacobians against finite
// differences, a two-link arm from its hand-derived Lagrangian, a cylindrical (RPP) arm
// with prismatic joints from its closed form, and the float instantiation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <vector>

#include "arms.hpp"
#include "rtmanip/core/integrators.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;

template <int N>
double inf_norm(const Vector<double, N>& v) {
  return v.cwiseAbs().maxCoeff();
}

// Properties that any correct rigid-body model has, checked at fixed-seed random states.
template <int N>
void check_identities(const SerialArmModel<N>& model, const char* name) {
  SCOPED_TRACE(name);
  SerialArmData<N> d;
  Random<N> rnd;
  for (int k = 0; k < 20; ++k) {
    const Vector<double, N> q = rnd(3.0), qd = rnd(2.0), qdd = rnd(5.0);
    const Vector<double, N> tau = rnea(model, d, q, qd, qdd);
    const Vector<double, N> b = bias(model, d, q, qd);
    const Vector<double, N> g = gravity(model, d, q);
    const SquareMatrix<double, N> M = crba(model, d, q);
    const SquareMatrix<double, N> C = coriolis_matrix(model, d, q, qd);
    const double scale = 1.0 + inf_norm<N>(tau);
    // RNEA = M a + bias; bias = C qd + g (round-off level, relative to the torques).
    EXPECT_LT(inf_norm<N>(tau - (M * qdd + b)), 1e-10 * scale);
    EXPECT_LT(inf_norm<N>(b - (C * qd + g)), 1e-10 * scale);
    // Forward dynamics inverts RNEA (both algorithms).
    const Vector<double, N> a1 = aba(model, d, q, qd, tau);
    const Vector<double, N> a2 = forward_dynamics_crba(model, d, q, qd, tau);
    EXPECT_LT(inf_norm<N>(a1 - qdd), 1e-10 * (1.0 + inf_norm<N>(qdd)));
    EXPECT_LT(inf_norm<N>(a2 - qdd), 1e-10 * (1.0 + inf_norm<N>(qdd)));
    // M symmetric positive definite.
    EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::SelfAdjointEigenSolver<SquareMatrix<double, N>> es(M);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
    // Kinetic energy 1/2 qd^T M qd (from body velocities, no M).
    EXPECT_NEAR(kinetic_energy(model, d, q, qd), 0.5 * qd.dot(M * qd),
                1e-12 * (1.0 + 0.5 * qd.dot(M * qd)));
    // g = dV/dq by a five-point stencil (step 1e-3: truncation h^4/30 |V'''''| and
    // round-off eps sum|m g c| / h are both below 1e-10 of the torque scale sum m |g| x 1 m).
    Vector<double, N> dV;
    const double hg = 1e-3;
    for (int j = 0; j < N; ++j) {
      const Vector<double, N> e = Vector<double, N>::Unit(j) * hg;
      const auto V = [&](const Vector<double, N>& x) { return potential_energy(model, d, x); };
      dV(j) = (-V(q + 2 * e) + 8 * V(q + e) - 8 * V(q - e) + V(q - 2 * e)) / (12 * hg);
    }
    double mass = 0.0;
    for (const auto& j : model.spec().joints) mass += j.link.mass;
    const double gscale = 1.0 + mass * model.gravity_vector().norm();
    EXPECT_LT(inf_norm<N>(dV - g), 1e-9 * gscale);
    const double h = 1e-6;
    // M' - 2C skew-symmetric; M' = dM/dq . qd by central differences along qd (truncation
    // h^2 |M'''| ~ 1e-12, round-off eps |M| / h ~ 2e-10 |M|).
    // (crba returns a reference into d: copy before the second call.)
    const SquareMatrix<double, N> M_plus = crba(model, d, q + h * qd);
    const SquareMatrix<double, N> M_minus = crba(model, d, q - h * qd);
    const SquareMatrix<double, N> Mdot = (M_plus - M_minus) / (2 * h);
    const SquareMatrix<double, N> S = Mdot - 2.0 * C;
    EXPECT_LT((S + S.transpose()).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + M.cwiseAbs().maxCoeff()));
  }
}

TEST(SerialArmIdentities, Ur5) { check_identities<6>(ur5_from_dh(), "UR5 (DH)"); }
TEST(SerialArmIdentities, Panda) { check_identities<7>(panda_from_urdf(), "Panda (URDF)"); }
TEST(SerialArmIdentities, MixedRevolutePrismaticOddAxes) {
  check_identities<5>(mixed_arm(), "mixed arm");
}
TEST(SerialArmIdentities, OneJoint) {
  SerialArmSpec<1> s;
  s.joints[0].axis = Eigen::Vector3d(1, 1, 0);
  s.joints[0].link = LinkInertia<double>{2.0, Eigen::Vector3d(0.1, -0.2, 0.3),
                                         Eigen::Vector3d(0.02, 0.03, 0.04).asDiagonal()};
  check_identities<1>(checked(make_serial_arm_model(s)), "one joint");
}

// Jacobian of the tip (and of a point on a middle link) against finite differences of the
// forward kinematics: v = dp/dt, [w]x = dR/dt R^T.
template <int N>
void check_jacobian(const SerialArmModel<N>& model, int link, const Eigen::Vector3d& point) {
  SerialArmData<N> d;
  Random<N> rnd;
  const double h = 1e-6;
  for (int k = 0; k < 5; ++k) {
    const Vector<double, N> q = rnd(2.0);
    forward_kinematics(model, d, q);
    const Matrix<double, 6, N> J =
        link == N - 1 ? tip_jacobian(model, d) : frame_jacobian(model, d, link, point);
    const auto pose = [&](const Vector<double, N>& qq) {
      forward_kinematics(model, d, qq);
      if (link == N - 1) return d.tip_frame;
      Placement<double> f = d.link_frames[static_cast<std::size_t>(link)];
      f.p = f.act(point);
      return f;
    };
    for (int j = 0; j < N; ++j) {
      const Vector<double, N> e = Vector<double, N>::Unit(j) * h;
      const Placement<double> fp = pose(q + e), fm = pose(q - e);
      const Eigen::Vector3d v = (fp.p - fm.p) / (2 * h);
      const Eigen::Matrix3d W = (fp.R - fm.R) / (2 * h) * (0.5 * (fp.R + fm.R)).transpose();
      const Eigen::Vector3d w(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
      EXPECT_LT((J.col(j).template head<3>() - v).cwiseAbs().maxCoeff(), 1e-8) << "joint " << j;
      EXPECT_LT((J.col(j).template tail<3>() - 0.5 * w).cwiseAbs().maxCoeff(), 1e-8)
          << "joint " << j;
    }
  }
}

TEST(SerialArmJacobian, MatchesFiniteDifferences) {
  check_jacobian<6>(ur5_from_urdf(), 5, Eigen::Vector3d::Zero());
  check_jacobian<6>(ur5_from_urdf(), 2, Eigen::Vector3d(0.1, -0.2, 0.05));
  check_jacobian<7>(panda_from_dh(), 6, Eigen::Vector3d::Zero());
  check_jacobian<5>(mixed_arm(), 4, Eigen::Vector3d::Zero());
  check_jacobian<5>(mixed_arm(), 1, Eigen::Vector3d(0.3, 0.1, -0.2));
}

// Energy of the unforced, frictionless arm under RK4 at h, 2h, 4h: E(t) - E(0) is the
// integration error, O(h^4) for RK4, so halving h divides the drift by ~16.
template <int N>
std::vector<double> rk4_energy_drift(const SerialArmModel<N>& model,
                                     const Vector<double, 2 * N>& x0, double duration,
                                     const std::vector<double>& steps) {
  const SerialArmPlant<N> plant(model);
  std::vector<double> drift;
  const double e0 = plant.energy(x0);
  for (double h : steps) {
    Vector<double, 2 * N> x = x0;
    const auto n = static_cast<long>(std::lround(duration / h));
    double worst = 0.0;
    for (long k = 0; k < n; ++k) {
      x = Rk4::step(plant, static_cast<double>(k) * h, x, Vector<double, N>::Zero(), h);
      worst = std::max(worst, std::abs(plant.energy(x) - e0));
    }
    drift.push_back(worst);
  }
  return drift;
}

template <int N>
void check_energy(const SerialArmModel<N>& model, const char* name) {
  SCOPED_TRACE(name);
  Random<N> rnd;
  Vector<double, 2 * N> x0;
  x0 << rnd(1.5), rnd(2.0);
  const SerialArmPlant<N> plant(model);
  const double kinetic = plant.kinetic_energy(x0.template head<N>(), x0.template tail<N>());
  ASSERT_GT(kinetic, 0.1);
  const std::vector<double> d = rk4_energy_drift<N>(model, x0, 1.0, {4e-3, 2e-3, 1e-3});
  const double o1 = std::log2(d[0] / d[1]), o2 = std::log2(d[1] / d[2]);
  std::printf("%s: RK4 energy drift %.3e %.3e %.3e J (h = 4, 2, 1 ms), orders %.2f %.2f\n", name,
              d[0], d[1], d[2], o1, o2);
  EXPECT_NEAR(o1, 4.0, 0.5);
  EXPECT_NEAR(o2, 4.0, 0.5);
  EXPECT_LT(d[2], 1e-6 * (kinetic + std::abs(plant.potential_energy(x0.template head<N>()))));
}

SerialArmModel<5> frictionless_mixed_arm() {
  const SerialArmModel<5> m = mixed_arm();
  SerialArmSpec<5> s = m.spec();
  for (auto& j : s.joints) j.friction = JointFriction<double>{};
  return checked(make_serial_arm_model(s));
}

TEST(SerialArmEnergy, ConservedUnderRk4WithFourthOrderDrift) {
  check_energy<6>(ur5_from_urdf(), "UR5");
  check_energy<7>(panda_from_urdf(), "Panda");
  check_energy<5>(frictionless_mixed_arm(), "mixed arm (armature, no friction)");
}

TEST(SerialArmEnergy, FrictionDissipates) {
  // With friction the energy rate is -qd . tau_f <= 0: check it against the derivative.
  const SerialArmModel<5> m = mixed_arm();
  const SerialArmPlant<5> plant(m);
  Random<5> rnd;
  for (int k = 0; k < 5; ++k) {
    Vector<double, 10> x;
    x << rnd(1.0), rnd(2.0);
    const Vector<double, 10> dx = plant.derivative(0.0, x, Vector<double, 5>::Zero());
    const double h = 1e-6;
    const double rate = (plant.energy(x + h * dx) - plant.energy(x - h * dx)) / (2 * h);
    const Vector<double, 5> qd = x.tail<5>();
    EXPECT_NEAR(rate, -qd.dot(plant.friction(qd)), 1e-6);
    EXPECT_LT(rate, 0.0);
  }
}

// Two-link planar arm in a vertical plane, axes along z, gravity along -y, angles from x.
// Lagrangian: T = 1/2 qd^T M qd, V = g (m1 lc1 s1 + m2 (l1 s1 + lc2 s12)).
struct Planar2 {
  double l1 = 0.7, lc1 = 0.3, lc2 = 0.2, m1 = 2.3, m2 = 1.7, I1 = 0.11, I2 = 0.07, g = 9.81;
  Eigen::Matrix2d M(const Eigen::Vector2d& q) const {
    const double c2 = std::cos(q(1));
    Eigen::Matrix2d m;
    m(0, 0) = m1 * lc1 * lc1 + I1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I2;
    m(0, 1) = m(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2;
    m(1, 1) = m2 * lc2 * lc2 + I2;
    return m;
  }
  Eigen::Matrix2d C(const Eigen::Vector2d& q, const Eigen::Vector2d& qd) const {
    const double h = m2 * l1 * lc2 * std::sin(q(1));
    Eigen::Matrix2d c;
    c << -h * qd(1), -h * (qd(0) + qd(1)), h * qd(0), 0.0;
    return c;
  }
  Eigen::Vector2d G(const Eigen::Vector2d& q) const {
    const double c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
    return Eigen::Vector2d((m1 * lc1 + m2 * l1) * g * c1 + m2 * lc2 * g * c12, m2 * lc2 * g * c12);
  }
  SerialArmModel<2> model() const {
    SerialArmSpec<2> s;
    s.joints[0].link = LinkInertia<double>{m1, Eigen::Vector3d(lc1, 0, 0),
                                           Eigen::Vector3d(0.05, 0.09, I1).asDiagonal()};
    s.joints[1].placement.p = Eigen::Vector3d(l1, 0, 0);
    s.joints[1].link = LinkInertia<double>{m2, Eigen::Vector3d(lc2, 0, 0),
                                           Eigen::Vector3d(0.03, 0.06, I2).asDiagonal()};
    s.gravity = Eigen::Vector3d(0, -g, 0);
    return checked(make_serial_arm_model(s));
  }
};

TEST(SerialArmClosedForm, TwoLinkPlanarArmMatchesItsLagrangian) {
  const Planar2 p;
  const SerialArmModel<2> m = p.model();
  SerialArmData<2> d;
  Random<2> rnd;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector2d q = rnd(3.0), qd = rnd(2.0), qdd = rnd(4.0);
    EXPECT_LT((crba(m, d, q) - p.M(q)).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((coriolis_matrix(m, d, q, qd) - p.C(q, qd)).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((gravity(m, d, q) - p.G(q)).cwiseAbs().maxCoeff(), 1e-13);
    const Eigen::Vector2d tau = p.M(q) * qdd + p.C(q, qd) * qd + p.G(q);
    EXPECT_LT((rnea(m, d, q, qd, qdd) - tau).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((aba(m, d, q, qd, tau) - qdd).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Cylindrical (RPP) arm: joint 1 turns about the vertical z, joint 2 lifts along z, joint 3
// extends radially along x of link 2 (a prismatic axis off z). Centres of mass of links 1
// and 2 on the vertical axis; link 3's at radius r = q3 + c3. Velocities: link 3 moves
// radially at q3', vertically at q2', tangentially at r q1', mutually orthogonal, so
//   T = 1/2 (I1 + I2 + I3 + m3 r^2) q1'^2 + 1/2 (m2 + m3) q2'^2 + 1/2 m3 q3'^2,
//   V = g (m2 + m3) q2 + const,
// with I_k the inertia of link k about the vertical through its centre of mass, and
//   M = diag(I1 + I2 + I3 + m3 r^2, m2 + m3, m3 + armature_3),
//   C = m3 r [[q3', 0, q1'], [0, 0, 0], [-q1', 0, 0]],  G = (0, g (m2 + m3), 0).
TEST(SerialArmClosedForm, CylindricalArmWithPrismaticJoints) {
  const double m1 = 5.0, m2 = 3.0, m3 = 1.5, c3 = 0.25, g = 9.81;
  const double I1 = 0.08, I2 = 0.05, I3 = 0.03, arm3 = 0.2;
  SerialArmSpec<3> s;
  Eigen::Matrix3d T1, T2, T3;  // full tensors; only the vertical moment enters
  T1 << 0.11, 0.01, 0.02, 0.01, 0.09, -0.01, 0.02, -0.01, I1;
  T2 << 0.06, 0.0, 0.01, 0.0, 0.07, 0.0, 0.01, 0.0, I2;
  T3 << 0.02, 0.004, 0.0, 0.004, 0.025, 0.0, 0.0, 0.0, I3;
  s.joints[0].link = LinkInertia<double>{m1, Eigen::Vector3d(0, 0, 0.1), T1};
  s.joints[1].type = JointType::prismatic;
  s.joints[1].placement.p = Eigen::Vector3d(0, 0, 0.2);
  s.joints[1].link = LinkInertia<double>{m2, Eigen::Vector3d(0, 0, 0.05), T2};
  s.joints[2].type = JointType::prismatic;
  s.joints[2].axis = Eigen::Vector3d::UnitX();
  s.joints[2].placement.p = Eigen::Vector3d(0, 0, 0.1);
  s.joints[2].link = LinkInertia<double>{m3, Eigen::Vector3d(c3, 0, 0), T3};
  s.joints[2].armature = arm3;
  s.gravity = Eigen::Vector3d(0, 0, -g);
  const SerialArmModel<3> m = checked(make_serial_arm_model(s));
  SerialArmData<3> d;
  Random<3> rnd;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d q = rnd(1.0), qd = rnd(2.0), qdd = rnd(3.0);
    const double r = q(2) + c3;
    const Eigen::Matrix3d M =
        Eigen::Vector3d(I1 + I2 + I3 + m3 * r * r, m2 + m3, m3 + arm3).asDiagonal();
    Eigen::Matrix3d C;
    C << m3 * r * qd(2), 0, m3 * r * qd(0), 0, 0, 0, -m3 * r * qd(0), 0, 0;
    const Eigen::Vector3d G(0, g * (m2 + m3), 0);
    EXPECT_LT((crba(m, d, q) - M).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((coriolis_matrix(m, d, q, qd) - C).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((gravity(m, d, q) - G).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((rnea(m, d, q, qd, qdd) - (M * qdd + C * qd + G)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(potential_energy(m, d, q) - potential_energy(m, d, Eigen::Vector3d::Zero()),
                g * (m2 + m3) * q(1), 1e-12);
  }
}

TEST(SerialArmModel, RefusesUnphysicalSpecs) {
  const auto with = [](auto edit) {
    SerialArmSpec<2> s;
    for (auto& j : s.joints)
      j.link =
          LinkInertia<double>{1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 0.01};
    edit(s);
    return make_serial_arm_model(s);
  };
  EXPECT_TRUE(with([](SerialArmSpec<2>&) {}).ok);
  const auto r1 = with([](SerialArmSpec<2>& s) { s.joints[1].link.mass = -1.0; });
  EXPECT_FALSE(r1.ok);
  EXPECT_EQ(r1.joint, 1);
  EXPECT_STREQ(r1.error, "link mass must be finite and >= 0");
  EXPECT_FALSE(with([](SerialArmSpec<2>& s) { s.joints[0].link.inertia(0, 0) = -0.1; }).ok);
  EXPECT_STREQ(with([](SerialArmSpec<2>& s) {
                 s.joints[0].link.inertia = Eigen::Vector3d(0.01, 0.01, 0.05).asDiagonal();
               }).error,
               "link inertia violates the triangle inequality (I1 + I2 >= I3)");
  EXPECT_FALSE(with([](SerialArmSpec<2>& s) { s.joints[0].axis.setZero(); }).ok);
  EXPECT_FALSE(with([](SerialArmSpec<2>& s) { s.joints[0].placement.R(0, 0) = 2.0; }).ok);
  EXPECT_FALSE(with([](SerialArmSpec<2>& s) {
                 s.joints[1].limits.lower = 1.0;
                 s.joints[1].limits.upper = 0.0;
               }).ok);
  EXPECT_FALSE(with([](SerialArmSpec<2>& s) { s.joints[1].friction.coulomb_width = 0.0; }).ok);
  // Joint 1 about an axis through a point mass, no armature: M is singular.
  const auto r2 = with([](SerialArmSpec<2>& s) {
    for (auto& j : s.joints)
      j.link = LinkInertia<double>{1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()};
  });
  EXPECT_FALSE(r2.ok);
  EXPECT_EQ(r2.joint, -1);
}

TEST(SerialArmModel, AcceptsTheEdgesOfPhysicalInertias) {
  // Two point masses joined are a rod, principal moments (0, I, I): on the edge of the
  // triangle inequality, with a double moment (where closed-form eigenvalues lose half their
  // digits). Here 0.5 kg at (0.3, 0, 0) and 0.2 kg at (0, 0.4, 0.1), and the same rod along
  // a cardinal axis; a thin plate, moments (a, b, a + b); a point mass (zero tensor).
  const LinkInertia<double> rod =
      LinkInertia<double>{0.5, Eigen::Vector3d(0.3, 0, 0), Eigen::Matrix3d::Zero()}.merged(
          LinkInertia<double>{0.2, Eigen::Vector3d(0, 0.4, 0.1), Eigen::Matrix3d::Zero()});
  const LinkInertia<double> edges[] = {
      rod,
      {1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.02, 0.02).asDiagonal()},
      {1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.01, 0.03, 0.04).asDiagonal()},
      {1.0, Eigen::Vector3d(0.1, 0, 0), Eigen::Matrix3d::Zero()}};
  for (const auto& l : edges) EXPECT_EQ(detail::check_link(l), nullptr) << l.inertia;
  // Just past the edges: refused.
  const auto diagonal = [](double a, double b, double c) {
    return LinkInertia<double>{1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(a, b, c).asDiagonal()};
  };
  EXPECT_STREQ(detail::check_link(diagonal(0.01, 0.03, 0.0401)),
               "link inertia violates the triangle inequality (I1 + I2 >= I3)");
  EXPECT_STREQ(detail::check_link(diagonal(-1e-4, 0.02, 0.02)),
               "link inertia must be positive semi-definite");
}

TEST(SerialArmFloat, CompilesAndAgreesWithDouble) {
  const SerialArmModel<6> md = ur5_from_dh();
  const SerialArmModel<6, float> mf = md.cast<float>();
  SerialArmData<6> dd;
  SerialArmData<6, float> df;
  Random<6> rnd;
  const Vector<double, 6> q = rnd(2.0), qd = rnd(1.0), qdd = rnd(2.0);
  const Vector<float, 6> qf = q.cast<float>(), qdf = qd.cast<float>(), qddf = qdd.cast<float>();
  // float carries ~7 digits; torques are O(10) N m, accelerations O(10) rad/s^2.
  const auto close = [](const auto& a, const auto& b) {
    return (a.template cast<double>() - b).cwiseAbs().maxCoeff() <
           1e-4 * (1.0 + b.cwiseAbs().maxCoeff());
  };
  EXPECT_TRUE(close(rnea(mf, df, qf, qdf, qddf), rnea(md, dd, q, qd, qdd)));
  EXPECT_TRUE(close(crba(mf, df, qf), crba(md, dd, q)));
  EXPECT_TRUE(close(aba(mf, df, qf, qdf, qf), aba(md, dd, q, qd, q)));
  EXPECT_TRUE(
      close(forward_dynamics_crba(mf, df, qf, qdf, qf), forward_dynamics_crba(md, dd, q, qd, q)));
  EXPECT_TRUE(close(gravity(mf, df, qf), gravity(md, dd, q)));
  EXPECT_TRUE(close(coriolis_matrix(mf, df, qf, qdf), coriolis_matrix(md, dd, q, qd)));
  forward_kinematics(mf, df, qf);
  forward_kinematics(md, dd, q);
  EXPECT_TRUE(close(tip_jacobian(mf, df), tip_jacobian(md, dd)));
  EXPECT_NEAR(kinetic_energy(mf, df, qf, qdf), kinetic_energy(md, dd, q, qd), 1e-4);
  EXPECT_NEAR(potential_energy(mf, df, qf), potential_energy(md, dd, q), 1e-4);
  const SerialArmPlant<6, float> plant(mf);
  static_assert(MechanicalPlant<SerialArmPlant<6, float>>);
  Vector<float, 12> x;
  x << qf, qdf;
  EXPECT_TRUE(plant.derivative(0.0f, x, Vector<float, 6>::Zero()).allFinite());
}

}  // namespace
