// Feedback linearisation with integral action (include/rtmanip/control/
// feedback_linearization_integral.hpp): pole placement of the fourth-order error dynamics,
// the Routh check, zero static error under a constant parameter error where the plain
// law's equals its closed form k1^-1 D_c^-1 (P - P_c), the anti-windup rule, Table 1 with
// integral action, condition 1 for the augmented A_c against simulation, allocation and
// float.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>

#include "alloc_counter.hpp"
#include "arm_runs.hpp"
#include "rtmanip/analysis/lyapunov_robustness.hpp"
#include "rtmanip/control/feedback_linearization_integral.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;
using Gains = FeedbackLinearizationGains<double, 3>;
using IGains = IntegralFeedbackLinearizationGains<double, 3>;
using IControllerD = IntegralFeedbackLinearizationController<ModelD>;
using C = std::complex<double>;

constexpr double kDeg = 180.0 / std::numbers::pi;

/// The paper's k (1000, 300, 10) with the fourth eigenvalue at the paper's real one.
IGains paper_integral_gains() {
  const Gains g;
  const double p = real_pole_magnitude(g.k1(0), g.k2(0), g.k3(0));
  return integral_gains_with_pole<double, 3>(g, Vec3d::Constant(p));
}

ArmD::State holding_start(const ArmD& plant, const TrajD& traj) {
  return plant.holding_state(traj.q_initial);
}

using ILoop = AnalogIntegralFeedbackLoop<ArmD, IControllerD, TimeShiftedReference<TrajD>>;

/// The slowest decay rate of the integral loop at its rest point at q_f: eigenvalues of
/// the finite-difference Jacobian of the analog loop's right-hand side there.
double slowest_rate(const ArmD& plant, const IControllerD& ctrl, const TrajD& traj,
                    const ILoop::State& rest) {
  const ILoop loop(plant, ctrl, TimeShiftedReference<TrajD>{traj, traj.duration + 1.0});
  SquareMatrix<double, 12> jac;
  const ArmD::Input w = ArmD::Input::Zero();
  for (int c = 0; c < 12; ++c) {
    const double d = 1e-6 * std::max(1.0, std::abs(rest(c)));
    ILoop::State a = rest, b = rest;
    a(c) += d;
    b(c) -= d;
    jac.col(c) = (loop.derivative(0.0, a, w) - loop.derivative(0.0, b, w)) / (2.0 * d);
  }
  const Eigen::EigenSolver<SquareMatrix<double, 12>> es(jac);
  return -es.eigenvalues().real().maxCoeff();
}

/// The integral loop's rest point at q_f: at rest, the true holding current, and
/// k0 e0 = D_c^-1 (P - P_c) (what the plain law leaves as k1 e1).
ILoop::State rest_point(const ArmatureArmParams<double>& p, const ModelD& est, const IGains& ig,
                        const Vec3d& q_f) {
  ILoop::State rest = ILoop::State::Zero();
  rest.head<9>() = seed001_plant(p).holding_state(q_f);
  const Vec3d z = Vec3d::Zero();
  const auto t_true = seed001_arm(p).third_order_terms(q_f, z, z);
  const auto t_est = est.third_order_terms(q_f, z, z);
  rest.tail<3>() = t_est.d.lu().solve(t_true.p - t_est.p).cwiseQuotient(ig.k0);
  return rest;
}

TEST(IntegralPolePlacement, GainsPlaceTheFourEigenvaluesOfTheAugmentedAc) {
  std::array<std::array<C, 4>, 3> poles{};
  poles[0] = {C(-1, 0), C(-2, 0), C(-3, 0), C(-4, 0)};
  poles[1] = {C(-5, 7), C(-5, -7), C(-1, 0), C(-2, 0)};
  poles[2] = {C(-3, 4), C(-3, -4), C(-6, 2), C(-6, -2)};
  const auto res = integral_gains_from_poles<double, 3>(poles);
  ASSERT_TRUE(res.ok) << res.error;
  // (s+1)(s+2)(s+3)(s+4) = s^4 + 10 s^3 + 35 s^2 + 50 s + 24.
  EXPECT_DOUBLE_EQ(res.gains.k3(0), 10.0);
  EXPECT_DOUBLE_EQ(res.gains.k2(0), 35.0);
  EXPECT_DOUBLE_EQ(res.gains.k1(0), 50.0);
  EXPECT_DOUBLE_EQ(res.gains.k0(0), 24.0);
  EXPECT_TRUE(res.gains.validate().ok);
  const Eigen::EigenSolver<SquareMatrix<double, 12>> es(integral_closed_loop_matrix(res.gains));
  for (const auto& joint : poles) {
    for (const auto& mu : joint) {
      double best = 1e9;
      for (int i = 0; i < 12; ++i) best = std::min(best, std::abs(es.eigenvalues()(i) - mu));
      EXPECT_LT(best, 1e-9 * std::abs(mu)) << mu;
    }
  }
  std::array<std::array<C, 4>, 3> bad = poles;
  bad[1][0] = C(-5, 6);  // no longer a conjugate pair
  EXPECT_FALSE((integral_gains_from_poles<double, 3>(bad).ok));
  bad = poles;
  bad[2][3] = C(0.5, 0);
  EXPECT_FALSE((integral_gains_from_poles<double, 3>(bad).ok));
}

TEST(IntegralPolePlacement, AddingAPoleKeepsThePaperEigenvalues) {
  const Gains g;
  const double p = real_pole_magnitude(g.k1(0), g.k2(0), g.k3(0));
  EXPECT_NEAR(((-p + 10.0) * -p + 300.0) * -p + 1000.0, 0.0, 1e-9);
  EXPECT_NEAR(p, 3.61, 0.005);
  const IGains ig = paper_integral_gains();
  ASSERT_TRUE(ig.validate().ok);
  const Eigen::EigenSolver<SquareMatrix<double, 9>> plain(closed_loop_matrix(g));
  const Eigen::EigenSolver<SquareMatrix<double, 12>> aug(integral_closed_loop_matrix(ig));
  // The plain eigenvalues (a double real pole now: -p twice per joint; its copies split by
  // ~sqrt(eps |A_c|) ~ 1e-6) and -p again.
  for (int i = 0; i < 9; ++i) {
    double best = 1e9;
    for (int k = 0; k < 12; ++k)
      best = std::min(best, std::abs(aug.eigenvalues()(k) - plain.eigenvalues()(i)));
    EXPECT_LT(best, 1e-5) << plain.eigenvalues()(i);
  }
  // Characteristic polynomial per joint: s^4 + k3 s^3 + k2 s^2 + k1 s + k0 at every eigenvalue.
  for (int k = 0; k < 12; ++k) {
    const C s = aug.eigenvalues()(k);
    const C v = (((s + ig.k3(0)) * s + ig.k2(0)) * s + ig.k1(0)) * s + ig.k0(0);
    EXPECT_LT(std::abs(v), 1e-8 * ig.k0(0)) << s;
  }
}

TEST(IntegralPolePlacement, RouthRejectsNonHurwitzGains) {
  IGains g = paper_integral_gains();
  g.k0 = Vec3d(1e6, g.k0(1), g.k0(2));  // k3 k2 k1 < k1^2 + k3^2 k0 on joint 1
  EXPECT_FALSE(g.validate().ok);
  g = paper_integral_gains();
  g.k1(2) = -1.0;
  EXPECT_FALSE(g.validate().ok);
}

TEST(IntegralAction, StaticErrorIsZeroWhereThePlainLawsEqualsItsClosedForm) {
  // delta = 5 %, every parameter group under-estimated, no payload. The plain law settles
  // at k1 e1 = D_c^-1 (P - P_c) (18.2 and 10.8 deg on joints 2 and 3); with integral
  // action the rest point has e1 = 0. The run length follows from the integral loop's
  // slowest eigenvalue sigma at that rest point: the error left after the move (< 2 rad)
  // decays by e^(-sigma t), so 2 s + ln(2e7)/sigma leaves < 1e-7 rad, and we ask for 1e-6
  // rad (a factor 10 for the eigenvectors' conditioning and CVODE's tolerance).
  ArmatureArmParams<double> p;
  const ParameterErrorSigns signs{-1, -1, -1, -1, -1, -1, -1};
  const ModelD est = seed001_arm(scaled_parameters(p, 0.05, signs));
  const ArmD plant = seed001_plant(p);
  const TrajD traj = paper_trajectory();

  const ControllerD plain(est, Gains{}, 0.01);
  const RunSummary pr = run_analog(plant, plain, traj, holding_start(plant, traj), 32.0, 0.01);
  ASSERT_TRUE(pr.finite);
  const Vec3d predicted = predicted_static_error(seed001_arm(p), est, Gains{}, traj.q_final);
  EXPECT_LT((pr.error.back() - predicted).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(predicted.cwiseAbs().maxCoeff(), 0.1);  // the plain law's error is large

  const IGains ig = paper_integral_gains();
  const IControllerD ctrl(est, ig, 0.01);
  const ILoop::State rest = rest_point(p, est, ig, traj.q_final);
  const double sigma = slowest_rate(plant, ctrl, traj, rest);
  ASSERT_GT(sigma, 0.0) << "the integral loop is not stable at its rest point";
  const double duration = 2.0 + std::log(2e7) / sigma;
  std::printf("integral loop at delta 5 %%: slowest rate %.4f 1/s, run %.1f s\n", sigma, duration);
  ASSERT_LT(duration, 200.0);
  ILoop::State xf;
  const RunSummary ir = run_analog_loop<ILoop>(plant, ctrl, traj, holding_start(plant, traj),
                                               duration, 0.01, closed_loop_cvode(), &xf);
  ASSERT_TRUE(ir.finite);
  EXPECT_LT(ir.error.back().cwiseAbs().maxCoeff(), 1e-6)
      << ir.error.back().transpose() * kDeg << " deg";
  // The integral took up exactly the plain law's static mismatch.
  EXPECT_LT((xf.tail<3>() - rest.tail<3>()).cwiseAbs().maxCoeff(),
            1e-6 * (1.0 + rest.tail<3>().cwiseAbs().maxCoeff()));
}

TEST(IntegralAction, Table1WithIntegralAction) {
  // Table 1's four cases (analog law, CVODE, signs -1, 2 s): the max error and the error at
  // 2 s with integral action, and the error at 10 s (printed for the documentation, beside
  // the plain law's Table 1 there). Checked: each case's integral loop is stable at its
  // rest point (slowest rate > 0; the rest point has e1 = 0), and the run stays finite.
  // Pinned: the documented max error and error at 2 s (deg), to 1e-3 deg (the rounding of
  // the printed figures; CVODE at rtol 1e-10 reproduces them far closer). The paper's
  // Table 1 (0.39-0.84 deg max) is not reproduced by either law: see the seed 001 page.
  //
  // The static error removed: the integral loop's rest point has e1 = 0, so what is left
  // after the move is a transient, whose slowest mode decays as e^(-sigma (t - 2 s)), sigma
  // the slowest rate at the rest point. At t_c = 2 s + ln(10^3) / sigma it is 10^-3 of the
  // transient at the end of the move, |e(2 s)| (7-27 deg here), which is of the order of the
  // plain law's static error k1^-1 D_c^-1 (P - P_c) (11-43 deg on joints 2 and 3; at most
  // 2.5 times smaller than |e(2 s)|): so |e_j(t_c)| is expected at about 10^-3 (at most 2.5e-3)
  // of |static_j|, and 0.01 |static_j| holds with a margin of at least four, joint by joint
  // (measured: 2.4e-4 .. 2.5e-3). On joint 1 the plain law has no static error (exactly 0:
  // D_c^-1 (P - P_c) has no first component); there the scale is the joint's own transient,
  // its largest error during the move. t_c is 9.8, 9.4, 16.8 and 16.0 s for the four cases.
  // (At 10 s, 8 s after the move, the decay e^(-8 sigma) is 8e-4 and 6e-4 for delta = 5 %
  // (sigma 0.89, 0.94 1/s) but 2.4e-2 and 1.9e-2 for delta = 10 % (sigma 0.47, 0.49 1/s): 0.01
  // of the static error is not the order reached by 10 s there, and the 2 kg case is above
  // it on joint 2, 1.08e-2.)
  struct Pin {
    double max_deg[3], e2_deg[3];
  };
  const Pin pins[4] = {{{8.555, 14.758, 36.067}, {-7.1575, 9.6972, -15.5994}},
                       {{8.378, 14.564, 35.936}, {-6.4840, 10.2810, -18.7857}},
                       {{18.376, 22.915, 60.949}, {-18.3763, -0.5556, 27.1856}},
                       {{18.446, 22.588, 61.679}, {-18.4464, -0.7336, 24.8783}}};
  int case_index = 0;
  const TrajD traj = paper_trajectory();
  const IGains ig = paper_integral_gains();
  for (double delta : {0.05, 0.10}) {
    for (double payload : {0.0, 2.0}) {
      ArmatureArmParams<double> p;
      p.payload = payload;
      const ParameterErrorSigns signs{-1, -1, -1, -1, -1, -1, -1};
      const ModelD est = seed001_arm(scaled_parameters(p, delta, signs));
      const ArmD plant = seed001_plant(p);
      const IControllerD ctrl(est, ig, 0.01);
      const double sigma = slowest_rate(plant, ctrl, traj, rest_point(p, est, ig, traj.q_final));
      ASSERT_GT(sigma, 0.0) << "delta " << delta << " payload " << payload;
      const double t_c = traj.duration + std::log(1e3) / sigma;
      ASSERT_LT(t_c, 30.0);
      const RunSummary ir = run_analog_loop<ILoop>(plant, ctrl, traj, holding_start(plant, traj),
                                                   std::max(10.0, t_c), 0.01);
      ASSERT_TRUE(ir.finite);
      Vec3d max2 = Vec3d::Zero();
      for (std::size_t k = 0; k < ir.t.size() && ir.t[k] <= 2.0 + 1e-9; ++k)
        max2 = max2.cwiseMax(ir.error[k].cwiseAbs());
      const Vec3d e2 = ir.error_at(2.0), e10 = ir.error_at(10.0), e_c = ir.error_at(t_c);
      const Vec3d plain_static = predicted_static_error(seed001_arm(p), est, Gains{}, traj.q_final);
      std::printf(
          "table1 integral delta %.2f payload %.0f kg: slowest rate %.3f 1/s | max(0..2 s) %.3f "
          "%.3f %.3f deg | "
          "e(2 s) %.4f %.4f %.4f deg | e(10 s) %.2e %.2e %.2e deg | plain static %.3f %.3f %.3f "
          "deg\n",
          delta, payload, sigma, max2(0) * kDeg, max2(1) * kDeg, max2(2) * kDeg, e2(0) * kDeg,
          e2(1) * kDeg, e2(2) * kDeg, e10(0) * kDeg, e10(1) * kDeg, e10(2) * kDeg,
          plain_static(0) * kDeg, plain_static(1) * kDeg, plain_static(2) * kDeg);
      const Pin& pin = pins[case_index++];
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(max2(j) * kDeg, pin.max_deg[j], 1e-3) << "joint " << j + 1;
        EXPECT_NEAR(e2(j) * kDeg, pin.e2_deg[j], 1e-3) << "joint " << j + 1;
        const bool has_static = plain_static(j) != 0.0;
        const double scale = has_static ? std::abs(plain_static(j)) : max2(j);
        std::printf("  joint %d: |e(t_c = %.1f s)| = %.2e deg, %.2e of its %s\n", j + 1, t_c,
                    std::abs(e_c(j)) * kDeg, std::abs(e_c(j)) / scale,
                    has_static ? "plain static error" : "largest error over the move");
        EXPECT_LE(std::abs(e_c(j)), 0.01 * scale)
            << "delta " << delta << " payload " << payload << ", joint " << j + 1
            << " at t_c = " << t_c << " s";
      }
    }
  }
}

/// Condition 1 for the augmented error dynamics over the paper's run (the plain law's
/// condition_over_run in test_lyapunov.cpp, with H = B Delta [k0 k1 k2 k3]).
Condition1Result<double> integral_condition_over_run(const ArmatureArmParams<double>& p,
                                                     double delta, const ParameterErrorSigns& signs,
                                                     double a, double b) {
  const IGains ig = paper_integral_gains();
  auto w = worst_perturbation_over_paper_move<12>(
      seed001_arm(p), seed001_arm(scaled_parameters(p, delta, signs)),
      [&](const SquareMatrix<double, 3>& dm) {
        return integral_perturbation_matrix<double, 3>(dm, ig);
      },
      a, b);
  if (delta == 0.0) w.pattern.setIdentity();
  return integral_condition_1<double, 3>(
      ig, integral_theorem_4_2(ig, a), w.h,
      integral_perturbation_structure<double, 3>(w.pattern, a != b), a, b);
}

TEST(IntegralCondition1, CertifiesOnlyStableLoopsAndFailsWhereTheSimulatedLoopGrows) {
  // Under-estimating L alone scales D_c by (1 - delta), so Delta = delta I at every
  // configuration and the error dynamics per joint are s^4 + g (k3 s^3 + k2 s^2 + k1 s +
  // k0), g = 1 - delta. Routh (a3 a2 a1 > a1^2 + a3^2 a0) puts their stability boundary at
  // g* = k1^2 / (k3 k2 k1 - k3^2 k0). Checked: the Lyapunov solve; epsilon = delta max(k)
  // (b = a), so certified = bound / max(k); whatever delta is certified, A_c + H has its
  // eigenvalues left of -b; the simulated nonlinear loop is stable below the Routh boundary
  // and grows above it, and there condition 1 fails for every margin.
  const ArmatureArmParams<double> p;
  const ParameterErrorSigns only_l{0, 0, 0, -1, 0, 0, 0};
  const IGains ig = paper_integral_gains();
  const double a = 0.5, b = 0.5;
  const auto lyap = integral_theorem_4_2(ig, a);
  ASSERT_TRUE(lyap.ok) << lyap.error;
  EXPECT_LT(lyap.residual, 1e-9 * lyap.P.cwiseAbs().maxCoeff());
  const auto small = integral_condition_over_run(p, 1e-5, only_l, a, b);
  ASSERT_TRUE(small.ok) << small.error;
  EXPECT_TRUE(small.holds);
  const double certified = largest_true<double>(
      [&](double d) { return integral_condition_over_run(p, d, only_l, a, b).holds; }, 1e-3, 100,
      1e-10);
  const double k_max = std::max({ig.k0(0), ig.k1(0), ig.k2(0), ig.k3(0)});
  std::printf(
      "integral law: bound %.4g, largest certified inductance error (a = b = %.1f) %.4g (bound / "
      "%.0f)\n",
      small.bound, a, certified, k_max);
  EXPECT_NEAR(certified, small.bound / k_max, 1e-8);
  for (double d : {0.25 * certified, 0.5 * certified, certified}) {
    const SquareMatrix<double, 12> h =
        integral_perturbation_matrix<double, 3>(d * SquareMatrix<double, 3>::Identity(), ig);
    const SquareMatrix<double, 12> perturbed = integral_closed_loop_matrix(ig) + h;
    EXPECT_LT((max_real_eigenvalue<double, 12>(perturbed)), -b) << d;
  }
  const double g_star =
      ig.k1(0) * ig.k1(0) / (ig.k3(0) * ig.k2(0) * ig.k1(0) - ig.k3(0) * ig.k3(0) * ig.k0(0));
  std::printf("integral law: Routh boundary at inductance error %.4f\n", 1.0 - g_star);
  ASSERT_GT(1.0 - g_star, 0.3);
  ASSERT_LT(1.0 - g_star, 0.75);
  const ArmD plant = seed001_plant(p);
  const TrajD traj = paper_trajectory();
  const auto grows = [&](double delta) {
    const IControllerD ctrl(seed001_arm(scaled_parameters(p, delta, only_l)), ig, 0.01);
    try {
      // 4 s: the move ends at 2 s; a growing loop's error after 3 s is its largest.
      const RunSummary run = run_analog_loop<ILoop>(plant, ctrl, traj, holding_start(plant, traj),
                                                    4.0, 0.01, closed_loop_cvode(1e-8, 1e-10));
      std::printf("integral law, inductance error %.2f: max |e| %.3g rad, after 3 s %.3g rad\n",
                  delta, run.max_abs_error.maxCoeff(), run.max_error_after(3.0));
      return !run.finite || run.max_error_after(3.0) > run.max_abs_error.maxCoeff() * 0.99;
    } catch (const solvers::SolverError& ex) {
      if (!is_cvode_too_much_work(ex)) throw;  // not divergence: the test fails
      std::printf("integral law, inductance error %.2f: %s\n", delta, ex.what());
      return true;
    }
  };
  EXPECT_FALSE(grows(0.3));
  ASSERT_TRUE(grows(0.75));
  for (double am : {0.5, 1.0, 2.0, 3.0}) {
    for (double bm : {am, 0.5 * am}) {
      const auto r = integral_condition_over_run(p, 0.75, only_l, am, bm);
      ASSERT_TRUE(r.ok) << r.error;
      EXPECT_FALSE(r.holds) << "a=" << am << " b=" << bm;
    }
  }
}

TEST(IntegralAction, AntiWindupFreezesAClippedJointDrivenFurtherIntoItsLimit) {
  const ArmatureArmParams<double> p;
  IGains g = paper_integral_gains();
  g.voltage_limit = Vec3d::Constant(1.0);
  const IControllerD ctrl(seed001_arm(p), g, 0.01);
  IControllerD::LawResult law;
  law.e.setZero();
  law.e.head<3>() = Vec3d(0.1, -0.1, 0.1);
  law.u = Vec3d(1.0, 1.0, 0.5);  // joints 1 and 2 clipped at +1 V, joint 3 inside
  const Vec3d d = ctrl.integrand(law);
  EXPECT_EQ(d(0), 0.0);   // e1 > 0 would raise u_1 further: frozen
  EXPECT_EQ(d(1), -0.1);  // e1 < 0 brings u_2 back: integrates
  EXPECT_EQ(d(2), 0.1);   // not clipped
}

TEST(IntegralAction, SampledStepAccumulatesTheTrapezoidOfE1AndDoesNotAllocate) {
  const ArmatureArmParams<double> p;
  const ArmD plant = seed001_plant(p);
  IControllerD ctrl(seed001_arm(p), paper_integral_gains(), 0.01);
  const TrajD traj = paper_trajectory();
  ArmD::State x = plant.holding_state(traj.q_initial);
  x(0) -= 0.01;  // e1 = +0.01 rad on joint 1, constant (the plant is not advanced)
  const auto y = plant.output(0.0, x);
  const auto r = traj(0.0);
  Vec3d acc = Vec3d::Zero();
  {
    AllocationCounter guard;
    for (int k = 0; k < 10; ++k) acc += ctrl.step(y, r);
    acc += ctrl.step(y, r, -1.0);  // a bad dt holds and leaves the integral alone
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(acc.allFinite());
  EXPECT_NEAR(ctrl.integral()(0), 9 * 0.01 * 0.01, 1e-15);  // nine intervals after the first sample
  EXPECT_EQ(ctrl.integral()(1), 0.0);
}

TEST(IntegralAction, FloatCompiles) {
  const ArmatureArmParams<float> p;
  const DrivenSerialArm<3, float> plant = seed001_plant(p);
  const FeedbackLinearizationGains<float, 3> g3;
  const auto g = integral_gains_with_pole<float, 3>(g3, Vector<float, 3>::Constant(3.6f));
  IntegralFeedbackLinearizationController<DrivenSerialArmDynamics<3, float>> ctrl(seed001_arm(p), g,
                                                                                  0.01f);
  const BlendedRampTrajectory<float, 3> traj{Vector<float, 3>(0.f, 1.f, 0.1f),
                                             Vector<float, 3>(1.2f, -0.5f, 1.6f), 2.f};
  const auto u = ctrl.step(plant.output(0.f, plant.holding_state(traj.q_initial)), traj(0.2f));
  EXPECT_TRUE(u.allFinite());
}

}  // namespace
