// Force sensing and hybrid force/motion control (control/hybrid_force_motion.hpp):
//   - the force-torque sensor (SerialArmPlant::sensed_wrench): the contact force and its
//     moment about the sensor, in the sensor's axes, by hand; a contact on a link before
//     the sensor is not sensed;
//   - before contact the law is Cartesian impedance to the bit, and the switch is bumpless
//     (the command at the switching sample is the impedance's);
//   - two force steps by hand: tau = g + J_v^T n F_n, F_n = f_r + k_p (f_r - f) + k_i xi;
//   - pressing on a table, the Panda's force settles on its reference with no steady error
//     on a soft and on a stiff table, with a controller whose model's gravity is 10 % off
//     (without the integral that error shows in the force; impedance alone gives the
//     springs in series K k_w / (K + k_w) delta_d, different on each table);
//   - faults hold the last command; no allocation; float compiles.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "arms.hpp"
#include "rtmanip/control/cartesian_impedance.hpp"
#include "rtmanip/control/hybrid_force_motion.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/contact.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;

/// The UR5 with its tool 1 mm into a table at the tool's own height (no friction unless given).
struct Ur5Pressed {
  SerialArmPlant<6> free{ur5_from_urdf()};
  Vector<double, 6> q{0.3, -1.2, 1.4, -1.7, -1.4, 0.2};
  SerialArmPlant<6> arm(double mu = 0.0, double depth = 1e-3) const {
    ContactEnvironment<double> e;
    e.plane_count = 1;
    e.point_count = 1;  // the tip
    e.planes[0] = table(2e4, 100.0, mu, free.task_frame(q).pose.p.z() + depth);
    return free.with_contact(e);
  }
};

TEST(SensedWrench, IsTheContactForceAndItsMomentInTheSensorsAxes) {
  const Ur5Pressed s;
  ContactEnvironment<double> e;
  e.plane_count = 1;
  e.point_count = 2;
  const Placement<double> tool = s.free.task_frame(s.q).pose;
  e.planes[0] = table(2e4, 100.0, 0.4, tool.p.z() + 1e-3);
  e.points[0].link = -1;  // the tip
  // A second point 5 cm along the flange's x axis (it may or may not touch).
  e.points[1].link = 5;
  e.points[1].offset = Eigen::Vector3d(0.05, 0.0, 0.0);
  const SerialArmPlant<6> arm = s.free.with_contact(e);
  const Vector<double, 6> qd(0.05, -0.1, 0.02, 0.1, 0.0, 0.1);
  const Vector<double, 12> x = SerialArmPlant<6>::make_state(s.q, qd);
  const ContactSummary<double> c = arm.contact_summary(x);
  ASSERT_TRUE(c.in_contact);

  // By hand: each point's force from the plane, summed with its moment about the tool.
  const SerialArmModel<6>& m = s.free.model();
  SerialArmData<6> d;
  forward_kinematics(m, d, s.q);
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), mo = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2; ++i) {
    const ArmFrame<double> fr =
        i == 0 ? tip_frame(m, d)
               : ArmFrame<double>{
                     5, Placement<double>{Eigen::Matrix3d::Identity(), e.points[1].offset}};
    const Placement<double> at = frame_placement(d, fr);
    const Eigen::Vector3d v = frame_jacobian(m, d, fr.link, fr.offset.p).topRows<3>() * qd;
    const ContactForce<double> cf = contact_force(arm.contact().planes[0], at.p, v, 1e-3);
    f += cf.force;
    mo += (at.p - tool.p).cross(cf.force);
  }
  EXPECT_LT((f - c.force).norm(), 1e-12 * c.force.norm());
  const Vector<double, 6> w = arm.sensed_wrench(x);
  EXPECT_LT((w.head<3>() - tool.R.transpose() * f).norm(), 1e-12 * f.norm());
  EXPECT_LT((w.tail<3>() - tool.R.transpose() * mo).norm(), 1e-12 * f.norm());

  // A sensor on the tip's link does not sense a contact on the link before it.
  ContactEnvironment<double> before = e;
  before.point_count = 1;
  before.points[0].link = 4;
  before.points[0].offset.setZero();
  before.planes[0].point.z() = 10.0;  // everything below a plane high above: in contact
  const SerialArmPlant<6> elbow = s.free.with_contact(before);
  ASSERT_TRUE(elbow.contact_summary(x).in_contact);
  EXPECT_EQ(elbow.sensed_wrench(x), (Vector<double, 6>::Zero()));
  // ... and a sensor on that link does.
  EXPECT_GT(elbow.with_task_frame(4).sensed_wrench(x).head<3>().norm(), 0.0);
  // Without an environment there is nothing to sense.
  EXPECT_EQ(s.free.sensed_wrench(x), (Vector<double, 6>::Zero()));
}

HybridForceMotionGains<double, 6> ur5_gains() {
  HybridForceMotionGains<double, 6> g;
  g.stiffness << 1500, 1500, 800, 80, 80, 80;
  g.damping << 60, 60, 50, 5, 5, 5;
  g.force_direction = Eigen::Vector3d(0, 0, -1);
  g.force_kp = 0.5;
  g.force_ki = 15.0;
  g.force_damping = 40.0;
  g.contact_force = 1.0;
  return g;
}

Vector<double, 13> with_force(const Vector<double, 12>& r, double f) noexcept {
  Vector<double, 13> out;
  out << r, f;
  return out;
}

TEST(HybridForceMotion, BeforeContactItIsCartesianImpedanceAndTheSwitchIsBumpless) {
  const Ur5Pressed s;
  const SerialArmPlant<6> arm = s.arm();
  const HybridForceMotionGains<double, 6> g = ur5_gains();
  HybridForceMotion<double, 6, SerialArmPlant<6>> hybrid(g, 1e-3, arm);
  CartesianImpedance<double, 6, SerialArmPlant<6>> impedance(g, 1e-3, arm);
  CartesianSample<double> target = cartesian_hold(arm.task_frame(s.q).pose);
  target.pose.p += Eigen::Vector3d(0.01, -0.02, -0.03);
  const Vector<double, 12> r = cartesian_impedance_reference(target);
  const Vector<double, 6> qd(0.1, -0.05, 0.02, 0.1, 0.0, -0.1);
  Vector<double, 18> y;
  y << s.q, qd, Vector<double, 6>::Zero();
  // No force on the tool: impedance, to the bit.
  EXPECT_EQ(hybrid.step(y, with_force(r, 10.0)), impedance.step(y.head<12>(), r));
  EXPECT_FALSE(hybrid.in_force_control());
  // The tool pushes 0.99 N along n (the environment pushes back along +z in the tool's
  // axes): below the switch.
  const Eigen::Matrix3d R = arm.task_frame(s.q).pose.R;
  y.segment<3>(12) = R.transpose() * Eigen::Vector3d(0, 0, 0.99);
  EXPECT_EQ(hybrid.step(y, with_force(r, 10.0)), impedance.step(y.head<12>(), r));
  EXPECT_NEAR(hybrid.applied_force(), 0.99, 1e-14);
  // 1.5 N: it switches, and its command is still the impedance's.
  y.segment<3>(12) = R.transpose() * Eigen::Vector3d(0, 0, 1.5);
  const Vector<double, 6> u = hybrid.step(y, with_force(r, 10.0));
  const Vector<double, 6> u_imp = impedance.step(y.head<12>(), r);
  EXPECT_TRUE(hybrid.in_force_control());
  EXPECT_LT((u - u_imp).norm(), 1e-12 * u_imp.norm());
  EXPECT_EQ(hybrid.faults().last, Fault::none);
}

TEST(HybridForceMotion, TwoForceStepsByHand) {
  const Ur5Pressed s;
  const SerialArmPlant<6> arm = s.arm();
  HybridForceMotionGains<double, 6> g = ur5_gains();
  g.force_in_tool_frame = true;
  g.force_direction = Eigen::Vector3d(0.0, 0.3, 1.0);  // the tool's z, tilted: normalised
  const double h = 1e-3, fd = 10.0;
  HybridForceMotion<double, 6, SerialArmPlant<6>> law(g, h, arm);
  // At rest on the target: the impedance wrench is zero, F = n F_n.
  const TaskFrame<double, 6> tf = arm.task_frame(s.q);
  const Vector<double, 12> r = cartesian_impedance_reference(cartesian_hold(tf.pose));
  const Eigen::Vector3d n = tf.pose.R * Eigen::Vector3d(0.0, 0.3, 1.0).normalized();
  auto measured = [&](double f_applied) {
    Vector<double, 18> y;
    // The environment pushes back with -f n (in the sensor's axes).
    y << s.q, Vector<double, 6>::Zero(), tf.pose.R.transpose() * (-f_applied * n),
        Eigen::Vector3d::Zero();
    return y;
  };
  const Vector<double, 6> gq = arm.gravity(s.q);
  // 1: the switch at f = 2 N. The integral starts where F_n = n . F = 0: u = g.
  const double f1 = 2.0;
  const Vector<double, 6> u1 = law.step(measured(f1), with_force(r, fd));
  EXPECT_TRUE(law.in_force_control());
  EXPECT_LT((law.force_direction_base() - n).norm(), 1e-15);
  EXPECT_LT((u1 - gq).norm(), 1e-12 * gq.norm());
  const double xi0 = (0.0 - fd - g.force_kp * (fd - f1)) / g.force_ki;
  const double xi1 = xi0 + h * (fd - f1);
  EXPECT_NEAR(law.force_integral(), xi1, 1e-15);
  // 2: f = 4 N: F_n = f_d + k_p (f_d - f) + k_i xi_1 (no velocity, no damping term).
  const double f2 = 4.0;
  const Vector<double, 6> u2 = law.step(measured(f2), with_force(r, fd));
  const double fn = fd + g.force_kp * (fd - f2) + g.force_ki * xi1;
  const Vector<double, 6> expect = gq + tf.jacobian.topRows<3>().transpose() * (n * fn);
  EXPECT_LT((u2 - expect).norm(), 1e-12 * expect.norm());
  EXPECT_NEAR(law.force_integral(), xi1 + h * (fd - f2), 1e-15);
  // A moving tool adds -d_n (n . v) along n.
  Vector<double, 18> y = measured(f2);
  const Vector<double, 6> qd(0.01, 0.02, -0.01, 0.0, 0.03, 0.0);
  y.segment<6>(6) = qd;
  HybridForceMotion<double, 6, SerialArmPlant<6>> moving = law;
  const double xi2 = moving.force_integral();
  const Vector<double, 6> u3 = moving.step(y, with_force(r, fd));
  const double vn = n.dot(tf.jacobian.topRows<3>() * qd);
  const Vector<double, 6> e_dot = -tf.jacobian * qd;
  Vector<double, 6> F = g.damping.cwiseProduct(e_dot);  // e = 0
  F.head<3>() += n * (fd + g.force_kp * (fd - f2) + g.force_ki * xi2 - g.force_damping * vn -
                      n.dot(F.head<3>()));
  const Vector<double, 6> expect3 = arm.gravity(s.q) + tf.jacobian.transpose() * F;
  EXPECT_LT((u3 - expect3).norm(), 1e-12 * expect3.norm());
}

/// The Panda pressing on a table of stiffness kw: the law sampled at 1 ms (ZOH), RK4.
struct PandaPress {
  SerialArmPlant<7> free{panda_from_urdf()};
  /// The controller's model: gravity 10 % low, so that its gravity compensation leaves a
  /// torque error that presses on the table too (the URDF's masses are -9.81 m/s^2).
  SerialArmPlant<7> estimate{free.model().with_gravity(Eigen::Vector3d(0.0, 0.0, -0.9 * 9.81))};
  Vector<double, 7> q0{0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785};
  double gap = 0.005;  ///< the table below the tool at q0 (m)

  SerialArmPlant<7> arm(double kw) const {
    ContactEnvironment<double> e;
    e.plane_count = 1;
    e.point_count = 1;
    e.planes[0] = table(kw, 200.0, 0.0, free.task_frame(q0).pose.p.z() - gap);
    return free.with_contact(e);
  }
  /// The force the tool presses on the table with (N) after T seconds; the target 2 cm
  /// below the table.
  template <class Law>
  double press(const SerialArmPlant<7>& arm, Law law, double fd, double T) const {
    CartesianSample<double> target = cartesian_hold(free.task_frame(q0).pose);
    target.pose.p.z() -= gap + 0.02;
    const Vector<double, 12> r = cartesian_impedance_reference(target);
    Vector<double, 14> x = SerialArmPlant<7>::make_state(q0);
    const double h = 1e-3;
    for (long k = 0; k < std::lround(T / h); ++k) {
      Vector<double, 7> u;
      if constexpr (Law::Reference::RowsAtCompileTime == 13) {
        Vector<double, 20> y;
        y << x, arm.sensed_wrench(x);
        u = law.step(y, with_force(r, fd));
      } else {
        u = law.step(x, r);
      }
      x = Rk4::step(arm, 0.0, x, u, h);
    }
    return arm.contact_summary(x).force.z();
  }
};

HybridForceMotionGains<double, 7> panda_gains(const Vector<double, 7>& q0) {
  HybridForceMotionGains<double, 7> g;
  g.stiffness << 2000, 2000, 500, 100, 100, 100;
  g.nullspace_stiffness.setConstant(10.0);
  g.nullspace_damping.setConstant(2.0);
  g.posture = q0;
  g.force_ki = 20.0;
  g.force_damping = 100.0;
  g.contact_force = 1.0;
  g.force_ramp_time = 0.2;
  return g;
}

TEST(HybridForceMotion, ThePandasForceSettlesOnItsReferenceWhateverTheTableAndModelError) {
  const PandaPress s;
  const double fd = 10.0, T = 3.0;
  using Law = HybridForceMotion<double, 7, SerialArmPlant<7>>;
  for (const double kw : {1e4, 5e4}) {
    const SerialArmPlant<7> arm = s.arm(kw);
    const HybridForceMotionGains<double, 7> g = panda_gains(s.q0);
    // The PI's slowest mode decays as exp(-k_i t) at rest on the table (k_w >> the
    // impedance's, f = k_w delta): after 60 time constants only rounding is left.
    EXPECT_NEAR(s.press(arm, Law(g, 1e-3, s.estimate), fd, T), fd, 1e-6) << "k_w " << kw;
    // With the exact model even the force feed-forward alone (k_i = 0) presses with f_d;
    // with the estimate's gravity error it does not: the integral is what removes it.
    HybridForceMotionGains<double, 7> p = g;
    p.force_ki = 0.0;
    EXPECT_NEAR(s.press(arm, Law(p, 1e-3, s.free), fd, T), fd, 1e-6) << "k_w " << kw;
    EXPECT_GT(std::abs(s.press(arm, Law(p, 1e-3, s.estimate), fd, T) - fd), 0.1) << "k_w " << kw;
    // Impedance alone (the exact model) presses with the springs in series: 9.52 N on the
    // soft table, 9.90 N on the stiff one.
    const double fi =
        s.press(arm, CartesianImpedance<double, 7, SerialArmPlant<7>>(g, 1e-3, s.free), fd, T);
    const double series = 500.0 * kw / (500.0 + kw) * 0.02;
    EXPECT_NEAR(fi, series, 1e-4 * series) << "k_w " << kw;
  }
}

TEST(HybridForceMotion, FaultsHoldTheLastCommand) {
  const Ur5Pressed s;
  const SerialArmPlant<6> arm = s.arm();
  HybridForceMotion<double, 6, SerialArmPlant<6>> law(ur5_gains(), 1e-3, arm);
  const Vector<double, 12> r =
      cartesian_impedance_reference(cartesian_hold(arm.task_frame(s.q).pose));
  Vector<double, 18> y;
  y << s.q, Vector<double, 6>::Zero(), Vector<double, 6>::Zero();
  const Vector<double, 6> u = law.step(y, with_force(r, 5.0));
  y(14) = std::nan("");
  EXPECT_EQ(law.step(y, with_force(r, 5.0)), u);
  EXPECT_TRUE(has(law.faults().last, Fault::non_finite_input));
  y(14) = 0.0;
  EXPECT_EQ(law.step(y, with_force(r, 5.0), 0.0), u);  // dt = 0
  EXPECT_TRUE(has(law.faults().last, Fault::bad_sample_time));

  HybridForceMotionGains<double, 6> bad = ur5_gains();
  bad.force_direction.setZero();
  EXPECT_EQ(std::string(bad.validate().key), "force_direction");
  HybridForceMotion<double, 6, SerialArmPlant<6>> refused(bad, 1e-3, arm);
  EXPECT_EQ(refused.step(y, with_force(r, 5.0)), (Vector<double, 6>::Zero()));
  EXPECT_TRUE(has(refused.faults().last, Fault::invalid_parameters));
  bad = ur5_gains();
  bad.contact_force = 0.0;
  EXPECT_EQ(std::string(bad.validate().key), "contact_force");
  bad = ur5_gains();
  bad.force_ki = -1.0;
  EXPECT_EQ(std::string(bad.validate().key), "force_ki");
}

TEST(HybridForceMotion, StepsWithoutAllocatingAndInFloat) {
  const Ur5Pressed s;
  const SerialArmPlant<6> arm = s.arm();
  HybridForceMotion<double, 6, SerialArmPlant<6>> law(ur5_gains(), 1e-3, arm);
  const Vector<double, 12> r =
      cartesian_impedance_reference(cartesian_hold(arm.task_frame(s.q).pose));
  const Vector<double, 12> x = SerialArmPlant<6>::make_state(s.q);
  Vector<double, 18> y;
  y << x, arm.sensed_wrench(x);
  Vector<double, 6> u;
  {
    const AllocationCounter counter;
    u = law.step(y, with_force(r, 5.0));
    u = law.step(y, with_force(r, 5.0));
    y.tail<6>() = arm.sensed_wrench(x);
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_TRUE(law.in_force_control());  // 1 mm into a 20 kN/m table: 20 N
  EXPECT_TRUE(u.allFinite());
  static_assert(noexcept(law.step(y, with_force(r, 5.0))));
  static_assert(noexcept(arm.sensed_wrench(x)));

  const SerialArmPlant<6, float> armf(arm.model().cast<float>());
  HybridForceMotionGains<float, 6> gf;
  gf.stiffness.setConstant(100.0f);
  gf.force_ki = 10.0f;
  HybridForceMotion<float, 6, SerialArmPlant<6, float>> lawf(gf, 1e-3f, armf);
  Vector<float, 18> yf = Vector<float, 18>::Zero();
  yf.head<6>() = s.q.cast<float>();
  const Vector<float, 13> rf = Vector<float, 13>::Zero();
  EXPECT_TRUE(lawf.step(yf, rf).allFinite());
}

}  // namespace
