// Staged NLopt optimisation: known minimisers (Rosenbrock, a projection onto a half plane
// with its KKT multiplier, an equality-constrained minimum), failed evaluations treated as
// infeasible, the returned point feasible by construction, NLopt's result codes by name,
// errors for impossible set-ups, exceptions propagated, and determinism under a seed.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtmanip/solvers/optimize.hpp"

namespace {
using rtmanip::solvers::Evaluation;
using rtmanip::solvers::optimize;
using rtmanip::solvers::OptimizeOptions;
using rtmanip::solvers::OptimizeProblem;
using rtmanip::solvers::OptimizeStage;
using rtmanip::solvers::SolverError;

OptimizeStage stage(const std::string& alg, int evals, double xtol = 1e-10) {
  OptimizeStage s;
  s.algorithm = alg;
  s.max_evaluations = evals;
  s.xtol_rel = xtol;
  return s;
}

std::string message_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const SolverError& e) {
    return e.what();
  }
  return "(no SolverError thrown)";
}

OptimizeProblem rosenbrock() {
  OptimizeProblem p;
  p.lower = {-2.0, -2.0};
  p.upper = {2.0, 2.0};
  p.x0 = {-1.2, 1.0};
  p.evaluate = [](const std::vector<double>& x, bool) {
    Evaluation e;
    e.objective = 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
    return e;
  };
  return p;
}

// min (x - 2)^2 + (y - 1)^2 subject to x + y <= 1: the projection of (2, 1) onto the half
// plane is (1, 0), where grad f = (-2, -2) = -lambda grad c with lambda = 2 >= 0 (KKT).
OptimizeProblem half_plane() {
  OptimizeProblem p;
  p.lower = {-5.0, -5.0};
  p.upper = {5.0, 5.0};
  p.x0 = {-3.0, -3.0};
  p.inequality_count = 1;
  p.evaluate = [](const std::vector<double>& x, bool) {
    Evaluation e;
    e.objective = std::pow(x[0] - 2.0, 2) + std::pow(x[1] - 1.0, 2);
    e.inequality = {x[0] + x[1] - 1.0};
    return e;
  };
  return p;
}

TEST(Optimize, BobyqaFindsTheRosenbrockMinimum) {
  OptimizeOptions o;
  o.stages = {stage("LN_BOBYQA", 5000, 1e-12)};
  const auto r = optimize(rosenbrock(), o);
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[1], 1.0, 1e-6);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_EQ(r.stages[0].status.rfind("NLOPT_", 0), 0u);
  EXPECT_GT(r.stages[0].code, 0) << r.stages[0].status;
  EXPECT_EQ(r.evaluations, r.stages[0].evaluations);
}

TEST(Optimize, HalfPlaneProjectionSatisfiesKkt) {
  for (const std::string alg : {"LN_COBYLA", "AUGLAG"}) {
    OptimizeOptions o;
    o.stages = {stage(alg, 4000, 1e-12)};
    const auto r = optimize(half_plane(), o);
    ASSERT_TRUE(r.feasible) << alg;
    EXPECT_LE(r.at.inequality[0], 0.0) << alg;  // feasible by construction
    EXPECT_NEAR(r.x[0], 1.0, 1e-5) << alg;
    EXPECT_NEAR(r.x[1], 0.0, 1e-5) << alg;
    // KKT: grad f + lambda grad c = 0 with lambda >= 0, from the returned point.
    const double gx = 2.0 * (r.x[0] - 2.0), gy = 2.0 * (r.x[1] - 1.0);
    const double lambda = -0.5 * (gx + gy);
    EXPECT_NEAR(lambda, 2.0, 1e-4) << alg;
    EXPECT_NEAR(gx + lambda, 0.0, 1e-4) << alg;
    EXPECT_NEAR(gy + lambda, 0.0, 1e-4) << alg;
  }
}

TEST(Optimize, GlobalThenLocalStagesStartFromTheBestPoint) {
  OptimizeOptions o;
  o.seed = 7;
  o.stages = {stage("GN_ISRES", 600), stage("LN_COBYLA", 2000, 1e-12)};
  const auto r = optimize(half_plane(), o);
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[0].status, "NLOPT_MAXEVAL_REACHED");
  EXPECT_EQ(r.stages[0].evaluations, 600);
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(r.x[0], 1.0, 1e-5);
  EXPECT_NEAR(r.x[1], 0.0, 1e-5);
  EXPECT_LE(r.evaluations, 2600);
}

TEST(Optimize, DirectWithConstraintsNeedsThePenaltyAndThenHonoursThem) {
  OptimizeOptions o;
  o.stages = {stage("GN_DIRECT_L", 300)};
  const std::string msg = message_of([&] { (void)optimize(half_plane(), o); });
  EXPECT_NE(msg.find("GN_DIRECT_L takes no inequality constraints"), std::string::npos) << msg;
  o.stages[0].allow_penalty = true;
  o.stages.push_back(stage("LN_COBYLA", 2000, 1e-12));
  const auto r = optimize(half_plane(), o);
  EXPECT_TRUE(r.stages[0].used_penalty);
  EXPECT_FALSE(r.stages[1].used_penalty);
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(r.x[0], 1.0, 1e-5);
}

TEST(Optimize, SlsqpWithDifferencesMeetsAnEqualityConstraint) {
  // min x^2 + y^2 subject to x y = 1, from (2, 0.7): the minimum (1, 1), lambda = 2.
  OptimizeProblem p;
  p.lower = {0.1, 0.1};
  p.upper = {4.0, 4.0};
  p.x0 = {2.0, 0.7};
  p.equality_count = 1;
  p.equality_tolerance = 1e-9;
  p.evaluate = [](const std::vector<double>& x, bool) {
    Evaluation e;
    e.objective = x[0] * x[0] + x[1] * x[1];
    e.equality = {x[0] * x[1] - 1.0};
    return e;
  };
  OptimizeOptions o;
  o.stages = {stage("LD_SLSQP", 2000, 1e-12)};
  const auto r = optimize(p, o);
  ASSERT_TRUE(r.feasible);
  EXPECT_LE(std::abs(r.at.equality[0]), 1e-9);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[1], 1.0, 1e-6);
}

TEST(Optimize, FailedEvaluationsAreInfeasibleNotFatal) {
  // The objective "diverges" (ok = false, or NaN) for x + y > 1: the same minimiser as the
  // half-plane problem, found without ever returning a failed point.
  OptimizeProblem p = half_plane();
  p.inequality_count = 0;
  int failed = 0;
  p.evaluate = [&failed](const std::vector<double>& x, bool) {
    Evaluation e;
    e.objective = std::pow(x[0] - 2.0, 2) + std::pow(x[1] - 1.0, 2);
    if (x[0] + x[1] > 1.0) {
      ++failed;
      if (failed % 2 == 0)
        e.ok = false;
      else
        e.objective = std::nan("");
    }
    return e;
  };
  OptimizeOptions o;
  o.stages = {stage("GN_ISRES", 500), stage("LN_COBYLA", 3000, 1e-12)};
  const auto r = optimize(p, o);
  ASSERT_TRUE(r.feasible);
  EXPECT_TRUE(r.at.ok);
  EXPECT_GT(r.failed_evaluations, 0);
  EXPECT_EQ(r.failed_evaluations, failed);
  EXPECT_LE(r.x[0] + r.x[1], 1.0);
  EXPECT_NEAR(r.x[0] + r.x[1], 1.0, 1e-3);
}

TEST(Optimize, NoFeasiblePointIsReportedAsSuch) {
  OptimizeProblem p = half_plane();
  p.evaluate = [](const std::vector<double>& x, bool) {
    Evaluation e;
    e.objective = x[0];
    e.inequality = {1.0 + x[0] * x[0]};  // never <= 0
    return e;
  };
  OptimizeOptions o;
  o.stages = {stage("LN_COBYLA", 200)};
  const auto r = optimize(p, o);
  EXPECT_FALSE(r.feasible);
  EXPECT_NEAR(r.violation, 1.0, 1e-3);  // the least infeasible point: x = 0
}

TEST(Optimize, SameSeedSameResult) {
  OptimizeOptions o;
  o.seed = 42;
  o.stages = {stage("GN_ISRES", 300)};
  const auto a = optimize(half_plane(), o);
  const auto b = optimize(half_plane(), o);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.evaluations, b.evaluations);
  o.seed = 43;
  const auto c = optimize(half_plane(), o);
  EXPECT_NE(a.x, c.x);
}

TEST(Optimize, NloptFailureCodesAreNamed) {
  // Controlled random search needs a population of at least n + 1 points: with 2 on a
  // two-variable problem NLopt returns NLOPT_INVALID_ARGS.
  OptimizeOptions o;
  o.stages = {stage("GN_CRS2_LM", 100)};
  o.stages[0].population = 2;
  const std::string msg = message_of([&] { (void)optimize(rosenbrock(), o); });
  EXPECT_NE(msg.find("NLOPT_INVALID_ARGS"), std::string::npos) << msg;
  EXPECT_NE(msg.find("GN_CRS2_LM"), std::string::npos) << msg;
  o.throw_on_failure = false;
  const auto r = optimize(rosenbrock(), o);
  EXPECT_EQ(r.stages[0].status, "NLOPT_INVALID_ARGS");
  EXPECT_LT(r.stages[0].code, 0);
}

TEST(Optimize, BadSetUpsThrowSolverError) {
  OptimizeOptions o;
  o.stages = {stage("LN_NOT_AN_ALGORITHM", 10)};
  EXPECT_NE(message_of([&] { (void)optimize(rosenbrock(), o); }).find("unknown algorithm"),
            std::string::npos);
  o.stages = {stage("LN_BOBYQA", 10)};
  OptimizeProblem p = rosenbrock();
  p.lower[0] = 3.0;
  EXPECT_NE(message_of([&] { (void)optimize(p, o); }).find("bounds"), std::string::npos);
  o.stages = {stage("LN_BOBYQA", 0)};
  EXPECT_NE(message_of([&] { (void)optimize(rosenbrock(), o); }).find("max_evaluations"),
            std::string::npos);
}

TEST(Optimize, CallbackExceptionPropagates) {
  OptimizeProblem p = rosenbrock();
  int calls = 0;
  p.evaluate = [&calls](const std::vector<double>&, bool) -> Evaluation {
    if (++calls == 5) throw std::runtime_error("boom");
    return {};
  };
  OptimizeOptions o;
  o.stages = {stage("LN_COBYLA", 100)};
  EXPECT_THROW((void)optimize(p, o), std::runtime_error);
}

TEST(Optimize, ProgressSeesEveryEvaluationAndTheBudget) {
  OptimizeOptions o;
  o.stages = {stage("GN_DIRECT_L", 50), stage("LN_BOBYQA", 60)};
  int seen = 0, last = 0, budget = 0;
  o.progress = [&](const rtmanip::solvers::OptimizeProgress& pr) {
    ++seen;
    last = pr.evaluations;
    budget = pr.budget;
  };
  const auto r = optimize(rosenbrock(), o);
  EXPECT_EQ(seen, r.evaluations);
  EXPECT_EQ(last, r.evaluations);
  EXPECT_EQ(budget, 110);
  EXPECT_LE(r.stages[0].evaluations, 50);
  EXPECT_LE(r.stages[1].evaluations, 60);
}

}  // namespace
