// Position control of the flexible link with the paper's modified PID (Section 7,
// Figs. 7-9) and the free swing with 1..4 modes (Section 6, Figs. 3-5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "rtmanip/control/constant_command.hpp"
#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/metrics.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/solvers/cvode.hpp"
#include "rtmanip/solvers/assumed_modes.hpp"

namespace {

using rtmanip::FlexibleLink;
using rtmanip::Shortening;
constexpr double kPi = std::numbers::pi;
constexpr double kTarget = kPi / 4;

rtmanip::ModifiedPidParams<double> paper_gains() {
  rtmanip::ModifiedPidParams<double> g;  // Section 7
  g.kp = 0.9960;
  g.ki = 2.0462;
  g.kd = 0.7207;
  g.b = 0.3;
  g.n = 5000;
  return g;
}

struct Response {
  std::vector<double> t, theta, tip_x, tip_y;
};

template <class P, class Advancer>
Response run(const P& plant, const FlexibleLink<2>& kin, Advancer adv, double duration) {
  rtmanip::ModifiedPid<double> pid(paper_gains(), 1e-3);
  const auto r = rtmanip::Vector<double, 1>::Constant(kTarget);
  rtmanip::RecordingSink<P, rtmanip::Vector<double, 1>> sink(20001);
  const auto x0 = P::State::Zero().eval();
  (void)rtmanip::simulate(
      plant, pid, [r](double) { return r; }, std::move(adv), 1e-3, x0,
      rtmanip::sample_count(duration, 1e-3), sink);
  Response out;
  for (std::size_t k = 0; k < sink.size(); ++k) {
    out.t.push_back(sink.t()[k]);
    out.theta.push_back(sink.x()[k](0));
    const auto tip = kin.tip_position(sink.x()[k]);
    out.tip_x.push_back(tip(0));
    out.tip_y.push_back(tip(1));
  }
  return out;
}

FlexibleLink<2> paper_link() {
  const auto p = rtmanip::solvers::paper_table1(1, 1, Shortening::paper);
  return FlexibleLink<2>(p, rtmanip::solvers::flexible_link_modal_data<2>(p));
}

// The computed step metrics, pinned. The tolerance comes from RK4's error at h = 1 ms,
// estimated by halving the plant step (substeps 2): the metrics move by at most 2.3e-10
// percentage points of overshoot and 2.4e-10 s of settling time (nonlinear; the linearized
// plant 2e-11 and 8e-11), and CVODE at rtol 1e-12 agrees with the halved step to 3e-11.
// Ten times the larger estimate, rounded up: 2.5e-9 for both (the tests re-measure the
// estimate and require it to stay below a tenth of that).
constexpr double kOvershootTol = 2.5e-9;  // percentage points
constexpr double kSettlingTol = 2.5e-9;   // s

struct Expected {
  double overshoot_percent, settling_time_s;
};

void expect_paper_like(const Response& r, const Response& halved, const char* what,
                       const Expected& e) {
  const rtmanip::StepMetrics m = rtmanip::step_metrics(r.t, r.theta, 0.0, kTarget);
  ASSERT_TRUE(m.ok) << m.error;
  const rtmanip::StepMetrics mh = rtmanip::step_metrics(halved.t, halved.theta, 0.0, kTarget);
  ASSERT_TRUE(mh.ok) << mh.error;
  std::printf("%s: overshoot %.12g %%, settling %.12g s; halved step: %.3g, %.3g\n", what,
              m.overshoot_percent, m.settling_time, m.overshoot_percent - mh.overshoot_percent,
              m.settling_time - mh.settling_time);
  EXPECT_LT(std::abs(m.overshoot_percent - mh.overshoot_percent), 0.1 * kOvershootTol) << what;
  EXPECT_LT(std::abs(m.settling_time - mh.settling_time), 0.1 * kSettlingTol) << what;
  // The paper reads "about 2 %" overshoot and "about 2.5 s" to steady state off Fig. 7.
  // The overshoot is NOT reproduced: this model gives 0.21 % nonlinear and 0.50 %
  // linearized (see docs/papers/seed-000-flexible-link.md); the settling time (2 % band)
  // is within the reading of a plot.
  EXPECT_NEAR(m.overshoot_percent, e.overshoot_percent, kOvershootTol)
      << what << " (the paper: about 2 %, not met)";
  EXPECT_NEAR(m.settling_time, e.settling_time_s, kSettlingTol)
      << what << " (the paper: about 2.5 s)";
  EXPECT_LT(std::abs(kTarget - r.theta.back()), 1e-3) << what;  // the bound at 10 s
  // Tip reverse motion (Figs. 8-9): the tip's first excursion beyond 0.1 % of the step
  // (0.8 mrad, a dip visible at the figures' scale) is against the commanded direction.
  const double psi0 = std::atan2(r.tip_x[0], -r.tip_y[0]);
  bool decided = false, reverse = false;
  for (std::size_t k = 0; k < r.t.size() && !decided; ++k) {
    const double d = std::atan2(r.tip_x[k], -r.tip_y[k]) - psi0;
    if (std::abs(d) > 1e-3 * kTarget) {
      decided = true;
      reverse = d < 0;
    }
  }
  EXPECT_TRUE(reverse) << what;
  ::testing::Test::RecordProperty(std::string(what) + "_overshoot_percent",
                                  std::to_string(m.overshoot_percent));
  ::testing::Test::RecordProperty(std::string(what) + "_settling_time_s",
                                  std::to_string(m.settling_time));
}

TEST(FlexibleLinkPositionControl, NonlinearPlantRk4) {
  const FlexibleLink<2> link = paper_link();
  expect_paper_like(run(link, link, rtmanip::FixedStep<rtmanip::Rk4>{1}, 10.0),
                    run(link, link, rtmanip::FixedStep<rtmanip::Rk4>{2}, 10.0), "nonlinear",
                    {0.206953471632, 2.36301270592});
}

TEST(FlexibleLinkPositionControl, LinearizedPlantOfEq27) {
  const FlexibleLink<2> link = paper_link();
  const auto eq = link.equilibrium_at_angle(kTarget);
  ASSERT_TRUE(eq.ok);
  const auto lin = link.linearize_at(eq.q, eq.torque);
  ASSERT_TRUE(lin.ok);
  const rtmanip::FlexibleLinkLinearized<2> plant(lin);
  expect_paper_like(run(plant, link, rtmanip::FixedStep<rtmanip::Rk4>{1}, 10.0),
                    run(plant, link, rtmanip::FixedStep<rtmanip::Rk4>{2}, 10.0), "linearized",
                    {0.502548759739, 2.12067294033});
}

TEST(FlexibleLinkPositionControl, Rk4AgreesWithCvode) {
  // The one loop with RK4 at 1 ms against CVODE (rtol 1e-10) over 3 s: the hub angle
  // agrees to 1e-6 rad (RK4's error at h = 1 ms for the 7 Hz second mode, ~(wh)^4).
  const FlexibleLink<2> link = paper_link();
  const Response a = run(link, link, rtmanip::FixedStep<rtmanip::Rk4>{1}, 3.0);
  rtmanip::solvers::CvodeOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  const Response b = run(link, link, rtmanip::solvers::CvodeAdvancer<FlexibleLink<2>>(o), 3.0);
  ASSERT_EQ(a.theta.size(), b.theta.size());
  double d = 0.0;
  for (std::size_t k = 0; k < a.theta.size(); ++k)
    d = std::max(d, std::abs(a.theta[k] - b.theta[k]));
  EXPECT_LT(d, 1e-6);
}

template <int N>
std::vector<rtmanip::Vector<double, 2>> swing_tip(double duration) {
  const auto p = rtmanip::solvers::paper_table1(1, 1, Shortening::paper);
  const FlexibleLink<N> link(p, rtmanip::solvers::flexible_link_modal_data<N>(p));
  typename FlexibleLink<N>::State x = FlexibleLink<N>::State::Zero();
  x(0) = kPi / 6;
  std::vector<rtmanip::Vector<double, 2>> tip;
  for (int k = 0; k < static_cast<int>(duration / 1e-3); ++k) {
    tip.push_back(link.tip_position(x));
    x = rtmanip::Rk4::step(link, 1e-3 * k, x, FlexibleLink<N>::Input::Zero(), 1e-3);
  }
  return tip;
}

TEST(FlexibleLinkFreeSwing, TipDifferencesShrinkWithModeCount) {
  // Section 6: one mode differs clearly from two or more; two or more are alike. Over 5 s
  // the largest tip X difference against 4 modes must decrease from n = 1 to n = 3, and the
  // n = 2 difference must be well below the n = 1 one (factor 2).
  const auto t1 = swing_tip<1>(5.0), t2 = swing_tip<2>(5.0), t3 = swing_tip<3>(5.0),
             t4 = swing_tip<4>(5.0);
  const auto diff = [&](const auto& a) {
    double d = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - t4[k]).norm());
    return d;
  };
  const double d1 = diff(t1), d2 = diff(t2), d3 = diff(t3);
  EXPECT_GT(d1, d2);
  EXPECT_GT(d2, d3);
  EXPECT_LT(d2, 0.5 * d1);
  ::testing::Test::RecordProperty("tip_diff_n1_m", std::to_string(d1));
  ::testing::Test::RecordProperty("tip_diff_n2_m", std::to_string(d2));
  ::testing::Test::RecordProperty("tip_diff_n3_m", std::to_string(d3));
}

}  // namespace
