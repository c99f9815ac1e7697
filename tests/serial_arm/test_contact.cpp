// The contact environment (models/contact.hpp) and an arm placed in it
// (SerialArmPlant::with_contact):
//   - the force law by hand: penetration, spring and damper (and Hunt-Crossley's), no pull
//     when separating, regularised Coulomb friction, nothing out of contact;
//   - J^T f: the contact torque against the work of the force over a small motion (a
//     virtual-work check with the point's finite-difference velocity);
//   - springs in series: the UR5 under Cartesian impedance (K_c along z) with its target
//     delta_d below a plane of stiffness k_w rests where the force is
//     K_c k_w / (K_c + k_w) delta_d, and the Panda (redundant, a posture in its null space)
//     does too;
//   - passivity: with the target fixed, the law evaluated continuously, the stored energy
//     (kinetic + the impedance springs + the contact spring) never grows, sample by sample;
//   - sliding: the tangential force is mu f_n |v_t| / sqrt(|v_t|^2 + v_s^2), -> mu f_n;
//   - no allocation in derivative(), and nothing changes without an environment.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "arms.hpp"
#include "rtmanip/control/cartesian_impedance.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/contact.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;

TEST(ContactForce, SpringDamperFrictionByHand) {
  const ContactPlane<double> p = table(1e4, 50.0, 0.4);
  // 1 mm deep, moving 0.1 m/s along x and 0.01 m/s down.
  const ContactForce<double> f =
      contact_force(p, Eigen::Vector3d(0.3, 0.0, -1e-3), Eigen::Vector3d(0.1, 0.0, -0.01), 1e-3);
  EXPECT_TRUE(f.in_contact);
  EXPECT_DOUBLE_EQ(f.penetration, 1e-3);
  const double fn = 1e4 * 1e-3 + 50.0 * 0.01;  // 10.5 N
  EXPECT_NEAR(f.normal_force, fn, 1e-12);
  EXPECT_NEAR(f.force.z(), fn, 1e-12);
  EXPECT_NEAR(f.force.x(), -0.4 * fn * 0.1 / std::sqrt(0.01 + 1e-6), 1e-12);
  EXPECT_EQ(f.force.y(), 0.0);
  // Hunt-Crossley: k delta + d delta delta'.
  ContactPlane<double> hc = p;
  hc.hunt_crossley = true;
  EXPECT_NEAR(contact_force(hc, Eigen::Vector3d(0, 0, -1e-3), Eigen::Vector3d(0, 0, -0.01), 1e-3)
                  .normal_force,
              10.0 + 50.0 * 1e-3 * 0.01, 1e-12);
  // Separating faster than the spring pushes: in contact, but no pull.
  const ContactForce<double> up =
      contact_force(p, Eigen::Vector3d(0, 0, -1e-3), Eigen::Vector3d(0, 0, 1.0), 1e-3);
  EXPECT_TRUE(up.in_contact);
  EXPECT_EQ(up.normal_force, 0.0);
  EXPECT_EQ(up.force.norm(), 0.0);
  // Above the plane: nothing.
  const ContactForce<double> free =
      contact_force(p, Eigen::Vector3d(0, 0, 1e-3), Eigen::Vector3d(0, 0, -1.0), 1e-3);
  EXPECT_FALSE(free.in_contact);
  EXPECT_EQ(free.force.norm(), 0.0);
  EXPECT_EQ(contact_energy(p, Eigen::Vector3d(0, 0, -2e-3)), 0.5 * 1e4 * 4e-6);
}

TEST(ContactEnvironment, BadPlanesAreRefused) {
  ContactEnvironment<double> e;
  e.plane_count = 1;
  e.point_count = 1;
  e.planes[0] = table(1e4, 0, 0);
  EXPECT_TRUE(e.validate().ok);
  e.planes[0].normal.setZero();
  EXPECT_EQ(std::string(e.validate().key), "normal");
  e.planes[0] = table(0.0, 0, 0);
  EXPECT_EQ(std::string(e.validate().key), "stiffness_n_m");
  e.planes[0] = table(1e4, -1.0, 0);
  EXPECT_EQ(std::string(e.validate().key), "damping_n_s_m");
}

/// The UR5 at q with its tool `depth` below a table at its own height.
struct Ur5OnTable {
  SerialArmPlant<6> free{ur5_from_urdf()};
  Vector<double, 6> q{0.3, -1.2, 1.4, -1.7, -1.4, 0.2};
  SerialArmPlant<6> arm(double k, double d, double mu, double depth) const {
    ContactEnvironment<double> e;
    e.plane_count = 1;
    e.point_count = 1;  // the tip
    e.planes[0] = table(k, d, mu, free.task_frame(q).pose.p.z() + depth);
    return free.with_contact(e);
  }
};

TEST(ContactArm, ContactTorqueIsTheVirtualWorkOfTheForce) {
  const Ur5OnTable s;
  const SerialArmPlant<6> arm = s.arm(1e4, 30.0, 0.5, 2e-3);
  const Vector<double, 6> qd(0.1, -0.2, 0.15, 0.3, -0.1, 0.2);
  Vector<double, 12> x;
  x << s.q, qd;
  const ContactSummary<double> c = arm.contact_summary(x);
  ASSERT_TRUE(c.in_contact);
  // tau . dq = f . dp for a small dq (the point's displacement by central differences).
  const Vector<double, 6> tau = arm.contact_torque(s.q, qd);
  const Vector<double, 6> dq = 1e-5 * Vector<double, 6>(0.3, -0.1, 0.2, 0.5, 0.4, -0.6);
  const Eigen::Vector3d dp = (s.free.task_frame(Vector<double, 6>(s.q + dq)).pose.p -
                              s.free.task_frame(Vector<double, 6>(s.q - dq)).pose.p) /
                             2.0;
  // (the central difference is exact to O(|dq|^2) relative, and rounds at 1e-16 |p| / |dp|)
  EXPECT_NEAR(tau.dot(dq), c.force.dot(dp), 1e-8 * c.force.norm() * dp.norm());
  // derivative() is the free arm's under u + tau_c.
  const Vector<double, 6> u(1.0, -2.0, 0.5, 0.1, 0.2, -0.1);
  const Vector<double, 12> with = arm.derivative(0.0, x, u);
  const Vector<double, 12> expect = s.free.derivative(0.0, x, Vector<double, 6>(u + tau));
  EXPECT_LT((with - expect).norm(), 1e-12 * expect.norm());
  // Out of reach of the plane, derivative() is the free arm's to the bit.
  const SerialArmPlant<6> above = s.arm(1e4, 30.0, 0.5, -0.05);
  EXPECT_EQ(above.derivative(0.0, x, u), s.free.derivative(0.0, x, u));
  {
    const AllocationCounter counter;
    const Vector<double, 12> dx = arm.derivative(0.0, x, u);
    EXPECT_EQ(counter.count(), 0u);
    EXPECT_TRUE(dx.allFinite());
  }
}

/// The law inside the arm's derivative: the continuous closed loop.
template <int N>
struct ImpedanceLoop : PlantTypes<double, 2 * N, N, 2 * N> {
  using Base = PlantTypes<double, 2 * N, N, 2 * N>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::State;
  SerialArmPlant<N> arm;
  mutable CartesianImpedance<double, N, SerialArmPlant<N>> law;
  Vector<double, 12> r;
  [[nodiscard]] State derivative(double t, const State& x, const Input&) const noexcept {
    return arm.derivative(t, x, law.step(x, r));
  }
  [[nodiscard]] Output output(double, const State& x) const noexcept { return x; }
};

template <int N>
Vector<double, 2 * N> settle(const SerialArmPlant<N>& arm,
                             const CartesianImpedanceGains<double, N>& g,
                             const Vector<double, 12>& r, const Vector<double, N>& q0, double T) {
  ImpedanceLoop<N> loop{{}, arm, CartesianImpedance<double, N, SerialArmPlant<N>>(g, 1e-3, arm), r};
  Vector<double, 2 * N> x = SerialArmPlant<N>::make_state(q0);
  const int steps = static_cast<int>(std::lround(T / 1e-3));
  for (int k = 0; k < steps; ++k)
    x = Rk4::step(loop, 0.0, x, Vector<double, N>::Zero().eval(), 1e-3);
  return x;
}

TEST(ContactArm, PressingThroughTheImpedanceIsTwoSpringsInSeries) {
  const Ur5OnTable s;
  const double kw = 2e4, kc = 800.0, delta_d = 0.02;
  // The plane at the tool's height; the target delta_d below it.
  const SerialArmPlant<6> arm = s.arm(kw, 200.0, 0.0, 0.0);
  CartesianImpedanceGains<double, 6> g;
  g.stiffness << 2000, 2000, kc, 100, 100, 100;
  CartesianSample<double> target = cartesian_hold(s.free.task_frame(s.q).pose);
  target.pose.p.z() -= delta_d;
  const Vector<double, 12> x = settle<6>(arm, g, cartesian_impedance_reference(target), s.q, 4.0);
  const ContactSummary<double> c = arm.contact_summary(x);
  ASSERT_TRUE(c.in_contact);
  const double expect = kc * kw / (kc + kw) * delta_d;  // 15.38 N
  EXPECT_NEAR(c.normal_force, expect, 1e-6 * expect) << c.normal_force;
  EXPECT_NEAR(c.penetration, expect / kw, 1e-6 * expect / kw);
}

TEST(ContactArm, TheRedundantPandaPressesTheSameWithAPostureInItsNullSpace) {
  const SerialArmPlant<7> free(panda_from_urdf());
  const Vector<double, 7> q0(0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785);
  const double kw = 1e4, kc = 500.0, delta_d = 0.02;
  ContactEnvironment<double> e;
  e.plane_count = 1;
  e.point_count = 1;
  e.planes[0] = table(kw, 100.0, 0.0, free.task_frame(q0).pose.p.z());
  const SerialArmPlant<7> arm = free.with_contact(e);
  CartesianImpedanceGains<double, 7> g;
  g.stiffness << 2000, 2000, kc, 100, 100, 100;
  g.nullspace_stiffness.setConstant(5.0);
  g.nullspace_damping.setConstant(2.0);
  g.posture = q0;
  g.posture(2) += 0.3;  // pulls the elbow round in the null space while the tool presses
  CartesianSample<double> target = cartesian_hold(free.task_frame(q0).pose);
  target.pose.p.z() -= delta_d;
  const Vector<double, 14> x = settle<7>(arm, g, cartesian_impedance_reference(target), q0, 8.0);
  const double expect = kc * kw / (kc + kw) * delta_d;  // 9.52 N
  EXPECT_NEAR(arm.contact_summary(x).normal_force, expect, 1e-6 * expect);
}

TEST(ContactArm, ImpedanceOnAPassivePlaneNeverGainsEnergy) {
  const Ur5OnTable s;
  const SerialArmPlant<6> arm = s.arm(2e4, 100.0, 0.3, 0.0);
  CartesianImpedanceGains<double, 6> g;
  g.stiffness << 1500, 1500, 1500, 60, 60, 60;  // isotropic in rotation: a potential
  // From the plane's height, the target 1 cm inside it and 1 cm aside, the base turning.
  const Placement<double> start = s.free.task_frame(s.q).pose;
  CartesianSample<double> target = cartesian_hold(start);
  target.pose.p += Eigen::Vector3d(0.01, 0.0, -0.01);
  ImpedanceLoop<6> loop{{},
                        arm,
                        CartesianImpedance<double, 6, SerialArmPlant<6>>(g, 1e-3, arm),
                        cartesian_impedance_reference(target)};
  auto stored = [&](const Vector<double, 12>& x) {
    const Vector<double, 6> q = x.head<6>(), qd = x.tail<6>();
    const Placement<double> p = s.free.task_frame(q).pose;
    const Vector<double, 6> e = pose_error(p, target.pose);
    double v = s.free.kinetic_energy(q, qd) + arm.contact_summary(x).energy;
    for (int i = 0; i < 3; ++i) v += 0.5 * g.stiffness(i) * e(i) * e(i);
    v += 0.5 * g.stiffness(3) * e.tail<3>().squaredNorm();
    return v;
  };
  Vector<double, 12> x;
  x << s.q, Vector<double, 6>(0.2, 0.0, 0.0, 0.0, 0.0, 0.0);
  const double v0 = stored(x);
  double prev = v0, touched = 0;
  for (int k = 0; k < 3000; ++k) {
    x = Rk4::step(loop, 0.0, x, Vector<double, 6>::Zero().eval(), 1e-3);
    const double v = stored(x);
    EXPECT_LE(v, prev + 1e-9 * v0) << "k = " << k;
    prev = v;
    if (arm.contact_summary(x).in_contact) ++touched;
  }
  EXPECT_GT(touched, 1000);  // it did press
  EXPECT_LT(prev, v0);
}

TEST(ContactArm, SlidingFrictionIsMuTimesTheNormalForce) {
  const Ur5OnTable s;
  const double mu = 0.3, vs = 1e-3;
  Vector<double, 12> x;
  // Pressed 1 mm into the plane, sliding at 0.1 m/s along x.
  const Vector<double, 6> qd =
      s.free.task_frame(s.q).jacobian.lu().solve(Vector<double, 6>(0.1, 0, 0, 0, 0, 0));
  x << s.q, qd;
  const SerialArmPlant<6> pressed = s.arm(2e4, 200.0, mu, 1e-3);
  const ContactSummary<double> c = pressed.contact_summary(x);
  ASSERT_TRUE(c.in_contact);
  const double vt = 0.1;
  const double ft = std::hypot(c.force.x(), c.force.y());
  EXPECT_NEAR(ft, mu * c.normal_force * vt / std::hypot(vt, vs), 1e-9 * c.normal_force);
  EXPECT_NEAR(ft / c.normal_force, mu, 1e-4 * mu);  // 0.1 m/s >> v_s
  EXPECT_LT(c.force.x(), 0.0);                      // against the slide
}

}  // namespace
