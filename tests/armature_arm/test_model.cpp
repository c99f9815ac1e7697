// Physics of the 3-link arm with armature-controlled DC motors (seed 001). The checks that
// hold for any model of the arm (inertia, energy conservation, the holding state, the
// third-order terms, allocation, float) run on both models: the general serial arm the
// command line and the other seed 001 tests use (seed001_plant, models/serial_arm_seeds.hpp)
// and the closed-form ArmatureArm that is their oracle. The closed form's own parts (its
// analytic partials, Christoffel form, third-order state form, parameter scaling) are
// checked on it alone.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/models/serial_arm_seeds.hpp"
#include "rtmanip/solvers/cvode.hpp"

namespace {
using namespace rtmanip;
using Arm = ArmatureArm<double>;
using Arm3 = ArmatureArmThirdOrder<double>;
using Vec3 = Vector<double, 3>;
using Mat3 = SquareMatrix<double, 3>;
using State9 = Vector<double, 9>;  // [q, q', i] in both models

Vec3 random_q(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-3.1, 3.1);
  return Vec3(d(rng), d(rng), d(rng));
}

/// The two models of the seed 001 arm, for the typed tests.
struct ClosedForm {
  template <class S>
  using Arm = ArmatureArm<S>;
  template <class S>
  static Arm<S> make(const ArmatureArmParams<S>& p) {
    return Arm<S>(p);
  }
};
struct General {
  template <class S>
  using Arm = DrivenSerialArm<3, S>;
  template <class S>
  static Arm<S> make(const ArmatureArmParams<S>& p) {
    return seed001_plant(p);
  }
};
template <class M>
class Seed001ArmModel : public ::testing::Test {};
using Seed001Models = ::testing::Types<General, ClosedForm>;
TYPED_TEST_SUITE(Seed001ArmModel, Seed001Models);

solvers::CvodeOptions tight() {
  solvers::CvodeOptions o;
  o.rtol = 1e-12;
  o.atol = 1e-12;
  o.max_steps = 1000000;
  return o;
}

TYPED_TEST(Seed001ArmModel, InertiaIsSymmetricPositiveDefinite) {
  std::mt19937 rng(7);
  ArmatureArmParams<double> p;
  p.payload = 2.0;
  p.rotor_inertia.setZero();  // the link part alone must already be positive definite
  const auto dyn = TypeParam::make(p);
  for (int n = 0; n < 2000; ++n) {
    Vec3 q = random_q(rng);
    if (n % 10 == 0) q(2) = 0.0;  // stretched arm
    const Mat3 d = dyn.mass_matrix(q);
    EXPECT_LT((d - d.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    // Positive semi-definite always; D11 vanishes only with the tip on the waist axis
    // (r = 0) and the elbow on it too (c2 = 0), which a random draw does not hit.
    const Eigen::SelfAdjointEigenSolver<Mat3> es(d);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << q.transpose();
  }
}

TYPED_TEST(Seed001ArmModel, InertiaMatchesKineticEnergyOfPointMasses) {
  // Independent check of D(q): 1/2 sum m |v|^2 of the point masses from the elbow and tip
  // positions (written here: q2 the elevation of link 2, q3 that of link 3 relative to it)
  // differentiated numerically, against 1/2 q'^T D q' without the rotors.
  std::mt19937 rng(3);
  ArmatureArmParams<double> p;
  p.payload = 2.0;
  p.rotor_inertia.setZero();
  const auto dyn = TypeParam::make(p);
  for (int n = 0; n < 50; ++n) {
    const Vec3 q = random_q(rng), qd = random_q(rng);
    const double eps = 1e-6;
    const auto elbow = [&](const Vec3& qq) {
      const double r = p.link2_length * std::cos(qq(1));
      return Vec3(r * std::cos(qq(0)), r * std::sin(qq(0)), p.link2_length * std::sin(qq(1)));
    };
    const auto tip = [&](const Vec3& qq) {
      const double r = p.link3_length * std::cos(qq(1) + qq(2));
      return Vec3(elbow(qq) + Vec3(r * std::cos(qq(0)), r * std::sin(qq(0)),
                                   p.link3_length * std::sin(qq(1) + qq(2))));
    };
    const Vec3 v_tip = (tip(q + eps * qd) - tip(q - eps * qd)) / (2 * eps);
    const Vec3 v_elbow = (elbow(q + eps * qd) - elbow(q - eps * qd)) / (2 * eps);
    const double t_points =
        0.5 * p.mass2 * v_elbow.squaredNorm() + 0.5 * (p.mass3 + p.payload) * v_tip.squaredNorm();
    const double t_model = 0.5 * qd.dot(dyn.mass_matrix(q) * qd);
    EXPECT_NEAR(t_model, dyn.kinetic_energy(q, qd), 1e-12 * (1.0 + t_points));
    // Central differences of smooth trig functions: error ~ eps^2 * |q'|^3.
    EXPECT_NEAR(t_model, t_points, 1e-7 * (1.0 + t_points));
  }
}

TEST(ArmatureArmModel, PartialDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(11);
  const ArmatureArmDynamics<double> dyn(ArmatureArmParams<double>{});
  for (int n = 0; n < 100; ++n) {
    const Vec3 q = random_q(rng);
    const auto d = dyn.inertia_derivatives(q);
    const double eps = 1e-5;
    for (int k = 0; k < 3; ++k) {
      const Vec3 dq = eps * Vec3::Unit(k);
      const Mat3 fd = (dyn.mass_matrix(q + dq) - dyn.mass_matrix(q - dq)) / (2 * eps);
      EXPECT_LT((fd - d.dm[k]).cwiseAbs().maxCoeff(), 1e-8) << "k=" << k;
      const auto dp = dyn.inertia_derivatives(q + dq), dmn = dyn.inertia_derivatives(q - dq);
      for (int l = 0; l < 3; ++l) {
        const Mat3 fd2 = (dp.dm[l] - dmn.dm[l]) / (2 * eps);
        EXPECT_LT((fd2 - d.d2m[l][k]).cwiseAbs().maxCoeff(), 1e-8) << "l=" << l << " k=" << k;
      }
      const Vec3 gfd = (dyn.gravity_torque(q + dq) - dyn.gravity_torque(q - dq)) / (2 * eps);
      EXPECT_LT((gfd - dyn.gravity_jacobian(q).col(k)).cwiseAbs().maxCoeff(), 1e-8);
      // Gravity is the gradient of the potential energy.
      const double vfd = (dyn.potential_energy(q + dq) - dyn.potential_energy(q - dq)) / (2 * eps);
      EXPECT_NEAR(vfd, dyn.gravity_torque(q)(k), 1e-7);
    }
  }
}

TEST(ArmatureArmModel, MassMatrixRateMinusTwoCoriolisIsSkew) {
  std::mt19937 rng(5);
  ArmatureArmParams<double> p;
  p.payload = 2.0;
  const ArmatureArmDynamics<double> dyn(p);
  double worst = 0.0, scale = 0.0;
  for (int n = 0; n < 500; ++n) {
    const Vec3 q = random_q(rng), qd = random_q(rng);
    // M' along q' by central differences (independent of the analytic partials).
    const double eps = 1e-6;
    const Mat3 m_dot = (dyn.mass_matrix(q + eps * qd) - dyn.mass_matrix(q - eps * qd)) / (2 * eps);
    const Mat3 s = m_dot - 2.0 * dyn.coriolis_matrix(q, qd);
    worst = std::max(worst, (s + s.transpose()).cwiseAbs().maxCoeff());
    scale = std::max(scale, s.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(scale, 1.0);   // the matrix is not trivially zero
  EXPECT_LT(worst, 1e-7);  // finite-difference error of M'
}

// --- energy conservation under CVODE (rtol = atol = 1e-12, checked to 1e-9 relative) ---

// Relative drift of T + V (mechanical) or of T + V + 1/2 L i^2 (with_magnetic).
template <class A>
double relative_energy_drift(const A& arm, const State9& x0, double t_end, bool with_magnetic) {
  const auto energy = [&](const State9& x) {
    const double mech = arm.kinetic_energy(x.segment<3>(0), x.segment<3>(3)) +
                        arm.potential_energy(x.segment<3>(0));
    return with_magnetic ? mech + arm.magnetic_energy(x.segment<3>(6)) : mech;
  };
  std::vector<double> times;
  for (int k = 0; k <= 200; ++k) times.push_back(t_end * k / 200.0);
  const auto xs = solvers::integrate_open_loop(arm, x0, A::Input::Zero(), times, tight());
  const double e0 = energy(x0);
  double worst = 0.0, scale = std::abs(e0);
  for (const State9& x : xs) {
    worst = std::max(worst, std::abs(energy(x) - e0));
    scale = std::max(scale, arm.kinetic_energy(x.segment<3>(0), x.segment<3>(3)));
  }
  std::printf("relative energy drift over %.1f s: %.3g\n", t_end, worst / scale);
  return worst / scale;
}

TYPED_TEST(Seed001ArmModel, KineticEnergyConservedWithoutTorqueAndGravity) {
  ArmatureArmParams<double> p;
  // Motors exert no torque: the arm coasts (the back-EMF still drives the decoupled
  // current, so only the mechanical energy T is conserved).
  p.torque_constant.setZero();
  p.gravity = 0.0;
  p.payload = 2.0;
  const auto arm = TypeParam::make(p);
  State9 x0 = State9::Zero();
  x0.segment<3>(0) = Vec3(0.2, 0.7, -1.1);
  x0.segment<3>(3) = Vec3(1.5, -2.0, 3.0);
  const double drift = relative_energy_drift(arm, x0, 5.0, false);
  EXPECT_LT(drift, 1e-9);
}

TYPED_TEST(Seed001ArmModel, KineticPlusPotentialConservedWithGravity) {
  ArmatureArmParams<double> p;
  p.torque_constant.setZero();
  const auto arm = TypeParam::make(p);
  State9 x0 = State9::Zero();
  x0.segment<3>(0) = Vec3(0.0, 1.0, 0.1);
  x0.segment<3>(3) = Vec3(0.5, 0.0, -1.0);
  EXPECT_LT(relative_energy_drift(arm, x0, 5.0, false), 1e-9);
}

TYPED_TEST(Seed001ArmModel, ElectromechanicalEnergyConservedWithoutResistance) {
  // K_T = K_e (SI, ideal motor), R = 0, no damping, u = 0: the motor exchanges energy
  // between the inductance and the arm, and T + V + 1/2 L i^2 is conserved.
  ArmatureArmParams<double> p;
  p.resistance.setZero();
  const auto arm = TypeParam::make(p);
  State9 x0 = arm.holding_state(Vec3(0.0, 1.0, 0.1));
  x0.segment<3>(3) = Vec3(0.3, -0.2, 0.4);
  EXPECT_LT(relative_energy_drift(arm, x0, 1.0, true), 1e-9);
}

TYPED_TEST(Seed001ArmModel, EnergyDriftDetectsAMismatchedTorqueConstant) {
  // The same run with K_T != K_e creates energy: the check above is able to fail.
  ArmatureArmParams<double> p;
  p.resistance.setZero();
  p.torque_constant *= 1.01;
  const auto arm = TypeParam::make(p);
  State9 x0 = arm.holding_state(Vec3(0.0, 1.0, 0.1));
  x0.segment<3>(3) = Vec3(0.3, -0.2, 0.4);
  EXPECT_GT(relative_energy_drift(arm, x0, 1.0, true), 1e-6);
}

TYPED_TEST(Seed001ArmModel, HoldingStateIsAnEquilibrium) {
  ArmatureArmParams<double> p;
  p.payload = 2.0;
  const auto arm = TypeParam::make(p);
  const State9 x = arm.holding_state(Vec3(0.3, 1.0, 0.1));
  // u = R i holds the current; the arm does not move.
  const Vec3 u = p.resistance.cwiseProduct(x.segment<3>(6));
  EXPECT_LT(arm.derivative(0.0, x, u).cwiseAbs().maxCoeff(), 1e-12);
}

// --- the two state forms ---

TYPED_TEST(Seed001ArmModel, ThirdOrderTermsReproduceTheCurrentForm) {
  // At any state, q''' from the current form (d/dt of q'' along the flow, by central
  // differences in time) equals D3^-1 (u - P3).
  std::mt19937 rng(9);
  ArmatureArmParams<double> p;
  p.payload = 2.0;
  p.joint_damping = Vec3(0.5, 1.0, 0.2);
  const auto arm = TypeParam::make(p);
  for (int n = 0; n < 50; ++n) {
    State9 x;
    x.segment<3>(0) = random_q(rng);
    x.segment<3>(3) = random_q(rng);
    x.segment<3>(6) = 3.0 * random_q(rng);
    const Vec3 u = 10.0 * random_q(rng);
    const auto qdd = [&](const State9& s) {
      return arm.joint_acceleration(s.segment<3>(0), s.segment<3>(3), s.segment<3>(6));
    };
    const double dt = 1e-6;
    const State9 f = arm.derivative(0.0, x, u);
    const Vec3 jerk_fd = (qdd(x + dt * f) - qdd(x - dt * f)) / (2 * dt);
    const auto terms = arm.third_order_terms(x.segment<3>(0), x.segment<3>(3), qdd(x));
    const Vec3 jerk = terms.d.lu().solve(u - terms.p);
    EXPECT_LT((jerk - jerk_fd).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + jerk.cwiseAbs().maxCoeff()));
  }
}

TEST(ArmatureArmModel, TwoStateFormsGiveTheSameTrajectory) {
  ArmatureArmParams<double> p;
  p.payload = 2.0;
  const Arm arm(p);
  const Arm3 arm3(p);
  const Arm::State x0 = arm.holding_state(Vec3(0.0, 1.0, 0.1));
  const Arm3::State z0 = arm3.from_current_form(x0);
  // A voltage that accelerates every joint: holding voltage plus a few volts.
  const Vec3 u = p.resistance.cwiseProduct(x0.segment<3>(6)) + Vec3(3.0, -2.0, 2.5);
  std::vector<double> times;
  for (int k = 0; k <= 100; ++k) times.push_back(0.5 * k / 100.0);
  const auto xs = solvers::integrate_open_loop(arm, x0, u, times, tight());
  const auto zs = solvers::integrate_open_loop(arm3, z0, u, times, tight());
  double worst_q = 0.0, worst_qd = 0.0, travel = 0.0;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    worst_q = std::max(worst_q, (xs[k].segment<3>(0) - zs[k].segment<3>(0)).cwiseAbs().maxCoeff());
    worst_qd =
        std::max(worst_qd, (xs[k].segment<3>(3) - zs[k].segment<3>(3)).cwiseAbs().maxCoeff());
    travel = std::max(travel, (xs[k].segment<3>(0) - x0.segment<3>(0)).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(travel, 0.1);  // the arm really moves
  EXPECT_LT(worst_q, 1e-8);
  EXPECT_LT(worst_qd, 1e-8);
  // The current recovered from the third-order state matches the integrated current.
  const Arm3::Output y3 = arm3.output(0.0, zs.back());
  EXPECT_LT((y3.segment<3>(9) - xs.back().segment<3>(6)).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(ArmatureArmModel, ScaledParametersScaleEveryGroup) {
  const ArmatureArmParams<double> p;
  ParameterErrorSigns s;
  s.lengths = -1;
  s.torque_constant = 0;
  const auto e = scaled_parameters(p, 0.1, s);
  EXPECT_DOUBLE_EQ(e.mass2, 11.0);
  EXPECT_DOUBLE_EQ(e.link3_length, 0.45);
  EXPECT_DOUBLE_EQ(e.torque_constant(1), p.torque_constant(1));
  EXPECT_DOUBLE_EQ(e.resistance(2), 1.76);
  EXPECT_DOUBLE_EQ(e.gear_ratio(1), p.gear_ratio(1));
}

TYPED_TEST(Seed001ArmModel, DerivativeAndOutputDoNotAllocate) {
  const auto arm = TypeParam::make(ArmatureArmParams<double>{});
  using A = std::decay_t<decltype(arm)>;
  const typename A::State x = arm.holding_state(Vec3(0.1, 0.9, 0.2));
  const typename A::Input u(1.0, 2.0, 3.0);
  typename A::State acc = A::State::Zero();
  {
    test::AllocationCounter guard;
    acc += arm.derivative(0.0, x, u);
    acc.template head<3>() += arm.output(0.0, x).template head<3>();
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(acc.allFinite());
}

TEST(ArmatureArmModel, ThirdOrderFormDoesNotAllocate) {
  const Arm3 arm3{ArmatureArmParams<double>{}};
  const Arm::State x = Arm{ArmatureArmParams<double>{}}.holding_state(Vec3(0.1, 0.9, 0.2));
  const Arm::Input u(1.0, 2.0, 3.0);
  Arm::State acc = Arm::State::Zero();
  {
    test::AllocationCounter guard;
    acc += arm3.derivative(0.0, x, u);
    acc.head<3>() += arm3.output(0.0, x).head<3>();
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(acc.allFinite());
}

TYPED_TEST(Seed001ArmModel, FloatCompilesAndAgrees) {
  const auto armf = TypeParam::make(ArmatureArmParams<float>{});
  const auto arm = TypeParam::make(ArmatureArmParams<double>{});
  using A = std::decay_t<decltype(arm)>;
  const typename A::State x = arm.holding_state(Vec3(0.1, 0.9, 0.2));
  const typename A::Input u(1.0, 2.0, 3.0);
  const typename A::State dx = arm.derivative(0.0, x, u);
  const auto dxf = armf.derivative(0.0f, x.template cast<float>(), u.template cast<float>());
  // float has ~1e-7 relative precision; the current rate divides by L = 4.8 mH.
  EXPECT_LT((dxf.template cast<double>() - dx).cwiseAbs().maxCoeff(),
            1e-4 * dx.cwiseAbs().maxCoeff());
}

}  // namespace
