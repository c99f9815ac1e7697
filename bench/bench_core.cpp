// Cost of one real-time call of the core: RK4 on the pendulum and on a 6-state linear
// plant, the discrete LTI step, the derivatives of Pendulum and LinearPlant, and the
// PdController and ConstantCommand steps, in double and float. Each iteration is one call;
// the state is carried from iteration to iteration so that the work cannot be hoisted.
// Every benchmark here is a per-call benchmark (bench/support/per_call.hpp).
#include <benchmark/benchmark.h>

#include <cmath>

#include "rtmanip/control/constant_command.hpp"
#include "rtmanip/control/pd.hpp"
#include "rtmanip/core/discretization.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/core/linear_plant.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "support/per_call.hpp"

namespace {
using namespace rtmanip;
using rtmanip::bench::per_call;
using rtmanip::bench::per_call_name;

// A stable, lightly damped 6-state, 2-input chain of three masses (state [q, q_dot]).
template <class S>
void chain_model(Matrix<S, 6, 6>& a, Matrix<S, 6, 2>& b) {
  a.setZero();
  a.template topRightCorner<3, 3>().setIdentity();
  Matrix<S, 3, 3> k;
  k << S(2), S(-1), S(0), S(-1), S(2), S(-1), S(0), S(-1), S(1);
  a.template bottomLeftCorner<3, 3>() = -S(40) * k;
  a.template bottomRightCorner<3, 3>() = -S(0.4) * k - S(0.05) * Matrix<S, 3, 3>::Identity();
  b.setZero();
  b(3, 0) = S(1);
  b(5, 1) = S(1);
}

template <class S>
void BM_Rk4Pendulum(benchmark::State& state) {
  const Pendulum<S> plant({S(1), S(1), S(0.1), S(9.81)});
  typename Pendulum<S>::State x(S(0.5), S(0));
  typename Pendulum<S>::Input u = Pendulum<S>::Input::Constant(S(0.1));
  const S h = S(1e-3);
  S t = S(0);
  per_call(state, [&] {
    benchmark::DoNotOptimize(u);
    x = Rk4::step(plant, t, x, u, h);
    benchmark::DoNotOptimize(x);
    t += h;
  });
  state.SetItemsProcessed(state.iterations());
}

// The peer of BM_Rk4Pendulum in the same run: the same RK4 step of the same pendulum
// written by hand on scalars, as a C programmer would (the same operations in the same
// order, so the same numbers).
template <class S>
void BM_Rk4PendulumHandWritten(benchmark::State& state) {
  const PendulumParams<S> p{S(1), S(1), S(0.1), S(9.81)};
  benchmark::DoNotOptimize(p);
  S th = S(0.5), om = S(0);
  S u = S(0.1);
  const S h = S(1e-3), h2 = h / S(2);
  const auto f = [&p](S a, S b, S uu, S& da, S& db) {
    const S ml2 = p.mass * p.length * p.length;
    da = b;
    db = (uu - p.damping * b - p.mass * p.g * p.length * std::sin(a)) / ml2;
  };
  per_call(state, [&] {
    benchmark::DoNotOptimize(u);
    S a1, b1, a2, b2, a3, b3, a4, b4;
    f(th, om, u, a1, b1);
    f(th + h2 * a1, om + h2 * b1, u, a2, b2);
    f(th + h2 * a2, om + h2 * b2, u, a3, b3);
    f(th + h * a3, om + h * b3, u, a4, b4);
    th = th + (h / S(6)) * (a1 + S(2) * a2 + S(2) * a3 + a4);
    om = om + (h / S(6)) * (b1 + S(2) * b2 + S(2) * b3 + b4);
    benchmark::DoNotOptimize(th);
    benchmark::DoNotOptimize(om);
  });
  state.SetItemsProcessed(state.iterations());
}

template <class S>
void BM_Rk4Linear6(benchmark::State& state) {
  Matrix<S, 6, 6> a;
  Matrix<S, 6, 2> b;
  chain_model(a, b);
  const LinearPlant<S, 6, 2> plant(a, b);
  Vector<S, 6> x;
  x << S(0.1), S(-0.2), S(0.05), S(0), S(0), S(0);
  Vector<S, 2> u(S(0.3), S(-0.1));
  const S h = S(1e-3);
  S t = S(0);
  per_call(state, [&] {
    benchmark::DoNotOptimize(u);
    x = Rk4::step(plant, t, x, u, h);
    benchmark::DoNotOptimize(x);
    t += h;
  });
  state.SetItemsProcessed(state.iterations());
}

template <class S>
void BM_DiscreteLtiStep(benchmark::State& state) {
  Matrix<S, 6, 6> a;
  Matrix<S, 6, 2> b;
  chain_model(a, b);
  const DiscretePair<S, 6, 2> d = c2d_zoh(a, b, S(1e-3));
  if (!d.ok) {
    state.SkipWithError(d.error);
    return;
  }
  DiscreteLti<S, 6, 2, 6> sys(d, Matrix<S, 6, 6>::Identity(), Matrix<S, 6, 2>::Zero());
  Vector<S, 6> x0;
  x0 << S(0.1), S(-0.2), S(0.05), S(0), S(0), S(0);
  sys.reset(x0);
  Vector<S, 2> u(S(0.3), S(-0.1));
  benchmark::DoNotOptimize(sys);  // let the system escape, so ClobberMemory reaches it
  per_call(state, [&] {
    benchmark::DoNotOptimize(u);
    Vector<S, 6> y = sys.step(u);
    benchmark::DoNotOptimize(y);
    benchmark::ClobberMemory();  // the state update inside sys must be done each time
  });
  state.SetItemsProcessed(state.iterations());
}

template <class S>
void BM_PendulumDerivative(benchmark::State& state) {
  const Pendulum<S> plant({S(1), S(1), S(0.1), S(9.81)});
  typename Pendulum<S>::State x(S(0.5), S(0.2));
  const typename Pendulum<S>::Input u = Pendulum<S>::Input::Constant(S(0.1));
  per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    typename Pendulum<S>::State dx = plant.derivative(S(0), x, u);
    benchmark::DoNotOptimize(dx);
  });
}

template <class S>
void BM_LinearPlantDerivative(benchmark::State& state) {
  Matrix<S, 6, 6> a;
  Matrix<S, 6, 2> b;
  chain_model(a, b);
  const LinearPlant<S, 6, 2> plant(a, b);
  Vector<S, 6> x;
  x << S(0.1), S(-0.2), S(0.05), S(0.3), S(0), S(-0.1);
  const Vector<S, 2> u(S(0.3), S(-0.1));
  per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    Vector<S, 6> dx = plant.derivative(S(0), x, u);
    benchmark::DoNotOptimize(dx);
  });
}

// The affine model of linearize() (core/linear_control.hpp), 6-state plant.
void BM_LinearizationDerivative(benchmark::State& state) {
  Matrix<double, 6, 6> a;
  Matrix<double, 6, 2> b;
  chain_model(a, b);
  const LinearPlant<double, 6, 2> plant(a, b);
  const Linearization<LinearPlant<double, 6, 2>> lin =
      linearize(plant, 0.0, Vector<double, 6>::Zero().eval(), Vector<double, 2>::Zero().eval());
  if (!lin.ok) {
    state.SkipWithError(lin.error);
    return;
  }
  Vector<double, 6> x;
  x << 0.1, -0.2, 0.05, 0.3, 0.0, -0.1;
  const Vector<double, 2> u(0.3, -0.1);
  per_call(state, [&] {
    benchmark::DoNotOptimize(x);
    Vector<double, 6> dx = lin.derivative(x, u);
    benchmark::DoNotOptimize(dx);
  });
}

// PD on N joints with limits set (the clipping branch is taken on the first axis).
template <class S, int N>
void BM_PdStep(benchmark::State& state) {
  PdGains<S, N> g;
  g.kp.setConstant(S(40));
  g.kd.setConstant(S(3));
  g.feedforward.setConstant(S(0.1));
  g.u_max.setConstant(S(100));
  g.u_max(0) = S(1);
  PdController<S, N> pd(g, S(1e-3));
  Vector<S, 2 * N> y = Vector<S, 2 * N>::Constant(S(0.1));
  Vector<S, 2 * N> r = Vector<S, 2 * N>::Zero();  // the set-point [q_d, 0]
  r.template head<N>().setConstant(S(0.8));
  per_call(state, [&] {
    y(0) += S(1e-7);
    benchmark::DoNotOptimize(y);
    Vector<S, N> u = pd.step(y, r);
    benchmark::DoNotOptimize(u);
  });
}

template <class S>
void BM_ConstantCommandStep(benchmark::State& state) {
  ConstantCommand<S, 3, 6> c(Vector<S, 3>(S(1), S(2), S(3)));
  const Vector<S, 6> y = Vector<S, 6>::Constant(S(0.1));
  const Vector<S, 1> r = Vector<S, 1>::Zero();
  per_call(state, [&] {
    benchmark::DoNotOptimize(y);
    Vector<S, 3> u = c.step(y, r);
    benchmark::DoNotOptimize(u);
  });
}

// The dt overload, which validates the measured sample time.
template <class S>
void BM_ConstantCommandStepDt(benchmark::State& state) {
  ConstantCommand<S, 3, 6> c(Vector<S, 3>(S(1), S(2), S(3)));
  const Vector<S, 6> y = Vector<S, 6>::Constant(S(0.1));
  const Vector<S, 1> r = Vector<S, 1>::Zero();
  S dt = S(1e-3);
  per_call(state, [&] {
    benchmark::DoNotOptimize(dt);
    Vector<S, 3> u = c.step(y, r, dt);
    benchmark::DoNotOptimize(u);
  });
}

BENCHMARK_TEMPLATE(BM_Rk4Pendulum, double)->Name(per_call_name("Rk4::step/Pendulum<double>"));
BENCHMARK_TEMPLATE(BM_Rk4Pendulum, float)->Name(per_call_name("Rk4::step/Pendulum<float>"));
BENCHMARK_TEMPLATE(BM_Rk4PendulumHandWritten, double)
    ->Name(per_call_name("peer/Rk4ByHand/Pendulum<double>"));
BENCHMARK_TEMPLATE(BM_Rk4Linear6, double)->Name(per_call_name("Rk4::step/LinearPlant<double,6,2>"));
BENCHMARK_TEMPLATE(BM_Rk4Linear6, float)->Name(per_call_name("Rk4::step/LinearPlant<float,6,2>"));
BENCHMARK_TEMPLATE(BM_DiscreteLtiStep, double)
    ->Name(per_call_name("DiscreteLti<double,6,2,6>::step"));
BENCHMARK_TEMPLATE(BM_DiscreteLtiStep, float)
    ->Name(per_call_name("DiscreteLti<float,6,2,6>::step"));
BENCHMARK_TEMPLATE(BM_PendulumDerivative, double)
    ->Name(per_call_name("Pendulum<double>::derivative"));
BENCHMARK_TEMPLATE(BM_PendulumDerivative, float)
    ->Name(per_call_name("Pendulum<float>::derivative"));
BENCHMARK_TEMPLATE(BM_LinearPlantDerivative, double)
    ->Name(per_call_name("LinearPlant<double,6,2>::derivative"));
BENCHMARK_TEMPLATE(BM_LinearPlantDerivative, float)
    ->Name(per_call_name("LinearPlant<float,6,2>::derivative"));
BENCHMARK(BM_LinearizationDerivative)
    ->Name(per_call_name("Linearization<LinearPlant<double,6,2>>::derivative"));
BENCHMARK_TEMPLATE(BM_PdStep, double, 1)->Name(per_call_name("PdController<double,1>::step"));
BENCHMARK_TEMPLATE(BM_PdStep, float, 1)->Name(per_call_name("PdController<float,1>::step"));
BENCHMARK_TEMPLATE(BM_PdStep, double, 3)->Name(per_call_name("PdController<double,3>::step"));
BENCHMARK_TEMPLATE(BM_ConstantCommandStep, double)
    ->Name(per_call_name("ConstantCommand<double,3,6>::step"));
BENCHMARK_TEMPLATE(BM_ConstantCommandStepDt, double)
    ->Name(per_call_name("ConstantCommand<double,3,6>::step(dt)"));

}  // namespace

BENCHMARK_MAIN();
