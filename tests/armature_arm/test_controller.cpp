// Feedback linearisation of the armature-driven arm (seed 001, sections III-V): the
// trajectory generator, Theorem 4.1, exact-model tracking, the effect of parameter errors
// and of sampling, fault handling and allocation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>

#include "alloc_counter.hpp"
#include "arm_runs.hpp"
#include "rtmanip/core/discretization.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;
using Gains = FeedbackLinearizationGains<double, 3>;

constexpr double kDeg = 180.0 / std::numbers::pi;

TEST(BlendedRampTrajectory, EndpointsAndDerivatives) {
  for (double T : {2.0, 0.7, 5.0}) {
    const TrajD traj{Vec3d(0.0, 1.0, 0.1), Vec3d(1.2, -0.5, 1.6), T};
    const auto r0 = traj(0.0), rT = traj(T), rh = traj(0.5 * T);
    EXPECT_LT((r0.head<3>() - traj.q_initial).norm(), 1e-15);
    EXPECT_LT((rT.head<3>() - traj.q_final).norm(), 1e-15);
    EXPECT_LT((rh.head<3>() - 0.5 * (traj.q_initial + traj.q_final)).norm(), 1e-12);
    // Peak velocity 2 (q_f - q_i) / T at T/2; the paper prints (q_f - q_i)/2 (1 - cos pi t)
    // for T = 2.
    EXPECT_LT((rh.segment<3>(3) - 2.0 * (traj.q_final - traj.q_initial) / T).norm(), 1e-12);
    // Each derivative is the time derivative of the one before (central differences).
    for (double t : {0.1 * T, 0.33 * T, 0.8 * T}) {
      const double dt = 1e-6 * T;
      const TrajD::Reference d = (traj(t + dt) - traj(t - dt)) / (2 * dt);
      const TrajD::Reference r = traj(t);
      const double scale = r.cwiseAbs().maxCoeff() + 1.0;
      EXPECT_LT((d.head<9>() - r.tail<9>()).cwiseAbs().maxCoeff(), 1e-6 * scale / (T * T));
    }
  }
  // The paper's printed formulas for T = 2 s, at t = 0.3 s.
  const TrajD traj = paper_trajectory();
  const Vec3d dq = traj.q_final - traj.q_initial;
  const double t = 0.3, pi = std::numbers::pi;
  const TrajD::Reference r = traj(t);
  EXPECT_LT(
      (r.segment<3>(0) - (traj.q_initial + dq * t / 2 - dq * std::sin(pi * t) / (2 * pi))).norm(),
      1e-14);
  EXPECT_LT((r.segment<3>(3) - (dq / 2 - dq * std::cos(pi * t) / 2)).norm(), 1e-14);
  EXPECT_LT((r.segment<3>(6) - pi * dq * std::sin(pi * t) / 2).norm(), 1e-14);
  EXPECT_LT((r.segment<3>(9) - pi * pi * dq * std::cos(pi * t) / 2).norm(), 1e-13);
}

TEST(Theorem41, GainsPlaceTheEigenvaluesOfAc) {
  std::array<std::array<std::complex<double>, 3>, 3> poles{};
  poles[0] = {std::complex<double>(-2, 0), std::complex<double>(-3, 0),
              std::complex<double>(-4, 0)};
  poles[1] = {std::complex<double>(-5, 7), std::complex<double>(-5, -7),
              std::complex<double>(-1, 0)};
  poles[2] = {std::complex<double>(-10, 0), std::complex<double>(-10, 0),
              std::complex<double>(-10, 0)};
  const auto res = gains_from_poles<double, 3>(poles);
  ASSERT_TRUE(res.ok) << res.error;
  EXPECT_DOUBLE_EQ(res.gains.k1(0), 24.0);
  EXPECT_DOUBLE_EQ(res.gains.k2(0), 26.0);
  EXPECT_DOUBLE_EQ(res.gains.k3(0), 9.0);
  const Eigen::EigenSolver<SquareMatrix<double, 9>> es(closed_loop_matrix(res.gains));
  // Every requested eigenvalue appears in eig(A_c). The triple pole at -10 is defective:
  // rounding of size eps |A_c| (~ 1e-13) moves its copies by ~ (1e-13 * 100)^(1/3) ~ 2e-4.
  for (const auto& joint : poles) {
    for (const auto& mu : joint) {
      double best = 1e9;
      for (int i = 0; i < 9; ++i) best = std::min(best, std::abs(es.eigenvalues()(i) - mu));
      EXPECT_LT(best, mu.real() == -10.0 ? 1e-3 : 1e-10) << mu;
    }
  }
}

TEST(Theorem41, PaperGainsRoundTrip) {
  const Gains paper;  // k1 = 1000, k2 = 300, k3 = 10
  ASSERT_TRUE(paper.validate());
  const Eigen::EigenSolver<SquareMatrix<double, 9>> es(closed_loop_matrix(paper));
  std::array<std::array<std::complex<double>, 3>, 3> poles{};
  // Joint 1's three eigenvalues: the roots of s^3 + 10 s^2 + 300 s + 1000.
  Eigen::Matrix3d comp;
  comp << 0, 1, 0, 0, 0, 1, -1000, -300, -10;
  const Eigen::EigenSolver<Eigen::Matrix3d> ej(comp);
  for (auto& joint : poles)
    for (int i = 0; i < 3; ++i) joint[static_cast<std::size_t>(i)] = ej.eigenvalues()(i);
  const auto res = gains_from_poles<double, 3>(poles);
  ASSERT_TRUE(res.ok);
  EXPECT_NEAR(res.gains.k1(1), 1000.0, 1e-9);
  EXPECT_NEAR(res.gains.k2(1), 300.0, 1e-10);
  EXPECT_NEAR(res.gains.k3(1), 10.0, 1e-12);
  // The paper's A_c has a real eigenvalue near -3.61 1/s and a pair -3.19 +- 16.33j; the
  // pair's real part bounds the margin a of Theorem 4.2.
  for (int i = 0; i < 9; ++i) {
    const std::complex<double> s = es.eigenvalues()(i);
    EXPECT_LT(std::abs(((s + 10.0) * s + 300.0) * s + 1000.0), 1e-9);
  }
  EXPECT_NEAR(es.eigenvalues().real().maxCoeff(), -3.19, 0.005);
  EXPECT_NEAR(es.eigenvalues().imag().maxCoeff(), 16.33, 0.005);
}

TEST(Theorem41, RejectsUnphysicalPoles) {
  std::array<std::array<std::complex<double>, 3>, 3> poles{};
  for (auto& j : poles)
    j = {std::complex<double>(-1, 2), std::complex<double>(-1, 1), std::complex<double>(-2, 0)};
  EXPECT_FALSE((gains_from_poles<double, 3>(poles).ok));  // not a conjugate pair
  for (auto& j : poles)
    j = {std::complex<double>(1, 0), std::complex<double>(-1, 0), std::complex<double>(-2, 0)};
  EXPECT_FALSE((gains_from_poles<double, 3>(poles).ok));  // unstable
  Gains g;
  g.k1(2) = 4000.0;  // k3 k2 = 3000 < k1: A_c not Hurwitz
  EXPECT_FALSE(g.validate());
}

ArmD::State holding_start(const ArmD& plant, const TrajD& traj) {
  return plant.holding_state(traj.q_initial);
}

TEST(FeedbackLinearization, ExactModelTracksBelowMicroradianUnderCvode) {
  for (double payload : {0.0, 2.0}) {
    ArmatureArmParams<double> p;
    p.payload = payload;
    const ArmD plant = seed001_plant(p);
    const ControllerD ctrl(seed001_arm(p), Gains{}, 0.01);
    const TrajD traj = paper_trajectory();
    // Started at rest, holding: e(0) = 0, so with an exact model e(t) = 0 for all t; what
    // remains is the CVODE error (rtol 1e-10).
    const RunSummary run = run_analog(plant, ctrl, traj, holding_start(plant, traj), 3.0, 0.01);
    ASSERT_TRUE(run.finite);
    EXPECT_LT(run.max_abs_error.maxCoeff(), 1e-6) << "payload " << payload;
  }
}

TEST(FeedbackLinearization, ExactModelErrorFollowsTheLinearErrorDynamics) {
  // Start off the trajectory: e(t) = expm(A_c t) e(0) exactly (eqs. 3-8, 4-1), so after
  // the transient of the error dynamics the error is below 1e-6 rad.
  const ArmatureArmParams<double> p;
  const ArmD plant = seed001_plant(p);
  const Gains g;
  const ControllerD ctrl(seed001_arm(p), g, 0.01);
  const TrajD traj = paper_trajectory();
  ArmD::State x0 = plant.holding_state(traj.q_initial + Vec3d(0.02, -0.01, 0.015));
  const Vector<double, 9> e0 = traj(0.0).head<9>() - plant.output(0.0, x0).head<9>();
  const RunSummary run = run_analog(plant, ctrl, traj, x0, 6.0, 0.01);
  ASSERT_TRUE(run.finite);
  const auto ac = closed_loop_matrix(g);
  double worst = 0.0;
  for (std::size_t k = 0; k < run.t.size(); k += 10) {
    const Vector<double, 9> e_lin = expm(SquareMatrix<double, 9>(ac * run.t[k])) * e0;
    worst = std::max(worst, (e_lin.head<3>() - run.error[k]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-7);                         // the nonlinear loop is exactly linear
  EXPECT_GT(run.max_abs_error.maxCoeff(), 0.01);  // there was a transient
  EXPECT_LT(run.max_error_after(5.0), 1e-6);      // ... and it has died out
}

TEST(FeedbackLinearization, CurrentBasedAccelerationEqualsMeasuredWithExactModel) {
  const ArmatureArmParams<double> p;
  const ArmD plant = seed001_plant(p);
  ControllerD a(seed001_arm(p), Gains{}, 0.01, AccelerationSource::measured);
  ControllerD b(seed001_arm(p), Gains{}, 0.01, AccelerationSource::from_current);
  const TrajD traj = paper_trajectory();
  ArmD::State x = plant.holding_state(Vec3d(0.1, 0.8, 0.3));
  x.segment<3>(3) = Vec3d(0.2, -0.4, 0.6);
  x.segment<3>(6) += Vec3d(1.0, -2.0, 0.5);
  const auto y = plant.output(0.0, x);
  const auto r = traj(0.4);
  EXPECT_LT((a.step(y, r) - b.step(y, r)).cwiseAbs().maxCoeff(), 1e-9);
  // With a corrupted acceleration channel only the current-based controller is unaffected.
  auto y_bad = y;
  y_bad.segment<3>(6) += Vec3d(5.0, 5.0, 5.0);
  EXPECT_GT((a.step(y_bad, r) - b.step(y, r)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((b.step(y_bad, r) - b.step(y, r)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FeedbackLinearization, SampledErrorIsFirstOrderInTheSampleTime) {
  // With a zero-order-held voltage the linearisation is exact only at the sample instants;
  // the tracking error of the exact model shrinks like h (measured order ~ 1).
  const ArmatureArmParams<double> p;
  const ArmD plant = seed001_plant(p);
  const TrajD traj = paper_trajectory();
  std::vector<double> errs;
  for (double h : {1e-3, 5e-4, 2.5e-4}) {
    ControllerD ctrl(seed001_arm(p), Gains{}, h);
    const RunSummary run = run_sampled(plant, ctrl, traj, holding_start(plant, traj), 2.0, h,
                                       closed_loop_cvode(1e-9, 1e-11));
    ASSERT_TRUE(run.finite);
    errs.push_back(run.max_abs_error.maxCoeff());
    std::printf("sampled exact model h = %g s: max |e| = %.4f deg\n", h, errs.back() * kDeg);
  }
  const double order1 = std::log2(errs[0] / errs[1]), order2 = std::log2(errs[1] / errs[2]);
  EXPECT_NEAR(order1, 1.0, 0.15);
  EXPECT_NEAR(order2, 1.0, 0.15);
}

TEST(FeedbackLinearization, SteadyStateErrorUnderParameterErrorMatchesPrediction) {
  // After the trajectory the arm rests near q_f; with an estimated model the law balances
  // the true holding voltage only with a static error k1 e1 = D_c^-1 (P - P_c). The run is
  // held for 30 s: at delta = 10 % the slowest mode of the perturbed loop decays at only
  // ~0.5 1/s (the residual falls from 1e-2 rad at 10 s to 8e-5 rad at 20 s).
  for (double delta : {0.05, 0.10}) {
    for (double payload : {0.0, 2.0}) {
      ArmatureArmParams<double> p;
      p.payload = payload;
      ParameterErrorSigns signs;
      signs = ParameterErrorSigns{-1, -1, -1, -1, -1, -1, -1};
      const ModelD est = seed001_arm(scaled_parameters(p, delta, signs));
      const ArmD plant = seed001_plant(p);
      const ControllerD ctrl(est, Gains{}, 0.01);
      const TrajD traj = paper_trajectory();
      const RunSummary run = run_analog(plant, ctrl, traj, holding_start(plant, traj), 32.0, 0.01);
      ASSERT_TRUE(run.finite);
      const Vec3d predicted = predicted_static_error(seed001_arm(p), est, Gains{}, traj.q_final);
      const Vec3d final_error = run.error.back();
      std::printf(
          "delta %.2f payload %.0f kg: max |e| = (%.3f %.3f %.3f) deg, e(2 s) = (%.4f %.4f %.4f) "
          "deg, "
          "e(32 s) = (%.4f %.4f %.4f) deg, predicted static (%.4f %.4f %.4f) deg\n",
          delta, payload, run.max_abs_error(0) * kDeg, run.max_abs_error(1) * kDeg,
          run.max_abs_error(2) * kDeg, run.error_at(2.0)(0) * kDeg, run.error_at(2.0)(1) * kDeg,
          run.error_at(2.0)(2) * kDeg, final_error(0) * kDeg, final_error(1) * kDeg,
          final_error(2) * kDeg, predicted(0) * kDeg, predicted(1) * kDeg, predicted(2) * kDeg);
      // Bounded: the error settles to the static prediction (1e-6 rad: the residual of the
      // slowest mode after 30 s plus the CVODE tolerance).
      EXPECT_LT((final_error - predicted).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

TEST(FeedbackLinearization, StaticErrorDoesNotDependOnTheTorqueConstant) {
  // At rest D = L M / (N K_T) and P = R G / (N K_T) (eq. 2-4), so the static error
  // k1 e1 = D_c^-1 (P - P_c) keeps K_T only through the ratio K_T,c / K_T = 1 - delta:
  // no choice of the garbled K_T makes it small. The reflected rotor inertia, in M, does
  // change it (the control that this comparison can fail).
  const ParameterErrorSigns signs{-1, -1, -1, -1, -1, -1, -1};
  const TrajD traj = paper_trajectory();
  const auto static_error = [&](double kt, double j_rotor) {
    ArmatureArmParams<double> p;
    p.torque_constant.setConstant(kt);
    p.rotor_inertia.setConstant(j_rotor);
    const ModelD est = seed001_arm(scaled_parameters(p, 0.05, signs));
    return predicted_static_error(seed001_arm(p), est, Gains{}, traj.q_final);
  };
  const Vec3d base = static_error(0.19, 2e-4);
  for (double kt : {0.261, 0.5, 1.0}) {
    EXPECT_LT((static_error(kt, 2e-4) - base).cwiseAbs().maxCoeff(), 1e-9) << "K_T " << kt;
  }
  EXPECT_GT((static_error(0.19, 4e-4) - base).cwiseAbs().maxCoeff(), 1e-3);
  std::printf("static error at delta 5 %%, no payload: (%.3f %.3f %.3f) deg for every K_T\n",
              base(0) * kDeg, base(1) * kDeg, base(2) * kDeg);
}

TEST(FeedbackLinearization, OverestimatedResistiveDropDestabilises) {
  // The law feeds R_c i_c back; if the estimate over-states R M / K_T the loop sees a
  // negative armature resistance and diverges even at a few percent (see docs). CVODE is
  // held to 20000 steps per 10 ms output interval: the same loop with the paper's -5 %
  // estimate completes within that bound (checked here), so running out of it means the
  // solution is blowing up, and the diverging run stops there instead of at 1e6 steps.
  ArmatureArmParams<double> p;
  const ArmD plant = seed001_plant(p);
  const TrajD traj = paper_trajectory();
  solvers::CvodeOptions o = closed_loop_cvode(1e-8, 1e-10);
  o.max_steps = 20000;
  const auto diverges = [&](double delta, int sign) {
    const ParameterErrorSigns s{sign, sign, sign, sign, sign, sign, sign};
    const ControllerD ctrl(seed001_arm(scaled_parameters(p, delta, s)), Gains{}, 0.01);
    try {
      const RunSummary run =
          run_analog(plant, ctrl, traj, holding_start(plant, traj), 1.0, 0.01, o);
      return !run.finite || run.max_abs_error.maxCoeff() > 1.0;
    } catch (const solvers::SolverError& ex) {
      if (!is_cvode_too_much_work(ex)) throw;  // not divergence: the test fails
      return true;                             // CVODE ran out of steps on the exploding solution
    }
  };
  EXPECT_FALSE(diverges(0.05, -1));  // the paper's pattern: bounded, within the step bound
  EXPECT_TRUE(diverges(0.05, +1));   // every parameter +5 %
}

TEST(FeedbackLinearization, OnlyCvodesStepBoundCountsAsDivergence) {
  // The divergence tests (here, test_lyapunov.cpp, test_integral.cpp) count a run that ends
  // in CV_TOO_MUCH_WORK as a diverging loop and nothing else. The predicate against CVODE
  // itself: one internal step per 10 ms output interval is too few for this loop (the step
  // bound is what a blowing-up solution hits), while invalid options are a SolverError too
  // but say nothing about the loop.
  const ArmatureArmParams<double> p;
  const ArmD plant = seed001_plant(p);
  const TrajD traj = paper_trajectory();
  const ControllerD ctrl(seed001_arm(p), Gains{}, 0.01);
  const auto failure = [&](const solvers::CvodeOptions& o) -> std::string {
    try {
      (void)run_analog(plant, ctrl, traj, holding_start(plant, traj), 0.1, 0.01, o);
    } catch (const solvers::SolverError& e) {
      return is_cvode_too_much_work(e) ? "too much work" : e.what();
    }
    return "none";
  };
  solvers::CvodeOptions one_step = closed_loop_cvode(1e-8, 1e-10);
  one_step.max_steps = 1;
  EXPECT_EQ(failure(one_step), "too much work");
  solvers::CvodeOptions bad = closed_loop_cvode(1e-8, 1e-10);
  bad.rtol = -1.0;
  EXPECT_NE(failure(bad).find("CVODE: invalid options"), std::string::npos) << failure(bad);
  EXPECT_EQ(failure(closed_loop_cvode(1e-8, 1e-10)), "none");
}

TEST(FeedbackLinearization, FaultsHoldTheLastCommandAndLeaveTheStateAlone) {
  const ArmatureArmParams<double> p;
  const ArmD plant = seed001_plant(p);
  ControllerD ctrl(seed001_arm(p), Gains{}, 0.01);
  const TrajD traj = paper_trajectory();
  const ArmD::State x = plant.holding_state(traj.q_initial);
  const auto y = plant.output(0.0, x);
  const auto r = traj(0.1);
  const auto u0 = ctrl.step(y, r);
  const auto e0 = ctrl.last_error();
  EXPECT_FALSE(any(ctrl.faults().last));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double dt : {0.0, -0.01, nan, std::numeric_limits<double>::infinity()}) {
    const auto u = ctrl.step(plant.output(0.0, plant.holding_state(Vec3d(1, 1, 1))), traj(1.0), dt);
    EXPECT_EQ(u, u0);
    EXPECT_TRUE(has(ctrl.faults().last, Fault::bad_sample_time));
    EXPECT_EQ(ctrl.last_error(), e0);
  }
  auto y_nan = y;
  y_nan(4) = nan;
  EXPECT_EQ(ctrl.step(y_nan, r), u0);
  EXPECT_TRUE(has(ctrl.faults().last, Fault::non_finite_input));
  auto r_inf = r;
  r_inf(10) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ctrl.step(y, r_inf), u0);
  EXPECT_TRUE(has(ctrl.faults().last, Fault::non_finite_input));
  EXPECT_EQ(ctrl.faults().count, 6u);
  // A valid step afterwards gives what a fresh controller gives.
  ControllerD fresh(seed001_arm(p), Gains{}, 0.01);
  EXPECT_EQ(ctrl.step(y, r), fresh.step(y, r));
  EXPECT_FALSE(any(ctrl.faults().last));
}

TEST(FeedbackLinearization, VoltageLimitClipsAndFlags) {
  const ArmatureArmParams<double> p;
  const ArmD plant = seed001_plant(p);
  Gains g;
  g.voltage_limit = Vec3d::Constant(5.0);
  ControllerD ctrl(seed001_arm(p), g, 0.01);
  const TrajD traj = paper_trajectory();
  // Far from the reference: a large command, clipped to 5 V.
  const auto y = plant.output(0.0, plant.holding_state(Vec3d(1.0, 0.0, -1.0)));
  const auto u = ctrl.step(y, traj(0.5));
  EXPECT_LE(u.cwiseAbs().maxCoeff(), 5.0);
  EXPECT_DOUBLE_EQ(u.cwiseAbs().maxCoeff(), 5.0);
  EXPECT_TRUE(has(ctrl.faults().last, Fault::saturated));
}

TEST(FeedbackLinearization, StepDoesNotAllocate) {
  const ArmatureArmParams<double> p;
  const ArmD plant = seed001_plant(p);
  ControllerD ctrl(seed001_arm(p), Gains{}, 0.01);
  ControllerD ctrl_i(seed001_arm(p), Gains{}, 0.01, AccelerationSource::from_current);
  const TrajD traj = paper_trajectory();
  const auto y = plant.output(0.0, plant.holding_state(traj.q_initial));
  Vec3d acc = Vec3d::Zero();
  {
    AllocationCounter guard;
    for (int k = 0; k < 10; ++k) {
      const auto r = traj(0.01 * k);
      acc += ctrl.step(y, r);
      acc += ctrl_i.step(y, r, 0.01);
      acc += ctrl.step(y, r, -1.0);
    }
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(acc.allFinite());
}

TEST(FeedbackLinearization, FloatCompiles) {
  const ArmatureArmParams<float> p;
  const DrivenSerialArm<3, float> plant = seed001_plant(p);
  FeedbackLinearizationController<DrivenSerialArmDynamics<3, float>> ctrl(
      seed001_arm(p), FeedbackLinearizationGains<float, 3>{}, 0.01f);
  const BlendedRampTrajectory<float, 3> traj{Vector<float, 3>(0.f, 1.f, 0.1f),
                                             Vector<float, 3>(1.2f, -0.5f, 1.6f), 2.f};
  const auto u = ctrl.step(plant.output(0.f, plant.holding_state(traj.q_initial)), traj(0.2f));
  // The double controller on the same input.
  const ArmD pd = seed001_plant(ArmatureArmParams<double>{});
  ControllerD cd(seed001_arm(ArmatureArmParams<double>{}), Gains{}, 0.01);
  const auto ud = cd.step(pd.output(0.0, pd.holding_state(paper_trajectory().q_initial)),
                          paper_trajectory()(0.2));
  EXPECT_LT((u.cast<double>() - ud).cwiseAbs().maxCoeff(), 1e-3 * (1.0 + ud.cwiseAbs().maxCoeff()));
}

}  // namespace
