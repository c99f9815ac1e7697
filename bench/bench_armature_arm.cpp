// Armature-driven 3-link arm (seed 001): cost of the model (both state forms, and the
// analog closed loop's right-hand side), of the feedback-linearising controller step
// (per-call benchmarks, bench/support/per_call.hpp), and of the paper's 2 s run at h = 1 ms
// under RK4 and CVODE.
#include <benchmark/benchmark.h>

#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/solvers/cvode.hpp"
#include "support/per_call.hpp"

namespace {
using namespace rtmanip;
using Arm = ArmatureArm<double>;
using Arm3 = ArmatureArmThirdOrder<double>;
using Model = ArmatureArmDynamics<double>;
using Controller = FeedbackLinearizationController<Model>;
using Traj = BlendedRampTrajectory<double, 3>;
using Vec3 = Vector<double, 3>;
using rtmanip::bench::per_call;
using rtmanip::bench::per_call_name;

Traj paper_trajectory() { return Traj{Vec3(0.0, 1.0, 0.1), Vec3(1.2, -0.5, 1.6), 2.0}; }

void BM_DerivativeCurrentForm(benchmark::State& state) {
  const Arm arm{ArmatureArmParams<double>{}};
  Arm::State x = arm.holding_state(Vec3(0.1, 0.9, 0.2));
  x.segment<3>(3) = Vec3(0.3, -0.4, 0.5);
  const Arm::Input u(1.0, 2.0, 3.0);
  per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    Arm::State dx = arm.derivative(0.0, x, u);
    benchmark::DoNotOptimize(dx);
  });
}
BENCHMARK(BM_DerivativeCurrentForm)->Name(per_call_name("ArmatureArm<double>::derivative"));

void BM_DerivativeThirdOrderForm(benchmark::State& state) {
  const Arm3 arm{ArmatureArmParams<double>{}};
  Arm3::State x;
  x << 0.1, 0.9, 0.2, 0.3, -0.4, 0.5, 1.0, -2.0, 0.5;
  const Arm3::Input u(1.0, 2.0, 3.0);
  per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    Arm3::State dx = arm.derivative(0.0, x, u);
    benchmark::DoNotOptimize(dx);
  });
}
BENCHMARK(BM_DerivativeThirdOrderForm)
    ->Name(per_call_name("ArmatureArmThirdOrder<double>::derivative"));

void BM_ControllerStep(benchmark::State& state) {
  const ArmatureArmParams<double> p;
  const Arm plant(p);
  const auto source =
      state.range(0) == 0 ? AccelerationSource::measured : AccelerationSource::from_current;
  Controller ctrl(Model(scaled_parameters(p, -0.05)), FeedbackLinearizationGains<double, 3>{}, 1e-3,
                  source);
  const Traj traj = paper_trajectory();
  Arm::State x = plant.holding_state(Vec3(0.1, 0.9, 0.2));
  x.segment<3>(3) = Vec3(0.3, -0.4, 0.5);
  const Controller::Measurement y = plant.output(0.0, x);
  const Controller::Reference r = traj(0.7);
  per_call(state, [&] {
    benchmark::DoNotOptimize(y);
    Vec3 u = ctrl.step(y, r);
    benchmark::DoNotOptimize(u);
  });
}
BENCHMARK(BM_ControllerStep)
    ->Name(per_call_name("FeedbackLinearizationController::step"))
    ->Arg(0)
    ->Arg(1)
    ->ArgName("from_current");

// The right-hand side of the analog loop: the law evaluated at (t, x), then the plant.
void BM_AnalogLoopDerivative(benchmark::State& state) {
  const ArmatureArmParams<double> p;
  const Arm plant(p);
  const Traj traj = paper_trajectory();
  const Controller ctrl(Model(scaled_parameters(p, -0.05)), FeedbackLinearizationGains<double, 3>{},
                        1e-3);
  const AnalogFeedbackLoop<Arm, Controller, Traj> loop(plant, ctrl, traj);
  Arm::State x = plant.holding_state(Vec3(0.1, 0.9, 0.2));
  x.segment<3>(3) = Vec3(0.3, -0.4, 0.5);
  const Arm::Input w = Arm::Input::Zero();
  per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    Arm::State dx = loop.derivative(0.7, x, w);
    benchmark::DoNotOptimize(dx);
  });
}
BENCHMARK(BM_AnalogLoopDerivative)
    ->Name(per_call_name("AnalogFeedbackLoop<ArmatureArm>::derivative"));

// The zero command that runs an analog loop through the sampled simulation loop.
void BM_ZeroCommandStep(benchmark::State& state) {
  ZeroCommand<double, 3, Traj::Reference> none;
  const Arm plant{ArmatureArmParams<double>{}};
  const Arm::Output y = plant.output(0.0, plant.holding_state(Vec3(0.1, 0.9, 0.2)));
  const Traj::Reference r = paper_trajectory()(0.7);
  per_call(state, [&] {
    benchmark::DoNotOptimize(y);
    Vec3 u = none.step(y, r);
    benchmark::DoNotOptimize(u);
  });
}
BENCHMARK(BM_ZeroCommandStep)->Name(per_call_name("ZeroCommand<double,3>::step"));

void BM_TrajectoryEval(benchmark::State& state) {
  const Traj traj = paper_trajectory();
  double t = 0.3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(t);
    Traj::Reference r = traj(t);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_TrajectoryEval);

// The paper's 2 s run, sampled law at h = 1 ms, 5 % parameter error; reports simulated
// seconds per wall second.
void BM_Run2sRk4(benchmark::State& state) {
  const ArmatureArmParams<double> p;
  const Arm plant(p);
  const Traj traj = paper_trajectory();
  const double h = 1e-3;
  const long n = sample_count(2.0, h);
  for (auto _ : state) {
    Controller ctrl(Model(scaled_parameters(p, -0.05)), FeedbackLinearizationGains<double, 3>{}, h);
    Arm::State x = simulate(plant, ctrl, traj, FixedStep<Rk4>{1}, h,
                            plant.holding_state(traj.q_initial), n, NullSink{});
    benchmark::DoNotOptimize(x);
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(
      2.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Run2sRk4)->Unit(benchmark::kMillisecond);

void BM_Run2sCvode(benchmark::State& state) {
  const ArmatureArmParams<double> p;
  const Arm plant(p);
  const Traj traj = paper_trajectory();
  const double h = 1e-3;
  const long n = sample_count(2.0, h);
  solvers::CvodeOptions o;
  o.rtol = 1e-8;
  o.atol = 1e-10;
  for (auto _ : state) {
    Controller ctrl(Model(scaled_parameters(p, -0.05)), FeedbackLinearizationGains<double, 3>{}, h);
    Arm::State x = simulate(plant, ctrl, traj, solvers::CvodeAdvancer<Arm>(o), h,
                            plant.holding_state(traj.q_initial), n, NullSink{});
    benchmark::DoNotOptimize(x);
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(
      2.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Run2sCvode)->Unit(benchmark::kMillisecond);

// The analog law (evaluated in the right-hand side) under CVODE, recorded every 1 ms.
void BM_Run2sAnalogCvode(benchmark::State& state) {
  const ArmatureArmParams<double> p;
  const Arm plant(p);
  const Traj traj = paper_trajectory();
  const double h = 1e-3;
  const long n = sample_count(2.0, h);
  solvers::CvodeOptions o;
  o.rtol = 1e-8;
  o.atol = 1e-10;
  using Loop = AnalogFeedbackLoop<Arm, Controller, Traj>;
  for (auto _ : state) {
    const Controller ctrl(Model(scaled_parameters(p, -0.05)),
                          FeedbackLinearizationGains<double, 3>{}, h);
    const Loop loop(plant, ctrl, traj);
    ZeroCommand<double, 3, Traj::Reference> none;
    Arm::State x = simulate(loop, none, traj, solvers::CvodeAdvancer<Loop>(o), h,
                            plant.holding_state(traj.q_initial), n, NullSink{});
    benchmark::DoNotOptimize(x);
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(
      2.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Run2sAnalogCvode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
