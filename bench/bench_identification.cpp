// Identification (rtmanip/solvers/identification.hpp, excitation.hpp): the estimation of
// the Panda's base parameters (config/serial_arm/panda.urdf, 62 of 91) from a 20 s record
// at 1 kHz (20 001 samples of the sum of sines of tests/solvers/sum_of_sines.hpp, the
// torques from rnea + friction): filter, differences, the base regressor stacked and the
// weighted least squares, as `rtmanip identify` runs it on one core. The identification
// issue's target: under 2 s. And one evaluation of the excitation design's objective (the
// base regressor's condition number at 200 instants of a period) on the Panda, and the
// physically consistent parameters behind a noisy estimate.
#include <benchmark/benchmark.h>

#include <stdexcept>
#include <string>

#include "../tests/solvers/sum_of_sines.hpp"
#include "rtmanip/io/urdf.hpp"
#include "rtmanip/models/serial_arm_description.hpp"
#include "rtmanip/solvers/excitation.hpp"
#include "rtmanip/solvers/identification.hpp"
#include "rtmanip/solvers/physical_consistency.hpp"

#ifndef RTMANIP_SOURCE_DIR
#error "RTMANIP_SOURCE_DIR must name the source tree (bench/CMakeLists.txt defines it)"
#endif

namespace {
using namespace rtmanip;

const SerialArmModel<7>& panda() {
  static const SerialArmModel<7> m = [] {
    const auto r = make_serial_arm_model<7>(
        io::load_urdf(std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/panda.urdf"));
    if (!r.ok) throw std::runtime_error(r.error);
    return r.model;
  }();
  return m;
}

void BM_IdentifyPanda20s1kHz(benchmark::State& st) {
  const solvers::JointRecord full = test::sum_of_sines(panda(), 20.0, 1e-3, 0.5);
  solvers::JointRecord rec;  // what a run records: t, q, q', tau
  rec.t = full.t;
  rec.q = full.q;
  rec.qd = full.qd;
  rec.tau = full.tau;
  for (auto _ : st) {
    const solvers::Identification id = solvers::identify(panda(), rec);
    benchmark::DoNotOptimize(id.fit.estimate.data());
  }
  st.counters["samples"] = static_cast<double>(rec.t.size());
}
BENCHMARK(BM_IdentifyPanda20s1kHz)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ExcitationObjectivePanda(benchmark::State& st) {
  const solvers::BaseParameterSet base = solvers::base_parameters(panda());
  const Eigen::VectorXd from =
      (Eigen::VectorXd(7) << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785).finished();
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(7, 5, 0.05), b = a;
  a.col(0) = -a.rightCols(4).rowwise().sum();
  b.col(0) = -(b.rightCols(4) * Eigen::Vector4d(2, 3, 4, 5));
  for (auto _ : st)
    benchmark::DoNotOptimize(solvers::excitation_condition<7>(panda(), base, from, a, b, 0.1, 200));
}
BENCHMARK(BM_ExcitationObjectivePanda)->Unit(benchmark::kMillisecond);

}  // namespace

// The physically consistent parameters behind a noisy estimate (the one of
// tests/solvers/test_physical_consistency.cpp: 10 s at 100 Hz, 0.5 N m of torque noise).
void BM_PhysicallyConsistentPanda(benchmark::State& st) {
  solvers::JointRecord r = test::sum_of_sines(panda(), 10.0, 1e-2, 0.5);
  test::add_torque_noise(r, 0.5, 11);
  solvers::IdentificationOptions o;
  o.cutoff_hz = 0;
  o.margin = 0;
  const solvers::Identification id = solvers::identify(panda(), r, o);
  const Eigen::VectorXd prior = standard_parameters(panda());
  int steps = 0;
  for (auto _ : st) {
    const solvers::ConsistentParameters c =
        solvers::physically_consistent(id.base, prior, id.fit.estimate, id.fit.std_dev);
    steps = c.iterations;
    benchmark::DoNotOptimize(c.standard.data());
  }
  st.counters["newton_steps"] = steps;
}
BENCHMARK(BM_PhysicallyConsistentPanda)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
