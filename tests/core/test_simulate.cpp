// The one simulation loop: first update at t = 0, the command held between samples (ZOH),
// sub-stepping, recording, and no allocation in the inner step.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "alloc_counter.hpp"
#include "rtmanip/control/pd.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/linear_plant.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/pendulum.hpp"

namespace {
using namespace rtmanip;

// x' = u: the exact response to a piecewise-constant u is piecewise linear, so the state at
// each sample tells exactly which command was held over the previous interval.
using Integrator1 = LinearPlant<double, 1, 1>;
Integrator1 make_integrator() {
  return Integrator1(Matrix<double, 1, 1>::Zero(), Matrix<double, 1, 1>::Identity());
}

// Commands the sample index k (0, 1, 2, ...) and remembers at which times it was asked.
struct CountingController {
  using Reference = Vector<double, 1>;
  std::vector<double> seen_y;
  long k = 0;
  void reset() { k = 0; }
  Vector<double, 1> step(const Vector<double, 1>& y, const Reference&) {
    seen_y.push_back(y(0));
    return Vector<double, 1>::Constant(static_cast<double>(k++));
  }
};

TEST(Simulate, FirstUpdateAtZeroAndCommandHeldOverEachSample) {
  const auto plant = make_integrator();
  CountingController c;
  const double h = 0.1;
  RecordingSink<Integrator1, Vector<double, 1>> sink(16);
  const auto x = simulate(
      plant, c, [](double) { return Vector<double, 1>::Zero(); }, FixedStep<Rk4>{3}, h,
      Vector<double, 1>::Zero(), 5, sink);
  ASSERT_EQ(sink.size(), 6u);  // t = 0, 0.1, ..., 0.5
  EXPECT_DOUBLE_EQ(sink.t().front(), 0.0);
  EXPECT_DOUBLE_EQ(sink.t().back(), 0.5);
  // u_k = k held over [t_k, t_k+1): x_k = h * (0 + 1 + ... + k-1).
  for (std::size_t k = 0; k < sink.size(); ++k) {
    const double kd = static_cast<double>(k);
    EXPECT_NEAR(sink.x()[k](0), h * kd * (kd - 1.0) / 2.0, 1e-12) << k;
    EXPECT_DOUBLE_EQ(sink.u()[k](0), static_cast<double>(k));
  }
  EXPECT_NEAR(x(0), h * (0 + 1 + 2 + 3 + 4), 1e-12);
  // The controller saw the measurement at the sample instants, the first at t = 0.
  ASSERT_EQ(c.seen_y.size(), 6u);
  EXPECT_DOUBLE_EQ(c.seen_y[0], 0.0);
}

TEST(Simulate, SampleTimesAreComputedNotAccumulated) {
  const auto plant = make_integrator();
  CountingController c;
  RecordingSink<Integrator1, Vector<double, 1>> sink(100001);
  simulate(
      plant, c, [](double) { return Vector<double, 1>::Zero(); }, FixedStep<ExplicitEuler>{1}, 1e-3,
      Vector<double, 1>::Zero(), 100000, sink);
  EXPECT_DOUBLE_EQ(sink.t().back(), 100.0);
  EXPECT_EQ(sample_count(2.0, 1e-3), 2000);
  EXPECT_EQ(sample_count(0.3, 0.1), 3);
}

TEST(Simulate, RecordingSinkCountsWhatDoesNotFit) {
  const auto plant = make_integrator();
  CountingController c;
  RecordingSink<Integrator1, Vector<double, 1>> sink(3);
  simulate(
      plant, c, [](double) { return Vector<double, 1>::Zero(); }, FixedStep<Heun>{1}, 0.1,
      Vector<double, 1>::Zero(), 9, sink);
  EXPECT_EQ(sink.size(), 3u);
  EXPECT_EQ(sink.dropped(), 7u);
}

TEST(Simulate, InnerStepDoesNotAllocate) {
  const Pendulum<double> plant({1.0, 0.5, 0.05, 9.81});
  PdGains<double, 1> g;
  g.kp << 40.0;
  g.kd << 3.0;
  PdController<double, 1> pd(g, 1e-3);
  const Vector<double, 2> r(0.8, 0.0);  // set-point [q_d, 0]
  auto ref = [r](double) { return r; };
  ClosedLoop loop(plant, pd, ref, FixedStep<Rk4>{2}, 1e-3, Pendulum<double>::State::Zero());
  RecordingSink<Pendulum<double>, Vector<double, 2>> sink(2000);
  {
    test::AllocationCounter guard;
    for (int k = 0; k < 1000; ++k) loop.step(sink);
    for (int k = 0; k < 1000; ++k) loop.step(NullSink{});
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_EQ(sink.size(), 1000u);
  EXPECT_NEAR(loop.time(), 2.0, 1e-12);
}

TEST(Simulate, FloatLoopRuns) {
  const Pendulum<float> plant({1.0f, 0.5f, 0.05f, 9.81f});
  PdGains<float, 1> g;
  g.kp << 40.0f;
  g.kd << 3.0f;
  g.feedforward << 9.81f * 0.5f * std::sin(0.8f);
  PdController<float, 1> pd(g, 1e-3f);
  const Vector<float, 2> r(0.8f, 0.0f);  // set-point [q_d, 0]
  const auto x = simulate(
      plant, pd, [r](float) { return r; }, FixedStep<Rk4>{1}, 1e-3f, Pendulum<float>::State::Zero(),
      5000, NullSink{});
  EXPECT_NEAR(x(0), 0.8f, 1e-4f);
}

}  // namespace
