// Seed 003: cost of the 3-link DH dynamics (RNEA, mass matrix, forward dynamics, Coriolis
// matrix, derivative()) and of one near-minimum-time controller step including the eta
// search (per-call benchmarks, bench/support/per_call.hpp); simulated seconds per wall
// second for case A under RK4. The minimum-time plan on the seed 003 arm (cases A-C), the
// UR5 and the Panda (config/serial_arm/*_near_min_time.yaml), each with today's predictor
// (PlantSamplePredictor: analytical Jacobians and the series ZOH) and the first one
// (FiniteDifferenceSamplePredictor: central differences and the exponential), in one run.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/serial_arm_description.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"
#include "rtmanip/io/urdf.hpp"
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
NearMinTimeParams<double, 3> plan_params_seed003() {
  auto p = params();
  p.selection = EtaSelection::minimum_time_plan;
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

// selection: minimum_time_plan. Each arm's plan with two predictors: "analytic"
// (PlantSamplePredictor on prediction_plant(arm): the serial model's analytical ABA
// derivatives and the series ZOH, as the command line uses) and "finite_differences"
// (FiniteDifferenceSamplePredictor on the arm itself: central differences and the
// exponential of c2d_zoh, the first predictor). RK4 with 2 steps per sample in both.
//   predict       one call of the predictor at the first state;
//   first_sample  the first sample of the run (no previous plan: the most linear programs);
//   mean          every sample of the first 0.3 s in order (the plan carries over);
// and each run's worst sample, found by timing every sample of the first 0.3 s on a copy of
// the controller as it stood (least of 5 repetitions of each, thread CPU time): counters
// worst_sample_us and worst_sample_index.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <int N>
struct PlanCase {
  using State = Vector<double, 2 * N>;
  using Input = Vector<double, N>;
  using Control = NearMinTimeController<double, N>;
  std::string name;
  std::vector<NearMinTimeDesign<double, N>> designs;  // one per run
  std::vector<State> x0;
  NearMinTimeParams<double, N> params;
  std::unique_ptr<SamplePredictor<double, N, 2 * N>> analytic, finite_differences;
  std::function<State(const State&, const Input&)> advance;  // the plant, RK4, 10 sub-steps
  std::vector<std::vector<State>> states;                    // per run, with the analytic predictor
};

template <int N>
std::vector<std::vector<typename PlanCase<N>::State>> record(PlanCase<N>& c) {
  std::vector<std::vector<typename PlanCase<N>::State>> runs;
  for (std::size_t r = 0; r < c.designs.size(); ++r) {
    auto ctl = std::make_unique<typename PlanCase<N>::Control>(c.designs[r], c.params);
    ctl->set_predictor(c.analytic.get());
    auto x = c.x0[r];
    runs.emplace_back();
    for (int k = 0; k < 30; ++k) {
      runs.back().push_back(x);
      x = c.advance(x, ctl->step(x, c.designs[r].x_f));
    }
  }
  return runs;
}

PlanCase<3>& seed003_case() {
  static PlanCase<3> c = [] {
    PlanCase<3> p;
    p.name = "seed003";
    for (const auto& d : designs()) p.designs.push_back(d);
    const double x0s[3][6] = {{-7.7, -24.8, 73.55, 2.03, 314.55, 1.41},
                              {-10.62, -41.63, 81.16, 0.88, -98.41, 0.35},
                              {-52.17, -71.55, 12.40, 0.56, 4.48, -35.8}};
    for (const auto& r : x0s) p.x0.push_back(Eigen::Map<const X>(r) * kDeg);
    p.params = plan_params_seed003();
    p.analytic =
        std::make_unique<PlantSamplePredictor<SerialArmPlant<3>>>(prediction_plant(arm()), 0.010);
    p.finite_differences = std::make_unique<FiniteDifferenceSamplePredictor<Arm>>(arm(), 0.010);
    p.advance = [](const X& x, const Eigen::Vector3d& u) { return advance_state(x, u); };
    p.states = record(p);
    return p;
  }();
  return c;
}

/// A shipped arm's scenario (config/serial_arm/<name>_near_min_time.yaml, written out here).
template <int N>
PlanCase<N> serial_case(const char* name, const char* urdf, const std::vector<double>& armature,
                        const std::vector<double>& q0, const std::vector<double>& qf) {
  auto desc = io::load_urdf(std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/" + urdf);
  desc.gravity = Eigen::Vector3d(0, 0, -9.81);
  for (std::size_t i = 0; i < armature.size(); ++i) desc.joints[i].joint.armature = armature[i];
  const auto built = make_serial_arm_model<N>(desc);
  if (!built.ok) throw std::runtime_error(built.error);
  const SerialArmPlant<N> plant(built.model);
  PlanCase<N> p;
  p.name = name;
  const Vector<double, N> qfv = Eigen::Map<const Vector<double, N>>(qf.data());
  p.designs.push_back(design_near_min_time(plant, qfv, 0.010));
  if (!p.designs.back().ok) throw std::runtime_error(p.designs.back().error);
  p.x0.push_back(SerialArmPlant<N>::make_state(Eigen::Map<const Vector<double, N>>(q0.data())));
  p.params.u_max = plant.effort_limit();
  p.params.selection = EtaSelection::minimum_time_plan;
  p.analytic = std::make_unique<PlantSamplePredictor<SerialArmPlant<N>>>(plant, 0.010);
  p.finite_differences =
      std::make_unique<FiniteDifferenceSamplePredictor<SerialArmPlant<N>>>(plant, 0.010);
  p.advance = [plant](const Vector<double, 2 * N>& x, const Vector<double, N>& u) {
    Vector<double, 2 * N> y = x;
    advance<Rk4>(plant, 0.0, y, u, 0.010, 10);
    return y;
  };
  p.states = record(p);
  return p;
}
PlanCase<6>& ur5_case() {
  static PlanCase<6> c = serial_case<6>(
      "ur5", "ur5.urdf", {0.714, 0.714, 0.714, 0.153, 0.153, 0.153},
      {0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0},
      {0.6, -1.0, 1.2, -1.8, -1.2, 0.5});
  return c;
}
PlanCase<7>& panda_case() {
  static PlanCase<7> c =
      serial_case<7>("panda", "panda.urdf", {}, {0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785},
                     {0.5, -0.3, 0.3, -1.8, 0.3, 1.8, 1.2});
  return c;
}

template <int N>
const SamplePredictor<double, N, 2 * N>& predictor_of(const PlanCase<N>& c, bool analytic) {
  return analytic ? *c.analytic : *c.finite_differences;
}

template <int N>
void plan_predict(benchmark::State& st, PlanCase<N>& (*get)(), bool analytic) {
  PlanCase<N>& c = get();
  const auto& pred = predictor_of(c, analytic);
  Vector<double, 2 *N> x = c.x0[0], xn;
  Matrix<double, 2 * N, 2 * N> phi;
  Matrix<double, 2 * N, N> gamma;
  per_call(st, [&] {
    x(0) += 1e-12;
    pred.predict(x, c.designs[0].u_f, xn, phi, gamma);
    benchmark::DoNotOptimize(phi);
  });
}

template <int N>
void plan_first_sample(benchmark::State& st, PlanCase<N>& (*get)(), bool analytic) {
  PlanCase<N>& c = get();
  auto ctl = std::make_unique<typename PlanCase<N>::Control>(c.designs[0], c.params);
  ctl->set_predictor(&predictor_of(c, analytic));
  int lps = 0, pivots = 0, plan = 0;
  per_call(st, [&] {
    ctl->reset();
    auto u = ctl->step(c.x0[0], c.designs[0].x_f);
    benchmark::DoNotOptimize(u);
    lps = ctl->lp_solves();
    pivots = ctl->pivots();
    plan = ctl->plan_samples();
  });
  st.counters["lp_solves"] = lps;
  st.counters["pivots"] = pivots;
  st.counters["plan_samples"] = plan;
}

template <int N>
void plan_mean(benchmark::State& st, PlanCase<N>& (*get)(), bool analytic) {
  PlanCase<N>& c = get();
  std::vector<std::unique_ptr<typename PlanCase<N>::Control>> ctls;
  for (const auto& d : c.designs) {
    ctls.push_back(std::make_unique<typename PlanCase<N>::Control>(d, c.params));
    ctls.back()->set_predictor(&predictor_of(c, analytic));
  }
  std::size_t r = 0, k = 0;
  long lps = 0, steps = 0;
  per_call(st, [&] {
    if (k == 0) ctls[r]->reset();  // each pass replays the run from its start
    auto u = ctls[r]->step(c.states[r][k], c.designs[r].x_f);
    benchmark::DoNotOptimize(u);
    lps += ctls[r]->lp_solves();
    ++steps;
    if (++k == c.states[r].size()) {
      k = 0;
      r = (r + 1) % c.designs.size();
    }
  });
  st.counters["lp_solves_per_step"] =
      benchmark::Counter(static_cast<double>(lps) / static_cast<double>(steps));
  // The worst sample: each sample timed on copies of the controller as it stood.
  double worst = 0.0;
  int worst_k = -1;
  for (std::size_t run = 0; run < c.designs.size(); ++run) {
    auto ctl = std::make_unique<typename PlanCase<N>::Control>(c.designs[run], c.params);
    ctl->set_predictor(&predictor_of(c, analytic));
    auto copy = std::make_unique<typename PlanCase<N>::Control>(*ctl);
    for (std::size_t s = 0; s < c.states[run].size(); ++s) {
      double best = 1e300;
      for (int rep = 0; rep < 5; ++rep) {
        *copy = *ctl;
        const double t0 = thread_cpu_seconds();
        auto u = copy->step(c.states[run][s], c.designs[run].x_f);
        best = std::min(best, thread_cpu_seconds() - t0);
        benchmark::DoNotOptimize(u);
      }
      if (best > worst) {
        worst = best;
        worst_k = static_cast<int>(run * 100 + s);
      }
      (void)ctl->step(c.states[run][s], c.designs[run].x_f);
    }
  }
  st.counters["worst_sample_us"] = 1e6 * worst;
  st.counters["worst_sample_index"] = worst_k;  // run * 100 + sample
}

template <int N>
int register_plan_benchmarks(const char* label, PlanCase<N>& (*get)()) {
  for (const bool a : {true, false}) {
    const std::string kind = a ? "analytic" : "finite_differences";
    const std::string base = std::string("minimum_time_plan/") + label + "/";
    benchmark::RegisterBenchmark(per_call_name(base + "predict/" + kind).c_str(),
                                 [get, a](benchmark::State& st) { plan_predict<N>(st, get, a); });
    benchmark::RegisterBenchmark(
        per_call_name(base + "first_sample/" + kind).c_str(),
        [get, a](benchmark::State& st) { plan_first_sample<N>(st, get, a); });
    benchmark::RegisterBenchmark(per_call_name(base + "mean_first_0.3s/" + kind).c_str(),
                                 [get, a](benchmark::State& st) { plan_mean<N>(st, get, a); });
  }
  return 0;
}
[[maybe_unused]] const int kPlanBenchmarks = register_plan_benchmarks<3>("seed003", &seed003_case) +
                                             register_plan_benchmarks<6>("ur5", &ur5_case) +
                                             register_plan_benchmarks<7>("panda", &panda_case);

void BM_SimulateCaseARk4(benchmark::State& st) {
  const auto& d = designs()[0];
  const double T = 0.010, duration = 2.0;
  const long n = sample_count(duration, T);
  for (auto _ : st) {
    Ctl ctl(d, params());
    const X xf = d.x_f;
    auto x = simulate(
        arm(), ctl, [xf](double) { return xf; }, FixedStep<Rk4>{10}, T, case_a_x0(), n, NullSink{});
    benchmark::DoNotOptimize(x);
  }
  st.counters["sim_s_per_wall_s"] = benchmark::Counter(
      duration * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateCaseARk4)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
