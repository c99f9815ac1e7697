// The drive layer (seed 001's armature-controlled DC motors on any serial arm): the seed 001
// arm built as a point-mass serial arm reproduces ArmatureArm's derivative and output, the
// third-order terms and the feedback-linearising law of FeedbackLinearizationController, and
// the Table 1 closed loop (closed form = test oracle); the dual-number rate of M q'' + h
// against finite differences on a six-joint arm with friction; energy balance of the drives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "arms.hpp"
#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/core/dual.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/models/serial_arm_seeds.hpp"
#include "rtmanip/solvers/cvode.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;
using Vec3 = Eigen::Vector3d;
using ClosedArm = ArmatureArm<double>;
using ClosedModel = ArmatureArmDynamics<double>;
using GenArm = DrivenSerialArm<3>;
using GenModel = DrivenSerialArmDynamics<3>;

static_assert(ThirdOrderManipulatorModel<GenModel>);
static_assert(ThirdOrderManipulatorModel<DrivenSerialArmDynamics<7, float>>);
static_assert(Plant<GenArm>);

/// max |a - b| relative to the largest entry of b (and at least 1e-300).
template <class A, class B>
double rel(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

TEST(Dual, DerivativesOfElementaryFunctions) {
  const Dual<double> x(0.7, 1.0);
  const auto f = sin(x) * cos(x) + tanh(x) * x / (Dual<double>(2.0) + x) + exp(x) - sqrt(x);
  const double v = 0.7;
  const double df = std::cos(2 * v) + (1 - std::tanh(v) * std::tanh(v)) * v / (2 + v) +
                    std::tanh(v) * 2 / ((2 + v) * (2 + v)) + std::exp(v) - 0.5 / std::sqrt(v);
  EXPECT_NEAR(f.b, df, 1e-15);
}

ArmatureArmParams<double> params_with(double payload, double damping) {
  ArmatureArmParams<double> p;
  p.payload = payload;
  p.joint_damping = Vec3(damping, 0.5 * damping, 0.25 * damping);
  return p;
}

// Tolerance 1e-9 relative to the largest entry of each vector: the two models differ only by
// round-off (closed-form Christoffel symbols vs RNEA), ~1e-14 of the entries.
TEST(DrivenSerialArm, Seed001ReproducesArmatureArmDerivativeAndOutput) {
  for (double payload : {0.0, 2.0}) {
    for (double damping : {0.0, 3.0}) {
      const auto p = params_with(payload, damping);
      const ClosedArm closed(p);
      const GenArm general(seed001_arm(p));
      Random<9> rnd;
      Random<3> rnd3;
      for (int k = 0; k < 50; ++k) {
        const Vector<double, 9> x = rnd(3.0);
        const Vec3 u = rnd3(40.0);
        EXPECT_LT(rel(general.derivative(0.0, x, u), closed.derivative(0.0, x, u)), 1e-9);
        EXPECT_LT(rel(general.output(0.0, x), closed.output(0.0, x)), 1e-9);
        EXPECT_NEAR(general.total_energy(x), closed.total_energy(x),
                    1e-9 * std::abs(closed.total_energy(x)));
        const Vec3 q = x.head<3>(), qd = x.segment<3>(3), qdd = x.tail<3>();
        EXPECT_LT(rel(general.mass_matrix(q), closed.mass_matrix(q)), 1e-9);
        EXPECT_LT(rel(general.bias_torque(q, qd), closed.bias_torque(q, qd)), 1e-9);
        EXPECT_LT(rel(general.armature_current(q, qd, qdd), closed.armature_current(q, qd, qdd)),
                  1e-9);
        const auto tg = general.third_order_terms(q, qd, qdd);
        const auto tc = closed.third_order_terms(q, qd, qdd);
        EXPECT_LT(rel(tg.d, tc.d), 1e-9);
        EXPECT_LT(rel(tg.p, tc.p), 1e-9);
      }
      const Vec3 q0(0.0, 1.0, 0.1);
      EXPECT_LT(rel(general.holding_state(q0), closed.holding_state(q0)), 1e-9);
    }
  }
}

TEST(DrivenSerialArm, PerturbedEstimateIsTheArmOfThePerturbedParameters) {
  // The estimate the controller entry builds (perturbed) against the seed 001 arm built from
  // parameters perturbed by hand: by groups (seed 001's patterns) and parameter by parameter
  // (to round-off: (m3 + payload)(1 + e) against m3 (1 + e) + payload (1 + e)) (joint 2's
  // link is m2 at l2, joint 3's m3 + payload at l3, joint 1's link massless with nothing to
  // scale).
  const auto p = params_with(2.0, 1.0);
  const GenModel truth = seed001_arm(p);
  Random<9> rnd;
  const ParameterErrorSigns signs{-1, 1, 0, -1, 1, -1, 1};
  const GenModel by_group = truth.perturbed(0.07, signs);
  const GenModel by_hand_group = seed001_arm(scaled_parameters(p, 0.07, signs));
  DriveArmErrors<3> e;
  e.mass << 0.3, -0.04, 0.06;
  e.length << -0.2, 0.03, -0.05;
  e.resistance << 0.01, -0.02, 0.09;
  e.inductance << -0.08, 0.04, 0.02;
  e.back_emf << 0.05, -0.06, 0.01;
  e.torque_constant << -0.03, 0.07, -0.01;
  e.rotor_inertia << 0.02, -0.09, 0.04;
  ASSERT_TRUE(e.valid());
  ArmatureArmParams<double> q = p;
  q.mass2 *= 1 + e.mass(1);
  q.mass3 *= 1 + e.mass(2);
  q.payload *= 1 + e.mass(2);
  q.link2_length *= 1 + e.length(1);
  q.link3_length *= 1 + e.length(2);
  q.resistance = q.resistance.cwiseProduct(Vec3::Ones() + e.resistance);
  q.inductance = q.inductance.cwiseProduct(Vec3::Ones() + e.inductance);
  q.back_emf = q.back_emf.cwiseProduct(Vec3::Ones() + e.back_emf);
  q.torque_constant = q.torque_constant.cwiseProduct(Vec3::Ones() + e.torque_constant);
  q.rotor_inertia = q.rotor_inertia.cwiseProduct(Vec3::Ones() + e.rotor_inertia);
  const GenModel by_joint = truth.perturbed(e);
  const GenModel by_hand_joint = seed001_arm(q);
  double moved = 0.0;
  for (int k = 0; k < 30; ++k) {
    const Vector<double, 9> x = rnd(2.0);
    const Vec3 qq = x.head<3>(), qd = x.segment<3>(3), qdd = x.tail<3>();
    const auto a = by_group.third_order_terms(qq, qd, qdd),
               b = by_hand_group.third_order_terms(qq, qd, qdd);
    EXPECT_LT(rel(a.d, b.d), 1e-14);
    EXPECT_LT(rel(a.p, b.p), 1e-14);
    const auto c = by_joint.third_order_terms(qq, qd, qdd),
               d = by_hand_joint.third_order_terms(qq, qd, qdd);
    EXPECT_LT(rel(c.d, d.d), 1e-14);
    EXPECT_LT(rel(c.p, d.p), 1e-14);
    moved = std::max(moved, rel(c.p, truth.third_order_terms(qq, qd, qdd).p));
  }
  EXPECT_GT(moved, 1e-3);  // the errors do change the model
  DriveArmErrors<3> bad = e;
  bad.length(0) = -1.0;
  EXPECT_FALSE(bad.valid());
}

TEST(DrivenSerialArm, Seed001FeedbackLinearizationLawMatches) {
  using CtlClosed = FeedbackLinearizationController<ClosedModel>;
  using CtlGen = FeedbackLinearizationController<GenModel>;
  const BlendedRampTrajectory<double, 3> traj{Vec3(0.0, 1.0, 0.1), Vec3(1.2, -0.5, 1.6), 2.0};
  for (double delta : {0.0, 0.05, 0.10}) {
    for (AccelerationSource src :
         {AccelerationSource::measured, AccelerationSource::from_current}) {
      const auto p = params_with(2.0, 1.0);
      const auto est = scaled_parameters(p, delta, ParameterErrorSigns{-1, -1, -1, -1, -1, -1, -1});
      CtlClosed a(ClosedModel(est), FeedbackLinearizationGains<double, 3>{}, 0.01, src);
      CtlGen b(seed001_arm(est), FeedbackLinearizationGains<double, 3>{}, 0.01, src);
      const ClosedArm plant(p);
      Random<9> rnd;
      for (int k = 0; k < 50; ++k) {
        const Vector<double, 9> x = rnd(2.0);
        const auto y = plant.output(0.0, x);
        const auto r = traj(0.04 * k);
        const Vec3 ua = a.step(y, r), ub = b.step(y, r);
        EXPECT_LT(rel(ub, ua), 1e-9) << "delta " << delta;
      }
    }
  }
}

TEST(DrivenSerialArm, PerturbedEstimateIsTheSeed001EstimatedModel) {
  // DrivenSerialArmDynamics::perturbed (the general estimate) of the seed 001 arm against the
  // arm built from the closed form's estimated parameters (scaled_parameters): the same
  // third-order terms, for each parameter group alone and all together.
  const auto p = params_with(2.0, 1.0);
  const ParameterErrorSigns cases[] = {{-1, 0, 0, 0, 0, 0, 0}, {0, 1, 0, 0, 0, 0, 0},
                                       {0, 0, -1, 0, 0, 0, 0}, {0, 0, 0, 1, 0, 0, 0},
                                       {0, 0, 0, 0, -1, 0, 0}, {0, 0, 0, 0, 0, 1, 0},
                                       {0, 0, 0, 0, 0, 0, -1}, {-1, -1, -1, -1, -1, -1, -1}};
  Random<3> rnd;
  for (const ParameterErrorSigns& signs : cases) {
    const GenModel perturbed = seed001_arm(p).perturbed(0.05, signs);
    const GenModel expected = seed001_arm(scaled_parameters(p, 0.05, signs));
    for (int k = 0; k < 10; ++k) {
      const Vec3 q = rnd(1.5), qd = rnd(1.0), qdd = rnd(2.0);
      const auto a = perturbed.third_order_terms(q, qd, qdd),
                 b = expected.third_order_terms(q, qd, qdd);
      EXPECT_LT(rel(a.d, b.d), 1e-12);
      EXPECT_LT(rel(a.p, b.p), 1e-12);
    }
  }
}

// ---- Table 1 of seed 001 on both models ---------------------------------------------------

struct Summary {
  Vec3 max_abs_error = Vec3::Zero();
  Vec3 error_at_end = Vec3::Zero();
  bool finite = true;
};

/// The analog law (AnalogFeedbackLoop) under CVODE (BDF, rtol 1e-10, atol 1e-12), 2 s,
/// recorded every 10 ms: the paper's Table 1 run (tests/armature_arm/arm_runs.hpp).
template <class PlantT, class ModelT>
Summary run_table1(const PlantT& plant, const ModelT& estimate, const typename PlantT::State& x0) {
  using Traj = BlendedRampTrajectory<double, 3>;
  using Ctl = FeedbackLinearizationController<ModelT>;
  using Loop = AnalogFeedbackLoop<PlantT, Ctl, Traj>;
  const Traj traj{Vec3(0.0, 1.0, 0.1), Vec3(1.2, -0.5, 1.6), 2.0};
  const Ctl ctl(estimate, FeedbackLinearizationGains<double, 3>{}, 0.01);
  const Loop loop(plant, ctl, traj);
  solvers::CvodeOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  o.max_steps = 1000000;
  ZeroCommand<double, 3, Traj::Reference> none;
  RecordingSink<Loop, Traj::Reference> sink(202);
  simulate(loop, none, traj, solvers::CvodeAdvancer<Loop>(o), 0.01, x0, sample_count(2.0, 0.01),
           sink);
  Summary s;
  for (std::size_t k = 0; k < sink.size(); ++k) {
    const Vec3 e = sink.r()[k].template head<3>() - sink.x()[k].template head<3>();
    s.finite = s.finite && e.allFinite();
    s.max_abs_error = s.max_abs_error.cwiseMax(e.cwiseAbs());
    s.error_at_end = e;
  }
  return s;
}

TEST(DrivenSerialArm, Seed001Table1ClosedLoopMatchesClosedForm) {
  // Table 1: 5 % and 10 % parameter error (signs all -1), 0 and 2 kg payload, analog law.
  // Both loops are integrated by CVODE at rtol 1e-10; the models agree to round-off, so the
  // runs differ by the integration error, below the 1e-6 rad of the exact-model tracking
  // test of tests/armature_arm/test_controller.cpp.
  constexpr double kDeg = 180.0 / std::numbers::pi;
  for (double delta : {0.05, 0.10}) {
    for (double payload : {0.0, 2.0}) {
      ArmatureArmParams<double> p;
      p.payload = payload;
      const auto est = scaled_parameters(p, delta, ParameterErrorSigns{-1, -1, -1, -1, -1, -1, -1});
      const ClosedArm closed(p);
      const GenArm general(seed001_arm(p));
      const Vec3 qi(0.0, 1.0, 0.1);
      const Summary a = run_table1(closed, ClosedModel(est), closed.holding_state(qi));
      const Summary b = run_table1(general, seed001_arm(est), general.holding_state(qi));
      ASSERT_TRUE(a.finite && b.finite);
      std::printf(
          "delta %.2f payload %.0f kg: max |e| closed form (%.4f %.4f %.4f) deg, serial arm "
          "(%.4f %.4f %.4f) deg; e(2 s) (%.4f %.4f %.4f) / (%.4f %.4f %.4f) deg; "
          "differences %.1e, %.1e rad\n",
          delta, payload, a.max_abs_error(0) * kDeg, a.max_abs_error(1) * kDeg,
          a.max_abs_error(2) * kDeg, b.max_abs_error(0) * kDeg, b.max_abs_error(1) * kDeg,
          b.max_abs_error(2) * kDeg, a.error_at_end(0) * kDeg, a.error_at_end(1) * kDeg,
          a.error_at_end(2) * kDeg, b.error_at_end(0) * kDeg, b.error_at_end(1) * kDeg,
          b.error_at_end(2) * kDeg, (a.max_abs_error - b.max_abs_error).cwiseAbs().maxCoeff(),
          (a.error_at_end - b.error_at_end).cwiseAbs().maxCoeff());
      EXPECT_LT((a.max_abs_error - b.max_abs_error).cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LT((a.error_at_end - b.error_at_end).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

// ---- a six-joint arm with drives and friction ------------------------------------------------

SerialArmDrives<6> ur5_drives() {
  SerialArmDrives<6> d;
  d.gear_ratio << 100, 100, 100, 80, 80, 80;
  d.rotor_inertia << 3e-5, 3e-5, 3e-5, 1e-5, 1e-5, 1e-5;
  d.torque_constant << 0.13, 0.13, 0.13, 0.09, 0.09, 0.09;
  d.back_emf = d.torque_constant;
  d.resistance << 0.3, 0.3, 0.3, 0.8, 0.8, 0.8;
  d.inductance << 3e-4, 3e-4, 3e-4, 5e-4, 5e-4, 5e-4;
  return d;
}

SerialArmModel<6> ur5_with_friction() {
  SerialArmSpec<6> s = ur5_from_dh().spec();
  for (std::size_t i = 0; i < 6; ++i)
    s.joints[i].friction = JointFriction<double>{0.5 + 0.1 * static_cast<double>(i), 1.5, 0.05};
  return checked(make_serial_arm_model(s));
}

TEST(DrivenSerialArm, TorqueRateIsTheTimeDerivativeOfMqddPlusH) {
  // d/dt (M q'' + h) at fixed q'' = (d tau/dq) q' + (d tau/dq') q'' from one dual RNEA pass,
  // against central differences in time along (q', q'') (step 1e-6: error ~1e-9 of tau).
  const DrivenSerialArmDynamics<6> dyn(ur5_with_friction(), ur5_drives());
  Random<6> rnd;
  for (int k = 0; k < 20; ++k) {
    const Vector<double, 6> q = rnd(2.0), qd = rnd(1.5), qdd = rnd(4.0);
    Vector<double, 6> tau, rate;
    dyn.torque_and_rate(q, qd, qdd, tau, rate);
    const auto tau_at = [&](double t) {
      SerialArmData<6> d;
      const Vector<double, 6> qt = q + t * qd, qdt = qd + t * qdd;
      return Vector<double, 6>(rnea(dyn.model(), d, qt, qdt, qdd) +
                               joint_friction(dyn.model(), qdt));
    };
    const double h = 1e-6;
    const Vector<double, 6> fd = (tau_at(h) - tau_at(-h)) / (2 * h);
    EXPECT_LT(rel(tau, tau_at(0.0)), 1e-14);
    EXPECT_LT((rate - fd).cwiseAbs().maxCoeff(), 1e-7 * (1.0 + fd.cwiseAbs().maxCoeff()));
    // The third-order form: D3 q''' + P3 is the voltage whose current rate keeps q'''
    // consistent: u = L di/dt + R i + K_e N q' with i = (M q'' + h)/(N K_T).
    const auto terms = dyn.third_order_terms(q, qd, qdd);
    const Vector<double, 6> qddd = rnd(10.0);
    const Vector<double, 6> u = terms.d * qddd + terms.p;
    const auto& dr = dyn.drives();
    const Vector<double, 6> nkt = dr.torque_per_ampere();
    const Vector<double, 6> i = tau.cwiseQuotient(nkt);
    SerialArmData<6> d;
    const Vector<double, 6> di = (rate + crba(dyn.model(), d, q) * qddd).cwiseQuotient(nkt);
    const Vector<double, 6> u_circuit = dr.inductance.cwiseProduct(di) +
                                        dr.resistance.cwiseProduct(i) +
                                        dr.back_emf.cwiseProduct(dr.gear_ratio).cwiseProduct(qd);
    EXPECT_LT(rel(u, u_circuit), 1e-12);
  }
}

TEST(DrivenSerialArm, LosslessDrivesConserveTheTotalEnergy) {
  // R = 0, K_T = K_e, no friction, u = 0: dE/dt = 0 for E = T + V + 1/2 L i^2 (checked along
  // the vector field by central differences, step 1e-7).
  SerialArmDrives<6> dr = ur5_drives();
  dr.resistance.setZero();
  const DrivenSerialArm<6> arm(ur5_from_dh(), dr);
  Random<18> rnd;
  for (int k = 0; k < 10; ++k) {
    const Vector<double, 18> x = rnd(1.0);
    const Vector<double, 18> f = arm.derivative(0.0, x, Vector<double, 6>::Zero());
    const double h = 1e-7;
    const double rate = (arm.total_energy(x + h * f) - arm.total_energy(x - h * f)) / (2 * h);
    const Vector<double, 6> i = x.tail<6>();
    const double power = arm.joint_torque(i).cwiseAbs().dot(x.segment<6>(6).cwiseAbs());  // scale
    EXPECT_LT(std::abs(rate), 1e-6 * (1.0 + power));
  }
}

TEST(DrivenSerialArm, FloatCompiles) {
  const auto p = ArmatureArmParams<float>{};
  const DrivenSerialArm<3, float> arm(seed001_arm(p));
  const Vector<float, 9> x = Vector<float, 9>::Constant(0.3f);
  EXPECT_TRUE(arm.derivative(0.0f, x, Vector<float, 3>::Constant(1.0f)).allFinite());
  FeedbackLinearizationController<DrivenSerialArmDynamics<3, float>> ctl(
      seed001_arm(p), FeedbackLinearizationGains<float, 3>{}, 0.01f);
  const auto u = ctl.step(arm.output(0.0f, x), Vector<float, 12>::Zero());
  const GenArm ad(seed001_arm(ArmatureArmParams<double>{}));
  FeedbackLinearizationController<GenModel> cd(seed001_arm(ArmatureArmParams<double>{}),
                                               FeedbackLinearizationGains<double, 3>{}, 0.01);
  const auto ud = cd.step(ad.output(0.0, x.cast<double>()), Vector<double, 12>::Zero());
  EXPECT_LT((u.cast<double>() - ud).cwiseAbs().maxCoeff(), 1e-3 * (1.0 + ud.cwiseAbs().maxCoeff()));
}

}  // namespace
