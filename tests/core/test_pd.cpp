// PdController: hand-computed steps, limits, faults that hold the command, no allocation, and
// the one PD law: PdController is JointPid with ki = 0 (the command line's and Python's `pd`).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "alloc_counter.hpp"
#include "rtmanip/control/pd.hpp"
#include "rtmanip/control/pid.hpp"

namespace {
using namespace rtmanip;
using Pd2 = PdController<double, 2>;

PdGains<double, 2> gains() {
  PdGains<double, 2> g;
  g.kp << 10.0, 4.0;
  g.kd << 1.0, 0.5;
  g.feedforward << 0.25, 0.0;
  return g;
}

TEST(Pd, HandComputedStep) {
  Pd2 pd(gains(), 1e-3);
  const Pd2::Measurement y(0.1, -0.2, 0.5, 1.0);  // q = (0.1, -0.2), q_dot = (0.5, 1.0)
  const Pd2::Reference r(0.3, 0.0, 0.0, 0.0);     // set-point [q_d, 0]
  const auto u = pd.step(y, r);
  EXPECT_DOUBLE_EQ(u(0), 10.0 * 0.2 - 1.0 * 0.5 + 0.25);  // 1.75
  EXPECT_DOUBLE_EQ(u(1), 4.0 * 0.2 - 0.5 * 1.0);          // 0.3
  EXPECT_FALSE(any(pd.faults().latched));
}

TEST(Pd, LimitsClipAndFlag) {
  auto g = gains();
  g.u_max << 1.0, 0.0;  // axis 2 unlimited
  Pd2 pd(g, 1e-3);
  const auto u = pd.step(Pd2::Measurement(0.0, 0.0, 0.0, 0.0), Pd2::Reference(-5.0, 5.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(u(0), -1.0);
  EXPECT_DOUBLE_EQ(u(1), 20.0);
  EXPECT_TRUE(has(pd.faults().last, Fault::saturated));
}

TEST(Pd, BadSampleTimeOrNanHoldsLastCommand) {
  Pd2 pd(gains(), 1e-3);
  const Pd2::Measurement y(0.1, -0.2, 0.5, 1.0);
  const Pd2::Reference r(0.3, 0.0, 0.0, 0.0);  // set-point [q_d, 0]
  const auto u0 = pd.step(y, r);
  for (double dt : {0.0, -1e-3, std::numeric_limits<double>::quiet_NaN()}) {
    const auto u = pd.step(Pd2::Measurement(9, 9, 9, 9), r, dt);
    EXPECT_EQ(u, u0);
    EXPECT_TRUE(has(pd.faults().last, Fault::bad_sample_time));
  }
  Pd2::Measurement bad = y;
  bad(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(pd.step(bad, r), u0);
  EXPECT_TRUE(has(pd.faults().last, Fault::non_finite_input));
  EXPECT_EQ(pd.faults().count, 4u);
  // Recovers at once when the fault clears; the fault stays latched.
  const auto u1 = pd.step(y, r);
  EXPECT_EQ(u1, u0);
  EXPECT_FALSE(any(pd.faults().last));
  EXPECT_TRUE(any(pd.faults().latched));
  pd.reset();
  EXPECT_FALSE(any(pd.faults().latched));
  EXPECT_TRUE(pd.last_command().isZero());
}

TEST(Pd, GainsValidate) {
  auto g = gains();
  EXPECT_TRUE(g.validate());
  g.kp(1) = -1.0;
  EXPECT_FALSE(g.validate());
  g = gains();
  g.kd(0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(g.validate());
}

TEST(Pd, StepIsNoexceptAndDoesNotAllocate) {
  Pd2 pd(gains(), 1e-3);
  static_assert(noexcept(
      pd.step(std::declval<const Pd2::Measurement&>(), std::declval<const Pd2::Reference&>())));
  const Pd2::Measurement y(0.1, -0.2, 0.5, 1.0);
  const Pd2::Reference r(0.3, 0.0, 0.0, 0.0);  // set-point [q_d, 0]
  test::AllocationCounter guard;
  double acc = 0;
  for (int k = 0; k < 1000; ++k) acc += pd.step(y, r)(0);
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_GT(acc, 0.0);
}

TEST(Pd, FloatCompilesAndMatchesDouble) {
  PdGains<float, 2> gf;
  gf.kp << 10.0f, 4.0f;
  gf.kd << 1.0f, 0.5f;
  gf.feedforward << 0.25f, 0.0f;
  PdController<float, 2> pd(gf, 1e-3f);
  const auto u = pd.step(PdController<float, 2>::Measurement(0.1f, -0.2f, 0.5f, 1.0f),
                         PdController<float, 2>::Reference(0.3f, 0.0f, 0.0f, 0.0f));
  EXPECT_NEAR(u(0), 1.75f, 1e-6f);
}

// PD in rtmanip is one law, u = Kp (q_d - q) + Kd (q_d' - q') + u_ff clipped to +-u_max:
// PdController is JointPid with ki = 0 (the command line's and Python's `pd`, which also
// turns anti-windup off), here with rate references that are not zero.
TEST(Pd, IsTheSameLawAsJointPidWithZeroKi) {
  std::mt19937 gen(20240611u);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    PdGains<double, 3> pg;
    PidGains<double, 3> ig;
    for (int i = 0; i < 3; ++i) {
      pg.kp(i) = 25.0 * (1.0 + unit(gen));
      pg.kd(i) = 5.0 * (1.0 + unit(gen));
      pg.feedforward(i) = 2.0 * unit(gen);
    }
    pg.u_max << 0.0, 1.0 + std::abs(unit(gen)), 10.0 * (1.0 + unit(gen));  // 0 = no limit
    ig.kp = pg.kp;
    ig.ki.setZero();
    ig.kd = pg.kd;
    ig.feedforward = pg.feedforward;
    ig.u_max = pg.u_max;
    ig.anti_windup = PidAntiWindup::none;
    PdController<double, 3> pd(pg, 1e-3);
    JointPid<double, 3, NoCompensation<double, 3>> pid(ig, 1e-3);
    for (int k = 0; k < 50; ++k) {
      Vector<double, 6> y;
      Vector<double, 6> r;
      for (int i = 0; i < 6; ++i) {
        y(i) = 2.0 * unit(gen);
        r(i) = 2.0 * unit(gen);
      }
      for (int i = 3; i < 6; ++i) r(i) += std::copysign(0.1, r(i));  // q_d' != 0
      const double dt = 1e-3 * (1.0 + 0.5 * unit(gen));
      const auto u_pd = pd.step(y, r, dt);
      const auto u_pid = pid.step(y, r, dt);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(u_pd(i), u_pid(i), 1e-12) << trial << " " << k;
      EXPECT_EQ(has(pd.faults().last, Fault::saturated), has(pid.faults().last, Fault::saturated))
          << trial << " " << k;
    }
    EXPECT_TRUE(pid.integral().isZero());
  }
}

/// One step of a one-axis PD with kp 10, kd 2 and u_ff 0.3 from q = 0.2, q' = 0.1 towards
/// q_d = 1, q_d' = 0.5.
template <class S>
S rate_reference_step() {
  PdGains<S, 1> g;
  g.kp << S(10);
  g.kd << S(2);
  g.feedforward << S(0.3);
  PdController<S, 1> pd(g, S(1e-3));
  const auto u = pd.step(Vector<S, 2>(S(0.2), S(0.1)), Vector<S, 2>(S(1), S(0.5)));
  EXPECT_FALSE(any(pd.faults().latched));
  return u(0);
}

TEST(Pd, HandComputedStepWithARateReference) {
  // u = 10 * 0.8 + 2 * 0.4 + 0.3 = 9.1
  EXPECT_EQ(rate_reference_step<double>(), 10.0 * (1.0 - 0.2) + 2.0 * (0.5 - 0.1) + 0.3);
  EXPECT_DOUBLE_EQ(rate_reference_step<double>(), 9.1);
  EXPECT_FLOAT_EQ(rate_reference_step<float>(), 9.1f);
}

}  // namespace
