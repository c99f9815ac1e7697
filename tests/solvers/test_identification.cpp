// Identification from a recorded run (rtmanip/solvers/identification.hpp):
//   - the zero-phase low-pass against its exact frequency response (the bilinear
//     Butterworth's |H(f)|^2 = 1 / (1 + (tan(pi f h) / tan(pi fc h))^4), no phase), and the
//     central differences against their truncation errors on a sinusoid;
//   - noise-free records (exact q, q', q'' of a sum of sines, tau from rnea + friction): the
//     base parameters K pi of the arm come back to 1e-8 relative (infinity norm) on a planar
//     two-link arm, the seed 001 arm and the Panda;
//   - with noise on the torques (Gaussian, a different level per joint): over 50 seeds the
//     estimate lies within 3 of its standard deviations of the truth for at least 99 % of the
//     base parameters, and within one for 60 to 76 % (68.3 % expected), so the deviations are
//     neither too small nor too large. With the 550 and 1100 values of the planar and seed
//     001 arms, the chance that correct deviations fail the first bound is 0.42 % and
//     0.006 %, and the second below 0.01 % (binomial tails); the seeds are fixed, so the outcome is too;
//   - the bad records are refused with the reason: a shape that does not match, non-monotone
//     or non-uniform time, non-finite values, too few samples, a motion that excites too few
//     parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "../serial_arm/arms.hpp"
#include "sum_of_sines.hpp"
#include "rtmanip/models/serial_arm_regressor.hpp"
#include "rtmanip/models/serial_arm_seeds.hpp"
#include "rtmanip/solvers/identification.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;
using solvers::IdentificationError;
using solvers::JointRecord;

constexpr double kPi = std::numbers::pi;

// ---- filter and differences --------------------------------------------------------------

Eigen::MatrixXd sine(double f, double h, int n) {
  Eigen::MatrixXd x(n, 1);
  for (int k = 0; k < n; ++k) x(k, 0) = std::sin(2.0 * kPi * f * h * k);
  return x;
}

double digital_gain(double f, double fc, double h) {
  const double r = std::tan(kPi * f * h) / std::tan(kPi * fc * h);
  return 1.0 / (1.0 + std::pow(r, 4));
}

TEST(ZeroPhaseLowpass, GainIsTheSquaredButterworthAndThereIsNoLag) {
  const double h = 1e-3, fc = 20.0;
  const int n = 4001, edge = 200;
  for (double f : {1.0, 20.0, 100.0}) {
    const Eigen::MatrixXd x = sine(f, h, n);
    const Eigen::MatrixXd y = solvers::zero_phase_lowpass(x, h, fc);
    // Zero phase: y = G x sample by sample away from the ends.
    const double G = digital_gain(f, fc, h);
    const double err = (y - G * x).middleRows(edge, n - 2 * edge).cwiseAbs().maxCoeff();
    EXPECT_LT(err, 1e-3 * G + 1e-6) << f << " Hz: gain " << G;
  }
  EXPECT_NEAR(digital_gain(20.0, fc, h), 0.5, 1e-12);  // -6 dB at the cutoff
}

TEST(ZeroPhaseLowpass, EndsCarryNoStep) {
  // A ramp with an offset passes unchanged, ends included: the odd extension continues it,
  // and what is left is the start-up transient of the extension's first sample (the
  // forward pass's lag sqrt(2) / wc times the slope), decayed over the 3 fs / fc samples of
  // the extension at the rate wc / sqrt(2); twice that for the two passes.
  const double h = 1e-3, fc = 10.0, slope = 0.5, wc = 2.0 * kPi * fc;
  Eigen::MatrixXd x(500, 1);
  for (int k = 0; k < 500; ++k) x(k, 0) = 2.0 + slope * h * k;
  const double bound =
      2.0 * slope * std::numbers::sqrt2 / wc * std::exp(-wc / std::numbers::sqrt2 * 3.0 / fc);
  EXPECT_LT((solvers::zero_phase_lowpass(x, h, fc) - x).cwiseAbs().maxCoeff(), bound);
}

TEST(CentralDifference, TruncationErrorsOfASinusoid) {
  const double h = 1e-3, f = 3.0, w = 2.0 * kPi * f;
  const int n = 2000;
  const Eigen::MatrixXd x = sine(f, h, n);
  const Eigen::MatrixXd d1 = solvers::central_difference(x, h, 1);
  const Eigen::MatrixXd d2 = solvers::central_difference(x, h, 2);
  double e1 = 0, e2 = 0, e1_end = 0, e2_end = 0;
  for (int k = 0; k < n; ++k) {
    const double t = h * k;
    const double a = std::abs(d1(k, 0) - w * std::cos(w * t));
    const double b = std::abs(d2(k, 0) + w * w * std::sin(w * t));
    if (k == 0 || k == n - 1) {
      e1_end = std::max(e1_end, a);
      e2_end = std::max(e2_end, b);
    } else {
      e1 = std::max(e1, a);
      e2 = std::max(e2, b);
    }
  }
  const double wh2 = (w * h) * (w * h);
  EXPECT_LT(e1, 1.01 * w * wh2 / 6.0);
  EXPECT_GT(e1, 0.5 * w * wh2 / 6.0);  // the error is the formula's, not smaller by luck
  EXPECT_LT(e2, 1.01 * w * w * wh2 / 12.0);
  EXPECT_LT(e1_end, 1.01 * w * wh2 / 3.0);            // one-sided: h^2 x''' / 3
  EXPECT_LT(e2_end, 1.01 * w * w * wh2 * 11.0 / 12);  // one-sided: 11 h^2 x'''' / 12
}

// ---- records -----------------------------------------------------------------------------

solvers::IdentificationOptions exact_options() {
  solvers::IdentificationOptions o;
  o.cutoff_hz = 0.0;  // the record is exact: nothing to filter
  o.margin = 0;
  return o;
}

template <int N>
void expect_recovered(const SerialArmModel<N>& model, const JointRecord& r, int rank) {
  const solvers::Identification id = solvers::identify(model, r, exact_options());
  ASSERT_EQ(id.base.rank, rank);
  ASSERT_EQ(id.fit.estimate.size(), rank);
  const double scale = id.model_value.cwiseAbs().maxCoeff();
  EXPECT_LT((id.fit.estimate - id.model_value).cwiseAbs().maxCoeff(), 1e-8 * scale);
  EXPECT_LT(id.fit.residual_rms, 1e-9 * r.tau.cwiseAbs().maxCoeff());
}

TEST(Identify, NoiseFreeRecoversTheBaseParameters) {
  {
    SCOPED_TRACE("planar two-link arm");
    const SerialArmModel<2> arm = planar_two_link(9.81, 0.01, 0.2);
    expect_recovered(arm, sum_of_sines(arm, 10.0, 1e-2, 1.0), 11);
  }
  {
    SCOPED_TRACE("seed 001 arm");
    const SerialArmModel<3> arm(seed001_arm_spec(ArmatureArmParams<double>{}));
    const solvers::BaseParameterSet set = solvers::base_parameters(arm);
    expect_recovered(arm, sum_of_sines(arm, 10.0, 1e-2, 1.0), set.rank);
  }
  {
    SCOPED_TRACE("Panda");
    const SerialArmModel<7> arm = panda_from_urdf();
    expect_recovered(arm, sum_of_sines(arm, 20.0, 1e-2, 0.5), 62);
  }
}

/// Over `seeds` noise draws on `clean`'s torques (scale (j + 1) N m on joint j), the share
/// of base parameters within 1 and 3 of their standard deviations of the truth.
template <int N>
void calibration(const SerialArmModel<N>& model, const JointRecord& clean,
                 const solvers::IdentificationOptions& o, double scale, int seeds, double& within1,
                 double& within3, long& count) {
  long in1 = 0, in3 = 0, all = 0;
  for (int s = 0; s < seeds; ++s) {
    std::mt19937 gen(1000 + static_cast<unsigned>(s));
    std::normal_distribution<double> noise(0.0, 1.0);
    JointRecord r = clean;
    for (Eigen::Index k = 0; k < r.tau.rows(); ++k)
      for (int j = 0; j < N; ++j) r.tau(k, j) += scale * (j + 1) * noise(gen);
    const solvers::Identification id = solvers::identify(model, r, o);
    for (Eigen::Index p = 0; p < id.fit.estimate.size(); ++p) {
      const double z = std::abs(id.fit.estimate(p) - id.model_value(p)) / id.fit.std_dev(p);
      in1 += z <= 1.0;
      in3 += z <= 3.0;
      ++all;
    }
  }
  within1 = static_cast<double>(in1) / static_cast<double>(all);
  within3 = static_cast<double>(in3) / static_cast<double>(all);
  count = all;
}

template <int N>
void expect_calibrated(const SerialArmModel<N>& model, int seeds, double& within1, double& within3,
                       long& count) {
  calibration(model, sum_of_sines(model, 10.0, 1e-2, 1.0), exact_options(), 0.02, seeds, within1,
              within3, count);
}

TEST(Identify, StandardDeviationsCoverTheTruthWithNoise) {
  double w1 = 0, w3 = 0;
  long n = 0;
  expect_calibrated(planar_two_link(9.81, 0.01, 0.2), 50, w1, w3, n);
  std::printf("planar arm: %.3f within 1 sigma, %.4f within 3\n", w1, w3);
  EXPECT_EQ(n, 550);
  EXPECT_GE(w3, 0.99);
  EXPECT_GT(w1, 0.60);
  EXPECT_LT(w1, 0.76);
  expect_calibrated(SerialArmModel<3>(seed001_arm_spec(ArmatureArmParams<double>{})), 50, w1, w3,
                    n);
  std::printf("seed 001 arm (%ld values): %.3f within 1 sigma, %.4f within 3\n", n, w1, w3);
  EXPECT_GE(w3, 0.99);
  EXPECT_GT(w1, 0.60);
  EXPECT_LT(w1, 0.76);
}

// Steps 3 and 7. A record low-passed before it is differentiated (10 Hz at 1 kHz, q' and q''
// from q, as from an encoder) turns white torque noise into a residual correlated over about
// 60 samples (1 / the filter's noise power gain, the integral of |H|^2 over the band:
// 0.0167). Every sample taken as an independent row, the deviations come out about
// sqrt(60) times too small: most estimates lie outside 3 of them. Kept every
// round(0.6 fs / fc) = 60 samples, where the noise's autocorrelation is 0.038, the rows are
// nearly independent and the deviations cover the truth as the unfiltered record's do
// (20 seeds, 220 values; the bounds as in the test above, whose false-failure chance they
// share). What correlation is left, over 3 lags of 166 rows, reads 1 give or take
// sqrt(4 L / 3 n) = 0.16: it must lie within three of that, 0.5 to 1.5.
// The noise, 1 and 2 N m, is well above what the filter itself leaves in this arm's
// residual without noise (0.015 N m: its Coulomb friction of the filtered rate is not the
// filtered Coulomb torque).
TEST(Identify, FilteredNoiseIsDecimatedToIndependentRows) {
  const SerialArmModel<2> arm = planar_two_link(9.81, 0.01, 0.2);
  JointRecord clean = sum_of_sines(arm, 10.0, 1e-3, 1.0);
  clean.qd.resize(0, 0);
  clean.qdd.resize(0, 0);
  solvers::IdentificationOptions o;
  o.cutoff_hz = 10.0;
  double w1 = 0, w3 = 0;
  long n = 0;
  calibration(arm, clean, o, 1.0, 20, w1, w3, n);
  std::printf("every 60th sample: %.3f within 1 sigma, %.4f within 3\n", w1, w3);
  EXPECT_EQ(n, 220);
  EXPECT_GE(w3, 0.97);
  EXPECT_GT(w1, 0.55);
  EXPECT_LT(w1, 0.80);
  JointRecord noisy = clean;
  add_torque_noise(noisy, 1.0, 3);
  const solvers::Identification id = solvers::identify(arm, noisy, o);
  EXPECT_EQ(id.decimation, 60);
  EXPECT_EQ(id.samples_used, 166);  // (10001 - 2 * 50 - 1) / 60 + 1
  for (int j = 0; j < 2; ++j) {
    EXPECT_GT(id.fit.correlation_time(j), 0.5);
    EXPECT_LT(id.fit.correlation_time(j), 1.5);
  }
  o.decimation = 1;  // every sample, taken as independent
  o.correlation_lags = 0;
  calibration(arm, clean, o, 1.0, 20, w1, w3, n);
  std::printf("every sample, as independent: %.3f within 1 sigma, %.4f within 3\n", w1, w3);
  EXPECT_LT(w3, 0.6);
}

TEST(Identify, WeightingFollowsTheJointsNoise) {
  // Joint 2's torque is ten times noisier than joint 1's: the weighted fit's per-joint
  // sigma finds the ratio, and its deviations are smaller than the ordinary fit's.
  const SerialArmModel<2> arm = planar_two_link(9.81, 0.01, 0.2);
  JointRecord r = sum_of_sines(arm, 10.0, 1e-2, 1.0);
  std::mt19937 gen(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (Eigen::Index k = 0; k < r.tau.rows(); ++k) {
    r.tau(k, 0) += 0.01 * noise(gen);
    r.tau(k, 1) += 0.1 * noise(gen);
  }
  solvers::IdentificationOptions o = exact_options();
  const auto wls = solvers::identify(arm, r, o);
  o.weighted = false;
  const auto ols = solvers::identify(arm, r, o);
  EXPECT_NEAR(wls.fit.joint_sigma(0), 0.01, 0.001);
  EXPECT_NEAR(wls.fit.joint_sigma(1), 0.1, 0.01);
  EXPECT_LT(wls.fit.std_dev.sum(), ols.fit.std_dev.sum());
}

// ---- bad records ------------------------------------------------------------------------

std::string refusal(const auto& model, const JointRecord& r, long* sample = nullptr) {
  try {
    (void)solvers::identify(model, r, exact_options());
  } catch (const IdentificationError& e) {
    if (sample) *sample = e.sample();
    return e.what();
  }
  return "";
}

TEST(Identify, RefusesBadRecords) {
  const SerialArmModel<2> arm = planar_two_link(9.81, 0.01, 0.2);
  const JointRecord good = sum_of_sines(arm, 10.0, 1e-2, 1.0);
  {
    JointRecord r = good;
    r.tau.conservativeResize(Eigen::NoChange, 1);
    EXPECT_NE(refusal(arm, r).find("tau has 1001 x 1 values"), std::string::npos);
  }
  {
    JointRecord r = good;
    r.t(40) = r.t(39);
    long at = -1;
    EXPECT_NE(refusal(arm, r, &at).find("not strictly increasing"), std::string::npos);
    EXPECT_EQ(at, 40);
  }
  {
    JointRecord r = good;
    r.t.tail(500).array() += 0.005;
    EXPECT_NE(refusal(arm, r).find("not uniform"), std::string::npos);
  }
  {
    JointRecord r = good;
    r.q(7, 1) = std::nan("");
    long at = -1;
    EXPECT_NE(refusal(arm, r, &at).find("q of joint 2 is not finite"), std::string::npos);
    EXPECT_EQ(at, 7);
  }
  {
    JointRecord r = good;  // 5 samples: 10 equations for 11 parameters
    r.t.conservativeResize(5);
    for (Eigen::MatrixXd* m : {&r.q, &r.qd, &r.qdd, &r.tau}) m->conservativeResize(5, 2);
    EXPECT_NE(refusal(arm, r).find("10 equations for 11 base parameters"), std::string::npos);
  }
  {
    // At rest at one pose only gravity is seen: two equations (one per joint), rank 2.
    JointRecord r = good;
    for (Eigen::Index k = 0; k < r.q.rows(); ++k) r.q.row(k) = good.q.row(0);
    r.qd.setZero();
    r.qdd.setZero();
    const std::string why = refusal(arm, r);
    EXPECT_NE(why.find("the record excites rank 2 of the 11 base parameters"), std::string::npos)
        << why;
  }
}

}  // namespace
