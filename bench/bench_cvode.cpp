// CVODE cost per simulated second through the one simulation loop.
//
// Each benchmark iteration simulates 1 s, so the reported time is wall time per simulated
// second. Counters: rhs (right-hand-side evaluations, incl. difference-quotient Jacobians),
// steps (CVODE steps) and restarts (re-initialisations), all per simulated second.
//   * pendulum under PD control at h = 1 ms: the command changes every sample, so CVODE
//     restarts at every sample (1000 restarts per simulated second);
//   * a stable 6-state LinearPlant<double, 6, 2> under state feedback at h = 1 ms (restart
//     every sample) and open loop with a constant input (no restarts);
//   * the same loops with RK4 (one step per sample) for comparison.
// BDF and Adams at rtol 1e-8 and 1e-10 (atol = rtol / 100).
#include <benchmark/benchmark.h>

#include <cmath>

#include "rtmanip/control/pd.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/linear_plant.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/solvers/cvode.hpp"

namespace {
using namespace rtmanip;
using solvers::CvodeAdvancer;
using solvers::CvodeOptions;

constexpr double kSampleTime = 1e-3;
constexpr long kSamplesPerSecond = 1000;

CvodeOptions options_from(const benchmark::State& state) {
  CvodeOptions o;
  o.method = state.range(0) == 0 ? CvodeOptions::Method::bdf : CvodeOptions::Method::adams;
  o.rtol = std::pow(10.0, -static_cast<double>(state.range(1)));
  o.atol = o.rtol / 100.0;
  return o;
}

void label(benchmark::State& state) {
  state.SetLabel(std::string(state.range(0) == 0 ? "bdf" : "adams") + " rtol 1e-" +
                 std::to_string(state.range(1)));
}

void report(benchmark::State& state, const solvers::CvodeStats& total) {
  const auto per_second = benchmark::Counter::kAvgIterations;
  state.counters["rhs"] = benchmark::Counter(static_cast<double>(total.rhs_evals), per_second);
  state.counters["steps"] = benchmark::Counter(static_cast<double>(total.steps), per_second);
  state.counters["restarts"] = benchmark::Counter(static_cast<double>(total.reinits), per_second);
}

solvers::CvodeStats& operator+=(solvers::CvodeStats& a, const solvers::CvodeStats& b) {
  a.steps += b.steps;
  a.rhs_evals += b.rhs_evals;
  a.reinits += b.reinits;
  a.root_events += b.root_events;
  return a;
}

// --- pendulum under PD control -----------------------------------------------------------

struct PendulumSetup {
  Pendulum<double> plant{PendulumParams<double>{1.0, 1.0, 0.1, 9.81}};
  PdGains<double, 1> gains = [] {
    PdGains<double, 1> g;
    g.kp << 20.0;
    g.kd << 4.0;
    return g;
  }();
  static Vector<double, 2> reference(double) { return Vector<double, 2>(1.0, 0.0); }  // [q_d, 0]
};

void BM_CvodePendulumPd(benchmark::State& state) {
  const PendulumSetup s;
  const CvodeOptions o = options_from(state);
  solvers::CvodeStats total;
  for (auto _ : state) {
    PdController<double, 1> pd(s.gains, kSampleTime);
    ClosedLoop loop(s.plant, pd, &PendulumSetup::reference, CvodeAdvancer<Pendulum<double>>(o),
                    kSampleTime, Pendulum<double>::State(0.0, 0.0));
    for (long k = 0; k < kSamplesPerSecond; ++k) loop.step(NullSink{});
    benchmark::DoNotOptimize(loop.state());
    total += loop.advancer().stats();
  }
  label(state);
  report(state, total);
}

void BM_Rk4PendulumPd(benchmark::State& state) {
  const PendulumSetup s;
  for (auto _ : state) {
    PdController<double, 1> pd(s.gains, kSampleTime);
    ClosedLoop loop(s.plant, pd, &PendulumSetup::reference, FixedStep<Rk4>{1}, kSampleTime,
                    Pendulum<double>::State(0.0, 0.0));
    for (long k = 0; k < kSamplesPerSecond; ++k) loop.step(NullSink{});
    benchmark::DoNotOptimize(loop.state());
  }
  state.counters["rhs"] = benchmark::Counter(4.0 * kSamplesPerSecond);
}

// --- a stable 6-state, 2-input linear plant ----------------------------------------------

using Linear6 = LinearPlant<double, 6, 2>;

// Three lightly damped modes (1, 3, 10 rad/s; damping ratios 0.05, 0.1, 0.2), coupled to
// the two inputs: x = [p1, v1, p2, v2, p3, v3].
Linear6 make_linear6() {
  Linear6::MatA a = Linear6::MatA::Zero();
  const double wn[3] = {1.0, 3.0, 10.0};
  const double zeta[3] = {0.05, 0.1, 0.2};
  for (int i = 0; i < 3; ++i) {
    a(2 * i, 2 * i + 1) = 1.0;
    a(2 * i + 1, 2 * i) = -wn[i] * wn[i];
    a(2 * i + 1, 2 * i + 1) = -2.0 * zeta[i] * wn[i];
  }
  Linear6::MatB b = Linear6::MatB::Zero();
  b(1, 0) = 1.0;
  b(3, 0) = 0.5;
  b(3, 1) = 0.5;
  b(5, 1) = 1.0;
  return Linear6(a, b);
}

// u = K (r - y) with a fixed gain: a discrete controller whose command changes each sample.
struct StateFeedback {
  using Reference = Vector<double, 6>;
  Matrix<double, 2, 6> k = [] {
    Matrix<double, 2, 6> m = Matrix<double, 2, 6>::Zero();
    m(0, 0) = 2.0;
    m(0, 1) = 0.5;
    m(1, 4) = 5.0;
    m(1, 5) = 0.5;
    return m;
  }();
  void reset() noexcept {}
  [[nodiscard]] Vector<double, 2> step(const Vector<double, 6>& y, const Reference& r) noexcept {
    return k * (r - y);
  }
};

Vector<double, 6> linear_reference(double) {
  Vector<double, 6> r = Vector<double, 6>::Zero();
  r(0) = 1.0;
  r(4) = -0.5;
  return r;
}

void BM_CvodeLinear6Feedback(benchmark::State& state) {
  const Linear6 plant = make_linear6();
  const CvodeOptions o = options_from(state);
  solvers::CvodeStats total;
  for (auto _ : state) {
    StateFeedback c;
    ClosedLoop loop(plant, c, &linear_reference, CvodeAdvancer<Linear6>(o), kSampleTime,
                    Linear6::State::Zero());
    for (long k = 0; k < kSamplesPerSecond; ++k) loop.step(NullSink{});
    benchmark::DoNotOptimize(loop.state());
    total += loop.advancer().stats();
  }
  label(state);
  report(state, total);
}

void BM_CvodeLinear6OpenLoop(benchmark::State& state) {
  const Linear6 plant = make_linear6();
  const CvodeOptions o = options_from(state);
  const Linear6::Input u(1.0, -0.5);
  solvers::CvodeStats total;
  for (auto _ : state) {
    CvodeAdvancer<Linear6> adv(o);
    Linear6::State x = Linear6::State::Zero();
    for (long k = 0; k < kSamplesPerSecond; ++k) {
      adv.advance(plant, static_cast<double>(k) * kSampleTime, x, u, kSampleTime);
    }
    benchmark::DoNotOptimize(x);
    total += adv.stats();
  }
  label(state);
  report(state, total);
}

void BM_Rk4Linear6Feedback(benchmark::State& state) {
  const Linear6 plant = make_linear6();
  for (auto _ : state) {
    StateFeedback c;
    ClosedLoop loop(plant, c, &linear_reference, FixedStep<Rk4>{1}, kSampleTime,
                    Linear6::State::Zero());
    for (long k = 0; k < kSamplesPerSecond; ++k) loop.step(NullSink{});
    benchmark::DoNotOptimize(loop.state());
  }
  state.counters["rhs"] = benchmark::Counter(4.0 * kSamplesPerSecond);
}

// Args: {method (0 = BDF, 1 = Adams), -log10(rtol)}.
void cvode_args(benchmark::internal::Benchmark* b) {
  for (int method : {0, 1}) {
    for (int digits : {8, 10}) b->Args({method, digits});
  }
}

}  // namespace

BENCHMARK(BM_CvodePendulumPd)->Apply(cvode_args);
BENCHMARK(BM_Rk4PendulumPd);
BENCHMARK(BM_CvodeLinear6Feedback)->Apply(cvode_args);
BENCHMARK(BM_CvodeLinear6OpenLoop)->Apply(cvode_args);
BENCHMARK(BM_Rk4Linear6Feedback);

BENCHMARK_MAIN();
