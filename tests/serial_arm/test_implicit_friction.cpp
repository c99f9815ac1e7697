// Joint friction integrated implicitly by Rk4 (ARK4(3)6L[2]SA) and SemiImplicitEuler
// (core/integrators.hpp) on SerialArmPlant and DrivenSerialArm: a maker's URDF damping on a
// light link (the xArm 7's wrist) stays stable at 1 ms where the explicit methods diverge,
// the energy never grows without input, a joint held by friction keeps its exact
// quasi-steady velocity, the results converge to CVODE's at the schemes' orders, and plants
// without friction keep the plain methods bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "arms.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_drive.hpp"
#include "rtmanip/models/serial_arm_seeds.hpp"
#include "rtmanip/solvers/cvode.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;

static_assert(SeparableFrictionPlant<SerialArmPlant<2>>);
static_assert(SeparableFrictionPlant<SerialArmPlant<7, float>>);
static_assert(SeparableFrictionPlant<DrivenSerialArm<3>>);
static_assert(SeparableFrictionPlant<DrivenSerialArm<6, float>>);

// The xArm 7's joint friction (tests/data/real_robots/xarm7/xarm7.urdf: joints 6 and 7
// <dynamics damping="2" friction="1"/>, Coulomb smoothed over 0.01 rad/s by the loader).
constexpr JointFriction<double> kXarmWristFriction{2.0, 1.0, 0.01};

// Two links in a vertical plane (axes along z, gravity along -y): a forearm of 1.3 kg and
// 0.0116 kg m^2 about its joint (the xArm's link 6 about joint 6) and a wrist of 0.17 kg and
// 1.4e-4 kg m^2 about its joint (link 7 about joint 7), both with the xArm's wrist friction:
// h D / M at rest (D = 2 + 1/0.01 = 102 N m s/rad) reaches 730 at h = 1 ms, against RK4's
// bound 2.785.
SerialArmModel<2> light_wrist_arm(const JointFriction<double>& f = kXarmWristFriction) {
  SerialArmSpec<2> s;
  s.joints[0].placement = Placement<double>::identity();
  s.joints[0].link = LinkInertia<double>{1.3, Eigen::Vector3d(0.05, 0.0, 0.0),
                                         Eigen::Vector3d(0.002, 0.008, 0.0083).asDiagonal()};
  s.joints[1].placement.p = Eigen::Vector3d(0.08, 0.0, 0.0);
  s.joints[1].link = LinkInertia<double>{0.17, Eigen::Vector3d(0.01, 0.0, 0.0),
                                         Eigen::Vector3d(9e-5, 1.2e-4, 1.23e-4).asDiagonal()};
  for (auto& j : s.joints) j.friction = f;
  s.gravity = Eigen::Vector3d(0.0, -9.81, 0.0);
  return checked(make_serial_arm_model(s));
}

/// The plant with its friction hidden from the integrators (not a SeparableFrictionPlant):
/// Rk4 and SemiImplicitEuler then take it explicitly, as before the implicit treatment.
template <class P>
struct ExplicitFriction : PlantTypes<typename P::Scalar, P::kStates, P::kInputs, P::kOutputs> {
  static constexpr int kDof = P::kDof;
  P plant;
  using Base = PlantTypes<typename P::Scalar, P::kStates, P::kInputs, P::kOutputs>;
  [[nodiscard]] typename Base::State derivative(typename Base::Scalar t,
                                                const typename Base::State& x,
                                                const typename Base::Input& u) const noexcept {
    return plant.derivative(t, x, u);
  }
  [[nodiscard]] typename Base::Output output(typename Base::Scalar t,
                                             const typename Base::State& x) const noexcept {
    return plant.output(t, x);
  }
};
static_assert(!SeparableFrictionPlant<ExplicitFriction<SerialArmPlant<2>>>);

template <class Method, class P>
typename P::State run(const P& p, typename P::State x, const typename P::Input& u, double h,
                      double duration) {
  const long n = std::lround(duration / h);
  for (long k = 0; k < n; ++k) x = Method::step(p, static_cast<double>(k) * h, x, u, h);
  return x;
}

Vector<double, 4> swinging_state() { return Vector<double, 4>(0.5, -0.3, 2.0, 5.0); }

TEST(ImplicitFriction, LightWristStaysStableAtOneMillisecond) {
  const SerialArmPlant<2> plant(light_wrist_arm());
  const Vector<double, 2> u = Vector<double, 2>::Zero();
  const Vector<double, 4> x0 = swinging_state();
  // Without input the arm falls under gravity and stops on its friction: every state stays
  // finite and no joint speeds up beyond its start, 5 rad/s (a stable scheme dissipates).
  for (const auto& [name, x] :
       {std::pair{"rk4", run<Rk4>(plant, x0, u, 1e-3, 2.0)},
        std::pair{"semi_implicit_euler", run<SemiImplicitEuler>(plant, x0, u, 1e-3, 2.0)}}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(x.allFinite());
    EXPECT_LT(x.tail<2>().cwiseAbs().maxCoeff(), 5.0);
  }
  // The explicit treatments of the same friction diverge (|1 - 730| > 1 per step).
  const ExplicitFriction<SerialArmPlant<2>> explicit_plant{{}, plant};
  for (const auto& x :
       {run<Rk4>(explicit_plant, x0, u, 1e-3, 0.05),
        run<SemiImplicitEuler>(explicit_plant, x0, u, 1e-3, 0.05),
        run<ExplicitEuler>(plant, x0, u, 1e-3, 0.05), run<Heun>(plant, x0, u, 1e-3, 0.05)}) {
    EXPECT_FALSE(x.allFinite() && x.cwiseAbs().maxCoeff() < 1e6);
  }
}

// E = T + V of the arm; without input dE/dt = -q'.tau_f(q') <= 0. Each step must not raise
// it beyond the round-off of its evaluation: E (|T| + |V| below 1 J here) is summed from
// some 100 products per pass, so 1e-13 J is some 400 ulps of 1 J.
template <class Method>
void check_energy_never_grows(const char* name) {
  SCOPED_TRACE(name);
  const SerialArmPlant<2> plant(light_wrist_arm());
  Vector<double, 4> x = swinging_state();
  double e = plant.energy(x), worst_rise = -1.0;
  const double e0 = e;
  for (long k = 0; k < 3000; ++k) {
    x = Method::step(plant, 1e-3 * static_cast<double>(k), x, Vector<double, 2>::Zero(), 1e-3);
    const double e_next = plant.energy(x);
    worst_rise = std::max(worst_rise, e_next - e);
    e = e_next;
  }
  const double t0 = plant.kinetic_energy(swinging_state().head<2>(), swinging_state().tail<2>());
  const double t_end = plant.kinetic_energy(x.head<2>(), x.tail<2>());
  std::printf(
      "%s: E %.6f -> %.6f J over 3 s (kinetic %.3e -> %.3e J), largest change in one "
      "step %+.3e J\n",
      name, e0, e, t0, t_end, worst_rise);
  EXPECT_LE(worst_rise, 1e-13);
  // It did dissipate: the arm came to rest on its friction (it creeps under gravity at
  // g / (D = 102 N m s/rad), some 1e-2 rad/s: kinetic energy below 1e-3 of the start's).
  EXPECT_LT(t_end, 1e-3 * t0);
  EXPECT_LT(e, e0 - 0.5 * t0);
}

TEST(ImplicitFriction, EnergyNeverGrowsWithoutInputRk4) { check_energy_never_grows<Rk4>("rk4"); }
TEST(ImplicitFriction, EnergyNeverGrowsWithoutInputSemiImplicitEuler) {
  check_energy_never_grows<SemiImplicitEuler>("semi_implicit_euler");
}

// One joint (the xArm's wrist: 1.4e-4 kg m^2, its friction) under a constant 0.5 N m: its
// velocity settles where tau_f(v) = b v + c tanh(v / w) = 0.5 (the root v* by bisection),
// with time constant M / D below 1e-6 s. Both schemes are stiffly accurate: with every stage
// at v* the stage equations hold (the explicit and implicit parts cancel), so v* is their
// fixed point and q then advances by exactly h v* per step; explicit methods at 1 ms cannot
// even represent it (h D / M = 730).
TEST(ImplicitFriction, AJointHeldByFrictionCreepsAtItsQuasiSteadyVelocity) {
  SerialArmSpec<1> s;
  s.joints[0].link = LinkInertia<double>{0.17, Eigen::Vector3d::Zero(),
                                         Eigen::Vector3d(1e-4, 1e-4, 1.4e-4).asDiagonal()};
  s.joints[0].friction = kXarmWristFriction;
  s.gravity.setZero();
  const SerialArmPlant<1> plant(checked(make_serial_arm_model(s)));
  const double tau = 0.5;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (lo + hi);
    (plant.friction(Vector<double, 1>(m))(0) > tau ? hi : lo) = m;
  }
  const double v_star = lo;
  const auto check = [&](auto method, const char* name) {
    SCOPED_TRACE(name);
    Vector<double, 2> x(0.0, 1.0);  // 1 rad/s: stopped on the friction within the first step
    const Vector<double, 1> u(tau);
    for (int k = 0; k < 200; ++k) x = decltype(method)::step(plant, 1e-3 * k, x, u, 1e-3);
    const Vector<double, 2> y = decltype(method)::step(plant, 0.2, x, u, 1e-3);
    EXPECT_NEAR(x(1), v_star, 1e-12 * v_star);
    EXPECT_NEAR(y(0) - x(0), 1e-3 * v_star, 1e-15);
  };
  check(Rk4{}, "rk4");
  check(SemiImplicitEuler{}, "semi_implicit_euler");
}

/// max |x - y| over the state.
template <class X>
double dist(const X& a, const X& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// Observed orders from step halving against CVODE (Adams, rtol 1e-13, atol 1e-15: a global
// error of 10..15 rtol, some 1.5e-12, tests/solvers/test_cvode.cpp, at least 20 times below
// the smallest error used). The error of a method of order p is C h^p (1 + O(h)), so
// log2(e(h) / e(h/2)) = p + O(h): each observed order is required within 0.3 of p (0.15 for
// order 1), the steps chosen where that O(h) term is a few percent.
// The friction there has a Coulomb width of 0.5 rad/s: the error expansion holds once the
// velocity crosses the Coulomb zone over many steps (h |q''| << width); at the loader's
// 0.01 rad/s that needs steps below 0.1 ms (the stiff cases above are checked for stability,
// energy and the exact quasi-steady velocity instead).
template <class Method, class P>
std::vector<double> errors_against_cvode(const P& plant, const typename P::State& x0,
                                         const typename P::Input& u, double duration,
                                         const std::vector<double>& steps) {
  solvers::CvodeOptions o;
  o.method = solvers::CvodeOptions::Method::adams;
  o.rtol = 1e-13;
  o.atol = 1e-15;
  o.max_steps = 1000000;
  const auto ref = solvers::integrate_open_loop(plant, x0, u, {0.0, duration}, o).back();
  std::vector<double> e;
  for (double h : steps) e.push_back(dist(run<Method>(plant, x0, u, h, duration), ref));
  return e;
}

void expect_orders(const std::vector<double>& e, double p, double band, const char* name) {
  std::printf("%s:", name);
  for (double x : e) std::printf(" %.3e", x);
  std::printf(" ->");
  for (std::size_t i = 0; i + 1 < e.size(); ++i) std::printf(" %.2f", std::log2(e[i] / e[i + 1]));
  std::printf("\n");
  for (std::size_t i = 0; i + 1 < e.size(); ++i)
    EXPECT_NEAR(std::log2(e[i] / e[i + 1]), p, band)
        << name << " between steps " << i << ", " << i + 1;
}

// The five-joint arm of arms.hpp (prismatic joints, armature) with viscous friction of
// 0.5..2.5 N m s/rad and 2 N m of Coulomb friction over 0.5 rad/s on every joint: h D / M
// up to 0.15 at 8 ms, the friction a large part of the dynamics at 4 rad/s and 10 N m.
SerialArmModel<5> moderately_damped_arm() {
  SerialArmSpec<5> s = mixed_arm().spec();
  for (std::size_t i = 0; i < 5; ++i)
    s.joints[i].friction = JointFriction<double>{0.5 + 0.5 * static_cast<double>(i), 2.0, 0.5};
  return checked(make_serial_arm_model(s));
}

TEST(ImplicitFriction, ConvergesToCvodeAtTheSchemesOrders) {
  const SerialArmPlant<5> plant(moderately_damped_arm());
  Random<5> rnd;
  Vector<double, 10> x0;
  x0 << rnd(1.0), rnd(4.0);
  const Vector<double, 5> u = rnd(10.0);
  expect_orders(errors_against_cvode<Rk4>(plant, x0, u, 1.0, {8e-3, 4e-3, 2e-3, 1e-3}), 4.0, 0.3,
                "rk4 (ARK4(3)6L[2]SA), h = 8, 4, 2, 1 ms");
  expect_orders(
      errors_against_cvode<SemiImplicitEuler>(plant, x0, u, 1.0, {2e-3, 1e-3, 5e-4, 2.5e-4}), 1.0,
      0.15, "semi_implicit_euler, h = 2, 1, 0.5, 0.25 ms");
}

TEST(ImplicitFriction, DrivenArmConvergesToCvodeAtFourthOrder) {
  // The seed 001 arm with 2 N m s/rad of joint damping and 2 N m of Coulomb friction over
  // 0.5 rad/s (as above) behind its drives, from rest under the holding voltage plus 30, -20,
  // 25 V: the currents (L / R = 3 ms) are integrated by the explicit part.
  ArmatureArmParams<double> p;
  p.payload = 1.0;
  SerialArmSpec<3> s = seed001_arm_spec(p);
  for (auto& j : s.joints) j.friction = JointFriction<double>{2.0, 2.0, 0.5};
  const DrivenSerialArm<3> arm(SerialArmModel<3>(s), seed001_drives(p));
  const Vector<double, 3> q0(0.2, 0.8, -0.4);
  const auto x0 = arm.holding_state(q0);
  const Vector<double, 3> u = arm.gravity(q0) + Vector<double, 3>(30.0, -20.0, 25.0);
  expect_orders(errors_against_cvode<Rk4>(arm, x0, u, 0.5, {2e-3, 1e-3, 5e-4, 2.5e-4}), 4.0, 0.3,
                "driven arm, rk4, h = 2, 1, 0.5, 0.25 ms");
}

/// RK4 as it was before the implicit treatment (the plain formula over derivative()).
template <class P>
typename P::State plain_rk4(const P& p, double t, const typename P::State& x,
                            const typename P::Input& u, double h) {
  using State = typename P::State;
  const double h2 = h / 2.0;
  const State k1 = p.derivative(t, x, u);
  const State k2 = p.derivative(t + h2, detail::stage_point(x, h2, k1), u);
  const State k3 = p.derivative(t + h2, detail::stage_point(x, h2, k2), u);
  const State k4 = p.derivative(t + h, detail::stage_point(x, h, k3), u);
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

TEST(ImplicitFriction, PlantsWithoutFrictionKeepThePlainMethodsBitForBit) {
  const SerialArmPlant<6> ur5(ur5_from_urdf());  // <dynamics damping="0" friction="0"/>
  ASSERT_FALSE(ur5.has_friction());
  Random<6> rnd;
  Vector<double, 12> x;
  x << rnd(1.0), rnd(2.0);
  const Vector<double, 6> u = rnd(5.0);
  for (int k = 0; k < 20; ++k) {
    const Vector<double, 12> a = Rk4::step(ur5, 1e-3 * k, x, u, 1e-3);
    EXPECT_EQ(a, plain_rk4(ur5, 1e-3 * k, x, u, 1e-3));
    const Vector<double, 12> d = ur5.derivative(0.0, x, u);
    Vector<double, 12> b;
    b.tail<6>() = x.tail<6>() + 1e-3 * d.tail<6>();
    b.head<6>() = x.head<6>() + 1e-3 * b.tail<6>();
    EXPECT_EQ(SemiImplicitEuler::step(ur5, 0.0, x, u, 1e-3), b);
    x = a;
  }
  // A driven arm without friction: plain RK4 on derivative(), currents included.
  const DrivenSerialArm<3> arm(seed001_arm(ArmatureArmParams<double>{}));
  ASSERT_FALSE(arm.has_friction());
  const auto z = arm.holding_state(Vector<double, 3>(0.1, 0.9, 0.2));
  const Vector<double, 3> v(1.0, -2.0, 3.0);
  EXPECT_EQ(Rk4::step(arm, 0.0, z, v, 1e-3), plain_rk4(arm, 0.0, z, v, 1e-3));
}

TEST(ImplicitFriction, FrictionSlopeIsTheDerivativeOfTheFriction) {
  // Central differences of tau_f (error O(d^2) tau_f''' = 2e-6 relative at d = 1e-5 w).
  const SerialArmModel<2> m = light_wrist_arm();
  for (double v : {-0.3, -0.012, -0.001, 0.0, 0.004, 0.01, 0.05, 2.0}) {
    const Vector<double, 2> qd(v, -0.5 * v);
    const double d = 1e-7;
    const Vector<double, 2> fd =
        (joint_friction(m, Vector<double, 2>(qd + Vector<double, 2>::Constant(d))) -
         joint_friction(m, Vector<double, 2>(qd - Vector<double, 2>::Constant(d)))) /
        (2 * d);
    EXPECT_LT((joint_friction_slope(m, qd) - fd).cwiseAbs().maxCoeff(), 1e-6 * 102.0) << v;
  }
  EXPECT_NEAR(joint_friction_slope(m, Vector<double, 2>::Zero())(0), 102.0, 1e-12);
}

TEST(ImplicitFriction, FloatStepsFollowDouble) {
  // float's eps 1.2e-7 over 200 steps of a contracting scheme: 1e-4 of the state's scale.
  const SerialArmModel<2> m = light_wrist_arm();
  const SerialArmPlant<2> pd(m);
  const SerialArmPlant<2, float> pf(m.cast<float>());
  const Vector<double, 4> x0 = swinging_state();
  const Vector<double, 2> u(0.3, 0.05);
  const auto xd = run<Rk4>(pd, x0, u, 1e-3, 0.2);
  Vector<float, 4> xf = x0.cast<float>();
  for (int k = 0; k < 200; ++k)
    xf = Rk4::step(pf, 1e-3f * static_cast<float>(k), xf, u.cast<float>(), 1e-3f);
  EXPECT_LT((xf.cast<double>() - xd).cwiseAbs().maxCoeff(),
            1e-4 * (1.0 + xd.cwiseAbs().maxCoeff()));
  const auto sd = run<SemiImplicitEuler>(pd, x0, u, 1e-3, 0.2);
  Vector<float, 4> sf = x0.cast<float>();
  for (int k = 0; k < 200; ++k) sf = SemiImplicitEuler::step(pf, 0.0f, sf, u.cast<float>(), 1e-3f);
  EXPECT_LT((sf.cast<double>() - sd).cwiseAbs().maxCoeff(),
            1e-4 * (1.0 + sd.cwiseAbs().maxCoeff()));
}

}  // namespace
