// Computed-torque control (include/rtmanip/control/computed_torque.hpp) on serial arms: one
// step against a hand computation, the law against an independent RNEA on the UR5, the
// faults, zero allocations, float, and the sampled closed loop converging to the designed
// continuous error dynamics at first order in the sample time.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "arms.hpp"
#include "rtmanip/control/computed_torque.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/reference.hpp"

namespace {

using namespace rtmanip;

// One revolute joint about z, the link's centre of mass at (l, 0, 0), gravity along -y:
// M = I_zz + m l^2 + armature, g(q) = m g l cos q, no Coriolis term with one joint.
constexpr double kM = 2.0, kL = 0.5, kIzz = 0.1, kArm = 0.05, kG = 9.81;

SerialArmModel<1> one_link() {
  SerialArmSpec<1, double> s;
  s.joints[0].link.mass = kM;
  s.joints[0].link.com = Eigen::Vector3d(kL, 0.0, 0.0);
  s.joints[0].link.inertia = Eigen::Vector3d(0.01, 0.09, kIzz).asDiagonal();
  s.joints[0].armature = kArm;
  s.gravity = Eigen::Vector3d(0.0, -kG, 0.0);
  const auto r = make_serial_arm_model(s);
  EXPECT_TRUE(r.ok) << r.error;
  return r.model;
}

TEST(ComputedTorque, OneStepMatchesTheHandComputation) {
  const SerialArmPlant<1> plant(one_link());
  ComputedTorqueGains<double, 1> g;
  g.kp << 100.0;
  g.kd << 20.0;
  ComputedTorqueController<double, 1, SerialArmPlant<1>> ctl(g, 1e-3, plant);
  const double q = 0.3, qd = 0.2, q_d = 0.7, qd_d = 0.5, qdd_d = 1.0;
  // u = (I_zz + m l^2 + armature) (q_d'' + kd (q_d' - q') + kp (q_d - q)) + m g l cos q
  const double expected = (kIzz + kM * kL * kL + kArm) * (qdd_d + 20.0 * (qd_d - qd) + 100.0 * (q_d - q)) +
                          kM * kG * kL * std::cos(q);
  const auto u = ctl.step(Vector<double, 2>(q, qd), Vector<double, 3>(q_d, qd_d, qdd_d));
  EXPECT_NEAR(u(0), expected, 1e-12 * std::abs(expected));
  EXPECT_EQ(ctl.faults().last, Fault::none);
}

TEST(ComputedTorque, LawIsTheInverseDynamicsOfTheCommandedAcceleration) {
  // On the UR5: M (q_d'' + Kd e' + Kp e) + b = rnea(q, q', q_d'' + Kd e' + Kp e).
  const auto arm = make_serial_arm_model<6>(reference::load_urdf(test::arm_file("ur5.urdf")));
  ASSERT_TRUE(arm.ok) << arm.error;
  const SerialArmPlant<6> plant(arm.model);
  ComputedTorqueGains<double, 6> g;
  g.kp = Vector<double, 6>(100, 120, 140, 160, 180, 200);
  g.kd = Vector<double, 6>(20, 22, 24, 26, 28, 30);
  ComputedTorqueController<double, 6, SerialArmPlant<6>> ctl(g, 1e-3, plant);
  test::Random<6> rnd;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector<double, 6> q = rnd(2.0), qd = rnd(1.0);
    Vector<double, 18> r;
    r << rnd(2.0), rnd(1.0), rnd(3.0);
    Vector<double, 12> y;
    y << q, qd;
    const Vector<double, 6> v = r.tail<6>() + g.kd.cwiseProduct(r.segment<6>(6) - qd) +
                                g.kp.cwiseProduct(r.head<6>() - q);
    SerialArmData<6> d;
    const Vector<double, 6> expected = rnea(arm.model, d, q, qd, v);
    const Vector<double, 6> u = ctl.step(y, r);
    EXPECT_LE((u - expected).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + expected.cwiseAbs().maxCoeff()));
  }
}

TEST(ComputedTorque, SaturatesAndHoldsOnBadInput) {
  const SerialArmPlant<1> plant(one_link());
  ComputedTorqueGains<double, 1> g;
  g.kp << 100.0;
  g.kd << 20.0;
  g.u_max << 5.0;
  ComputedTorqueController<double, 1, SerialArmPlant<1>> ctl(g, 1e-3, plant);
  const auto u = ctl.step(Vector<double, 2>(0.0, 0.0), Vector<double, 3>(1.0, 0.0, 0.0));
  EXPECT_EQ(u(0), 5.0);
  EXPECT_TRUE(any(ctl.faults().last & Fault::saturated));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ctl.step(Vector<double, 2>(nan, 0.0), Vector<double, 3>(1.0, 0.0, 0.0))(0), 5.0);
  EXPECT_TRUE(any(ctl.faults().last & Fault::non_finite_input));
  EXPECT_EQ(ctl.step(Vector<double, 2>(0.0, 0.0), Vector<double, 3>(0.0, 0.0, 0.0), 0.0)(0), 5.0);
  EXPECT_TRUE(any(ctl.faults().last & Fault::bad_sample_time));
  EXPECT_EQ(ctl.step(Vector<double, 2>(0.0, 0.0), Vector<double, 3>(0.0, 0.0, 0.0), nan)(0), 5.0);
  EXPECT_TRUE(any(ctl.faults().last & Fault::bad_sample_time));
  g.kp << -1.0;
  ComputedTorqueController<double, 1, SerialArmPlant<1>> bad(g, 1e-3, plant);
  EXPECT_FALSE(g.validate().ok);
  EXPECT_EQ(bad.step(Vector<double, 2>(0.0, 0.0), Vector<double, 3>(1.0, 0.0, 0.0))(0), 0.0);
  EXPECT_TRUE(any(bad.faults().last & Fault::invalid_parameters));
}

TEST(ComputedTorque, StepAllocatesNothingAndFloatCompiles) {
  const auto arm = make_serial_arm_model<7>(reference::load_urdf(test::arm_file("panda.urdf")));
  ASSERT_TRUE(arm.ok) << arm.error;
  const SerialArmPlant<7> plant(arm.model);
  ComputedTorqueGains<double, 7> g;
  g.kp.setConstant(100.0);
  g.kd.setConstant(20.0);
  ComputedTorqueController<double, 7, SerialArmPlant<7>> ctl(g, 1e-3, plant);
  Vector<double, 14> y = Vector<double, 14>::Constant(0.1);
  Vector<double, 21> r = Vector<double, 21>::Constant(0.2);
  double acc = 0.0;
  {
    const test::AllocationCounter guard;
    for (int k = 0; k < 10; ++k) acc += ctl.step(y, r)(0);
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(std::isfinite(acc));

  const SerialArmPlant<7, float> plant_f(arm.model.cast<float>());
  ComputedTorqueGains<float, 7> gf;
  gf.kp.setConstant(100.0f);
  gf.kd.setConstant(20.0f);
  ComputedTorqueController<float, 7, SerialArmPlant<7, float>> ctl_f(gf, 1e-3f, plant_f);
  const Vector<float, 7> uf = ctl_f.step(y.cast<float>(), r.cast<float>());
  const Vector<double, 7> ud = ctl.step(y, r);
  EXPECT_LE((uf.cast<double>() - ud).cwiseAbs().maxCoeff(), 1e-4 * ud.cwiseAbs().maxCoeff());
}

/// Largest |e(t) - e_c(t)| over [0, 1 s] for the UR5 under computed torque at sample time h,
/// e_c = e0 (1 + w t) exp(-w t) the designed continuous error (Kp = w^2, Kd = 2 w, exact
/// model, start at rest on a minimum-jerk reference that starts at rest).
double deviation_from_design(const SerialArmPlant<6>& plant, double h, double w,
                             const Vector<double, 6>& e0) {
  ComputedTorqueGains<double, 6> g;
  g.kp.setConstant(w * w);
  g.kd.setConstant(2.0 * w);
  ComputedTorqueController<double, 6, SerialArmPlant<6>> ctl(g, h, plant);
  ReferenceSpec<double, 6> spec;
  spec.shape = ReferenceShape::minimum_jerk;
  spec.from = Vector<double, 6>(0.0, -1.2, 1.0, -1.4, -1.57, 0.0);
  spec.to = Vector<double, 6>(0.8, -0.6, 0.5, -1.0, -1.0, 0.5);
  spec.duration = 0.8;
  const ReferenceSignal<double, 6> ref(spec);
  Vector<double, 12> x;
  x << spec.from - e0, Vector<double, 6>::Zero();
  const long n = std::lround(1.0 / h);
  double worst = 0.0;
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * h;
    const auto rv = ref.at(t);
    const Vector<double, 6> e = rv.value - x.head<6>();
    const Vector<double, 6> ec = e0 * (1.0 + w * t) * std::exp(-w * t);
    worst = std::max(worst, (e - ec).cwiseAbs().maxCoeff());
    Vector<double, 18> r;
    r << rv.value, rv.rate, rv.acceleration;
    const Vector<double, 6> u = ctl.step(x, r);
    advance<Rk4>(plant, t, x, u, h, 4);
  }
  return worst;
}

TEST(ComputedTorque, SampledTrackingConvergesToTheDesignAtFirstOrder) {
  // The zero-order hold makes the sampled loop deviate from the continuous design by O(h):
  // halving h halves the deviation, to within O(w h) (w h = 0.01 at h = 1 ms). RK4 with 4
  // substeps adds O(h^4) only.
  const auto arm = make_serial_arm_model<6>(reference::load_urdf(test::arm_file("ur5.urdf")));
  ASSERT_TRUE(arm.ok) << arm.error;
  const SerialArmPlant<6> plant(arm.model);
  const double w = 10.0;
  const Vector<double, 6> e0(0.05, -0.04, 0.03, 0.02, -0.02, 0.01);
  const double d1 = deviation_from_design(plant, 1e-3, w, e0);
  const double d2 = deviation_from_design(plant, 0.5e-3, w, e0);
  EXPECT_GT(d1, 0.0);
  EXPECT_NEAR(d1 / d2, 2.0, 2.0 * 10.0 * w * 1e-3);  // 2 (1 +- 10 w h)
  // and the deviation is of the order of w h |e0|
  EXPECT_LT(d1, 10.0 * w * 1e-3 * e0.cwiseAbs().maxCoeff());
}

}  // namespace
