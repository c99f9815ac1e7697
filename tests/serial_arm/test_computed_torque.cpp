// Computed-torque control (include/rtmanip/control/computed_torque.hpp) on serial arms: one
// step against a hand computation, the law against an independent RNEA on the UR5, the
// faults, zero allocations, float, and the sampled closed loop converging to the designed
// continuous error dynamics at first order in the sample time; friction compensation: the
// held command's velocity change over a sample, the closed loop on an arm with friction
// against the same arm without (the floor), and gravity compensation with friction.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "arms.hpp"
#include "rtmanip/control/computed_torque.hpp"
#include "rtmanip/control/pid.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/reference.hpp"
#include "rtmanip/models/dh_arm.hpp"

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
  const double expected =
      (kIzz + kM * kL * kL + kArm) * (qdd_d + 20.0 * (qd_d - qd) + 100.0 * (q_d - q)) +
      kM * kG * kL * std::cos(q);
  const auto u = ctl.step(Vector<double, 2>(q, qd), Vector<double, 3>(q_d, qd_d, qdd_d));
  EXPECT_NEAR(u(0), expected, 1e-12 * std::abs(expected));
  EXPECT_EQ(ctl.faults().last, Fault::none);
}

TEST(ComputedTorque, LawIsTheInverseDynamicsOfTheCommandedAcceleration) {
  // On the UR5: M (q_d'' + Kd e' + Kp e) + b = rnea(q, q', q_d'' + Kd e' + Kp e).
  const auto arm = make_serial_arm_model<6>(io::load_urdf(test::arm_file("ur5.urdf")));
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
    const Vector<double, 6> v =
        r.tail<6>() + g.kd.cwiseProduct(r.segment<6>(6) - qd) + g.kp.cwiseProduct(r.head<6>() - q);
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
  const auto arm = make_serial_arm_model<7>(io::load_urdf(test::arm_file("panda.urdf")));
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
  const auto arm = make_serial_arm_model<6>(io::load_urdf(test::arm_file("ur5.urdf")));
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

// ---- friction compensation ---------------------------------------------------------------

TEST(ComputedTorque, HeldFrictionFractionRunsFromHalfToOne) {
  // psi(x) = 1 / (1 - e^-x) - 1 / x: 1/2 + x/12 - x^3/720 near 0, 1 - 1/x far out, increasing.
  EXPECT_EQ(held_friction_fraction(0.0), 0.5);
  EXPECT_NEAR(held_friction_fraction(1e-3), 0.5 + 1e-3 / 12.0 - 1e-9 / 720.0, 1e-15);
  EXPECT_NEAR(held_friction_fraction(1e6), 1.0 - 1e-6, 1e-15);
  // the series below 0.1 and the closed form above meet (truncation x^7 / 1209600 = 8e-14)
  const double below = held_friction_fraction(std::nextafter(0.1, 0.0));
  const double above = held_friction_fraction(0.1);
  EXPECT_NEAR(below, above, 1e-13);
  EXPECT_NEAR(above, 1.0 / -std::expm1(-0.1) - 10.0, 1e-15);
  double last = 0.0;
  for (double x = 1e-4; x < 1e5; x *= 1.5) {
    const double p = held_friction_fraction(x);
    EXPECT_GT(p, last);
    last = p;
  }
  EXPECT_NEAR(held_friction_fraction(1.0f), 1.0 / -std::expm1(-1.0) - 1.0, 1e-6);
}

// One joint without gravity and viscous friction b only (tau_f linear, so the law's
// linearisation is exact): under the held command u the joint obeys M s' = u - b (q' + s),
// s(t) = (u - b q') / b (1 - e^(-b t / M)), closed form. With compensation s(h) is the velocity
// change h v the design asks for, for any x = b h / M (round-off: 1e-12 of h |v|).
TEST(ComputedTorque, FrictionCompensationRealisesTheVelocityChangeOfTheSample) {
  for (double b : {1e-3, 0.1, 2.0, 50.0, 1e3}) {
    SerialArmSpec<1> s;
    s.joints[0].link = LinkInertia<double>{0.5, Eigen::Vector3d::Zero(),
                                           Eigen::Vector3d(0.01, 0.01, 0.02).asDiagonal()};
    s.joints[0].friction = JointFriction<double>{b, 0.0, 0.01};
    s.gravity.setZero();
    const SerialArmPlant<1> plant(test::checked(make_serial_arm_model(s)));
    const double m = plant.mass_matrix(Vector<double, 1>::Zero())(0, 0), h = 1e-3;
    ComputedTorqueGains<double, 1> g;
    g.kp << 400.0;
    g.kd << 40.0;
    for (bool compensate : {true, false}) {
      g.friction_compensation = compensate;
      ComputedTorqueController<double, 1, SerialArmPlant<1>> ctl(g, h, plant);
      const double q = 0.1, qd = 0.3;
      const Vector<double, 3> r(0.12, 0.25, 1.5);
      const double v = r(2) + 40.0 * (r(1) - qd) + 400.0 * (r(0) - q);
      const double u = ctl.step(Vector<double, 2>(q, qd), r)(0);
      const double x = b * h / m;
      const double s_h = (u - b * qd) / b * -std::expm1(-x);
      if (compensate)
        EXPECT_NEAR(s_h, h * v, 1e-12 * h * std::abs(v)) << "b h / M = " << x;
      else  // u = M v misses by q' (1 - e^-x) + h v (1 - (1 - e^-x) / x): 0.2 % at x = 5e-5
        EXPECT_GT(std::abs(s_h - h * v), 1e-3 * h * std::abs(v)) << "b h / M = " << x;
    }
  }
}

// The UR5 without gravity (g = 0: the floor is the zero-order hold's alone), with its
// scenario's armature and friction 1 N m s/rad + 0.5 N m over 0.05 rad/s on every joint, a
// 0.1 rad minimum-jerk move of every joint in 2 s, then 1 s at rest, Kp = 400, Kd = 40.
// The floor: on the exact frictionless model the held command leaves the error equation
// e'' + Kd e' + Kp e = h q_d''' / 2 + O(h^2) (the zero-order hold delays the acceleration by
// h/2); its poles are a double -20, whose impulse response is positive with integral 1 / Kp,
// so max|e| <= h max|q_d'''| / (2 Kp) = 1e-3 * (60 * 0.1 / 8) / 800 = 9.4e-7 rad (to O(w h),
// 2 %). With the friction compensated the loop stays on that floor to second order in h:
// psi's 1/2 and x/12 cancel the friction's change over the sample to first and second order
// in h D / M, what is left (the tanh's curvature over a sample) is O(h^2), so the distance
// from the floor falls by 4 per halving of h (observed order 2, within 0.3: p + O(h)).
// Without compensation the friction at the peak rate (0.094 rad/s), b q' + c tanh(q'/w) =
// 0.57 N m, leaves about 0.57 / (M_66 = 0.153) / 400 = 9.3e-3 rad on the wrist.
struct FrictionRuns {
  double floor = 0.0, compensated = 0.0, uncompensated = 0.0, settled = 0.0;
};

FrictionRuns friction_runs(double h) {
  io::UrdfOptions uo;
  uo.gravity.setZero();
  const auto loaded = make_serial_arm_model<6>(io::load_urdf(test::arm_file("ur5.urdf"), uo));
  EXPECT_TRUE(loaded.ok) << loaded.error;
  const SerialArmModel<6> bare =
      loaded.model.with_armature(Vector<double, 6>(0.714, 0.714, 0.714, 0.153, 0.153, 0.153));
  SerialArmSpec<6> s = bare.spec();
  for (auto& j : s.joints) j.friction = JointFriction<double>{1.0, 0.5, 0.05};
  const SerialArmPlant<6> frictionless(bare);
  const SerialArmPlant<6> with_friction(test::checked(make_serial_arm_model(s)));
  ReferenceSpec<double, 6> spec;
  spec.shape = ReferenceShape::minimum_jerk;
  spec.from << 0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966,
      -1.5707963267948966, 0.0;
  spec.to = spec.from + 0.1 * Vector<double, 6>(1, -1, 1, -1, 1, 1);
  spec.duration = 2.0;
  const ReferenceSignal<double, 6> ref(spec);
  const auto run = [&](const SerialArmPlant<6>& plant, bool compensate, double* settled) {
    ComputedTorqueGains<double, 6> g;
    g.kp.setConstant(400.0);
    g.kd.setConstant(40.0);
    g.friction_compensation = compensate;
    ComputedTorqueController<double, 6, SerialArmPlant<6>> ctl(g, h, plant);
    Vector<double, 12> x;
    x << spec.from, Vector<double, 6>::Zero();
    const long n = std::lround(3.0 / h);
    double worst = 0.0;
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * h;
      const auto rv = ref.at(t);
      const double e = (rv.value - x.head<6>()).cwiseAbs().maxCoeff();
      worst = std::max(worst, e);
      if (settled != nullptr) *settled = e;
      Vector<double, 18> r;
      r << rv.value, rv.rate, rv.acceleration;
      const Vector<double, 6> u = ctl.step(x, r);
      if (k < n) advance<Rk4>(plant, t, x, u, h, 4);
    }
    return worst;
  };
  FrictionRuns out;
  out.floor = run(frictionless, true, nullptr);
  out.compensated = run(with_friction, true, &out.settled);
  out.uncompensated = run(with_friction, false, nullptr);
  return out;
}

TEST(ComputedTorque, FrictionCompensatedTrackingStaysOnTheFrictionlessFloor) {
  const FrictionRuns a = friction_runs(2e-3), b = friction_runs(1e-3), c = friction_runs(5e-4);
  std::printf(
      "h = 2, 1, 0.5 ms: floor %.4e %.4e %.4e, compensated %.4e %.4e %.4e, "
      "uncompensated %.3e rad\n",
      a.floor, b.floor, c.floor, a.compensated, b.compensated, c.compensated, b.uncompensated);
  EXPECT_LE(b.floor, 1.02 * 9.4e-7);
  EXPECT_LE(b.compensated, 1e-6);
  EXPECT_LT(b.settled, 1e-12);  // 1 s at rest: (1 + 20 t) e^(-20 t) = 4e-8 of the error
  const double o1 = std::log2((a.compensated - a.floor) / (b.compensated - b.floor));
  const double o2 = std::log2((b.compensated - b.floor) / (c.compensated - c.floor));
  std::printf("distance from the floor: order %.2f %.2f\n", o1, o2);
  EXPECT_NEAR(o1, 2.0, 0.3);
  EXPECT_NEAR(o2, 2.0, 0.3);
  EXPECT_GT(b.uncompensated, 1e-3);  // a tenth of the 9.3e-3 rad estimated above
}

TEST(GravityCompensation, AddsTheModelsFrictionAtTheMeasuredRate) {
  SerialArmSpec<1> s;
  s.joints[0].link = LinkInertia<double>{2.0, Eigen::Vector3d(0.5, 0.0, 0.0),
                                         Eigen::Vector3d(0.01, 0.09, 0.1).asDiagonal()};
  s.joints[0].friction = JointFriction<double>{0.7, 0.3, 0.02};
  s.gravity = Eigen::Vector3d(0.0, -9.81, 0.0);
  const SerialArmPlant<1> plant(test::checked(make_serial_arm_model(s)));
  const Vector<double, 1> q(0.4), qd(-0.05);
  const double g = 2.0 * 9.81 * 0.5 * std::cos(0.4);
  const double f = 0.7 * -0.05 + 0.3 * std::tanh(-0.05 / 0.02);
  EXPECT_NEAR((GravityCompensation<SerialArmPlant<1>>{plant}(q, qd))(0), g + f, 1e-12);
  EXPECT_NEAR((GravityCompensation<SerialArmPlant<1>>{plant, false}(q, qd))(0), g, 1e-12);
  // A model without a friction of its own (DhArm): the gravity torque alone.
  const DhArm<3, double> dh(paper_three_link_params<double>());
  const Vector<double, 3> q3(0.1, 0.2, 0.3);
  EXPECT_EQ((GravityCompensation<DhArm<3, double>>{dh}(q3, Vector<double, 3>(1.0, 1.0, 1.0))),
            dh.gravity(q3));
}

}  // namespace
