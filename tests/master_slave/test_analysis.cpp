// Modal analysis of the master-slave pair against closed forms and the paper's numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "rtmanip/analysis/master_slave_modes.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::master_slave;
using P = MasterSlaveParams<double>;

constexpr double kPi = 3.14159265358979323846;

P table1(double km = 70.6, double ks = 70.6) {
  P p;  // Table 1 inertias are the defaults
  p.km = km;
  p.ks = ks;
  return p;
}
P case1() {  // Table 2, case 1
  P p = table1(40.2, 296.0);
  p.j2 = 0.338;
  return p;
}

TEST(OpenLoop, ClosedFormsMatchTheEigenproblem) {
  for (const P& p : {table1(), table1(70.6, 158.4), case1()}) {
    Eigen::GeneralizedSelfAdjointEigenSolver<Mat4<double>> es(stiffness_matrix(p), mass_matrix(p));
    const auto ev = es.eigenvalues();  // ascending: 0, 0, lambda_a, lambda_b
    const OpenLoopModes<double> m = open_loop_modes(p);
    EXPECT_LT(std::abs(ev(0)) + std::abs(ev(1)), 1e-9 * ev(3));
    const double lo = std::min(m.lambda_m2, m.lambda_s2), hi = std::max(m.lambda_m2, m.lambda_s2);
    EXPECT_NEAR(ev(2), lo, 1e-10 * hi);
    EXPECT_NEAR(ev(3), hi, 1e-10 * hi);
  }
}

TEST(OpenLoop, PaperFrequencies) {
  // The paper prints one decimal: tolerance half a unit of the last digit.
  EXPECT_NEAR(open_loop_modes(table1()).master_hz, 84.7, 0.05);  // sec. 5.1
  EXPECT_NEAR(open_loop_modes(table1()).slave_hz, 84.7, 0.05);
  EXPECT_NEAR(open_loop_modes(case1()).master_hz, 63.9, 0.05);  // sec. 5.3, K_m = 40.2
  // sec. 5.3 prints w_s2 = 88.4 Hz for K_s = 296 N/rad; with Table 1's Js it is 80.8 Hz
  // (errata). This records what the model gives.
  EXPECT_NEAR(open_loop_modes(case1()).slave_hz, 80.81, 0.01);
}

TEST(GainDesign, Simulation1GainsFromEquation18) {
  const PdGainPair<double> g = design_gains(table1(), 0.1, 2.0, 2 * kPi * 5.0);
  // printed to 3 significant figures: half a unit of the last digit
  EXPECT_NEAR(g.kd, 0.168, 0.0005);
  EXPECT_NEAR(g.kp, 1.32, 0.005);
}

TEST(GainDesign, Simulation3GainsNeedTheSlaveOnlyModalGain) {
  const PdGainPair<double> paper =
      design_gains(case1(), 0.1, 1.8, 2 * kPi * 2.0, GainRule::slave_only);
  EXPECT_NEAR(paper.kd, 15.3, 0.05);
  EXPECT_NEAR(paper.kp, 53.6, 0.05);
  // eq. (17) with a = 0.1 gives other gains (errata): K_p = 2.23, K_d = 0.638
  const PdGainPair<double> eq17 = design_gains(case1(), 0.1, 1.8, 2 * kPi * 2.0);
  EXPECT_NEAR(eq17.kp, 2.2256, 1e-3);
  EXPECT_NEAR(eq17.kd, 0.63759, 1e-4);
}

TEST(GainDesign, ModalMatrixIsMassNormalisedAndDiagonalisesK) {
  for (const P& p : {table1(), case1()}) {
    for (double alpha : {0.1, 0.5, 1.0}) {
      const ReducedModel<double> r = reduced_model(p, alpha);
      const Mat4<double> utmu = r.u.transpose() * mass_matrix(p) * r.u;
      EXPECT_LT((utmu - Mat4<double>::Identity()).norm(), 1e-12);
      const Mat4<double> utku = r.u.transpose() * stiffness_matrix(p) * r.u;
      const OpenLoopModes<double> m = open_loop_modes(p);
      Mat4<double> expect = Vec4<double>(0, 0, m.lambda_m2, m.lambda_s2).asDiagonal();
      EXPECT_LT((utku - expect).norm(), 1e-10 * m.lambda_s2);
      // eq. (17) closed form
      EXPECT_NEAR(r.g, alpha / (p.j1 + p.jm) + 1 / (p.j2 + p.js), 1e-12 * r.g);
      // g = (u2^T b)(c u2): the projection of eq. (16)
      const double proj = r.u.col(1).dot(control_direction(alpha)) *
                          measurement_direction<double>().dot(r.u.col(1));
      EXPECT_NEAR(proj, r.g, 1e-12 * r.g);
    }
  }
}

TEST(GainDesign, PrintedMasterModeIsNotMassNormalised) {
  // eq. (13) as printed, {u_m2} = b_m [sqrt(J1/Jm), -sqrt(Jm/J1)], fails U^T M U = I when
  // J1 != Jm: this is why the code uses b_m [sqrt(Jm/J1), -sqrt(J1/Jm)].
  const P p = table1();
  const double bm = 1 / std::sqrt(p.jm + p.j1);
  const Eigen::Vector2d printed(bm * std::sqrt(p.j1 / p.jm), -bm * std::sqrt(p.jm / p.j1));
  const double norm = p.j1 * printed(0) * printed(0) + p.jm * printed(1) * printed(1);
  EXPECT_GT(std::abs(norm - 1.0), 0.1);
}

TEST(Pbh, FindsTheSection32ModeWhateverTheGains) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> kp(0.0, 100.0), kd(0.0, 5.0), al(0.0, 1.0);
  const P p = table1();
  const double f2 = open_loop_modes(p).master_hz;
  for (int trial = 0; trial < 20; ++trial) {
    const double g_kp = trial == 0 ? 0.0 : kp(rng), g_kd = trial == 0 ? 0.0 : kd(rng);
    const double a = trial == 1 ? 1.0 : al(rng);
    const UncontrollableModes<double> u = uncontrollable_modes(p, g_kp, g_kd, a);
    ASSERT_EQ(u.count, 1) << "kp " << g_kp << " kd " << g_kd << " alpha " << a;
    EXPECT_NEAR(u.hz[0], f2, 1e-6 * f2);
    EXPECT_LT(std::abs(u.pole[0].real()), 1e-6 * f2);  // undamped
    EXPECT_TRUE(u.rigid_body);
  }
}

TEST(Pbh, RandomPerturbationsKeepingTheTuningStillHaveTheMode) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    P p = table1();
    p.j1 *= 1 + d(rng);
    p.jm *= 1 + d(rng);
    p.js *= 1 + d(rng);
    p.j2 *= 1 + d(rng);
    p.km *= 1 + d(rng);
    p.ks = open_loop_modes(p).lambda_m2 / (1 / p.js + 1 / p.j2);  // lambda_s2 = lambda_m2
    const UncontrollableModes<double> u = uncontrollable_modes(p, 1.32 * (1 + d(rng)), 0.168, 0.1);
    ASSERT_EQ(u.count, 1) << trial;
    EXPECT_NEAR(u.hz[0], open_loop_modes(p).master_hz, 1e-6 * u.hz[0]);
  }
}

TEST(Pbh, NoModeWhenTheFrequenciesDiffer) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1e-3, 1e-3);
  for (int trial = 0; trial < 20; ++trial) {
    P p = table1();
    p.j1 *= 1 + d(rng);
    p.jm *= 1 + d(rng);
    p.js *= 1 + d(rng);
    p.j2 *= 1 + d(rng);
    p.km *= 1 + d(rng);
    p.ks *= 1 + d(rng);
    const UncontrollableModes<double> u = uncontrollable_modes(p, 1.32, 0.168, 0.1);
    EXPECT_EQ(u.count, 0) << trial << ": f_m2 - f_s2 = "
                          << open_loop_modes(p).master_hz - open_loop_modes(p).slave_hz;
  }
  EXPECT_EQ(uncontrollable_modes(table1(70.6, 158.4), 1.32, 0.168, 0.1).count, 0);
  EXPECT_EQ(uncontrollable_modes(case1(), 53.6, 15.3, 0.1).count, 0);
}

TEST(KpSweep, LimitsAtZeroAreTheOpenLoop) {
  const P p = table1(70.6, 158.4);
  const Vec4<double> f = undamped_closed_loop_hz(p, 0.0, 0.1);
  const OpenLoopModes<double> m = open_loop_modes(p);
  EXPECT_LT(f(0) + f(1), 1e-4);
  EXPECT_NEAR(f(2), m.master_hz, 1e-9 * m.master_hz);
  EXPECT_NEAR(f(3), m.slave_hz, 1e-9 * m.slave_hz);
}

TEST(KpSweep, MonotoneAndConvergesToTheComputedLimits) {
  for (double alpha : {0.1, 0.5, 1.0}) {
    const P p = table1(70.6, 158.4);
    const OpenLoopModes<double> m = open_loop_modes(p);
    const Vector<double, 3> lim = kp_infinity_limit_hz(p, alpha);
    Vec4<double> prev = undamped_closed_loop_hz(p, 0.0, alpha);
    for (int i = 0; i <= 120; ++i) {
      const double kp = std::pow(10.0, -2.0 + 0.1 * i);  // 1e-2 .. 1e10
      const Vec4<double> f = undamped_closed_loop_hz(p, kp, alpha);
      // the rigid-body mode stays at zero: its eigenvalue to rounding (1e-12 of the largest),
      // i.e. its frequency to 1e-6 of the largest
      EXPECT_LE(f(0), 1e-6 * f(3));
      for (int j = 1; j < 4; ++j) EXPECT_GE(f(j), prev(j) * (1 - 1e-12)) << "kp " << kp;
      // paper's interlacing: 0 < w2' < f_m2 < w3' < f_s2 < w4'
      EXPECT_LT(f(1), m.master_hz);
      EXPECT_GT(f(2), m.master_hz);
      EXPECT_LT(f(2), m.slave_hz);
      EXPECT_GT(f(3), m.slave_hz);
      // and never beyond the K_p -> infinity limit
      EXPECT_LE(f(1), lim(1) * (1 + 1e-12));
      EXPECT_LE(f(2), lim(2) * (1 + 1e-12));
      prev = f;
    }
    // at K_p = 1e10 the gap to the limit is O(1/K_p)
    const Vec4<double> f = undamped_closed_loop_hz(p, 1e10, alpha);
    EXPECT_NEAR(f(1), lim(1), 1e-6 * lim(1)) << alpha;
    EXPECT_NEAR(f(2), lim(2), 1e-6 * lim(2)) << alpha;
  }
}

TEST(KpSweep, AlphaOneLimitIsEquation6) {
  const P p = table1(70.6, 158.4);
  const Vector<double, 3> rigid = rigid_drives_limit_hz(p), lim = kp_infinity_limit_hz(p, 1.0);
  EXPECT_NEAR(lim(1), rigid(1), 1e-12 * rigid(1));
  EXPECT_NEAR(lim(2), rigid(2), 1e-12 * rigid(2));
  // eq. (6) solved numerically as a 3-mass chain
  const double jms = p.jm + p.js;
  Eigen::Matrix3d m = Eigen::Vector3d(p.j1, jms, p.j2).asDiagonal(), k;
  k << p.km, -p.km, 0, -p.km, p.km + p.ks, -p.ks, 0, -p.ks, p.ks;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> es(k, m);
  EXPECT_NEAR(std::sqrt(es.eigenvalues()(1)) / (2 * kPi), rigid(1), 1e-9 * rigid(1));
  EXPECT_NEAR(std::sqrt(es.eigenvalues()(2)) / (2 * kPi), rigid(2), 1e-9 * rigid(2));
  // the sweep with a = 1 converges to eq. (6)
  const Vec4<double> f = undamped_closed_loop_hz(p, 1e10, 1.0);
  EXPECT_NEAR(f(1), rigid(1), 1e-6 * rigid(1));
  EXPECT_NEAR(f(2), rigid(2), 1e-6 * rigid(2));
}

TEST(KpSweep, Equation9AndOrderingClaims) {
  const P p = table1(70.6, 158.4);
  const OpenLoopModes<double> m = open_loop_modes(p);
  const double jms = p.jm + p.js;
  const double l3 = m.lambda_m2, l4 = m.lambda_s2;
  EXPECT_NEAR(rigid_drives_characteristic(p, l3), p.js * p.km / (p.jm * jms) * (l3 - l4),
              1e-9 * l4 * l4);  // eq. (9.1)
  EXPECT_NEAR(rigid_drives_characteristic(p, l4), p.jm * p.ks / (p.js * jms) * (l4 - l3),
              1e-9 * l4 * l4);  // eq. (9.2)
  EXPECT_TRUE(check_ordering(m, rigid_drives_limit_hz(p)).all());
  EXPECT_TRUE(check_ordering(m, kp_infinity_limit_hz(p, 0.1)).all());
  // with the tendons swapped (f_m2 > f_s2) the design condition fails
  EXPECT_FALSE(check_ordering(open_loop_modes(table1(158.4, 70.6)),
                              rigid_drives_limit_hz(table1(158.4, 70.6)))
                   .master_below_slave);
}

TEST(KpSweep, Simulation2PaperNumbers) {
  const P p = table1(70.6, 158.4);
  // Printed "K_p = 0: w3 = 78.9, w4 = 120.4 Hz" is the eq. (6) limit (errata). 0.05 Hz: one
  // printed decimal.
  const Vector<double, 3> rigid = rigid_drives_limit_hz(p);
  EXPECT_NEAR(rigid(1), 78.9, 0.05);
  EXPECT_NEAR(rigid(2), 120.4, 0.05);
  // Printed "K_p = infinity: w2 = 42.6, w3 = 85.0 Hz" are the a = 0.1 sweep at K_p = 100,
  // the end of the Fig. 4 axis (a reading, recorded here).
  const Vec4<double> f100 = undamped_closed_loop_hz(p, 100.0, 0.1);
  EXPECT_NEAR(f100(1), 42.6, 0.05);
  EXPECT_NEAR(f100(2), 85.0, 0.05);
  // The true limit for a = 0.1
  const Vector<double, 3> lim = kp_infinity_limit_hz(p, 0.1);
  EXPECT_NEAR(lim(1), 83.373, 1e-3);
  EXPECT_NEAR(lim(2), 113.970, 1e-3);
}

TEST(KpSweep, AlphaZeroUsesTheGeneralSolver) {
  const P p = table1(70.6, 158.4);
  const Vec4<double> f = undamped_closed_loop_hz(p, 10.0, 0.0);
  // a = 0: the master is not coupled back; its open-loop mode stays, the slave drive is
  // tied to the master drive by K_p.
  EXPECT_NEAR(f(2), open_loop_modes(p).master_hz, 1e-9 * f(2));
  EXPECT_TRUE(f.allFinite());
}

TEST(Frf, UnityAtDcAndEqualsTheStateSpaceTransfer) {
  const P p = case1();
  for (double alpha : {0.1, 1.0})
    for (const PdGainPair<double> g :
         {PdGainPair<double>{53.6, 15.3}, PdGainPair<double>{2.2, 0.6}}) {
      EXPECT_NEAR(std::abs(link_transfer(p, g.kp, g.kd, alpha, std::complex<double>(0.0))), 1.0,
                  1e-12);
      // independent path: solve (s^2 M3 + s D3 + K3) q = f th1 for q = [thm, ths, th2]
      for (double f : {0.5, 3.0, 37.0, 200.0}) {
        const std::complex<double> s(0.0, 2 * kPi * f);
        Eigen::Matrix3cd a;
        a << p.jm * s * s + alpha * (g.kd * s + g.kp) + p.km, -alpha * (g.kd * s + g.kp), 0.0,
            -(g.kd * s + g.kp), p.js * s * s + g.kd * s + g.kp + p.ks, -p.ks, 0.0, -p.ks,
            p.j2 * s * s + p.ks;
        const Eigen::Vector3cd q = a.partialPivLu().solve(Eigen::Vector3cd(p.km, 0.0, 0.0));
        const std::complex<double> g10 = link_transfer(p, g.kp, g.kd, alpha, s);
        EXPECT_LT(std::abs(q(2) - g10), 1e-9 * std::abs(q(2))) << f;
      }
    }
}

TEST(Frf, Case1ModesAndTrends) {
  const P p = case1();
  const auto modes = link_tracking_modes(p, 53.6, 15.3, 0.1);
  // "the third mode near 37 Hz" (sec. 5.3): +-1 Hz for "near".
  EXPECT_NEAR(modes[1].hz, 37.0, 1.0);
  // The poles are zeros of eq. (10)'s denominator: |G| is large near the lightly damped one.
  const double wn = 2 * kPi * modes[1].hz;
  const std::complex<double> s(-modes[1].zeta * wn,
                               wn * std::sqrt(1 - modes[1].zeta * modes[1].zeta));
  EXPECT_GT(std::abs(link_transfer(p, 53.6, 15.3, 0.1, s)), 1e6);
  // Paper: the range where the gain stays near 1 widens as zeta_d grows.
  double prev = 0.0;
  for (double z : {0.6, 1.0, 1.8, 3.0}) {
    const PdGainPair<double> g = design_gains(p, 0.1, z, 2 * kPi * 2.0, GainRule::slave_only);
    const FrfSummary<double> s3 = link_frf_summary(p, g.kp, g.kd, 0.1);
    EXPECT_TRUE(s3.left_band);
    EXPECT_GT(s3.bandwidth_hz, prev) << z;
    prev = s3.bandwidth_hz;
  }
}

TEST(SampledLoop, PaperGainsNeedAFastSampleRate) {
  // K_d = 15.3 on Js = 1.152e-3 kg m^2: K_d h / Js = 13 at h = 1 ms -> the ZOH loop diverges.
  const P p = case1();
  EXPECT_GT(sampled_loop_spectral_radius(p, 53.6, 15.3, 0.1, 1e-3), 10.0);
  // 1e-6: the rigid-body Jordan pair at z = 1 is computed to ~sqrt(eps) only
  EXPECT_LE(sampled_loop_spectral_radius(p, 53.6, 15.3, 0.1, 1e-4), 1.0 + 1e-6);
  const double hmax = max_stable_sample_time(p, 53.6, 15.3, 0.1);
  EXPECT_GT(hmax, 1e-4);
  EXPECT_LT(hmax, 1.5e-4);
  // Simulation 1's small gains are fine at 1 ms (the fixed mode sits on the unit circle).
  EXPECT_LE(sampled_loop_spectral_radius(table1(), 1.32, 0.168, 0.1, 1e-3), 1.0 + 1e-6);
  EXPECT_GE(sampled_loop_spectral_radius(table1(), 1.32, 0.168, 0.1, 1e-3), 1.0 - 1e-6);
}

TEST(TendonSelection, PaperCatalogAndLoads) {
  const std::vector<double> catalog{40.2, 70.6, 158.4, 296.2, 409.6}, loads{0.338, 0.113};
  TendonSelectionOptions<double> o;
  o.rule = GainRule::slave_only;
  o.margin = 0.1;
  const TendonSelection<double> s =
      select_tendons(table1(), std::span<const double>(catalog), std::span<const double>(loads), o);
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_EQ(s.candidates.size(), 25u);
  // feasibility by brute force: f_s2 >= 1.1 f_m2 at the heaviest load
  std::size_t n = 0;
  for (const auto& c : s.candidates) {
    P p = table1(c.km, c.ks);
    p.j2 = 0.338;
    const bool ok = open_loop_modes(p).slave_hz >= 1.1 * open_loop_modes(p).master_hz;
    EXPECT_EQ(c.feasible, ok) << c.km << " " << c.ks;
    n += ok ? 1 : 0;
  }
  ASSERT_EQ(s.feasible.size(), n);
  for (std::size_t i = 1; i < s.feasible.size(); ++i)
    EXPECT_GE(s.feasible[i - 1].separation, s.feasible[i].separation);
  // the ranking picks the paper's pair (K_m = 40.2, K_s = 296.2)
  EXPECT_EQ(s.feasible.front().km, 40.2);
  EXPECT_EQ(s.feasible.front().ks, 296.2);
}

TEST(TendonSelection, BadInput) {
  const std::vector<double> empty, loads{0.338}, catalog{40.2, -1.0};
  TendonSelectionOptions<double> o;
  auto s =
      select_tendons(table1(), std::span<const double>(empty), std::span<const double>(loads), o);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(std::string(s.error).find("empty"), std::string::npos);
  s = select_tendons(table1(), std::span<const double>(catalog), std::span<const double>(loads), o);
  EXPECT_FALSE(s.ok);
  s = select_tendons(table1(), std::span<const double>(loads), std::span<const double>(empty), o);
  EXPECT_FALSE(s.ok);
  o.alpha = -0.1;
  const std::vector<double> good{40.2};
  s = select_tendons(table1(), std::span<const double>(good), std::span<const double>(loads), o);
  EXPECT_FALSE(s.ok);
}

TEST(MeasureOscillation, RecoversAKnownFrequency) {
  std::vector<double> t, y;
  for (int k = 0; k < 3000; ++k) {
    t.push_back(1e-3 * k);
    y.push_back(0.2 + 0.01 * t.back() + 1e-3 * std::sin(2 * kPi * 84.66 * t.back() + 0.3));
  }
  const MeasuredOscillation m = measure_oscillation(t, y, 0.5);
  ASSERT_TRUE(m.ok);
  EXPECT_NEAR(m.hz, 84.66, 0.01);  // interpolated crossings over 2.5 s: ~1e-4 relative
  EXPECT_NEAR(m.amplitude, 1e-3, 1e-5);
}

TEST(FloatInstantiation, AnalysisCompilesForFloat) {
  MasterSlaveParams<float> p;
  const Vec4<float> f = undamped_closed_loop_hz(p, 1.0f, 0.1f);
  EXPECT_NEAR(f(2), 84.66f, 0.1f);
  // In float the 8x8 eigenvalues carry ~1e-7 relative error; the PBH call must still find
  // the fixed mode (its tolerance is loosened to 1e-3).
  const auto u = uncontrollable_modes(p, 1.32f, 0.168f, 0.1f, 1e-3f);
  ASSERT_GE(u.count, 1);
  EXPECT_NEAR(u.hz[0], 84.66f, 0.1f);
  EXPECT_TRUE(std::isfinite(link_frf_summary(p, 1.32f, 0.168f, 0.1f).peak_gain));
}

}  // namespace
