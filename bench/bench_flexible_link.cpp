// Speed of the flexible-link model and controller (seed 000): ns per derivative() for
// N = 1..4 (nonlinear model and the linearized plant of eq. (27)), ns per ModifiedPid::step
// (per-call benchmarks, bench/support/per_call.hpp), and simulated seconds per wall second
// of the 0 -> 45 deg position-control scenario under RK4 at 1 ms and under CVODE.
#include <benchmark/benchmark.h>

#include <chrono>
#include <numbers>

#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/solvers/cvode.hpp"
#include "rtmanip/solvers/assumed_modes.hpp"
#include "support/per_call.hpp"

namespace {

template <int N>
rtmanip::FlexibleLink<N> link() {
  const auto p = rtmanip::solvers::paper_table1(1, 1, rtmanip::Shortening::paper);
  return rtmanip::FlexibleLink<N>(p, rtmanip::solvers::flexible_link_modal_data<N>(p));
}

template <int N>
void BM_Derivative(benchmark::State& state) {
  const auto plant = link<N>();
  typename rtmanip::FlexibleLink<N>::State x = rtmanip::FlexibleLink<N>::State::Constant(0.01);
  x(0) = 0.4;
  const typename rtmanip::FlexibleLink<N>::Input u(0.5);
  rtmanip::bench::per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    auto dx = plant.derivative(0.0, x, u);
    benchmark::DoNotOptimize(dx);
  });
}
BENCHMARK(BM_Derivative<1>)->Name(rtmanip::bench::per_call_name("FlexibleLink<1>::derivative"));
BENCHMARK(BM_Derivative<2>)->Name(rtmanip::bench::per_call_name("FlexibleLink<2>::derivative"));
BENCHMARK(BM_Derivative<3>)->Name(rtmanip::bench::per_call_name("FlexibleLink<3>::derivative"));
BENCHMARK(BM_Derivative<4>)->Name(rtmanip::bench::per_call_name("FlexibleLink<4>::derivative"));

// The linearized plant about the hanging equilibrium (theta = 0, zero torque).
template <int N>
void BM_LinearizedDerivative(benchmark::State& state) {
  const auto nonlinear = link<N>();
  const auto lin = nonlinear.linearize_at(rtmanip::FlexibleLink<N>::Coordinates::Zero(), 0.0);
  if (!lin.ok) {
    state.SkipWithError(lin.error);
    return;
  }
  const rtmanip::FlexibleLinkLinearized<N> plant(lin);
  typename rtmanip::FlexibleLinkLinearized<N>::State x =
      rtmanip::FlexibleLinkLinearized<N>::State::Constant(0.01);
  x(0) = 0.4;
  const typename rtmanip::FlexibleLinkLinearized<N>::Input u(0.5);
  rtmanip::bench::per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    auto dx = plant.derivative(0.0, x, u);
    benchmark::DoNotOptimize(dx);
  });
}
BENCHMARK(BM_LinearizedDerivative<1>)
    ->Name(rtmanip::bench::per_call_name("FlexibleLinkLinearized<1>::derivative"));
BENCHMARK(BM_LinearizedDerivative<4>)
    ->Name(rtmanip::bench::per_call_name("FlexibleLinkLinearized<4>::derivative"));

rtmanip::ModifiedPidParams<double> paper_gains() {
  rtmanip::ModifiedPidParams<double> g;
  g.kp = 0.9960;
  g.ki = 2.0462;
  g.kd = 0.7207;
  g.b = 0.3;
  g.n = 5000;
  return g;
}

void BM_ModifiedPidStep(benchmark::State& state) {
  rtmanip::ModifiedPid<double> pid(paper_gains(), 1e-3);
  rtmanip::Vector<double, 1> y(0.0);
  const rtmanip::Vector<double, 1> r(std::numbers::pi / 4);
  rtmanip::bench::per_call(state, [&] {
    y(0) += 1e-7;
    benchmark::DoNotOptimize(y);
    auto u = pid.step(y, r);
    benchmark::DoNotOptimize(u);
  });
}
BENCHMARK(BM_ModifiedPidStep)->Name(rtmanip::bench::per_call_name("ModifiedPid<double>::step"));

/// The 0 -> 45 deg scenario (2 modes, paper shortening, 10 s at h = 1 ms); the counter
/// sim_s_per_wall_s is simulated time over wall time.
template <class MakeAdvancer>
void run_scenario(benchmark::State& state, MakeAdvancer make) {
  const auto plant = link<2>();
  const rtmanip::Vector<double, 1> r(std::numbers::pi / 4);
  const double duration = 10.0;
  double wall = 0.0;
  for (auto _ : state) {
    rtmanip::ModifiedPid<double> pid(paper_gains(), 1e-3);
    const auto t0 = std::chrono::steady_clock::now();
    auto x = rtmanip::simulate(
        plant, pid, [r](double) { return r; }, make(), 1e-3,
        rtmanip::FlexibleLink<2>::State::Zero().eval(), rtmanip::sample_count(duration, 1e-3),
        rtmanip::NullSink{});
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(x);
  }
  state.counters["sim_s_per_wall_s"] = static_cast<double>(state.iterations()) * duration / wall;
}

void BM_PositionScenarioRk4(benchmark::State& state) {
  run_scenario(state, [] { return rtmanip::FixedStep<rtmanip::Rk4>{1}; });
}
BENCHMARK(BM_PositionScenarioRk4)->Unit(benchmark::kMillisecond);

void BM_PositionScenarioCvode(benchmark::State& state) {
  run_scenario(state, [] {
    rtmanip::solvers::CvodeOptions o;  // defaults: BDF, rtol 1e-8, atol 1e-10
    return rtmanip::solvers::CvodeAdvancer<rtmanip::FlexibleLink<2>>(o);
  });
}
BENCHMARK(BM_PositionScenarioCvode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
