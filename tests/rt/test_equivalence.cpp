// With a simulated plant and no deadline miss, the real-time loop gives the controller
// exactly the samples rtmanip::simulate gives it: same t_k = k h, same measurements, same
// commands, same final state, bit for bit. Checked on a manual clock (with wake-up
// latency, which must not matter) for the pendulum under PD and the seed-000 flexible link
// under the modified PID, on the calling thread and on RtRunner's thread with the
// telemetry drained concurrently.
#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/control/pd.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/solvers/assumed_modes.hpp"
#include "rtmanip/rt/periodic_loop.hpp"
#include "rtmanip/rt/runner.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::rt;

constexpr Nanoseconds kUs = 1'000;

/// A wake-up 0..250 us after each deadline (fixed-seed generator): well inside the period.
struct LateWake {
  std::uint64_t state = 99;
  Nanoseconds operator()(Nanoseconds) noexcept {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<Nanoseconds>((state >> 33) % (250 * kUs));
  }
};

template <class Telemetry>
std::vector<Telemetry> drain(SpscRing<Telemetry>& ring) {
  std::vector<Telemetry> out;
  Telemetry s;
  while (ring.try_pop(s)) out.push_back(s);
  return out;
}

/// Every record of the loop equals the record of simulate(), bit for bit.
template <class Recording, class Telemetry>
void expect_same_samples(const Recording& sim, const std::vector<Telemetry>& rt) {
  ASSERT_EQ(sim.size(), rt.size());
  long mismatches = 0;
  for (std::size_t k = 0; k < rt.size(); ++k) {
    const bool same = rt[k].k == static_cast<long>(k) && rt[k].t == sim.t()[k] &&
                      rt[k].y == sim.y()[k] && rt[k].r == sim.r()[k] && rt[k].u == sim.u()[k];
    if (!same && mismatches++ < 3) {
      ADD_FAILURE() << "sample " << k << ": t " << rt[k].t << " vs " << sim.t()[k] << ", u "
                    << rt[k].u.transpose() << " vs " << sim.u()[k].transpose();
    }
  }
  EXPECT_EQ(mismatches, 0);
}

struct PendulumRig {
  Pendulum<double> plant{PendulumParams<double>{1.0, 0.5, 0.1, 9.81}};
  double h = 1e-3;
  double duration = 5.0;
  Vector<double, 2> x0{0.2, -0.5};
  static PdGains<double, 1> gains() {
    PdGains<double, 1> g;
    g.kp << 20.0;
    g.kd << 2.0;
    g.u_max << 5.0;  // the step saturates at first
    return g;
  }
  // Set-points [q_d, 0]: a step to 1, then to -0.5.
  static Vector<double, 2> reference(double t) {
    return Vector<double, 2>(t < 1.0 ? 1.0 : -0.5, 0.0);
  }
};

TEST(RtEquivalence, PendulumPdOnAManualClockMatchesSimulateBitForBit) {
  const PendulumRig rig;
  const long n = sample_count(rig.duration, rig.h);
  using Ref = PdController<double, 1>::Reference;
  RecordingSink<Pendulum<double>, Ref> sim_rec(static_cast<std::size_t>(n + 1));
  PdController<double, 1> pd_sim(PendulumRig::gains(), rig.h);
  const auto x_sim = simulate(rig.plant, pd_sim, &PendulumRig::reference, FixedStep<Rk4>{4}, rig.h,
                              rig.x0, n, sim_rec);

  for (DtSource dt : {DtSource::nominal, DtSource::scheduled}) {
    PdController<double, 1> pd(PendulumRig::gains(), rig.h);
    SimulatedPlant sim(rig.plant, FixedStep<Rk4>{4}, rig.x0, rig.h);
    ManualTime time{123'456'789};
    LoopOptions o;
    o.dt = dt;
    o.telemetry_capacity = static_cast<std::size_t>(n + 1);
    PeriodicLoop loop(sim, pd, &PendulumRig::reference, rig.h, o, ManualClock{&time},
                      ManualSleeper<LateWake>{&time});
    loop.run(samples_for_duration(rig.duration, rig.h));
    EXPECT_EQ(loop.counters().deadline_misses, 0);
    EXPECT_EQ(loop.counters().samples, n + 1);
    expect_same_samples(sim_rec, drain(loop.telemetry()));
    // simulate() returns x(n h); the loop's last write advanced one period further.
    EXPECT_EQ(sim.sample_index(), n + 1);
    Vector<double, 2> x = x_sim;
    FixedStep<Rk4>{4}.advance(rig.plant, static_cast<double>(n) * rig.h, x, pd.last_command(),
                              rig.h);
    EXPECT_EQ(sim.state(), x);
    EXPECT_EQ(pd.faults().latched, pd_sim.faults().latched);
  }
}

TEST(RtEquivalence, FlexibleLinkModifiedPidOnRtRunnersThreadMatchesSimulateBitForBit) {
  const auto p = solvers::paper_table1(1, 1, Shortening::paper);
  const FlexibleLink<2> plant(p, solvers::flexible_link_modal_data<2>(p));
  ModifiedPidParams<double> g;  // config/flexible_link/position_pid.yaml
  g.kp = 0.9960;
  g.ki = 2.0462;
  g.kd = 0.7207;
  g.b = 0.3;
  g.n = 5000;
  const double h = 1e-3;
  const double duration = 2.0;
  const auto r = [](double) { return Vector<double, 1>(std::numbers::pi / 4); };
  const auto x0 = FlexibleLink<2>::State::Zero().eval();
  const long n = sample_count(duration, h);

  RecordingSink<FlexibleLink<2>, Vector<double, 1>> sim_rec(static_cast<std::size_t>(n + 1));
  ModifiedPid<double> pid_sim(g, h);
  (void)simulate(plant, pid_sim, r, FixedStep<Rk4>{1}, h, x0, n, sim_rec);

  ModifiedPid<double> pid(g, h);
  SimulatedPlant sim(plant, FixedStep<Rk4>{1}, x0, h);
  ManualTime time{0};
  LoopOptions o;
  o.telemetry_capacity = static_cast<std::size_t>(n + 1);
  PeriodicLoop loop(sim, pid, r, h, o, ManualClock{&time}, ManualSleeper<LateWake>{&time});
  using Loop = decltype(loop);
  std::vector<Loop::Telemetry> drained;
  drained.reserve(static_cast<std::size_t>(n + 1));
  RtThreadOptions t;
  t.sched_fifo = false;  // this test is about the samples, not the host
  t.lock_memory = false;
  t.log = nullptr;
  const RtReport report = run_realtime(loop, samples_for_duration(duration, h), t,
                                       [&](const Loop::Telemetry& s) { drained.push_back(s); });
  EXPECT_EQ(report.samples, n + 1);
  EXPECT_EQ(report.deadline_misses, 0);
  EXPECT_EQ(report.telemetry_dropped, 0);
  expect_same_samples(sim_rec, drained);
}

}  // namespace
