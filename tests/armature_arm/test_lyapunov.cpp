// Theorem 4.2 and condition 1 (seed 001, section IV): the Lyapunov solution in closed form
// against the numerical solver, the perturbation H = B Delta k, and the consistency of the
// certified bound with simulations of the nonlinear loop.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "arm_runs.hpp"
#include "rtmanip/analysis/lyapunov_robustness.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;
using Gains = FeedbackLinearizationGains<double, 3>;
using Mat9 = SquareMatrix<double, 9>;

void expect_lyapunov_agreement(const Gains& g, double a) {
  const auto num = theorem_4_2_numeric(g, a);
  ASSERT_TRUE(num.ok) << num.error;
  const Mat9 closed = theorem_4_2_closed_form(g, a);
  const Mat9 shifted = closed_loop_matrix(g) + a * Mat9::Identity();
  const Mat9 residual = shifted.transpose() * closed + closed * shifted + 2.0 * Mat9::Identity();
  const double scale = closed.cwiseAbs().maxCoeff();
  // Both solve a 9x9 system whose entries reach k1 = 1e3; 1e-10 is ~1e5 eps.
  EXPECT_LT(num.residual, 1e-10);
  EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((num.P - closed).cwiseAbs().maxCoeff(), 1e-10 * scale) << "a = " << a;
  const Eigen::SelfAdjointEigenSolver<Mat9> es(closed);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  // The off-joint entries are zero: each block P_i is diagonal.
  for (int r = 0; r < 9; ++r)
    for (int c = 0; c < 9; ++c)
      if (r % 3 != c % 3) {
        EXPECT_EQ(closed(r, c), 0.0);
      }
}

TEST(Theorem42, ClosedFormAgreesWithNumericalSolution) {
  const Gains paper;
  for (double a : {0.0, 0.5, 1.0, 2.0, 3.0}) expect_lyapunov_agreement(paper, a);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> pole(-20.0, -0.5);
  for (int n = 0; n < 20; ++n) {
    std::array<std::array<std::complex<double>, 3>, 3> poles{};
    for (auto& j : poles) {
      const double re = pole(rng), im = -pole(rng);
      j = {std::complex<double>(re, im), std::complex<double>(re, -im),
           std::complex<double>(pole(rng), 0.0)};
    }
    const auto res = gains_from_poles<double, 3>(poles);
    ASSERT_TRUE(res.ok);
    // a below the slowest real part so that A_c + a I is Hurwitz.
    const double a = 0.4 * -max_real_eigenvalue<double, 9>(closed_loop_matrix(res.gains));
    expect_lyapunov_agreement(res.gains, a);
  }
}

TEST(Theorem42, FloatClosedFormCompilesAndAgrees) {
  const FeedbackLinearizationGains<float, 3> gf;
  const SquareMatrix<float, 9> pf = theorem_4_2_closed_form(gf, 0.5f);
  const Mat9 pd = theorem_4_2_closed_form(Gains{}, 0.5);
  // The numerators cancel terms of size k1^3 = 1e9: float keeps ~1e-7 * 1e9 / den.
  EXPECT_LT((pf.cast<double>() - pd).cwiseAbs().maxCoeff(), 1e-3 * pd.cwiseAbs().maxCoeff());
}

TEST(Theorem42, PerturbationMatrixIsBDeltaK) {
  SquareMatrix<double, 3> delta;
  delta << 0.1, 0.0, 0.0, 0.0, -0.05, 0.02, 0.0, 0.03, 0.07;
  Gains g;
  g.k1 = Vector<double, 3>(1000, 800, 600);
  const Mat9 h = perturbation_matrix<double, 3>(delta, g);
  const Mat9 direct = brunovsky_b<double, 3>() * delta *
                      (Matrix<double, 3, 9>() << g.k1.asDiagonal().toDenseMatrix(),
                       g.k2.asDiagonal().toDenseMatrix(), g.k3.asDiagonal().toDenseMatrix())
                          .finished();
  EXPECT_LT((h - direct).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(h.topRows<6>().cwiseAbs().maxCoeff(), 0.0);
  // A' = A_c + H equals A - B (I - Delta) k (eq. 4-9).
  const Mat9 a_prime = brunovsky_a<double, 3>() -
                       brunovsky_b<double, 3>() * (SquareMatrix<double, 3>::Identity() - delta) *
                           (Matrix<double, 3, 9>() << g.k1.asDiagonal().toDenseMatrix(),
                            g.k2.asDiagonal().toDenseMatrix(), g.k3.asDiagonal().toDenseMatrix())
                               .finished();
  EXPECT_LT((closed_loop_matrix(g) + h - a_prime).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Theorem42, MismatchOfTheArmModelHasTheExpectedForm) {
  // Only the inductance wrong by -delta: D_c = (1 - delta) D exactly, so Delta = delta I.
  const ArmatureArmParams<double> p;
  ParameterErrorSigns only_l{0, 0, 0, -1, 0, 0, 0};
  const ModelD truth = seed001_arm(p), est = seed001_arm(scaled_parameters(p, 0.2, only_l));
  const auto d = inertia_mismatch_at(truth, est, Vec3d(0.3, 0.8, -0.4));
  EXPECT_LT((d - 0.2 * SquareMatrix<double, 3>::Identity()).cwiseAbs().maxCoeff(), 1e-12);
}

/// Condition 1 over the paper's run for an estimated model with relative error delta.
Condition1Result<double> condition_over_run(const ArmatureArmParams<double>& p, double delta,
                                            const ParameterErrorSigns& signs, double a, double b) {
  const Gains g;
  auto w = worst_perturbation_over_paper_move<9>(
      seed001_arm(p), seed001_arm(scaled_parameters(p, delta, signs)),
      [&](const SquareMatrix<double, 3>& dm) { return perturbation_matrix<double, 3>(dm, g); }, a,
      b);
  if (delta == 0.0) w.pattern.setIdentity();
  return condition_1<double, 3>(g, w.h, perturbation_structure<double, 3>(w.pattern, a != b), a, b);
}

TEST(Condition1, HoldsForSmallErrorsAndImpliesTheEigenvalueMargin) {
  const ArmatureArmParams<double> p;
  const ParameterErrorSigns only_l{0, 0, 0, -1, 0, 0, 0};
  // b = a: E = H and U is the structure of H, as printed. With b < a the shift (a - b) on
  // the diagonal of E alone exceeds the bound (~1e-3 for the paper's gains), see below.
  const double a = 0.5, b = 0.5;
  const auto small = condition_over_run(p, 1e-4, only_l, a, b);
  ASSERT_TRUE(small.ok) << small.error;
  std::printf("a = %.2f b = %.2f: epsilon(1e-4) = %.4g, bound = %.4g\n", a, b, small.epsilon,
              small.bound);
  EXPECT_TRUE(small.holds);
  // With delta -> 0, epsilon -> a - b: the condition needs a - b < bound.
  EXPECT_TRUE(condition_over_run(p, 0.0, only_l, a, a).holds);
  EXPECT_FALSE(condition_over_run(p, 0.0, only_l, a, 0.5 * a).holds);
  // Whatever delta it certifies, A_c + H really has its eigenvalues left of -b.
  const double certified = largest_true<double>(
      [&](double d) { return condition_over_run(p, d, only_l, a, b).holds; }, 1.0, 400, 1e-7);
  std::printf("largest certified inductance error (a = %.1f, b = %.1f): %.5f\n", a, b, certified);
  const Gains g;
  for (double d : {0.25 * certified, 0.5 * certified, certified}) {
    const Mat9 h = perturbation_matrix<double, 3>(d * SquareMatrix<double, 3>::Identity(), g);
    const double mu = max_real_eigenvalue<double, 9>(Mat9(closed_loop_matrix(g) + h));
    EXPECT_LT(mu, -b) << d;
  }
  // Delta = delta I, so epsilon = delta k1 = 1000 delta: certified = bound / 1000.
  EXPECT_NEAR(certified, small.bound / 1000.0, 1e-6);
}

TEST(Condition1, FailsWhereTheSimulatedLoopGoesUnstable) {
  // Under-estimating L scales D_c by (1 - delta); the error dynamics s^3 + g (k3 s^2 + k2 s
  // + k1), g = 1 - delta, lose stability at g = k1 / (k2 k3) = 1/3. Find an unstable case
  // by simulating the nonlinear loop (not by assuming it), then check condition 1 there.
  const ArmatureArmParams<double> p;
  const ParameterErrorSigns only_l{0, 0, 0, -1, 0, 0, 0};
  const ArmD plant = seed001_plant(p);
  const TrajD traj = paper_trajectory();
  const auto grows = [&](double delta) {
    const ControllerD ctrl(seed001_arm(scaled_parameters(p, delta, only_l)), Gains{}, 0.01);
    try {
      const RunSummary run = run_analog(plant, ctrl, traj, plant.holding_state(traj.q_initial), 6.0,
                                        0.01, closed_loop_cvode(1e-8, 1e-10));
      std::printf("inductance error %.3f: max |e| %.3g rad, max |e| after 5 s %.3g rad\n", delta,
                  run.max_abs_error.maxCoeff(), run.max_error_after(5.0));
      // Unstable: the error after the move is larger than during it.
      return !run.finite || run.max_error_after(5.0) > run.max_abs_error.maxCoeff() * 0.99;
    } catch (const solvers::SolverError& ex) {
      if (!is_cvode_too_much_work(ex)) throw;  // not divergence: the test fails
      std::printf("inductance error %.3f: %s\n", delta, ex.what());
      return true;
    }
  };
  EXPECT_FALSE(grows(1e-4));
  EXPECT_FALSE(grows(0.5));
  const double unstable = 0.75;
  ASSERT_TRUE(grows(unstable));
  for (double a : {0.5, 1.0, 2.0, 3.0}) {
    for (double b : {a, 0.5 * a}) {
      const auto at_unstable = condition_over_run(p, unstable, only_l, a, b);
      ASSERT_TRUE(at_unstable.ok);
      EXPECT_FALSE(at_unstable.holds) << "a=" << a << " b=" << b;
    }
  }
  // And the condition holds at the small error where the simulation is stable.
  EXPECT_TRUE(condition_over_run(p, 1e-4, only_l, 0.5, 0.5).holds);
}

TEST(Condition1, RejectsAMarginBeyondTheStabilityOfAc) {
  const ArmatureArmParams<double> p;
  const auto r = condition_over_run(p, 0.01, ParameterErrorSigns{}, 3.5, 0.0);
  EXPECT_FALSE(r.ok);  // eig(A_c) has real parts -3.19: a = 3.5 is not a margin
}

TEST(Condition1, SweepOverTheFullParameterError) {
  const ArmatureArmParams<double> p;
  for (const ParameterErrorSigns signs :
       {ParameterErrorSigns{}, ParameterErrorSigns{-1, -1, -1, -1, -1, -1, -1}}) {
    for (double a : {0.5, 1.0, 2.0, 3.0}) {
      const double certified = largest_true<double>(
          [&](double d) { return condition_over_run(p, d, signs, a, a).holds; }, 0.01, 1000, 1e-9);
      std::printf("signs %+d: a = b = %.1f: largest certified delta = %.3g\n", signs.masses, a,
                  certified);
      // Certified, but tiny: epsilon ~ 3 delta k1 against a bound below 0.4.
      EXPECT_GT(certified, 0.0);
      EXPECT_LT(certified, 1e-3);
      EXPECT_TRUE(condition_over_run(p, 0.5 * certified, signs, a, a).holds);
      EXPECT_FALSE(condition_over_run(p, 2.0 * certified, signs, a, a).holds);
    }
  }
}

}  // namespace
