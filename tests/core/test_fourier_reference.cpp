// The fourier reference shape (core/reference.hpp) against what it must be: it starts at
// `from`; its rate, acceleration and jerk are the rates of its value, rate and acceleration
// (central differences); it is periodic and ends at `from`; with sum_l a_il = 0 and
// sum_l l b_il = 0 it starts and ends at rest, and is held outside; a single harmonic's
// closed form; the validation of its keys; evaluation allocates nothing; float compiles.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "alloc_counter.hpp"
#include "rtmanip/core/reference.hpp"

namespace {

using namespace rtmanip;
using Ref = ReferenceSignal<double, 2>;

// Two joints, three harmonics; joint 1 satisfies the rest conditions (a: 0.4 - 0.1 - 0.3 =
// 0; b: 0.6 + 2 (-0.6) + 3 (0.2) = 0), joint 2 does not.
const std::array<double, 6> kA = {0.4, -0.1, -0.3, 0.5, 0.2, -0.1};
const std::array<double, 6> kB = {0.6, -0.6, 0.2, 0.3, 0.1, 0.4};

Ref::Spec spec() {
  Ref::Spec s;
  s.shape = ReferenceShape::fourier;
  s.from = Vector<double, 2>(0.3, -1.2);
  s.to = s.from;
  s.at = 0.5;
  s.base_frequency_hz = 0.25;
  s.harmonics = 3;
  s.periods = 2;
  s.fourier_a = kA;
  s.fourier_b = kB;
  return s;
}

TEST(FourierReference, DerivativesAreTheRatesOfTheValue) {
  const Ref r(spec());
  ASSERT_TRUE(r.validate().ok);
  const double h = 1e-5;
  for (double t : {0.7, 1.9, 3.3, 6.1, 8.2}) {
    const auto m = r.at(t - h), p = r.at(t + h), c = r.at(t);
    // Central differences: error h^2/6 times the next derivative (<= 1e-9 here).
    EXPECT_LT(((p.value - m.value) / (2 * h) - c.rate).norm(), 1e-8) << t;
    EXPECT_LT(((p.rate - m.rate) / (2 * h) - c.acceleration).norm(), 1e-8) << t;
    EXPECT_LT(((p.acceleration - m.acceleration) / (2 * h) - c.jerk).norm(), 1e-7) << t;
  }
}

TEST(FourierReference, StartsAtFromIsPeriodicAndEndsAtFrom) {
  const Ref r(spec());
  const double T = 1.0 / 0.25;  // the base period
  EXPECT_DOUBLE_EQ(r.fourier_duration(), 2 * T);
  EXPECT_LT((r.at(0.5 + 1e-12).value - spec().from).norm(), 1e-10);
  for (double s : {0.3, 1.7, 2.9})
    EXPECT_LT((r.at(0.5 + s).value - r.at(0.5 + s + T).value).norm(), 1e-12) << s;
  EXPECT_LT((r.at(0.5 + 2 * T).value - spec().from).norm(), 1e-12);
  // Held outside, at rest.
  for (double t : {0.0, 0.5, 0.5 + 2 * T + 1e-9, 20.0}) {
    const auto v = r.at(t);
    EXPECT_EQ(v.value, spec().from) << t;
    EXPECT_TRUE(v.rate.isZero(0.0) && v.acceleration.isZero(0.0)) << t;
  }
  EXPECT_EQ(r.final_value(), spec().from);
  EXPECT_EQ(r.initial_value(), spec().from);
  double bp[2];
  ASSERT_EQ(r.breakpoints(bp), 2);
  EXPECT_EQ(bp[0], 0.5);
  EXPECT_EQ(bp[1], 0.5 + 2 * T);
}

TEST(FourierReference, RestConditionsGiveRestAtBothEnds) {
  const Ref r(spec());
  for (double t : {0.5 + 1e-12, 0.5 + 8.0}) {
    const auto v = r.at(t);
    EXPECT_NEAR(v.rate(0), 0.0, 1e-10) << t;              // sum a_1l = 0
    EXPECT_NEAR(v.acceleration(0), 0.0, 1e-10) << t;      // sum l b_1l = 0
    EXPECT_NEAR(v.rate(1), 0.5 + 0.2 - 0.1, 1e-10) << t;  // joint 2: sum a_2l
  }
}

TEST(FourierReference, OneHarmonicIsItsClosedForm) {
  Ref::Spec s = spec();
  const std::array<double, 2> a = {0.8, 0.0}, b = {0.0, 0.5};
  s.harmonics = 1;
  s.fourier_a = a;
  s.fourier_b = b;
  s.at = 0.0;
  const Ref r(s);
  const double w = 2 * std::numbers::pi * 0.25, t = 1.3;
  const auto v = r.at(t);
  EXPECT_NEAR(v.value(0), 0.3 + 0.8 / w * std::sin(w * t), 1e-14);
  EXPECT_NEAR(v.value(1), -1.2 - 0.5 / w * (std::cos(w * t) - 1), 1e-14);
  EXPECT_NEAR(v.rate(0), 0.8 * std::cos(w * t), 1e-14);
  EXPECT_NEAR(v.acceleration(1), 0.5 * w * std::cos(w * t), 1e-14);
}

TEST(FourierReference, Validation) {
  Ref::Spec s = spec();
  s.base_frequency_hz = 0.0;
  EXPECT_EQ(std::string(s.validate().key), "base_frequency_hz");
  s = spec();
  s.periods = 0;
  EXPECT_EQ(std::string(s.validate().key), "periods");
  s = spec();
  s.harmonics = 2;  // 6 coefficients are not 2 x 2
  EXPECT_EQ(std::string(s.validate().key), "a");
  s = spec();
  const std::array<double, 6> bad = {0.1, 0.2, std::nan(""), 0.0, 0.0, 0.0};
  s.fourier_b = bad;
  EXPECT_EQ(std::string(s.validate().key), "b");
}

TEST(FourierReference, EvaluationAllocatesNothingAndFloatCompiles) {
  const Ref r(spec());
  double sum = 0;
  {
    test::AllocationCounter c;
    for (int k = 0; k < 1000; ++k) sum += r.at(0.01 * k).value(0);
    EXPECT_EQ(c.count(), 0u);
  }
  EXPECT_TRUE(std::isfinite(sum));
  static_assert(noexcept(r.at(0.0)));
  const std::array<float, 6> af = {0.4f, -0.1f, -0.3f, 0.5f, 0.2f, -0.1f};
  ReferenceSpec<float, 2> sf;
  sf.shape = ReferenceShape::fourier;
  sf.harmonics = 3;
  sf.fourier_a = af;
  sf.fourier_b = af;
  EXPECT_TRUE(std::isfinite(ReferenceSignal<float, 2>(sf).at(1.0f).value(1)));
}

}  // namespace
