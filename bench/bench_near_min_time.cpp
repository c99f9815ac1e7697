// Seed 003: cost of the 3-link DH dynamics (RNEA, mass matrix, forward dynamics, Coriolis
// matrix, derivative()) and of one near-minimum-time controller step including the eta
// search (per-call benchmarks, bench/support/per_call.hpp); simulated seconds per wall
// second for case A under RK4.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"
#include "support/per_call.hpp"

namespace {
using namespace rtmanip;
using Arm = DhArm<3>;
using X = Eigen::Matrix<double, 6, 1>;
using Ctl = NearMinTimeController<double, 3>;
constexpr double kDeg = M_PI / 180.0;
using rtmanip::bench::per_call;
using rtmanip::bench::per_call_name;

const Arm& arm() {
  static const Arm a(paper_three_link_params<double>());
  return a;
}
X case_a_x0() {
  X x;
  x << -7.7, -24.8, 73.55, 2.03, 314.55, 1.41;
  return x * kDeg;
}
NearMinTimeParams<double, 3> params() {
  NearMinTimeParams<double, 3> p;
  p.u_max << 225.96, 225.96, 112.98;
  return p;
}

void BM_Rnea(benchmark::State& st) {
  Eigen::Vector3d q(0.1, 0.2, 0.3), qd(0.4, -0.5, 0.6), qdd(1.0, 2.0, -3.0);
  (void)arm();
  per_call(st, [&] {
    benchmark::DoNotOptimize(q);
    auto tau = arm().inverse_dynamics(q, qd, qdd);
    benchmark::DoNotOptimize(tau);
  });
}
BENCHMARK(BM_Rnea)->Name(per_call_name("DhArm<3>::inverse_dynamics (RNEA)"));

void BM_MassMatrix(benchmark::State& st) {
  Eigen::Vector3d q(0.1, 0.2, 0.3);
  (void)arm();
  per_call(st, [&] {
    benchmark::DoNotOptimize(q);
    auto M = arm().mass_matrix(q);
    benchmark::DoNotOptimize(M);
  });
}
BENCHMARK(BM_MassMatrix)->Name(per_call_name("DhArm<3>::mass_matrix"));

void BM_ForwardDynamics(benchmark::State& st) {
  Eigen::Vector3d q(0.1, 0.2, 0.3), qd(0.4, -0.5, 0.6), u(10.0, 50.0, 20.0);
  (void)arm();
  per_call(st, [&] {
    benchmark::DoNotOptimize(q);
    auto qdd = arm().forward_dynamics(q, qd, u);
    benchmark::DoNotOptimize(qdd);
  });
}
BENCHMARK(BM_ForwardDynamics)->Name(per_call_name("DhArm<3>::forward_dynamics"));

void BM_CoriolisMatrix(benchmark::State& st) {
  Eigen::Vector3d q(0.1, 0.2, 0.3), qd(0.4, -0.5, 0.6);
  (void)arm();
  per_call(st, [&] {
    benchmark::DoNotOptimize(q);
    auto C = arm().coriolis_matrix(q, qd);
    benchmark::DoNotOptimize(C);
  });
}
BENCHMARK(BM_CoriolisMatrix)->Name(per_call_name("DhArm<3>::coriolis_matrix"));

void BM_Derivative(benchmark::State& st) {
  (void)arm();
  X x;
  x << 0.1, 0.2, 0.3, 0.4, -0.5, 0.6;
  const Eigen::Vector3d u(10.0, 50.0, 20.0);
  per_call(st, [&] {
    benchmark::DoNotOptimize(x);
    X dx = arm().derivative(0.0, x, u);
    benchmark::DoNotOptimize(dx);
  });
}
BENCHMARK(BM_Derivative)->Name(per_call_name("DhArm<3>::derivative"));

X advance_state(const X& x, const Eigen::Vector3d& u) {
  X y = x;
  advance<Rk4>(arm(), 0.0, y, u, 0.010, 10);
  return y;
}

// The states met along the closed-loop trajectories of cases A-C at T = 10 ms.
struct Trajectory {
  std::vector<X> states;
  std::vector<X> targets;
  std::vector<const NearMinTimeDesign<double, 3>*> designs;
};
const std::vector<NearMinTimeDesign<double, 3>>& designs() {
  static const std::vector<NearMinTimeDesign<double, 3>> d = [] {
    std::vector<NearMinTimeDesign<double, 3>> v;
    for (const Eigen::Vector3d& qf_deg :
         {Eigen::Vector3d(0, 0, 90), Eigen::Vector3d(0, -90, 180), Eigen::Vector3d(0, -90, 90)})
      v.push_back(design_near_min_time(arm(), Eigen::Vector3d(qf_deg * kDeg), 0.010));
    return v;
  }();
  return d;
}
const Trajectory& trajectory() {
  static const Trajectory tr = [] {
    Trajectory t;
    const double x0s[3][6] = {{-7.7, -24.8, 73.55, 2.03, 314.55, 1.41},
                              {-10.62, -41.63, 81.16, 0.88, -98.41, 0.35},
                              {-52.17, -71.55, 12.40, 0.56, 4.48, -35.8}};
    for (int c = 0; c < 3; ++c) {
      const auto& d = designs()[static_cast<std::size_t>(c)];
      Ctl ctl(d, params());
      X x;
      for (int i = 0; i < 6; ++i) x(i) = x0s[c][i] * kDeg;
      for (int k = 0; k < 60; ++k) {  // the first 0.6 s: the search is active
        t.states.push_back(x);
        t.targets.push_back(d.x_f);
        t.designs.push_back(&d);
        const Eigen::Vector3d u = ctl.step(x, d.x_f);
        x = advance_state(x, u);
      }
    }
    return t;
  }();
  return tr;
}

void BM_ControllerStepMean(benchmark::State& st) {
  // Cycles through the recorded states; each controller sees its own case.
  std::vector<Ctl> ctls;
  for (const auto& d : designs()) ctls.emplace_back(d, params());
  const auto& tr = trajectory();
  std::size_t k = 0;
  long evals = 0, steps = 0;
  per_call(st, [&] {
    const std::size_t c = static_cast<std::size_t>(tr.designs[k] - designs().data());
    auto u = ctls[c].step(tr.states[k], tr.targets[k]);
    benchmark::DoNotOptimize(u);
    evals += ctls[c].evaluations();
    ++steps;
    if (++k == tr.states.size()) k = 0;
  });
  st.counters["evaluations_per_step"] =
      benchmark::Counter(static_cast<double>(evals) / static_cast<double>(steps));
}
BENCHMARK(BM_ControllerStepMean)
    ->Name(per_call_name("NearMinTimeController<double,3>::step/mean_over_trajectories"));

// The recorded state that needed the most evaluations (the worst case met in practice).
void BM_ControllerStepWorstRecorded(benchmark::State& st) {
  const auto& tr = trajectory();
  std::size_t worst = 0;
  int most = -1;
  for (std::size_t k = 0; k < tr.states.size(); ++k) {
    Ctl c(*tr.designs[k], params());
    (void)c.step(tr.states[k], tr.targets[k]);
    if (c.evaluations() > most) {
      most = c.evaluations();
      worst = k;
    }
  }
  Ctl ctl(*tr.designs[worst], params());
  per_call(st, [&] {
    auto u = ctl.step(tr.states[worst], tr.targets[worst]);
    benchmark::DoNotOptimize(u);
  });
  st.counters["evaluations"] = most;
  st.counters["bound"] = params().max_evaluations();
}
BENCHMARK(BM_ControllerStepWorstRecorded)
    ->Name(per_call_name("NearMinTimeController<double,3>::step/worst_recorded"));

// The cost of one evaluation of U(eta): a state with no feasible grid pole (eta_max tiny)
// runs the whole scan, 1 + scan_points evaluations, then clips. The worst-case step is
// bounded by this cost times params().max_evaluations().
void BM_ControllerEvaluationCost(benchmark::State& st) {
  auto p = params();
  p.eta_max = 1e-3;  // no feasible pole: exactly 1 + scan_points evaluations, then clipping
  Ctl ctl(designs()[0], p);
  const X x0 = case_a_x0();
  long evals = 0, steps = 0;
  per_call(st, [&] {
    auto u = ctl.step(x0, designs()[0].x_f);
    benchmark::DoNotOptimize(u);
    evals += ctl.evaluations();
    ++steps;
  });
  const double per_step = static_cast<double>(evals) / static_cast<double>(steps);
  st.counters["evaluations"] = per_step;
  // CPU time per evaluation (the timed calls only).
  st.counters["ns_per_evaluation"] =
      benchmark::Counter(per_step * static_cast<double>(st.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["bound_evaluations"] = params().max_evaluations();
}
BENCHMARK(BM_ControllerEvaluationCost)
    ->Name(per_call_name("NearMinTimeController<double,3>::step/full_scan_then_clip"));

// selection: minimum_time_plan, with the arm's predictor (PlantSamplePredictor: RK4 with 2
// steps per sample, Jacobians and their ZOH along the predicted path). The mean over the
// first 0.3 s of cases A-C at T = 10 ms, each controller stepping its own trajectory in
// order (the plan carries over from sample to sample), and the first sample of case A
// (no previous plan: the most linear programs met, 7 of the bound 9).
NearMinTimeParams<double, 3> plan_params() {
  auto p = params();
  p.selection = EtaSelection::minimum_time_plan;
  return p;
}
struct PlanTrajectories {
  std::vector<std::vector<X>> states;  // per case
};
const PlanTrajectories& plan_trajectories() {
  static const PlanTrajectories tr = [] {
    PlanTrajectories t;
    const double x0s[3][6] = {{-7.7, -24.8, 73.55, 2.03, 314.55, 1.41},
                              {-10.62, -41.63, 81.16, 0.88, -98.41, 0.35},
                              {-52.17, -71.55, 12.40, 0.56, 4.48, -35.8}};
    const PlantSamplePredictor<Arm> predictor(arm(), 0.010);
    for (int c = 0; c < 3; ++c) {
      const auto& d = designs()[static_cast<std::size_t>(c)];
      auto ctl = std::make_unique<Ctl>(d, plan_params());
      ctl->set_predictor(&predictor);
      X x;
      for (int i = 0; i < 6; ++i) x(i) = x0s[c][i] * kDeg;
      t.states.emplace_back();
      for (int k = 0; k < 30; ++k) {
        t.states.back().push_back(x);
        x = advance_state(x, ctl->step(x, d.x_f));
      }
    }
    return t;
  }();
  return tr;
}

void BM_PlanStepMean(benchmark::State& st) {
  const PlantSamplePredictor<Arm> predictor(arm(), 0.010);
  const auto& tr = plan_trajectories();
  std::vector<std::unique_ptr<Ctl>> ctls;
  for (const auto& d : designs()) {
    ctls.push_back(std::make_unique<Ctl>(d, plan_params()));
    ctls.back()->set_predictor(&predictor);
  }
  std::size_t c = 0, k = 0;
  long lps = 0, steps = 0;
  per_call(st, [&] {
    if (k == 0) ctls[c]->reset();  // each pass replays the case from its start
    auto u = ctls[c]->step(tr.states[c][k], designs()[c].x_f);
    benchmark::DoNotOptimize(u);
    lps += ctls[c]->lp_solves();
    ++steps;
    if (++k == tr.states[c].size()) {
      k = 0;
      c = (c + 1) % 3;
    }
  });
  st.counters["lp_solves_per_step"] = benchmark::Counter(static_cast<double>(lps) / static_cast<double>(steps));
}
BENCHMARK(BM_PlanStepMean)
    ->Name(per_call_name("NearMinTimeController<double,3>::step/minimum_time_plan/mean_first_0.3s"));

void BM_PlanStepFirstSample(benchmark::State& st) {
  const PlantSamplePredictor<Arm> predictor(arm(), 0.010);
  auto ctl = std::make_unique<Ctl>(designs()[0], plan_params());
  ctl->set_predictor(&predictor);
  const X x0 = case_a_x0();
  int lps = 0, pivots = 0;
  per_call(st, [&] {
    ctl->reset();
    auto u = ctl->step(x0, designs()[0].x_f);
    benchmark::DoNotOptimize(u);
    lps = ctl->lp_solves();
    pivots = ctl->pivots();
  });
  st.counters["lp_solves"] = lps;
  st.counters["pivots"] = pivots;
}
BENCHMARK(BM_PlanStepFirstSample)
    ->Name(per_call_name("NearMinTimeController<double,3>::step/minimum_time_plan/first_sample_case_a"));

void BM_SimulateCaseARk4(benchmark::State& st) {
  const auto& d = designs()[0];
  const double T = 0.010, duration = 2.0;
  const long n = sample_count(duration, T);
  for (auto _ : st) {
    Ctl ctl(d, params());
    const X xf = d.x_f;
    auto x = simulate(arm(), ctl, [xf](double) { return xf; }, FixedStep<Rk4>{10}, T,
                      case_a_x0(), n, NullSink{});
    benchmark::DoNotOptimize(x);
  }
  st.counters["sim_s_per_wall_s"] =
      benchmark::Counter(duration * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateCaseARk4)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
