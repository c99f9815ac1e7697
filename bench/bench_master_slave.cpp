// Master-slave teleoperator: cost of derivative() (in contact, and in the prescribed-motion
// mode), of the single tendon joint's derivative() and of BilateralPd::step (per-call
// benchmarks, bench/support/per_call.hpp), and simulated seconds per wall second for the
// contact scenario (RK4 and CVODE) and simulation 1.
#include <benchmark/benchmark.h>

#include "rtmanip/control/bilateral_pd.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/tendon_master_slave.hpp"
#include "rtmanip/solvers/cvode.hpp"
#include "support/per_call.hpp"

namespace {
using namespace rtmanip;
using Plant = TendonMasterSlave<double>;
using Ref = Vector<double, 0>;
constexpr double kDeg = 3.14159265358979323846 / 180;
using rtmanip::bench::per_call;
using rtmanip::bench::per_call_name;

Plant contact_plant() {
  MasterSlaveParams<double> p;
  p.km = 40.2;
  p.ks = 296.0;
  p.j2 = 0.338;
  OperatorParams<double> op;
  op.torque = 0.1;
  return Plant(p, op, WallParams<double>{true, 10 * kDeg, 20.0, 10.0});
}
BilateralPdParams<double> paper_gains() {
  BilateralPdParams<double> g;
  g.kp = 53.6;
  g.kd = 15.3;
  g.alpha = 0.1;
  return g;
}

void BM_Derivative(benchmark::State& state) {
  const Plant plant = contact_plant();
  Plant::State x = Plant::State::Constant(0.01);
  x(3) = 0.2;  // in contact
  const Plant::Input u(0.1, -0.2);
  per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    Plant::State dx = plant.derivative(0.0, x, u);
    benchmark::DoNotOptimize(dx);
  });
}
BENCHMARK(BM_Derivative)->Name(per_call_name("TendonMasterSlave<double>::derivative/contact"));

// Prescribed operator motion (simulation 3): theta1(t) from the filtered step.
void BM_DerivativePrescribed(benchmark::State& state) {
  MasterSlaveParams<double> p;
  OperatorParams<double> op;
  op.mode = OperatorMode::prescribed_motion;
  op.step_amplitude = 10 * kDeg;
  op.filter_bandwidth_hz = 2.0;
  op.filter_order = 2;
  const Plant plant(p, op);
  Plant::State x = Plant::State::Constant(0.01);
  const Plant::Input u(0.1, -0.2);
  double t = 0.3;
  per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(t);
    Plant::State dx = plant.derivative(t, x, u);
    benchmark::DoNotOptimize(dx);
  });
}
BENCHMARK(BM_DerivativePrescribed)
    ->Name(per_call_name("TendonMasterSlave<double>::derivative/prescribed_motion"));

void BM_TendonJointDerivative(benchmark::State& state) {
  const TendonJoint<double> j{TendonJointParams<double>{}};
  TendonJoint<double>::State x = TendonJoint<double>::State::Constant(0.01);
  per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    auto dx = j.derivative(0.0, x, TendonJoint<double>::Input::Constant(0.1));
    benchmark::DoNotOptimize(dx);
  });
}
BENCHMARK(BM_TendonJointDerivative)->Name(per_call_name("TendonJoint<double>::derivative"));

template <RateSource R>
void BM_BilateralPdStep(benchmark::State& state) {
  BilateralPdParams<double> g = paper_gains();
  g.rates = R;
  BilateralPd<double> pd(g, 1e-4);
  BilateralPd<double>::Measurement y(0.1, 0.09, 0.5, 0.4);
  per_call(state, [&] {
    benchmark::DoNotOptimize(y);
    auto u = pd.step(y, Ref());
    benchmark::DoNotOptimize(u);
    y(1) += 1e-9;
  });
}
BENCHMARK(BM_BilateralPdStep<RateSource::measured>)
    ->Name(per_call_name("BilateralPd<double>::step/measured_rates"));
BENCHMARK(BM_BilateralPdStep<RateSource::differenced>)
    ->Name(per_call_name("BilateralPd<double>::step/differenced_rates"));

// Contact scenario, 1 simulated second per iteration (the paper's gains need h = 0.1 ms).
void BM_ContactRk4(benchmark::State& state) {
  const Plant plant = contact_plant();
  const int substeps = static_cast<int>(state.range(0));
  for (auto _ : state) {
    BilateralPd<double> pd(paper_gains(), 1e-4);
    auto xf = simulate(
        plant, pd, [](double) { return Ref(); }, FixedStep<Rk4>{substeps}, 1e-4,
        Plant::State::Zero(), 10000, NullSink{});
    benchmark::DoNotOptimize(xf);
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ContactRk4)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

void BM_ContactCvode(benchmark::State& state) {
  const Plant plant = contact_plant();
  solvers::CvodeOptions o;
  o.rtol = 1e-9;
  o.atol = 1e-12;
  for (auto _ : state) {
    BilateralPd<double> pd(paper_gains(), 1e-4);
    auto xf = simulate(
        plant, pd, [](double) { return Ref(); }, solvers::CvodeAdvancer<Plant>(o), 1e-4,
        Plant::State::Zero(), 10000, NullSink{});
    benchmark::DoNotOptimize(xf);
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ContactCvode)->Unit(benchmark::kMillisecond);

// Simulation 1 at the paper's 1 ms with RK4 sub-steps for the 85-120 Hz modes.
void BM_Sim1Rk4At1ms(benchmark::State& state) {
  MasterSlaveParams<double> p;
  const Plant plant(p);
  BilateralPdParams<double> g;
  g.kp = 1.3194;
  g.kd = 0.16799;
  g.alpha = 0.1;
  Plant::State x0 = Plant::State::Zero();
  x0(0) = 10 * kDeg;
  const int substeps = static_cast<int>(state.range(0));
  for (auto _ : state) {
    BilateralPd<double> pd(g, 1e-3);
    auto xf = simulate(
        plant, pd, [](double) { return Ref(); }, FixedStep<Rk4>{substeps}, 1e-3, x0, 1000,
        NullSink{});
    benchmark::DoNotOptimize(xf);
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Sim1Rk4At1ms)->Arg(1)->Arg(4)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
