// Fault injection in the simulation loop, for every feedback controller on its own plant:
// NaN measurements, a sensor dropout (the sample repeated), +-20 % sample-time jitter and a
// saturated actuator. Each controller must report the fault, hold or limit its command as
// its header documents, and recover once the fault clears.
//
// "Recovers" is checked against the fault-free run of the same loop: at the end of the run
// the state must be back within 1 % of the commanded move (the distance from the initial
// to the final reference) of the fault-free final state. The windows end well before the
// end of each run, so that a stable loop has time to forget them; nothing was tuned to pass.
#include <gtest/gtest.h>

#include <cstdint>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "rtmanip/control/bilateral_pd.hpp"
#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/control/pd.hpp"
#include "rtmanip/core/fault_injection.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/models/tendon_master_slave.hpp"
#include "rtmanip/solvers/assumed_modes.hpp"
#include "alloc_counter.hpp"

namespace {
using namespace rtmanip;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

/// What a run records per sample (copied out of the loop).
struct Record {
  std::vector<Fault> last;
  std::vector<bool> at_limit;
  std::vector<std::uint32_t> holds;  ///< the controller's hold count after each sample
  std::vector<Eigen::VectorXd> u, applied;
  std::vector<double> dt;
  Eigen::VectorXd x_final;
};

/// A controller on its plant. Make() returns a fresh controller; limit() sets its own
/// command limits (the documented way to tell it about the actuator).
template <class P, class C, class RefFn>
struct Rig {
  std::string name;
  P plant;
  std::function<C()> make;
  std::function<void(C&, const Eigen::VectorXd&)> limit;
  RefFn reference;
  typename P::State x0;
  double h = 1e-3;
  int substeps = 1;
  long samples = 0;
  double move = 1.0;         ///< size of the commanded move, for the 1 % recovery band
  long first = 0, last = 0;  ///< the fault window (sample indices)
  /// How the controller reports that it limits its command (default: Fault::saturated).
  std::function<bool(const C&)> at_limit = [](const C& c) {
    return has(c.faults().last, Fault::saturated);
  };
};

template <class P, class C, class RefFn>
Record run(const Rig<P, C, RefFn>& rig, C& c, const FaultPlan<double, P::kInputs>& plan) {
  FaultInjectingLoop loop(rig.plant, c, rig.reference, FixedStep<Rk4>{rig.substeps}, rig.h, rig.x0,
                          plan);
  Record rec;
  const auto sink = [&](const auto& s) {
    rec.last.push_back(c.faults().last);
    rec.holds.push_back(c.faults().count);
    rec.at_limit.push_back(rig.at_limit ? rig.at_limit(c) : false);
    rec.u.push_back(Eigen::VectorXd(s.u));
    rec.applied.push_back(Eigen::VectorXd(s.applied));
    rec.dt.push_back(s.dt);
  };
  for (long k = 0; k < rig.samples; ++k) loop.step(sink);
  rec.x_final = loop.state();
  return rec;
}

template <class P, class C, class RefFn>
Record nominal(const Rig<P, C, RefFn>& rig) {
  C c = rig.make();
  return run(rig, c, FaultPlan<double, P::kInputs>{});
}

template <class P, class C, class RefFn>
void expect_recovered(const Rig<P, C, RefFn>& rig, const Record& faulty, const Record& clean,
                      const char* what) {
  ASSERT_TRUE(faulty.x_final.allFinite()) << rig.name << " " << what;
  const double off = (faulty.x_final - clean.x_final).cwiseAbs().maxCoeff();
  EXPECT_LT(off, 0.01 * rig.move) << rig.name << " " << what << ": final state off by " << off;
}

template <class P, class C, class RefFn>
void check_nan(const Rig<P, C, RefFn>& rig, const Record& clean) {
  FaultPlan<double, P::kInputs> plan;
  plan.add(InjectedFault::nan_measurement, rig.first, rig.last);
  C c = rig.make();
  const Record r = run(rig, c, plan);
  for (long k = rig.first; k <= rig.last; ++k) {
    const auto i = static_cast<std::size_t>(k);
    ASSERT_TRUE(has(r.last[i], Fault::non_finite_input)) << rig.name << " k=" << k;
    ASSERT_EQ(r.u[i], r.u[static_cast<std::size_t>(rig.first - 1)]) << rig.name << " held, k=" << k;
  }
  for (long k = rig.last + 1; k < rig.samples; ++k) {
    ASSERT_FALSE(has(r.last[static_cast<std::size_t>(k)], Fault::non_finite_input)) << rig.name;
  }
  EXPECT_EQ(c.faults().count, static_cast<std::uint32_t>(rig.last - rig.first + 1)) << rig.name;
  expect_recovered(rig, r, clean, "NaN");
}

template <class P, class C, class RefFn>
void check_dropout(const Rig<P, C, RefFn>& rig, const Record& clean) {
  FaultPlan<double, P::kInputs> plan;
  plan.add(InjectedFault::dropout, rig.first, rig.last);
  C c = rig.make();
  // Stale after one repeat, held for the whole window.
  c.set_sample_checks(SampleChecks<double>{1, 0.0, static_cast<int>(rig.last - rig.first + 1)});
  const Record r = run(rig, c, plan);
  // The plant moves through these windows, so every repeat is stale and the first fresh
  // samples after the window are not. (Before a plant starts moving, two equal readings
  // are legitimate and are held as stale too: see sample_monitor.hpp.)
  for (long k = rig.first; k < std::min(rig.samples, rig.last + 50); ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (k <= rig.last) {
      ASSERT_TRUE(has(r.last[i], Fault::stale_measurement)) << rig.name << " k=" << k;
      ASSERT_EQ(r.u[i], r.u[static_cast<std::size_t>(rig.first - 1)]) << rig.name << " k=" << k;
    } else {
      ASSERT_FALSE(has(r.last[i], Fault::stale_measurement)) << rig.name << " k=" << k;
    }
  }
  expect_recovered(rig, r, clean, "dropout");
  // The hold is bounded (sample_monitor.hpp): with stale_hold_max = 2 the first two stale
  // samples are held, the rest of the window is computed from the stale reading (and still
  // reported stale), so a long dropout cannot freeze the command.
  {
    C bounded = rig.make();
    bounded.set_sample_checks(SampleChecks<double>{1, 0.0, 2});
    const Record b = run(rig, bounded, plan);
    const auto before = static_cast<std::size_t>(rig.first - 1);
    ASSERT_GE(rig.last - rig.first, 3) << rig.name << ": the window must outlast the hold";
    for (long k = rig.first; k <= rig.last; ++k) {
      const auto i = static_cast<std::size_t>(k);
      ASSERT_TRUE(has(b.last[i], Fault::stale_measurement)) << rig.name << " k=" << k;
      if (k < rig.first + 2) {
        ASSERT_EQ(b.u[i], b.u[before]) << rig.name << " held, k=" << k;
      }
    }
    // Exactly two holds inside the window: the hold count rises at its first two samples
    // and not after (the rest are computed from the stale reading, still reported).
    const auto first = static_cast<std::size_t>(rig.first),
               last = static_cast<std::size_t>(rig.last);
    EXPECT_EQ(b.holds[first + 1] - b.holds[first - 1], 2u) << rig.name;
    EXPECT_EQ(b.holds[last] - b.holds[first + 1], 0u)
        << rig.name << ": holds beyond stale_hold_max";
  }
  // Off by default: the same dropout goes unnoticed (and is then only a delay).
  C quiet = rig.make();
  (void)run(rig, quiet, plan);
  EXPECT_FALSE(has(quiet.faults().latched, Fault::stale_measurement)) << rig.name;
}

template <class P, class C, class RefFn>
void check_jitter(const Rig<P, C, RefFn>& rig, const Record& clean) {
  // A longer window than the others, so that the +-20 % range is sampled.
  FaultPlan<double, P::kInputs> plan;
  plan.add(InjectedFault::jitter, rig.first,
           std::min(rig.samples / 2, rig.first + std::max(rig.last - rig.first, 200L)));
  C c = rig.make();
  const double tol = 0.1;
  c.set_sample_checks(SampleChecks<double>{0, tol, 0});
  const Record r = run(rig, c, plan);
  long expected = 0, reported = 0;
  double widest = 0.0;
  for (long k = 0; k < rig.samples; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double rel = std::abs(r.dt[i] - rig.h) / rig.h;
    widest = std::max(widest, rel);
    ASSERT_LE(rel, 0.2 + 1e-12) << rig.name;
    expected += rel > tol ? 1 : 0;
    reported += has(r.last[i], Fault::sample_time_jitter) ? 1 : 0;
    // A report only: the command is never held for jitter.
    ASSERT_FALSE(has(r.last[i], Fault::bad_sample_time)) << rig.name;
  }
  EXPECT_GT(expected, 0) << rig.name;
  EXPECT_GT(widest, 0.15) << rig.name << ": the jitter must reach towards +-20 %";
  EXPECT_EQ(reported, expected) << rig.name;
  EXPECT_EQ(c.faults().count, 0u) << rig.name;
  expect_recovered(rig, r, clean, "jitter");
}

/// For the whole run the actuator delivers at most the final (holding) command of the
/// fault-free run plus `fraction` of the way from it to the fault-free peak, per channel,
/// and the controller is told the same limit: the actuator can hold the final state but
/// not deliver the transient.
template <class P, class C, class RefFn>
void check_saturation(const Rig<P, C, RefFn>& rig, const Record& clean, double fraction) {
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(P::kInputs);
  for (const auto& u : clean.u) peak = peak.cwiseMax(u.cwiseAbs());
  const Eigen::VectorXd hold = clean.u.back().cwiseAbs();
  const Eigen::VectorXd lim = hold + fraction * (peak - hold);
  ASSERT_TRUE((lim.array() < peak.array()).all()) << rig.name << ": the limit must bind";
  FaultPlan<double, P::kInputs> plan;
  plan.add(InjectedFault::actuator_saturation, 0, rig.samples);
  plan.actuator_limit = lim;
  C c = rig.make();
  rig.limit(c, lim);
  const Record r = run(rig, c, plan);
  long saturated = 0, at_bound = 0;
  for (std::size_t i = 0; i < r.u.size(); ++i) {
    ASSERT_TRUE((r.u[i].cwiseAbs().array() <= lim.array() * (1 + 1e-12)).all())
        << rig.name << " k=" << i;
    ASSERT_EQ(r.u[i], r.applied[i])
        << rig.name << ": the controller asked for more than the actuator gives";
    saturated += r.at_limit[i] ? 1 : 0;
    // The physical fact, whatever the controller reports: the command is on the tightened
    // limit of some joint (which the fault-free run exceeded: lim < peak above).
    at_bound += (r.u[i].cwiseAbs().array() >= lim.array() * (1 - 1e-9)).any() ? 1 : 0;
  }
  EXPECT_GT(at_bound, 0) << rig.name << ": the command never reached the actuator's limit";
  if (rig.at_limit) EXPECT_GT(saturated, 0) << rig.name << ": the limiting was not reported";
  EXPECT_FALSE(r.at_limit.back()) << rig.name << ": still at the limit at the end";
  EXPECT_TRUE((r.u.back().cwiseAbs().array() < lim.array() * (1 - 1e-9)).all())
      << rig.name << ": the final (holding) command is still on the limit";
  ASSERT_TRUE(r.x_final.allFinite());
  const double off = (r.x_final - clean.x_final).cwiseAbs().maxCoeff();
  EXPECT_LT(off, 0.01 * rig.move) << rig.name << " saturation: final state off by " << off;
}

template <class R>
void check_all(const R& rig, double saturation_fraction) {
  const Record clean = nominal(rig);
  {
    SCOPED_TRACE("NaN");
    check_nan(rig, clean);
  }
  {
    SCOPED_TRACE("dropout");
    check_dropout(rig, clean);
  }
  {
    SCOPED_TRACE("jitter");
    check_jitter(rig, clean);
  }
  {
    SCOPED_TRACE("saturation");
    check_saturation(rig, clean, saturation_fraction);
  }
}

// --- the rigs -------------------------------------------------------------------------

using Vec1 = Vector<double, 1>;
struct ConstRef1 {
  Vec1 r;
  Vec1 operator()(double) const { return r; }
};
/// A PD set-point q_d: the reference [q_d, 0].
struct SetPoint1 {
  double q_d;
  Vector<double, 2> operator()(double) const { return Vector<double, 2>(q_d, 0.0); }
};

TEST(FaultInjection, PdOnPendulum) {
  using P = Pendulum<double>;
  using C = PdController<double, 1>;
  PendulumParams<double> pp;
  pp.damping = 0.05;
  Rig<P, C, SetPoint1> rig{"pd/pendulum", P(pp),          nullptr,
                           nullptr,       SetPoint1{0.5}, P::State::Zero()};
  rig.make = [] {
    PdGains<double, 1> g;
    g.kp(0) = 40.0;
    g.kd(0) = 8.0;
    return C(g, 1e-3);
  };
  rig.limit = [](C& c, const Eigen::VectorXd& lim) {
    PdGains<double, 1> g = c.gains();
    g.u_max = lim;
    c = C(g, c.sample_time());
  };
  rig.samples = 8000;
  rig.move = 0.5;
  rig.first = 200;
  rig.last = 320;
  check_all(rig, 0.5);
}

TEST(FaultInjection, ModifiedPidOnFlexibleLink) {
  using P = FlexibleLink<2>;
  using C = ModifiedPid<double>;
  const auto fp = solvers::paper_table1(1, 1, Shortening::paper);
  const P link(fp, solvers::flexible_link_modal_data<2>(fp));
  Rig<P, C, ConstRef1> rig{"modified_pid/flexible_link",
                           link,
                           nullptr,
                           nullptr,
                           ConstRef1{Vec1(kPi / 4)},
                           P::State::Zero()};
  const auto gains = [] {
    ModifiedPidParams<double> g;  // seed 000, section 7
    g.kp = 0.9960;
    g.ki = 2.0462;
    g.kd = 0.7207;
    g.b = 0.3;
    g.n = 5000;
    g.anti_windup = AntiWindup::conditional;
    return g;
  };
  rig.make = [gains] { return C(gains(), 1e-3); };
  rig.limit = [gains](C& c, const Eigen::VectorXd& lim) {
    ModifiedPidParams<double> g = gains();
    g.u_min = -lim(0);
    g.u_max = lim(0);
    c = C(g, 1e-3);
  };
  rig.samples = 12000;
  rig.move = kPi / 4;
  rig.first = 400;
  rig.last = 600;
  check_all(rig, 0.5);
}

using Vec0 = Vector<double, 0>;
struct NoRef {
  Vec0 operator()(double) const { return Vec0(); }
};

TEST(FaultInjection, BilateralPdOnMasterSlave) {
  using P = TendonMasterSlave<double>;
  using C = BilateralPd<double>;
  MasterSlaveParams<double> mp;  // seed 002, case 1, with joint damping so that it settles
  mp.km = 40.2;
  mp.ks = 296.0;
  mp.j2 = 0.338;
  mp.cm = mp.cs = 0.05;
  OperatorParams<double> op;
  op.torque = 0.1;
  const P plant(mp, op, WallParams<double>{true, 10 * kDeg, 20.0, 10.0});
  Rig<P, C, NoRef> rig{
      "bilateral_pd/master_slave", plant, nullptr, nullptr, NoRef{}, P::State::Zero()};
  const auto gains = [] {
    BilateralPdParams<double> g;  // simulation 3 gains, at 0.1 ms (see the README)
    g.kp = 53.6;
    g.kd = 15.3;
    g.alpha = 0.1;
    return g;
  };
  rig.h = 1e-4;
  rig.make = [gains] { return C(gains(), 1e-4); };
  rig.limit = [gains](C& c, const Eigen::VectorXd& lim) {
    BilateralPdParams<double> g = gains();
    g.master_torque_limit = lim(0);
    g.slave_torque_limit = lim(1);
    c = C(g, 1e-4);
  };
  rig.samples = 30000;
  rig.move = 10 * kDeg;
  rig.first = 1000;
  rig.last = 1400;
  check_all(rig, 0.5);
}

TEST(FaultInjection, FeedbackLinearizationOnArmatureArm) {
  using P = ArmatureArm<double>;
  using M = ArmatureArmDynamics<double>;
  using C = FeedbackLinearizationController<M>;
  using Traj = BlendedRampTrajectory<double, 3>;
  const ArmatureArmParams<double> ap;
  const P plant(ap);
  const Traj traj{Vector<double, 3>(0.0, 1.0, 0.1), Vector<double, 3>(1.2, -0.5, 1.6), 2.0};
  Rig<P, C, Traj> rig{"feedback_linearization/armature_arm", plant, nullptr, nullptr, traj,
                      plant.holding_state(traj.q_initial)};
  rig.make = [ap] { return C(M(ap), FeedbackLinearizationGains<double, 3>{}, 1e-3); };
  rig.limit = [ap](C& c, const Eigen::VectorXd& lim) {
    FeedbackLinearizationGains<double, 3> g;
    g.voltage_limit = lim;
    c = C(M(ap), g, 1e-3);
  };
  rig.substeps = 4;
  rig.samples = 4000;
  rig.move = 1.6;
  rig.first = 500;
  rig.last = 540;
  check_all(rig, 0.8);
}

struct ConstRef6 {
  Vector<double, 6> r;
  Vector<double, 6> operator()(double) const { return r; }
};

TEST(FaultInjection, NearMinTimeOnDhArm) {
  using P = DhArm<3>;
  using C = NearMinTimeController<double, 3>;
  const P arm(paper_three_link_params<double>());
  const Vector<double, 3> qf(0.0, 0.0, 90 * kDeg);  // case A of seed 003
  const auto design = design_near_min_time(arm, qf, 0.010);
  ASSERT_TRUE(design.ok);
  NearMinTimeParams<double, 3> params;
  params.u_max << 225.96, 225.96, 112.98;
  Vector<double, 6> x0;
  x0 << -7.7, -24.8, 73.55, 2.03, 314.55, 1.41;
  x0 *= kDeg;
  Rig<P, C, ConstRef6> rig{"near_min_time/dh_arm", arm, nullptr, nullptr,
                           ConstRef6{design.x_f},  x0};
  rig.make = [design, params] { return C(design, params); };
  // Its torque limits are the design's; a tighter actuator is given to it the same way.
  rig.limit = [design, params](C& c, const Eigen::VectorXd& lim) {
    NearMinTimeParams<double, 3> p = params;
    p.u_max = lim.cwiseMin(params.u_max);
    c = C(design, p);
  };
  // It rides its limits by design (eq. (8)): it limits by its choice of eta, with or
  // without an actuator fault, so torque_ratio() >= 1 says nothing here, and
  // Fault::saturated is kept for the last resort (no feasible pole). Only the physical
  // checks of check_saturation apply: never above the tightened limit, on it at some
  // sample, below it at the end.
  rig.at_limit = nullptr;
  rig.h = 0.010;
  rig.substeps = 10;
  rig.samples = 300;
  rig.move = 90 * kDeg;
  rig.first = 5;
  rig.last = 8;
  check_all(rig, 0.8);
}

// The faulty loop and the monitored controller step allocate nothing.
TEST(FaultInjection, LoopAndChecksDoNotAllocate) {
  using P = Pendulum<double>;
  using C = PdController<double, 1>;
  const P plant{PendulumParams<double>{}};
  PdGains<double, 1> g;
  g.kp(0) = 40.0;
  g.kd(0) = 8.0;
  C c(g, 1e-3);
  c.set_sample_checks(SampleChecks<double>{1, 0.1, 5});
  FaultPlan<double, 1> plan;
  plan.add(InjectedFault::nan_measurement, 10, 20);
  plan.add(InjectedFault::dropout, 30, 40);
  plan.add(InjectedFault::jitter, 50, 90);
  plan.add(InjectedFault::actuator_saturation, 0, 100);
  plan.actuator_limit(0) = 1.0;
  FaultInjectingLoop loop(plant, c, SetPoint1{0.5}, FixedStep<Rk4>{2}, 1e-3,
                          P::State::Zero().eval(), plan);
  const test::AllocationCounter count;
  for (int k = 0; k < 100; ++k) loop.step(NullSink{});
  EXPECT_EQ(count.count(), 0u);
  EXPECT_TRUE(has(c.faults().latched, Fault::non_finite_input));
  EXPECT_TRUE(has(c.faults().latched, Fault::stale_measurement));
  EXPECT_TRUE(has(c.faults().latched, Fault::sample_time_jitter));
}

}  // namespace
