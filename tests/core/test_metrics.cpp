// Step-response metrics on sampled signals with known analytic answers.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "rtmanip/core/metrics.hpp"

namespace {
using namespace rtmanip;

struct Signal {
  std::vector<double> t, y;
};

Signal sample(const std::function<double(double)>& f, double t_end, double dt) {
  Signal s;
  const long n = std::lround(t_end / dt);
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;
    s.t.push_back(t);
    s.y.push_back(f(t));
  }
  return s;
}

// Bisection for g(t) = 0 on [lo, hi] with a sign change, to 1e-14 s.
double bisect(const std::function<double(double)>& g, double lo, double hi) {
  double glo = g(lo);
  EXPECT_LT(glo * g(hi), 0.0) << "no sign change in [" << lo << ", " << hi << "]";
  while (hi - lo > 1e-14) {
    const double mid = 0.5 * (lo + hi);
    const double gm = g(mid);
    if ((gm < 0.0) == (glo < 0.0)) {
      lo = mid;
      glo = gm;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// Unit step response of w^2 / (s^2 + 2 zeta w s + w^2), 0 < zeta < 1.
struct SecondOrder {
  double zeta = 0.5, wn = 2.0;
  [[nodiscard]] double wd() const { return wn * std::sqrt(1.0 - zeta * zeta); }
  [[nodiscard]] double y(double t) const {
    return 1.0 -
           std::exp(-zeta * wn * t) *
               (std::cos(wd() * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd() * t));
  }
  [[nodiscard]] double dy(double t) const {  // impulse response
    return wn / std::sqrt(1.0 - zeta * zeta) * std::exp(-zeta * wn * t) * std::sin(wd() * t);
  }
};

// Linear interpolation of a crossing between samples dt apart misplaces it by at most
// (dt^2 / 8) max|y''| / |y'(t_cross)|; the tests allow twice that bound.
double interpolation_bound(double dt, double max_ypp, double slope) {
  return 2.0 * dt * dt / 8.0 * max_ypp / std::abs(slope);
}

// zeta = 0.5, w_n = 2 sampled at 1 ms for 15 s.
TEST(StepMetrics, UnderdampedSecondOrderMatchesClosedForm) {
  const SecondOrder so;
  const double dt = 1e-3;
  const Signal s = sample([&](double t) { return so.y(t); }, 15.0, dt);
  const StepMetrics m = step_metrics(s.t, s.y, 0.0, 1.0);
  ASSERT_TRUE(m.ok) << m.error;

  // Overshoot 100 exp(-pi zeta / sqrt(1 - zeta^2)) = 16.303 %; sampled peak within 0.01 %.
  const double os =
      100.0 * std::exp(-std::numbers::pi * so.zeta / std::sqrt(1.0 - so.zeta * so.zeta));
  EXPECT_NEAR(m.overshoot_percent, os, 0.01);
  EXPECT_NEAR(m.peak_time, std::numbers::pi / so.wd(), dt);

  // Rise time: the 10 % and 90 % crossings lie before the first peak, where y rises
  // monotonically; found by bisection on the closed form.
  const double tp = std::numbers::pi / so.wd();
  const double t10 = bisect([&](double t) { return so.y(t) - 0.1; }, 0.0, tp);
  const double t90 = bisect([&](double t) { return so.y(t) - 0.9; }, 0.0, tp);
  const double max_ypp = so.wn * so.wn / std::sqrt(1.0 - so.zeta * so.zeta);  // |y''| bound
  const double tol_rise =
      interpolation_bound(dt, max_ypp, so.dy(t10)) + interpolation_bound(dt, max_ypp, so.dy(t90));
  EXPECT_NEAR(m.rise_time, t90 - t10, tol_rise);
  EXPECT_LT(tol_rise, 1e-5);

  // 2 % settling: the last time |y - 1| = 0.02. Scan the closed form backwards on a 1e-5 s
  // grid (much finer than the 1 ms samples) for the last band exit, then bisect.
  const auto outside = [&](double t) { return std::abs(so.y(t) - 1.0) - 0.02; };
  double t_hi = 15.0;
  while (outside(t_hi - 1e-5) <= 0.0) t_hi -= 1e-5;
  const double ts = bisect(outside, t_hi - 1e-5, t_hi);
  const double tol_settle = interpolation_bound(dt, max_ypp, so.dy(ts));
  EXPECT_NEAR(m.settling_time, ts, tol_settle);
  // Sanity against the envelope estimate 4 / (zeta w_n) = 4 s (it is only an estimate).
  EXPECT_GT(m.settling_time, 2.5);
  EXPECT_LT(m.settling_time, 4.5);

  EXPECT_NEAR(m.steady_state_error, 1.0 - so.y(15.0), 1e-15);
  EXPECT_DOUBLE_EQ(m.peak_abs_error, 1.0);  // the initial error at t = 0
}

// First order y = K (1 - e^(-t/tau)): rise time tau ln 9, 2 % settling tau ln 50, no
// overshoot. Sampled at 1 ms; bound as above with |y''| <= K / tau^2.
TEST(StepMetrics, FirstOrderRiseAndSettling) {
  const double tau = 0.5, k = 2.0, dt = 1e-3;
  const Signal s = sample([&](double t) { return k * (1.0 - std::exp(-t / tau)); }, 6.0, dt);
  const StepMetrics m = step_metrics(s.t, s.y, 0.0, k);
  ASSERT_TRUE(m.ok);
  const auto slope = [&](double t) { return k / tau * std::exp(-t / tau); };
  const double ypp = k / (tau * tau);
  const double t10 = tau * std::log(1.0 / 0.9), t90 = tau * std::log(10.0);
  EXPECT_NEAR(m.rise_time, tau * std::log(9.0),
              interpolation_bound(dt, ypp, slope(t10)) + interpolation_bound(dt, ypp, slope(t90)));
  const double ts = tau * std::log(50.0);
  EXPECT_NEAR(m.settling_time, ts, interpolation_bound(dt, ypp, slope(ts)));
  EXPECT_EQ(m.overshoot_percent, 0.0);
  EXPECT_NEAR(m.steady_state_error, k * std::exp(-6.0 / tau), 1e-15);
}

// Options: a 5 % band gives tau ln 20; 5-95 % rise gives tau ln 19.
TEST(StepMetrics, ConfigurableBandAndRiseLevels) {
  const double tau = 0.3, dt = 1e-4;
  const Signal s = sample([&](double t) { return 1.0 - std::exp(-t / tau); }, 4.0, dt);
  const StepMetrics m = step_metrics(s.t, s.y, 0.0, 1.0, {0.05, 0.05, 0.95});
  ASSERT_TRUE(m.ok);
  EXPECT_NEAR(m.settling_time, tau * std::log(20.0), 1e-6);
  EXPECT_NEAR(m.rise_time, tau * std::log(19.0), 1e-6);
}

// A negative step from 2 to -1 with the same shapes: the metrics are unchanged.
TEST(StepMetrics, NegativeStepDirection) {
  const double tau = 0.5, dt = 1e-3;
  const Signal s =
      sample([&](double t) { return 2.0 - 3.0 * (1.0 - std::exp(-t / tau)); }, 6.0, dt);
  const StepMetrics m = step_metrics(s.t, s.y, 2.0, -1.0);
  ASSERT_TRUE(m.ok);
  EXPECT_NEAR(m.rise_time, tau * std::log(9.0), 1e-5);
  EXPECT_NEAR(m.settling_time, tau * std::log(50.0), 1e-5);
  EXPECT_EQ(m.overshoot_percent, 0.0);
  EXPECT_NEAR(m.steady_state_error, -1.0 - s.y.back(), 1e-15);
  EXPECT_LT(m.steady_state_error, 0.0);  // y ends above the (negative) target
  EXPECT_DOUBLE_EQ(m.peak_abs_error, 3.0);

  // Underdamped going down: overshoot below the target counts as overshoot.
  const SecondOrder so;
  const Signal s2 = sample([&](double t) { return 1.0 - 3.0 * so.y(t); }, 15.0, dt);
  const StepMetrics m2 = step_metrics(s2.t, s2.y, 1.0, -2.0);
  ASSERT_TRUE(m2.ok);
  EXPECT_NEAR(m2.overshoot_percent,
              100.0 * std::exp(-std::numbers::pi * so.zeta / std::sqrt(1.0 - so.zeta * so.zeta)),
              0.01);
}

// A sustained oscillation never settles (+inf); a response that stops at half the step
// never rises to 90 % (+inf) and never settles.
TEST(StepMetrics, NeverSettlesAndNeverRises) {
  const Signal osc = sample([](double t) { return 1.0 + 0.5 * std::sin(3.0 * t); }, 10.0, 1e-3);
  const StepMetrics m = step_metrics(osc.t, osc.y, 0.0, 1.0);
  ASSERT_TRUE(m.ok);
  EXPECT_EQ(m.settling_time, std::numeric_limits<double>::infinity());
  EXPECT_NEAR(m.overshoot_percent, 50.0, 1e-3);

  const Signal half = sample([](double t) { return 0.5 * (1.0 - std::exp(-t)); }, 10.0, 1e-3);
  const StepMetrics mh = step_metrics(half.t, half.y, 0.0, 1.0);
  ASSERT_TRUE(mh.ok);
  EXPECT_EQ(mh.rise_time, std::numeric_limits<double>::infinity());
  EXPECT_EQ(mh.settling_time, std::numeric_limits<double>::infinity());
  EXPECT_NEAR(mh.steady_state_error, 0.5, 1e-4);

  // Never leaving the start value: no rise at all.
  const std::vector<double> t = {0.0, 1.0, 2.0}, y = {0.0, 0.0, 0.0};
  EXPECT_EQ(step_metrics(t, y, 0.0, 1.0).rise_time, std::numeric_limits<double>::infinity());
}

TEST(StepMetrics, InvalidInputAndZeroStep) {
  const std::vector<double> t = {0.0, 1.0, 2.0}, y = {0.0, 0.5};
  const StepMetrics bad = step_metrics(t, y, 0.0, 1.0);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error, nullptr);
  EXPECT_TRUE(std::isnan(bad.rise_time));

  const std::vector<double> t_back = {0.0, 2.0, 1.0}, y3 = {0.0, 0.5, 1.0};
  EXPECT_FALSE(step_metrics(t_back, y3, 0.0, 1.0).ok);
  const std::vector<double> y_nan = {0.0, std::nan(""), 1.0};
  EXPECT_FALSE(step_metrics(t, y_nan, 0.0, 1.0).ok);

  // A zero step: the relative metrics are NaN, the errors are still defined.
  const std::vector<double> yz = {0.0, 0.2, -0.1};
  const StepMetrics z = step_metrics(t, yz, 0.0, 0.0);
  ASSERT_TRUE(z.ok);
  EXPECT_TRUE(std::isnan(z.rise_time));
  EXPECT_TRUE(std::isnan(z.overshoot_percent));
  EXPECT_TRUE(std::isnan(z.settling_time));
  EXPECT_DOUBLE_EQ(z.steady_state_error, 0.1);
  EXPECT_DOUBLE_EQ(z.peak_abs_error, 0.2);
}

}  // namespace
