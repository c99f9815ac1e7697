// The modified PID of seed 000 (eqs. 17-22) and the dominant-pole gain design (eqs. 23-26).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "rtmanip/analysis/flexible_modes.hpp"
#include "rtmanip/control/modified_pid.hpp"

namespace {

using rtmanip::Fault;
using rtmanip::ModifiedPid;
using rtmanip::ModifiedPidParams;
using V1 = ModifiedPid<double>::Measurement;

V1 v(double x) { return V1::Constant(x); }

ModifiedPidParams<double> hand_params() {
  ModifiedPidParams<double> p;
  p.kp = 2.0;
  p.ki = 1.0;
  p.kd = 0.5;
  p.b = 0.5;
  p.n = 10.0;
  return p;
}

TEST(ModifiedPid, TustinStepsByHand) {
  // Kp = 2, Ki = 1, Kd = 0.5 (Td = 0.25), b = 0.5, N = 10, h = 0.1, r = 1:
  //   a = (2Td - hN)/(2Td + hN) = (0.5 - 1)/1.5 = -1/3,  c = 2 Kp N Td/(2Td + hN) = 20/3.
  // k = 0, y = 0:   P = 1,   I = 0,    D = 0                      u = 1,        I -> 0.1
  // k = 1, y = 0.1: P = 0.8, I = 0.1,  D = -(20/3)(0.1) = -2/3    u = 0.233333, I -> 0.19
  // k = 2, y = 0.3: P = 0.4, I = 0.19, D = (-1/3)(-2/3) - (20/3)(0.2) = 2/9 - 4/3
  //                                                              u = 0.59 - 10/9
  ModifiedPid<double> pid(hand_params(), 0.1);
  EXPECT_NEAR(pid.step(v(0.0), v(1.0))(0), 1.0, 1e-15);
  EXPECT_NEAR(pid.integral(), 0.1, 1e-15);
  EXPECT_NEAR(pid.step(v(0.1), v(1.0))(0), 0.8 + 0.1 - 2.0 / 3.0, 1e-14);
  EXPECT_NEAR(pid.integral(), 0.19, 1e-15);
  EXPECT_NEAR(pid.step(v(0.3), v(1.0))(0), 0.4 + 0.19 + 2.0 / 9.0 - 4.0 / 3.0, 1e-14);
  EXPECT_NEAR(pid.terms().d, 2.0 / 9.0 - 4.0 / 3.0, 1e-14);
  EXPECT_FALSE(rtmanip::any(pid.faults().latched));
}

TEST(ModifiedPid, BackwardDifferenceStepsByHand) {
  // Backward difference: a = Td/(Td + hN) = 0.25/1.25 = 0.2, c = Kp N Td/(Td + hN) = 4.
  // k = 1, y = 0.1: D = -0.4;  k = 2, y = 0.3: D = 0.2 (-0.4) - 4 (0.2) = -0.88.
  auto p = hand_params();
  p.derivative = rtmanip::PidDerivative::backward;
  ModifiedPid<double> pid(p, 0.1);
  (void)pid.step(v(0.0), v(1.0));
  EXPECT_NEAR(pid.step(v(0.1), v(1.0))(0), 0.8 + 0.1 - 0.4, 1e-14);
  EXPECT_NEAR(pid.step(v(0.3), v(1.0))(0), 0.4 + 0.19 - 0.88, 1e-14);
}

TEST(ModifiedPid, PaperGainsFilterPole) {
  // With the paper's N = 5000 and h = 1 ms, hN = 5 > 2 Td = 1.447: the Tustin pole
  // (2Td - hN)/(2Td + hN) = -0.5512 is negative, so D alternates in sign after a step in y
  // and decays by that factor per sample. The derivative impulse sums to -Kd dy / h * h.
  ModifiedPidParams<double> p;
  p.kp = 0.9960;
  p.ki = 0.0;
  p.kd = 0.7207;
  p.b = 0.3;
  p.n = 5000;
  ModifiedPid<double> pid(p, 1e-3);
  (void)pid.step(v(0.0), v(0.0));
  const double td = p.kd / p.kp, a = (2 * td - 5.0) / (2 * td + 5.0);
  double d_prev = 0.0, sum = 0.0;
  for (int k = 1; k < 60; ++k) {
    (void)pid.step(v(1e-3), v(0.0));  // y steps by 1 mrad at k = 1, then stays
    const double d = pid.terms().d;
    if (k >= 2) {
      EXPECT_NEAR(d, a * d_prev, 1e-15);
    }
    sum += d;
    d_prev = d;
  }
  EXPECT_NEAR(a, -0.5511, 1e-4);  // 2Td = 1.4472, hN = 5
  // sum D_k = -c dy / (1 - a) = -Kp Td dy / h = -Kd dy / h: the filtered derivative of a
  // step dy = 1 mrad integrates (sum D_k h) to -Kd dy, as the ideal -Kd y' would.
  EXPECT_NEAR(sum * 1e-3, -p.kd * 1e-3, 1e-12);
}

TEST(ModifiedPid, SetpointWeightOnlyScalesTheReferenceInP) {
  auto p = hand_params();
  p.ki = 0.0;
  p.kd = 0.0;
  p.b = 0.3;
  ModifiedPid<double> pid(p, 0.01);
  EXPECT_NEAR(pid.step(v(0.2), v(1.0))(0), 2.0 * (0.3 - 0.2), 1e-15);
}

TEST(ModifiedPid, BadSampleTimeAndNonFiniteInputHoldTheCommand) {
  ModifiedPid<double> pid(hand_params(), 0.1);
  const double u0 = pid.step(v(0.0), v(1.0))(0);
  const double i0 = pid.integral();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double dt : {0.0, -0.1, nan, inf}) {
    EXPECT_EQ(pid.step(v(0.5), v(1.0), dt)(0), u0);
    EXPECT_TRUE(rtmanip::has(pid.faults().last, Fault::bad_sample_time));
    EXPECT_EQ(pid.integral(), i0);
  }
  EXPECT_EQ(pid.step(v(nan), v(1.0))(0), u0);
  EXPECT_TRUE(rtmanip::has(pid.faults().last, Fault::non_finite_input));
  EXPECT_EQ(pid.step(v(0.1), v(inf))(0), u0);
  EXPECT_EQ(pid.integral(), i0);
  EXPECT_EQ(pid.faults().count, 6u);
  // The state is untouched: the next good step is the hand value of k = 1.
  EXPECT_NEAR(pid.step(v(0.1), v(1.0))(0), 0.8 + 0.1 - 2.0 / 3.0, 1e-14);
  EXPECT_FALSE(rtmanip::any(pid.faults().last));
  EXPECT_TRUE(rtmanip::has(pid.faults().latched, Fault::non_finite_input));
}

TEST(ModifiedPid, InvalidParametersAreRejected) {
  auto p = hand_params();
  p.kp = 0.0;
  EXPECT_FALSE(p.validate().ok);
  p = hand_params();
  p.b = 1.5;
  EXPECT_FALSE(p.validate().ok);
  p = hand_params();
  p.n = std::nan("");
  EXPECT_FALSE(p.validate().ok);
  p = hand_params();
  p.u_min = 1.0;
  p.u_max = -1.0;
  EXPECT_FALSE(p.validate().ok);
  p = hand_params();
  p.anti_windup = rtmanip::AntiWindup::back_calculation;
  EXPECT_FALSE(p.validate().ok);
  // A controller built from invalid parameters holds zero and says so.
  p = hand_params();
  p.kp = -1.0;
  ModifiedPid<double> pid(p, 0.1);
  EXPECT_EQ(pid.step(v(0.0), v(1.0))(0), 0.0);
  EXPECT_TRUE(rtmanip::has(pid.faults().last, Fault::invalid_parameters));
}

TEST(ModifiedPid, OutputLimitsAndAntiWindup) {
  auto p = hand_params();
  p.kd = 0.0;
  p.b = 1.0;
  p.u_min = -0.5;
  p.u_max = 0.5;
  // Without anti-windup the integrator keeps growing while saturated.
  ModifiedPid<double> plain(p, 0.1);
  p.anti_windup = rtmanip::AntiWindup::conditional;
  ModifiedPid<double> cond(p, 0.1);
  p.anti_windup = rtmanip::AntiWindup::back_calculation;
  p.tracking_time = 0.2;
  ModifiedPid<double> back(p, 0.1);
  for (int k = 0; k < 50; ++k) {
    EXPECT_EQ(plain.step(v(0.0), v(1.0))(0), 0.5);
    EXPECT_EQ(cond.step(v(0.0), v(1.0))(0), 0.5);
    EXPECT_EQ(back.step(v(0.0), v(1.0))(0), 0.5);
  }
  EXPECT_TRUE(rtmanip::has(plain.faults().last, Fault::saturated));
  EXPECT_NEAR(plain.integral(), 5.0, 1e-12);  // 50 * Ki h e = 50 * 0.1
  EXPECT_EQ(cond.integral(), 0.0);            // held: e > 0 pushes further into u_max
  // Back-calculation: I -> I + h (Ki e + (u_sat - v)/Tt) with v = 2 + I: fixed point
  // Ki e + (0.5 - 2 - I)/Tt = 0 -> I = -1.5 + Tt Ki e = -1.3.
  EXPECT_NEAR(back.integral(), -1.3, 1e-6);
}

TEST(ModifiedPid, BumplessResetHasNoKickAndStartsFromTheGivenOutput) {
  auto p = hand_params();
  ModifiedPid<double> pid(p, 0.1);
  pid.reset(0.75);
  const double u = pid.step(v(0.4), v(1.0))(0);
  EXPECT_NEAR(u, 0.75, 1e-15);
  EXPECT_EQ(pid.terms().d, 0.0);  // no derivative kick although y_prev was 0
  // Without bumpless start the same first sample kicks: D = -(20/3)(0.4).
  ModifiedPid<double> kick(p, 0.1);
  (void)kick.step(v(0.4), v(1.0));
  EXPECT_NEAR(kick.terms().d, -(20.0 / 3.0) * 0.4, 1e-14);
}

TEST(ModifiedPid, StepDoesNotAllocateAndFloatCompiles) {
  ModifiedPid<double> pid(hand_params(), 0.001);
  ModifiedPidParams<float> pf;
  pf.kp = 2.0f;
  pf.ki = 1.0f;
  pf.kd = 0.5f;
  ModifiedPid<float> fpid(pf, 0.001f);
  double acc = 0.0;
  float facc = 0.0f;
  {
    rtmanip::test::AllocationCounter guard;
    for (int k = 0; k < 1000; ++k) {
      acc += pid.step(v(0.001 * k), v(1.0))(0);
      facc += fpid.step(ModifiedPid<float>::Measurement::Constant(0.001f * static_cast<float>(k)),
                        ModifiedPid<float>::Reference::Constant(1.0f))(0);
    }
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(std::isfinite(acc));
  EXPECT_TRUE(std::isfinite(facc));
}

TEST(DominantPoleDesign, RigidClosedLoopHasExactlyThePlacedPoles) {
  // Rigid link 1/(xi1 s^2 + xi2) (eq. 23) with the ideal PID u = Kp(b r - th) + Ki int(r - th)
  // - Kd th': the closed-loop state matrix in [th, th', z = int(r - th)] is built here from
  // the equations, not from the design formula, and its eigenvalues are compared with
  // -zeta w0 +- i w0 sqrt(1 - zeta^2) and -w0 (eqs. 24-26).
  struct Case {
    double xi1, xi2, zeta, w0;
  };
  for (const Case c :
       {Case{0.10191, 1.0424, 0.7, 3.0}, Case{0.5, 0.0, 0.3, 1.2}, Case{0.02, 2.0, 0.9, 20.0}}) {
    const auto g = rtmanip::dominant_pole_pid(c.xi1, c.xi2, c.zeta, c.w0);
    ASSERT_TRUE(g.ok) << g.error;
    Eigen::Matrix3d a;
    a << 0, 1, 0,                                              //
        -(c.xi2 + g.kp) / c.xi1, -g.kd / c.xi1, g.ki / c.xi1,  //
        -1, 0, 0;
    const Eigen::Vector3cd ev = a.eigenvalues();
    std::vector<std::complex<double>> want = {
        {-c.zeta * c.w0, c.w0 * std::sqrt(1 - c.zeta * c.zeta)},
        {-c.zeta * c.w0, -c.w0 * std::sqrt(1 - c.zeta * c.zeta)},
        {-c.w0, 0.0}};
    for (const auto& w : want) {
      double best = 1e300;
      for (int i = 0; i < 3; ++i) best = std::min(best, std::abs(ev(i) - w));
      EXPECT_LT(best, 1e-9 * c.w0) << "pole " << w;
    }
  }
  EXPECT_FALSE(rtmanip::dominant_pole_pid(0.1, 100.0, 0.7, 1.0).ok);  // Kp would be < 0
  EXPECT_FALSE(rtmanip::dominant_pole_pid(0.1, 1.0, 1.5, 10.0).ok);
}

}  // namespace
