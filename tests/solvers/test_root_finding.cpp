// 1-D root finding with NLopt: known roots to 1e-12, the sign-change check, the rescue
// when |f| has a local minimum that is not a root, non-finite values, and the scan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "rtmanip/solvers/root_finding.hpp"

namespace {
using rtmanip::solvers::bracket_sign_changes;
using rtmanip::solvers::find_root;
using rtmanip::solvers::RootOptions;
using rtmanip::solvers::SolverError;

// The default options ask for xtol_abs 1e-13, so 1e-12 leaves a factor 10 of margin; a
// root found by a minimiser of |f| without the bracket check would typically be off by
// far more than that when it stops early.
constexpr double kRootTol = 1e-12;

std::string message_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const SolverError& e) {
    return e.what();
  }
  return "(no SolverError thrown)";
}

TEST(FindRoot, CosineOnOneTwoIsHalfPi) {
  const auto r = find_root([](double x) { return std::cos(x); }, 1.0, 2.0);
  EXPECT_NEAR(r.x, std::numbers::pi / 2, kRootTol);
  EXPECT_EQ(r.status.rfind("NLOPT_", 0), 0u) << r.status;
  // The verified bracket holds the true root and is no wider than 2 xtol_abs (+ ulps).
  EXPECT_LE(r.bracket_lo, std::numbers::pi / 2);
  EXPECT_GE(r.bracket_hi, std::numbers::pi / 2);
  EXPECT_LE(r.bracket_width, 2.5e-13);
  EXPECT_LE(std::abs(r.fx), 1e-12);
  EXPECT_GT(r.evaluations, 2);
}

TEST(FindRoot, WallisCubic) {
  // x^3 - 2x - 5 = 0 has the single real root 2.0945514815423265... (Wallis's example).
  const auto f = [](double x) { return x * x * x - 2.0 * x - 5.0; };
  const auto r = find_root(f, 2.0, 3.0);
  EXPECT_NEAR(r.x, 2.0945514815423265, kRootTol);
  EXPECT_LE(std::abs(f(r.x)), 1e-11);  // |f'| ~ 11 at the root
}

TEST(FindRoot, CubicWithThreeRootsReturnsOneOfThem) {
  const auto f = [](double x) { return (x - 1.0) * (x - 2.0) * (x - 3.0); };
  const auto r = find_root(f, 0.5, 3.7);
  const double nearest = std::round(r.x);
  EXPECT_TRUE(nearest == 1.0 || nearest == 2.0 || nearest == 3.0) << r.x;
  EXPECT_NEAR(r.x, nearest, kRootTol);
}

// f = (x - 0.2)^2 + 1e-3 - 20 max(0, x - 0.9) on [0, 1]: |f| has a local minimum of 1e-3
// at x = 0.2, right downhill from the regula-falsi guess 0.03, and the only root is where
// the steep ramp after 0.9 pulls f below zero: x^2 - 20.4 x + 18.041 = 0.
double near_touching(double x) {
  return (x - 0.2) * (x - 0.2) + 1e-3 - 20.0 * std::max(0.0, x - 0.9);
}
const double kNearTouchingRoot = (20.4 - std::sqrt(20.4 * 20.4 - 4.0 * 18.041)) / 2.0;

TEST(FindRoot, LocalMinimumOfAbsFIsNotTakenForTheRoot) {
  const auto r = find_root(near_touching, 0.0, 1.0);
  EXPECT_NEAR(r.x, kNearTouchingRoot, kRootTol);
  EXPECT_GE(r.restarts, 1) << "the rescue path was not exercised; the test lost its point";
}

TEST(FindRoot, WithoutRestartsTheMissedRootIsReported) {
  // Same function with the rescue disabled: NLopt stops at the false minimum x = 0.2 and
  // the error must say so rather than return it.
  RootOptions o;
  o.max_restarts = 0;
  const std::string msg =
      message_of([&] { (void)find_root(near_touching, 0.0, 1.0, o, "test root"); });
  EXPECT_NE(msg.find("NLopt: test root on [0, 1]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("root missed"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ended at x = 0.19999"), std::string::npos) << msg;
}

TEST(FindRoot, BracketWithoutSignChangeThrows) {
  const std::string msg = message_of(
      [] { (void)find_root([](double x) { return x * x + 1.0; }, -1.0, 1.0, {}, "mode 3"); });
  EXPECT_NE(msg.find("NLopt: mode 3 on [-1, 1]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no sign change"), std::string::npos) << msg;
  EXPECT_NE(msg.find("f(a) = 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("f(b) = 2"), std::string::npos) << msg;
}

TEST(FindRoot, NonFiniteValueThrows) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // At a bracket end.
  std::string msg = message_of(
      [&] { (void)find_root([&](double x) { return x < 1.9 ? x - 1.5 : nan; }, 1.0, 2.0); });
  EXPECT_NE(msg.find("is not finite"), std::string::npos) << msg;
  // Inside the bracket, where the first (regula-falsi) guess 1.5 lands.
  msg = message_of([&] {
    (void)find_root([&](double x) { return std::abs(x - 1.5) < 0.1 ? nan : x - 1.5; }, 1.0, 2.0);
  });
  EXPECT_NE(msg.find("is not finite"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nan"), std::string::npos) << msg;
}

TEST(FindRoot, ExceptionFromFunctionPropagatesUnchanged) {
  EXPECT_THROW((void)find_root(
                   [](double x) -> double {
                     if (x > 1.2 && x < 1.8) throw std::domain_error("model undefined");
                     return x - 1.5;
                   },
                   1.0, 2.0),
               std::domain_error);
}

TEST(FindRoot, InvalidOptionsAndBracketThrow) {
  RootOptions o;
  o.xtol_abs = -1.0;
  EXPECT_THROW((void)find_root([](double x) { return x; }, -1.0, 1.0, o), SolverError);
  EXPECT_THROW((void)find_root([](double x) { return x; }, 1.0, -1.0), SolverError);
}

TEST(BracketSignChanges, AllRootsOfSineInOrder) {
  const auto f = [](double x) { return std::sin(x); };
  const auto brackets = bracket_sign_changes(f, 0.5, 20.0, 200);
  // sin has the roots k pi, k = 1..6, in [0.5, 20] (7 pi = 21.99 is outside).
  ASSERT_EQ(brackets.size(), 6u);
  for (std::size_t i = 0; i < brackets.size(); ++i) {
    const double root = static_cast<double>(i + 1) * std::numbers::pi;
    EXPECT_LT(brackets[i].first, root);
    EXPECT_GT(brackets[i].second, root);
    EXPECT_NEAR(brackets[i].second - brackets[i].first, 19.5 / 200.0, 1e-12);
    const auto r = find_root(f, brackets[i].first, brackets[i].second);
    // xtol_rel 1e-14 of |x| <= 19 plus xtol_abs: 1e-12 still holds.
    EXPECT_NEAR(r.x, root, kRootTol) << "root " << i + 1;
  }
}

TEST(BracketSignChanges, ExactZeroOnTheGridIsReportedOnce) {
  // Grid 0, 0.5, 1, 1.5, 2 hits the root 1 exactly.
  const auto f = [](double x) { return x - 1.0; };
  const auto brackets = bracket_sign_changes(f, 0.0, 2.0, 4);
  ASSERT_EQ(brackets.size(), 1u);
  EXPECT_EQ(brackets[0].first, 1.0);
  EXPECT_EQ(brackets[0].second, 1.0);
  const auto r = find_root(f, brackets[0].first, brackets[0].second);
  EXPECT_EQ(r.x, 1.0);
  EXPECT_EQ(r.status, "EXACT_ZERO_AT_BRACKET_END");
}

TEST(BracketSignChanges, BadArgumentsAndNaNThrow) {
  const auto f = [](double x) { return std::sin(x); };
  EXPECT_THROW((void)bracket_sign_changes(f, 0.0, 1.0, 0), SolverError);
  EXPECT_THROW((void)bracket_sign_changes(f, 1.0, 0.0, 10), SolverError);
  EXPECT_THROW((void)bracket_sign_changes([](double x) { return std::log(x - 0.5); }, 0.0, 1.0, 10),
               SolverError);
}

}  // namespace
