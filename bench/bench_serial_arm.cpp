// Serial arms (models/serial_arm.hpp): per-call benchmarks with allocation counts
// (bench/support/per_call.hpp) of every algorithm at N = 3 (the seed 003 arm), 6 (UR5,
// config/serial_arm/ur5.urdf) and 7 (Panda, panda.urdf): RNEA, bias, gravity, CRBA, ABA,
// CRBA + Cholesky forward dynamics (the comparison behind forward_dynamics() = ABA),
// Coriolis matrix, kinematics + tip Jacobian, energies, the plant's derivative(), and the
// drive layer (third-order terms by a dual-number RNEA, DrivenSerialArm::derivative, the
// feedback-linearising controller's step). The comparison with Pinocchio is
// bench/peers/run.sh.
#include <benchmark/benchmark.h>

#include <string>

#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_description.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"
#include "rtmanip/models/serial_arm_drive.hpp"
#include "rtmanip/io/urdf.hpp"
#include "support/per_call.hpp"

#ifndef RTMANIP_SOURCE_DIR
#error "RTMANIP_SOURCE_DIR must name the source tree (bench/CMakeLists.txt defines it)"
#endif

namespace {
using namespace rtmanip;
using rtmanip::bench::per_call;
using rtmanip::bench::per_call_name;

template <int N>
const SerialArmModel<N>& arm();

template <>
const SerialArmModel<3>& arm<3>() {
  static const SerialArmModel<3> m =
      make_serial_arm_model(serial_arm_spec_from_dh_arm(paper_three_link_params<double>())).model;
  return m;
}
template <int N>
SerialArmModel<N> load(const char* file) {
  const auto r = make_serial_arm_model<N>(
      io::load_urdf(std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/" + file));
  if (!r.ok) throw std::runtime_error(r.error);
  return r.model;
}
template <>
const SerialArmModel<6>& arm<6>() {
  static const SerialArmModel<6> m = load<6>("ur5.urdf");
  return m;
}
template <>
const SerialArmModel<7>& arm<7>() {
  static const SerialArmModel<7> m = load<7>("panda.urdf");
  return m;
}

template <int N>
struct Inputs {
  Vector<double, N> q, qd, qdd, tau;
  Inputs() {
    for (int i = 0; i < N; ++i) {
      const double k = static_cast<double>(i + 1);
      q(i) = 0.1 * k;
      qd(i) = 0.4 - 0.15 * k;
      qdd(i) = 1.0 - 0.3 * k;
      tau(i) = 10.0 - 2.0 * k;
    }
  }
};

std::string name(const char* what, int n) { return std::string(what) + "/N=" + std::to_string(n); }

template <int N>
void register_all() {
  static Inputs<N> in;
  static SerialArmData<N> d;
  (void)arm<N>();
  benchmark::RegisterBenchmark(per_call_name(name("serial_arm::rnea", N)).c_str(),
                               [](benchmark::State& st) {
                                 per_call(st, [] {
                                   benchmark::DoNotOptimize(in.q);
                                   benchmark::DoNotOptimize(rnea(arm<N>(), d, in.q, in.qd, in.qdd));
                                 });
                               });
  benchmark::RegisterBenchmark(per_call_name(name("serial_arm::bias", N)).c_str(),
                               [](benchmark::State& st) {
                                 per_call(st, [] {
                                   benchmark::DoNotOptimize(in.q);
                                   benchmark::DoNotOptimize(bias(arm<N>(), d, in.q, in.qd));
                                 });
                               });
  benchmark::RegisterBenchmark(per_call_name(name("serial_arm::gravity", N)).c_str(),
                               [](benchmark::State& st) {
                                 per_call(st, [] {
                                   benchmark::DoNotOptimize(in.q);
                                   benchmark::DoNotOptimize(gravity(arm<N>(), d, in.q));
                                 });
                               });
  benchmark::RegisterBenchmark(per_call_name(name("serial_arm::crba", N)).c_str(),
                               [](benchmark::State& st) {
                                 per_call(st, [] {
                                   benchmark::DoNotOptimize(in.q);
                                   benchmark::DoNotOptimize(crba(arm<N>(), d, in.q));
                                 });
                               });
  benchmark::RegisterBenchmark(per_call_name(name("serial_arm::aba", N)).c_str(),
                               [](benchmark::State& st) {
                                 per_call(st, [] {
                                   benchmark::DoNotOptimize(in.q);
                                   benchmark::DoNotOptimize(aba(arm<N>(), d, in.q, in.qd, in.tau));
                                 });
                               });
  benchmark::RegisterBenchmark(
      per_call_name(name("serial_arm::forward_dynamics_crba", N)).c_str(),
      [](benchmark::State& st) {
        per_call(st, [] {
          benchmark::DoNotOptimize(in.q);
          benchmark::DoNotOptimize(forward_dynamics_crba(arm<N>(), d, in.q, in.qd, in.tau));
        });
      });
  benchmark::RegisterBenchmark(
      per_call_name(name("serial_arm::coriolis_matrix", N)).c_str(), [](benchmark::State& st) {
        per_call(st, [] {
          benchmark::DoNotOptimize(in.q);
          benchmark::DoNotOptimize(coriolis_matrix(arm<N>(), d, in.q, in.qd));
        });
      });
  benchmark::RegisterBenchmark(
      per_call_name(name("serial_arm::forward_kinematics+tip_jacobian", N)).c_str(),
      [](benchmark::State& st) {
        per_call(st, [] {
          benchmark::DoNotOptimize(in.q);
          forward_kinematics(arm<N>(), d, in.q);
          auto J = tip_jacobian(arm<N>(), d);
          benchmark::DoNotOptimize(J);
        });
      });
  benchmark::RegisterBenchmark(
      per_call_name(name("serial_arm::kinetic+potential_energy", N)).c_str(),
      [](benchmark::State& st) {
        per_call(st, [] {
          benchmark::DoNotOptimize(in.q);
          double e = kinetic_energy(arm<N>(), d, in.q, in.qd) + potential_energy(arm<N>(), d, in.q);
          benchmark::DoNotOptimize(e);
        });
      });
  benchmark::RegisterBenchmark(per_call_name(name("SerialArmPlant::derivative", N)).c_str(),
                               [](benchmark::State& st) {
                                 static const SerialArmPlant<N> plant(arm<N>());
                                 Vector<double, 2 * N> x;
                                 x << in.q, in.qd;
                                 per_call(st, [&] {
                                   benchmark::DoNotOptimize(x);
                                   auto dx = plant.derivative(0.0, x, in.tau);
                                   benchmark::DoNotOptimize(dx);
                                 });
                               });
  // The drive layer with a generic drive per joint (gear 100, rotor 2e-5 kg m^2).
  static const DrivenSerialArm<N> driven = [] {
    SerialArmDrives<N> dr;
    dr.gear_ratio.setConstant(100.0);
    dr.rotor_inertia.setConstant(2e-5);
    return DrivenSerialArm<N>(arm<N>(), dr);
  }();
  benchmark::RegisterBenchmark(
      per_call_name(name("DrivenSerialArmDynamics::third_order_terms", N)).c_str(),
      [](benchmark::State& st) {
        per_call(st, [] {
          benchmark::DoNotOptimize(in.q);
          auto t = driven.third_order_terms(in.q, in.qd, in.qdd);
          benchmark::DoNotOptimize(t);
        });
      });
  benchmark::RegisterBenchmark(per_call_name(name("DrivenSerialArm::derivative", N)).c_str(),
                               [](benchmark::State& st) {
                                 Vector<double, 3 * N> x;
                                 x << in.q, in.qd, 0.1 * in.tau;
                                 per_call(st, [&] {
                                   benchmark::DoNotOptimize(x);
                                   auto dx = driven.derivative(0.0, x, in.tau);
                                   benchmark::DoNotOptimize(dx);
                                 });
                               });
  benchmark::RegisterBenchmark(
      per_call_name(name("FeedbackLinearizationController<DrivenSerialArmDynamics>::step", N))
          .c_str(),
      [](benchmark::State& st) {
        FeedbackLinearizationController<DrivenSerialArmDynamics<N>> ctl(
            driven, FeedbackLinearizationGains<double, N>{}, 1e-3);
        Vector<double, 3 * N> x;
        x << in.q, in.qd, 0.1 * in.tau;
        const auto y = driven.output(0.0, x);
        const Vector<double, 4 * N> r = Vector<double, 4 * N>::Zero();
        per_call(st, [&] {
          benchmark::DoNotOptimize(y);
          auto u = ctl.step(y, r);
          benchmark::DoNotOptimize(u);
        });
      });
}

}  // namespace

int main(int argc, char** argv) {
  register_all<3>();
  register_all<6>();
  register_all<7>();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
