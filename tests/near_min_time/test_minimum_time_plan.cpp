// The receding-horizon minimum-time rule of the near-minimum-time controller
// (EtaSelection::minimum_time_plan): the exact digital minimum time on the double
// integrator (double and float), the paper's cases A-C against the paper's rule, case C
// against the digital limit computed here on the nonlinear arm, the bound on linear
// programs per sample, no allocation, and a bad sample that leaves the plan intact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "design/minimum_time.hpp"
#include "paper_cases.hpp"
#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/linear_plant.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"
#include "runner/registry.hpp"

namespace {
using namespace rtmanip;

// ---------------------------------------------------------------- double integrator
template <class S>
using DoubleIntegrator = LinearPlant<S, 2, 1>;

template <class S>
DoubleIntegrator<S> double_integrator() {
  Matrix<S, 2, 2> a;
  a << S(0), S(1), S(0), S(0);
  Matrix<S, 2, 1> b;
  b << S(0), S(1);
  return DoubleIntegrator<S>(a, b);
}

/// The digital minimum time from rest to rest over d with |u| <= U, period T: the smallest
/// N with U T^2 floor(N^2 / 4) >= d (bang-bang, switching at N/2).
int exact_limit(double d, double T, double u_max) {
  int n = 1;
  while (u_max * T * T * static_cast<double>((n * n) / 4) < d) ++n;
  return n;
}

/// Samples until |x - x_f| <= tol (the state after each sample), -1 if never within n_max.
template <class S, bool WithPredictor>
int arrival_samples(S d, S T, S u_max, S tol, int n_max, S* worst_ratio, S weight_exponent = S(2)) {
  const auto plant = double_integrator<S>();
  using State = typename DoubleIntegrator<S>::State;
  using Input = typename DoubleIntegrator<S>::Input;
  const State xf(d, S(0));
  const auto design = design_near_min_time(plant, xf, Input::Zero(), T);
  EXPECT_TRUE(design.ok);
  NearMinTimeParams<S, 1> p;
  p.u_max << u_max;
  p.selection = EtaSelection::minimum_time_plan;
  p.effort_weight_exponent = weight_exponent;
  NearMinTimeController<S, 1, 2> ctl(design, p);
  EXPECT_TRUE(ctl.valid());
  PlantSamplePredictor<DoubleIntegrator<S>> predictor(plant, T, 1);
  if constexpr (WithPredictor) ctl.set_predictor(&predictor);
  State x = State::Zero();
  *worst_ratio = S(0);
  for (int k = 1; k <= n_max; ++k) {
    const Input u = ctl.step(x, xf);
    *worst_ratio = std::max(*worst_ratio, std::abs(u(0)) / u_max);
    // The exact ZOH step of the double integrator (RK4 is exact on it too).
    x = Rk4::step(plant, S(0), x, u, T);
    if ((x - xf).template lpNorm<Eigen::Infinity>() <= tol) return k;
  }
  return -1;
}

TEST(MinimumTimePlan, DoubleIntegratorArrivesInExactlyTheDigitalMinimumTime) {
  // On a linear plant the plan's prediction is exact, so the receding-horizon rule is the
  // minimum-time control: at rest on X_f after exactly N samples, not one sooner.
  // (d chosen off the boundaries U T^2 floor(N^2/4) = d, where N is decided by round-off.)
  for (const double d : {0.29, 1.07, 2.3}) {
    const double T = 0.1, U = 1.0;
    const int n = exact_limit(d, T, U);
    ASSERT_LE(n, kNearMinTimeMaxHorizon);
    double ratio = 0.0;
    EXPECT_EQ((arrival_samples<double, false>(d, T, U, 1e-9, 60, &ratio)), n) << "d = " << d;
    EXPECT_LE(ratio, 1.0);
    EXPECT_EQ((arrival_samples<double, true>(d, T, U, 1e-9, 60, &ratio)), n) << "d = " << d;
    EXPECT_LE(ratio, 1.0);
    // The plan cost only chooses among the shortest plans: any exponent is as fast.
    for (const double pw : {0.0, 1.0})
      EXPECT_EQ((arrival_samples<double, false>(d, T, U, 1e-9, 60, &ratio, pw)), n)
          << "d = " << d << ", p = " << pw;
  }
}

TEST(MinimumTimePlan, FloatCompilesAndArrivesInTheMinimumTime) {
  const float d = 1.07f, T = 0.1f, U = 1.0f;
  float ratio = 0.0f;
  EXPECT_EQ((arrival_samples<float, false>(d, T, U, 1e-4f, 60, &ratio)),
            exact_limit(static_cast<double>(d), static_cast<double>(T), static_cast<double>(U)));
  EXPECT_LE(ratio, 1.0f);
}

// ---------------------------------------------------------------- the paper's arm
using namespace rtmanip::test::seed003;
using Ctl = NearMinTimeController<double, 3>;
/// The predictor the command line gives the plan on the DhArm: the equivalent serial arm
/// with its analytical linearization (prediction_plant).
using ArmPredictor = PlantSamplePredictor<SerialArmPlant<3>>;

// This rule's rise times (entry into the 1 % band) as `rtmanip run` computes them (the
// table in docs/papers/seed-003-near-min-time.md), pinned to one sample period; cases A-C,
// T = 10, 15, 20 ms. The pin guards against change; the rule's check is its arrival at
// rest against the digital limit (digital_limit, below).
constexpr double kPlanMs[3][3] = {
    {129.1, 134.0, 137.5}, {121.0, 132.9, 134.2}, {117.9, 118.6, 117.2}};
constexpr double kPeriods[3] = {0.010, 0.015, 0.020};
/// At rest on X_f: |W (X - X_f)|_inf within this, W = 1 on the angles and T on the rates
/// (rad, and rad per sample), as the limit's search counts arrival (MinimumTimeSettings).
constexpr double kRestTolerance = 1e-6;

/// The controller with the receding-horizon rule (static storage: 30 kB of plan workspace).
NearMinTimeParams<double, 3> plan_params() {
  NearMinTimeParams<double, 3> p;
  p.u_max = paper_u_max();
  p.selection = EtaSelection::minimum_time_plan;
  return p;
}

struct PlanRun {
  double rise_ms = 0, max_ratio = 0, final_error = 0;
  double overshoot[3] = {0, 0, 0};  // largest excursion past q_f,i, as a fraction of the move
  int max_lp = 0, max_pivots = 0;
  long saturated = 0;
  long arrival = -1;         ///< the first sample k whose state X(k T) is at rest on X_f
  std::vector<double> rest;  ///< |W (X(k T) - X_f)|_inf at each sample k
  std::vector<Eigen::Vector3d> u;
};

/// |W (X - X_f)|_inf, W = 1 on the angles and T on the rates.
double rest_distance(const X& x, const X& xf, double T) {
  X w = X::Ones();
  w.tail<3>().setConstant(T);
  return w.cwiseProduct(x - xf).cwiseAbs().maxCoeff();
}

PlanRun run(const Case& c, double T, EtaSelection sel, double duration) {
  const Arm& arm = paper_arm();
  const Eigen::Vector3d qf = target(c);
  const auto design = design_near_min_time(arm, qf, T);
  EXPECT_TRUE(design.ok);
  NearMinTimeParams<double, 3> p = plan_params();
  p.selection = sel;
  Ctl ctl(design, p);
  const ArmPredictor predictor(prediction_plant(arm), T);
  ctl.set_predictor(&predictor);
  const X x0 = initial_state(c);
  const X xf = design.x_f;
  PlanRun r;
  std::vector<double> t;
  std::vector<Eigen::Vector3d> q;
  auto sink = [&](const Sample<Arm, X>& s) {
    r.rest.push_back(rest_distance(s.x, xf, T));
    if (r.arrival < 0 && r.rest.back() <= kRestTolerance) r.arrival = static_cast<long>(t.size());
    t.push_back(s.t);
    q.push_back(s.x.head<3>());
    r.u.push_back(s.u);
    r.max_ratio = std::max(r.max_ratio, (s.u.cwiseAbs().cwiseQuotient(p.u_max)).maxCoeff());
    r.max_lp = std::max(r.max_lp, ctl.lp_solves());
    r.max_pivots = std::max(r.max_pivots, ctl.pivots());
  };
  // The plant as `rtmanip run` integrates it: RK4, 10 sub-steps per sample.
  const X xe = simulate(
      arm, ctl, [&](double) { return xf; }, FixedStep<Rk4>{10}, T, x0, sample_count(duration, T),
      sink);
  r.final_error = (xe - xf).norm();
  r.saturated = ctl.saturated_samples();
  for (int i = 0; i < 3; ++i) {
    const double d = qf(i) - x0(i);
    for (const auto& qk : q)
      if (d != 0.0) r.overshoot[i] = std::max(r.overshoot[i], (qk(i) - qf(i)) / d);
  }
  r.rise_ms = 1e3 * near_min_time_rise_time<double, 3>(std::span<const double>(t), q,
                                                       Eigen::Vector3d(x0.head<3>()), qf);
  return r;
}

/// The digital minimum-time limit of case c at period T: the smallest N for which inputs
/// within the limits bring X_0 to rest on X_f (kRestTolerance), the arm integrated as the
/// run integrates it (RK4, 10 sub-steps per sample). Found by the search of `rtmanip analyze`
/// (design/minimum_time.hpp, NLopt LD_SLSQP; exact on the double integrator's closed form,
/// tests/near_min_time/test_minimum_time.cpp), started from the plan's commands up to its
/// arrival.
cli::MinimumTimeResult digital_limit(const Case& c, double T, const PlanRun& plan) {
  cli::LoopSettings loop;
  loop.integrator = "rk4";
  loop.substeps = 10;
  loop.sample_time = T;
  const Arm& arm = paper_arm();
  const Eigen::Vector3d u_max = paper_u_max();
  const auto design = design_near_min_time(arm, target(c), T);
  cli::MinimumTimeProblem<Arm> problem(arm, loop, initial_state(c), design.x_f, u_max, {3, 4, 5});
  std::vector<double> start;
  for (long k = 0; k < plan.arrival; ++k)
    for (int j = 0; j < 3; ++j)
      start.push_back(std::clamp(plan.u[static_cast<std::size_t>(k)](j), -u_max(j), u_max(j)));
  cli::MinimumTimeSettings settings;
  settings.tolerance = kRestTolerance;
  return cli::digital_minimum_time(problem, start, settings);
}

TEST(MinimumTimePlan, PaperCasesRiseAsPinnedAndBeatThePapersRule) {
  // Every case and period: the rise time as pinned, sooner than the paper's rule
  // (torque_reversal), every torque within its limit without clipping, at rest on X_f at
  // the end, and the bound on the work of a sample.
  for (int ci = 0; ci < 3; ++ci)
    for (int k = 0; k < 3; ++k) {
      const Case& c = kCases[ci];
      const double T = kPeriods[k];
      const PlanRun plan = run(c, T, EtaSelection::minimum_time_plan, 0.4);
      const PlanRun paper = run(c, T, EtaSelection::torque_reversal, 0.4);
      SCOPED_TRACE(testing::Message() << "case " << c.name << ", T = " << 1e3 * T << " ms");
      EXPECT_NEAR(plan.rise_ms, kPlanMs[ci][k], 1e3 * T);
      EXPECT_LT(plan.rise_ms, paper.rise_ms);
      EXPECT_LE(plan.max_ratio, 1.0);
      EXPECT_EQ(plan.saturated, 0);
      EXPECT_GT(plan.arrival, 0);
      EXPECT_LT(plan.final_error, 1e-8);
      // 4 + ceil(log2(32)) linear programs at most.
      EXPECT_LE(plan.max_lp, 4 + 5);
      EXPECT_LE(plan.max_pivots, (4 + 5) * 400);
    }
}

TEST(MinimumTimePlan, CaseCArrivesAtRestTwoSamplesAfterTheDigitalLimit) {
  // The limit N is the least number of samples in which any input sequence within the
  // limits ends at rest on X_f. It is computed here for case C at T = 20 ms, the cheapest
  // search of the nine cells (about 1000 evaluations; cases A and B at 20 ms take 1.2 and
  // 2 times as many, and give the same result: docs/papers/seed-003-near-min-time.md).
  // The plan, whose torques stay within the limits, cannot arrive sooner than N. It was
  // meant to arrive within one sample of N; it arrives after N + 2 (pinned). It is
  // re-planned each sample on the arm linearised along its predicted path, so each plan
  // ends off X_f by that prediction's error: 2e-4 from rest at N and 1e-5 at N + 1
  // (printed), and the next sample settles it.
  const Case& c = kCases[2];
  const double T = kPeriods[2];
  const PlanRun plan = run(c, T, EtaSelection::minimum_time_plan, 0.4);
  ASSERT_GT(plan.arrival, 2);
  const cli::MinimumTimeResult limit = digital_limit(c, T, plan);
  ASSERT_TRUE(limit.found) << (limit.error ? limit.error : "");
  const auto at = [&](long k) { return plan.rest[static_cast<std::size_t>(k)]; };
  std::printf(
      "case %c, T = %2.0f ms: limit %d samples (residual %.1e; at N - 1 %.1e; %d evaluations "
      "in %d solves); the plan at rest after %ld (|W (X - X_f)| %.1e, %.1e, %.1e at N, N + 1, "
      "N + 2)\n",
      c.name, 1e3 * T, limit.samples, limit.residual, limit.residual_below, limit.evaluations,
      limit.solves, plan.arrival, at(limit.samples), at(limit.samples + 1), at(limit.samples + 2));
  EXPECT_GT(limit.residual_below, 1e3 * kRestTolerance);  // N - 1 is clearly out of reach
  EXPECT_GE(plan.arrival, limit.samples);
  EXPECT_EQ(plan.arrival, limit.samples + 2);
}

TEST(MinimumTimePlan, JointOneNoLongerOvershootsAtTwentyMilliseconds) {
  // At T = 20 ms the paper's rule ends with the two-sample deadbeat designed at X_f, which
  // overshoots joint 1 (the smallest move: 7.7 deg in A, 10.6 deg in B) beyond its 1 %
  // band; the plan, linearised along its path, stays within the band.
  for (int ci = 0; ci < 2; ++ci) {
    const PlanRun plan = run(kCases[ci], 0.020, EtaSelection::minimum_time_plan, 0.4);
    const PlanRun paper = run(kCases[ci], 0.020, EtaSelection::torque_reversal, 0.4);
    SCOPED_TRACE(testing::Message() << "case " << kCases[ci].name);
    EXPECT_LT(plan.overshoot[0], 0.01);
    EXPECT_GT(paper.overshoot[0], 0.01);
  }
}

TEST(MinimumTimePlan, CaseATorquesAreBangBangInsteadOfChattering) {
  // The paper's rule switches every joint between its limits sample after sample in case A
  // at T = 10 ms (7-8 sign reversals per joint in the first 20 samples); the plan is
  // bang-bang: accelerate, brake, then the holding torque (at most 2 reversals per joint).
  auto reversals = [](const std::vector<Eigen::Vector3d>& u, int j, std::size_t upto) {
    int n = 0;
    for (std::size_t k = 1; k < upto && k < u.size(); ++k)
      if (u[k](j) * u[k - 1](j) < 0.0 && std::abs(u[k](j) - u[k - 1](j)) > 100.0) ++n;
    return n;
  };
  const PlanRun plan = run(kCases[0], 0.010, EtaSelection::minimum_time_plan, 0.3);
  const PlanRun paper = run(kCases[0], 0.010, EtaSelection::torque_reversal, 0.3);
  int plan_total = 0, paper_total = 0;
  for (int j = 0; j < 3; ++j) {
    plan_total += reversals(plan.u, j, 20);
    paper_total += reversals(paper.u, j, 20);
    EXPECT_LE(reversals(plan.u, j, 20), 2) << "joint " << j + 1;
  }
  EXPECT_GT(paper_total, 3 * plan_total);
}

TEST(MinimumTimePlan, StepDoesNotAllocateAndIsNoexcept) {
  const double T = 0.010;
  const auto design = design_near_min_time(paper_arm(), target(kCases[0]), T);
  static Ctl ctl(design, plan_params());  // 30 kB of plan workspace: not on the test's stack
  const ArmPredictor predictor(prediction_plant(paper_arm()), T);
  ctl.set_predictor(&predictor);
  static_assert(noexcept(ctl.step(std::declval<const X&>(), std::declval<const X&>())));
  static_assert(noexcept(predictor.predict(
      std::declval<const X&>(), std::declval<const Eigen::Vector3d&>(), std::declval<X&>(),
      std::declval<Eigen::Matrix<double, 6, 6>&>(), std::declval<Eigen::Matrix<double, 6, 3>&>())));
  X x = initial_state(kCases[0]);
  int planned = 0;
  {
    rtmanip::test::AllocationCounter guard;
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d u = ctl.step(x, design.x_f);
      planned += ctl.plan_samples() > 0 ? 1 : 0;
      advance<Rk4>(paper_arm(), 0.0, x, u, T, 10);
    }
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_EQ(planned, 40);
  EXPECT_LT((x - design.x_f).norm(), 1e-8);
}

TEST(MinimumTimePlan, BadSampleHoldsAndLeavesThePlanIntact) {
  // A NaN measurement holds the last command and raises a fault; the next good sample
  // gives exactly what a controller that never saw the NaN gives.
  const double T = 0.010;
  const auto design = design_near_min_time(paper_arm(), target(kCases[1]), T);
  static Ctl a(design, plan_params()), b(design, plan_params());
  const ArmPredictor predictor(prediction_plant(paper_arm()), T);
  a.set_predictor(&predictor);
  b.set_predictor(&predictor);
  X x = initial_state(kCases[1]);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d ua = a.step(x, design.x_f);
    const Eigen::Vector3d ub = b.step(x, design.x_f);
    ASSERT_EQ(ua, ub);
    advance<Rk4>(paper_arm(), 0.0, x, ua, T, 10);
  }
  X bad = x;
  bad(2) = std::nan("");
  const Eigen::Vector3d held = a.last_command();
  EXPECT_EQ(a.step(bad, design.x_f), held);
  EXPECT_TRUE(has(a.faults().last, Fault::non_finite_input));
  EXPECT_EQ(a.step(x, design.x_f, -T), held);
  EXPECT_TRUE(has(a.faults().last, Fault::bad_sample_time));
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector3d ua = a.step(x, design.x_f);
    const Eigen::Vector3d ub = b.step(x, design.x_f);
    ASSERT_EQ(ua, ub) << "sample " << k;
    EXPECT_EQ(a.plan_samples(), b.plan_samples());
    advance<Rk4>(paper_arm(), 0.0, x, ua, T, 10);
  }
}

TEST(MinimumTimePlan, AnalyticPredictorAgreesWithTheFiniteDifferenceOne) {
  // Along case A's first samples: the state a sample ahead (RK4 on the serial model against
  // RK4 on DhArm<3>: the models agree to 1e-12, tests/serial_arm/test_dh.cpp) and (Phi,
  // Gamma) (exact Jacobians and the series ZOH against central differences, relative step
  // 1e-6, error ~1e-9 of A's entries at these rates, and the exponential).
  const double T = 0.010;
  const auto design = design_near_min_time(paper_arm(), target(kCases[0]), T);
  const ArmPredictor analytic(prediction_plant(paper_arm()), T);
  const FiniteDifferenceSamplePredictor<Arm> fd(paper_arm(), T);
  static Ctl ctl(design, plan_params());
  ctl.set_predictor(&analytic);
  X x = initial_state(kCases[0]);
  for (int k = 0; k < 15; ++k) {
    const Eigen::Vector3d u = ctl.step(x, design.x_f);
    X xa, xf;
    Eigen::Matrix<double, 6, 6> pa, pf;
    Eigen::Matrix<double, 6, 3> ga, gf;
    ASSERT_TRUE(analytic.predict(x, u, xa, pa, ga));
    ASSERT_TRUE(fd.predict(x, u, xf, pf, gf));
    EXPECT_LT((xa - xf).cwiseAbs().maxCoeff(), 1e-11 * (1.0 + xf.cwiseAbs().maxCoeff()));
    EXPECT_LT((pa - pf).cwiseAbs().maxCoeff(), 1e-8 * pf.cwiseAbs().maxCoeff());
    EXPECT_LT((ga - gf).cwiseAbs().maxCoeff(), 1e-8 * gf.cwiseAbs().maxCoeff());
    advance<Rk4>(paper_arm(), 0.0, x, u, T, 10);
  }
}

TEST(MinimumTimePlan, InvalidHorizonMakesAnInertController) {
  const auto design = design_near_min_time(paper_arm(), target(kCases[0]), 0.010);
  NearMinTimeParams<double, 3> p = plan_params();
  p.horizon = kNearMinTimeMaxHorizon + 1;  // beyond the capacity
  static Ctl ctl(design, p);
  EXPECT_FALSE(ctl.valid());
  p.horizon = 32;
  p.effort_weight_exponent = -1.0;
  EXPECT_EQ(std::string(p.validate().key), "effort_weight_exponent");
}

}  // namespace
