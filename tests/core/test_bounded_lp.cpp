// The bounded-variable simplex (rtmanip/core/bounded_lp.hpp): hand-solved programs, an
// infeasible one, redundant and sign-flipped rows, random programs against the
// enumeration of every vertex (solved cold and warm-started), programs of the
// near-minimum-time controller's size (6 rows, up to 192 variables) against HiGHS's optimum,
// Chvatal's cycling example, the pivot cap. Solving allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "rtmanip/core/bounded_lp.hpp"

namespace {
using rtmanip::BoundedLp;
using rtmanip::LpStatus;

constexpr double kTol = 1e-12;

TEST(BoundedLp, HandSolvedProgram) {
  // min x0 + 2 x1  s.t.  x0 + x1 = 1.5,  0 <= x <= 1: the cheap variable at its bound,
  // the other takes the rest: x = (1, 0.5), cost 2.
  BoundedLp<double, 2, 4> lp;
  lp.resize(1, 2);
  lp.a(0, 0) = 1.0;
  lp.a(0, 1) = 1.0;
  lp.b(0) = 1.5;
  lp.cost(0) = 1.0;
  lp.cost(1) = 2.0;
  lp.upper(0) = 1.0;
  lp.upper(1) = 1.0;
  EXPECT_EQ(lp.solve(50, 1e-12), LpStatus::optimal);
  EXPECT_TRUE(lp.feasible());
  EXPECT_NEAR(lp.x(0), 1.0, kTol);
  EXPECT_NEAR(lp.x(1), 0.5, kTol);
}

TEST(BoundedLp, NegativeRightHandSideAndTwoRows) {
  // x0 - x1 = -0.25, x1 + x2 = 1.25, bounds 1; min x2 - x0.
  // x1 = x0 + 0.25, x2 = 1 - x0; cost 1 - 2 x0 is least at x0 = 0.75 (x1 = 1 at its bound).
  BoundedLp<double, 2, 3> lp;
  lp.resize(2, 3);
  lp.a(0, 0) = 1.0;
  lp.a(0, 1) = -1.0;
  lp.a(1, 1) = 1.0;
  lp.a(1, 2) = 1.0;
  lp.b(0) = -0.25;
  lp.b(1) = 1.25;
  lp.cost(0) = -1.0;
  lp.cost(2) = 1.0;
  for (int j = 0; j < 3; ++j) lp.upper(j) = 1.0;
  EXPECT_EQ(lp.solve(50, 1e-12), LpStatus::optimal);
  EXPECT_NEAR(lp.x(0), 0.75, kTol);
  EXPECT_NEAR(lp.x(1), 1.0, kTol);
  EXPECT_NEAR(lp.x(2), 0.25, kTol);
}

TEST(BoundedLp, InfeasibleWhenTheBoundsCannotReachTheRow) {
  BoundedLp<double, 1, 2> lp;
  lp.resize(1, 2);
  lp.a(0, 0) = 1.0;
  lp.a(0, 1) = 1.0;
  lp.b(0) = 2.0 + 1e-6;  // at most 2
  lp.upper(0) = 1.0;
  lp.upper(1) = 1.0;
  EXPECT_EQ(lp.solve(50, 1e-12), LpStatus::infeasible);
  EXPECT_FALSE(lp.feasible());
  lp.resize(1, 2);
  lp.a(0, 0) = 1.0;
  lp.a(0, 1) = 1.0;
  lp.b(0) = 2.0;  // exactly reachable: both at their bounds
  lp.upper(0) = 1.0;
  lp.upper(1) = 1.0;
  EXPECT_EQ(lp.solve(50, 1e-12), LpStatus::optimal);
  EXPECT_NEAR(lp.x(0) + lp.x(1), 2.0, kTol);
}

TEST(BoundedLp, RedundantRowKeepsItsArtificialAtZero) {
  // The same row twice: feasible; the second artificial cannot leave the basis and must
  // stay at zero through phase 2.
  BoundedLp<double, 2, 3> lp;
  lp.resize(2, 3);
  for (int i = 0; i < 2; ++i) {
    lp.a(i, 0) = 1.0;
    lp.a(i, 1) = 2.0;
    lp.a(i, 2) = 3.0;
    lp.b(i) = 2.0;
  }
  lp.cost(0) = 1.0;
  lp.cost(1) = 1.0;
  lp.cost(2) = 1.0;
  for (int j = 0; j < 3; ++j) lp.upper(j) = 1.0;
  EXPECT_EQ(lp.solve(50, 1e-12), LpStatus::optimal);
  // Cheapest per unit of the row: x2 (3 per unit cost): x2 = 2/3.
  EXPECT_NEAR(lp.x(2), 2.0 / 3.0, kTol);
  EXPECT_NEAR(lp.x(0), 0.0, kTol);
  EXPECT_NEAR(lp.x(1), 0.0, kTol);
}

TEST(BoundedLp, BadInputIsRefused) {
  BoundedLp<double, 2, 2> lp;
  lp.resize(3, 2);  // more rows than the capacity
  EXPECT_EQ(lp.solve(50, 1e-12), LpStatus::bad_input);
  lp.resize(1, 2);
  lp.a(0, 0) = std::numeric_limits<double>::quiet_NaN();
  lp.upper(0) = lp.upper(1) = 1.0;
  EXPECT_EQ(lp.solve(50, 1e-12), LpStatus::bad_input);
}

// Random programs: the simplex's optimum equals the best of all vertices, enumerated by
// choosing which m columns are basic and putting every other variable at one of its bounds.
TEST(BoundedLp, MatchesVertexEnumerationOnRandomPrograms) {
  constexpr int m = 2, n = 5;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coef(-1.0, 1.0), bound(0.2, 1.5);
  int feasible_cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    double A[m][n], b[m], c[n], ub[n];
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < m; ++i) A[i][j] = coef(rng);
      c[j] = coef(rng);
      ub[j] = bound(rng);
    }
    // A right-hand side from a random point inside the box, or occasionally outside.
    for (int i = 0; i < m; ++i) {
      b[i] = 0.0;
      for (int j = 0; j < n; ++j) b[i] += A[i][j] * ub[j] * (trial % 7 == 0 ? 1.6 : 0.5);
    }
    // Enumerate: basic pair (p, q), the rest at 0 or ub.
    double best = std::numeric_limits<double>::infinity();
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) {
        const double det = A[0][p] * A[1][q] - A[0][q] * A[1][p];
        if (std::abs(det) < 1e-9) continue;
        for (int mask = 0; mask < (1 << n); ++mask) {
          double x[n];
          double r0 = b[0], r1 = b[1];
          bool skip = false;
          for (int j = 0; j < n; ++j) {
            if (j == p || j == q) continue;
            x[j] = (mask >> j) & 1 ? ub[j] : 0.0;
            if (((mask >> p) & 1) || ((mask >> q) & 1)) skip = true;
            r0 -= A[0][j] * x[j];
            r1 -= A[1][j] * x[j];
          }
          if (skip) continue;
          x[p] = (r0 * A[1][q] - r1 * A[0][q]) / det;
          x[q] = (A[0][p] * r1 - A[1][p] * r0) / det;
          if (x[p] < -1e-12 || x[p] > ub[p] + 1e-12 || x[q] < -1e-12 || x[q] > ub[q] + 1e-12)
            continue;
          double cost = 0.0;
          for (int j = 0; j < n; ++j) cost += c[j] * x[j];
          best = std::min(best, cost);
        }
      }
    BoundedLp<double, m, n> lp;
    lp.resize(m, n);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) lp.a(i, j) = A[i][j];
      lp.b(i) = b[i];
    }
    for (int j = 0; j < n; ++j) {
      lp.cost(j) = c[j];
      lp.upper(j) = ub[j];
    }
    // The same program warm-started from a random corner of the box: the same decision
    // and the same optimal cost.
    BoundedLp<double, m, n> warm = lp;
    for (int j = 0; j < n; ++j) warm.start_at_upper(j, ((trial * 7 + j * 3) % 5) < 2);
    const LpStatus st = lp.solve(200, 1e-12);
    const LpStatus wst = warm.solve(200, 1e-12);
    EXPECT_EQ(wst, st) << "trial " << trial;
    if (!std::isfinite(best)) {
      EXPECT_EQ(st, LpStatus::infeasible) << "trial " << trial;
      continue;
    }
    if (wst == LpStatus::optimal) {
      double wcost = 0.0;
      for (int j = 0; j < n; ++j) wcost += c[j] * warm.x(j);
      EXPECT_NEAR(wcost, best, 1e-10) << "trial " << trial;
    }
    ++feasible_cases;
    ASSERT_EQ(st, LpStatus::optimal) << "trial " << trial;
    double cost = 0.0, r0 = b[0], r1 = b[1];
    for (int j = 0; j < n; ++j) {
      const double xj = lp.x(j);
      EXPECT_GE(xj, 0.0);
      EXPECT_LE(xj, ub[j]);
      cost += c[j] * xj;
      r0 -= A[0][j] * xj;
      r1 -= A[1][j] * xj;
    }
    EXPECT_NEAR(r0, 0.0, 1e-10) << "trial " << trial;
    EXPECT_NEAR(r1, 0.0, 1e-10) << "trial " << trial;
    EXPECT_NEAR(cost, best, 1e-10) << "trial " << trial;
  }
  EXPECT_GT(feasible_cases, 200);  // the sample exercises phase 2, not only infeasibility
}

TEST(BoundedLp, SolveAllocatesNothing) {
  BoundedLp<double, 6, 60> lp;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coef(-1.0, 1.0);
  lp.resize(6, 60);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 60; ++j) lp.a(i, j) = coef(rng);
    lp.b(i) = 0.3 * coef(rng);
  }
  for (int j = 0; j < 60; ++j) {
    lp.upper(j) = 1.0;
    lp.cost(j) = 1.0 + j;
  }
  rtmanip::test::AllocationCounter counter;
  const LpStatus st = lp.solve(400, 1e-12);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(st, LpStatus::optimal);
}

// Chvatal's example of cycling (V. Chvatal, Linear Programming, 1983, ch. 3): maximise
// 10 x1 - 57 x2 - 9 x3 - 24 x4 subject to
//   0.5 x1 - 5.5 x2 - 2.5 x3 + 9 x4 <= 0,   0.5 x1 - 1.5 x2 - 0.5 x3 + x4 <= 0,   x1 <= 1,
// x >= 0, with slacks x5, x6, x7. Its optimum is 1 at x = (1, 0, 1, 0), slacks (2, 0, 0):
// both first rows are degenerate at the start, and the largest-coefficient rule cycles
// through six degenerate bases without end. Here it is the minimisation of the negated
// cost, every bound 100 (none binding at the optimum). With the largest-coefficient rule
// alone (Bland's rule switched off) this solve cycles until max_pivots and returns
// pivot_limit; Bland's smallest-index rule, taken after a run of degenerate pivots, ends it.
TEST(BoundedLp, SolvesChvatalsCyclingExampleByBlandsRule) {
  const double A[3][7] = {{0.5, -5.5, -2.5, 9.0, 1.0, 0.0, 0.0},
                          {0.5, -1.5, -0.5, 1.0, 0.0, 1.0, 0.0},
                          {1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0}};
  const double b[3] = {0.0, 0.0, 1.0};
  const double c[7] = {-10.0, 57.0, 9.0, 24.0, 0.0, 0.0, 0.0};
  BoundedLp<double, 3, 7> lp;
  lp.resize(3, 7);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 7; ++j) lp.a(i, j) = A[i][j];
    lp.b(i) = b[i];
  }
  for (int j = 0; j < 7; ++j) {
    lp.cost(j) = c[j];
    lp.upper(j) = 100.0;
  }
  ASSERT_EQ(lp.solve(1000, 1e-12), LpStatus::optimal) << lp.pivots() << " pivots";
  const double x_opt[7] = {1.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.0};
  double cost = 0.0;
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(lp.x(j), x_opt[j], 1e-12) << "x" << j + 1;
    cost += c[j] * lp.x(j);
  }
  EXPECT_NEAR(cost, -1.0, 1e-12);
}

// The cap on pivots: min x0 - x1 subject to x0 + x1 = 1, 0 <= x <= 1. Phase 1 (the
// largest-gain rule, the first of equal gains): pivot 1 takes x0 to its bound of 1 (a bound
// flip, the artificial down to 0), pivot 2 brings x1 into the basis at 0 in the artificial's
// place (degenerate); the point (1, 0) is feasible, with cost 1. Phase 2 needs pivot 3 to
// move to the optimum (0, 1), cost -1. With max_pivots 2 the solve stops at the feasible,
// not optimal, point and says so; with 3 it reaches the optimum.
TEST(BoundedLp, PivotCapInPhaseTwoIsPivotLimitAtAFeasiblePoint) {
  const auto solve = [](int cap, BoundedLp<double, 1, 2>& lp) {
    lp.resize(1, 2);
    lp.a(0, 0) = 1.0;
    lp.a(0, 1) = 1.0;
    lp.b(0) = 1.0;
    lp.cost(0) = 1.0;
    lp.cost(1) = -1.0;
    lp.upper(0) = 1.0;
    lp.upper(1) = 1.0;
    return lp.solve(cap, 1e-12);
  };
  BoundedLp<double, 1, 2> lp;
  EXPECT_EQ(solve(2, lp), LpStatus::pivot_limit);
  EXPECT_TRUE(lp.feasible());
  EXPECT_EQ(lp.pivots(), 2);
  EXPECT_NEAR(lp.x(0), 1.0, kTol);
  EXPECT_NEAR(lp.x(1), 0.0, kTol);
  EXPECT_EQ(solve(3, lp), LpStatus::optimal);
  EXPECT_EQ(lp.pivots(), 3);
  EXPECT_NEAR(lp.x(0), 0.0, kTol);
  EXPECT_NEAR(lp.x(1), 1.0, kTol);
}

// Programs of the near-minimum-time controller's form and size (6 equality rows, 2 N n
// variables for N = 3 inputs and horizons n up to its capacity of 32: 192 variables), drawn
// and solved by HiGHS in tests/data/bounded_lp/make_programs.py (which states how they are
// built and why each optimum is known to within its value_tolerance). Solved here with the
// controller's settings: max_pivots 400 and tolerance sqrt(eps) / 100.
TEST(BoundedLp, ControllerSizedProgramsMatchHighs) {
  const std::filesystem::path file =
      std::filesystem::path(RTMANIP_SOURCE_DIR) / "tests/data/bounded_lp/programs.json";
  std::ifstream in(file);
  ASSERT_TRUE(in) << file;
  const nlohmann::json doc = nlohmann::json::parse(in);
  constexpr int kM = 6, kV = 192;
  const double tolerance = std::sqrt(std::numeric_limits<double>::epsilon()) * 1e-2;
  int feasible = 0, infeasible = 0, largest = 0;
  BoundedLp<double, kM, kV> lp;
  for (std::size_t p = 0; p < doc.at("programs").size(); ++p) {
    const auto& prog = doc.at("programs")[p];
    const int m = prog.at("rows").get<int>(), n = prog.at("vars").get<int>();
    ASSERT_EQ(m, kM) << "program " << p;
    ASSERT_LE(n, kV) << "program " << p;
    largest = std::max(largest, n);
    const auto A = prog.at("A").get<std::vector<std::vector<double>>>();
    const auto b = prog.at("b").get<std::vector<double>>();
    const auto ub = prog.at("upper").get<std::vector<double>>();
    const auto c = prog.at("cost").get<std::vector<double>>();
    lp.resize(m, n);
    double b1 = 0.0;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j)
        lp.a(i, j) = A[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      lp.b(i) = b[static_cast<std::size_t>(i)];
      b1 += std::abs(b[static_cast<std::size_t>(i)]);
    }
    for (int j = 0; j < n; ++j) {
      lp.cost(j) = c[static_cast<std::size_t>(j)];
      lp.upper(j) = ub[static_cast<std::size_t>(j)];
    }
    const LpStatus st = lp.solve(400, tolerance);
    if (!prog.at("feasible").get<bool>()) {
      ++infeasible;
      EXPECT_EQ(st, LpStatus::infeasible) << "program " << p << " (" << n << " variables)";
      continue;
    }
    ++feasible;
    ASSERT_EQ(st, LpStatus::optimal)
        << "program " << p << " (" << n << " variables), " << lp.pivots() << " pivots";
    // The point: within its bounds, on the rows to the acceptance bound of phase 1
    // (tolerance (1 + |b|_1)), and its cost HiGHS's optimum to the stated tolerance.
    double cost = 0.0;
    std::vector<double> r(b);
    for (int j = 0; j < n; ++j) {
      const double xj = lp.x(j);
      EXPECT_GE(xj, 0.0);
      EXPECT_LE(xj, ub[static_cast<std::size_t>(j)]);
      cost += c[static_cast<std::size_t>(j)] * xj;
      for (int i = 0; i < m; ++i)
        r[static_cast<std::size_t>(i)] -=
            A[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] * xj;
    }
    for (int i = 0; i < m; ++i)
      EXPECT_LE(std::abs(r[static_cast<std::size_t>(i)]), tolerance * (1.0 + b1))
          << "program " << p << ", row " << i;
    EXPECT_NEAR(cost, prog.at("optimum").get<double>(), prog.at("value_tolerance").get<double>())
        << "program " << p << " (" << n << " variables), " << lp.pivots() << " pivots";
  }
  // The data holds what it claims: both outcomes, and the controller's largest program.
  EXPECT_GE(feasible, 10);
  EXPECT_GE(infeasible, 3);
  EXPECT_EQ(largest, kV);
}

}  // namespace
