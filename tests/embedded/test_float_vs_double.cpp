// Float against double on the paper scenarios of config/ (numbers in paper_data.hpp), one
// closed loop per controller:
//   ModifiedPid   on FlexibleLink<2>      config/flexible_link/position_pid.yaml   10 s, h 1 ms
//   BilateralPd   on TendonMasterSlave    config/master_slave/sim2.yaml             2 s, h 1 ms
//   feedback lin. on ArmatureArm          config/armature_arm/sampled_1ms_exact.yaml 2 s, h 1 ms
//   NearMinTime   on DhArm<3>             config/near_min_time/case_a.yaml          2 s, T 10 ms
// Each loop runs three ways: all double (the reference), all float (plant and controller,
// as the Cortex-M4 image runs them), and a float controller on the double plant (a float
// controller on a physical plant: measurement rounded to float, command back to double).
// Plants are advanced by RK4 with the scenario's sub-steps (CVODE in the YAML files of the
// armature arm; RK4 at 0.25 ms here, whose own error does not enter a float/double
// difference).
//
// Bounds. u = 2^-24 is the unit round-off of float. Each RK4 step rounds every state
// component with a relative error of at most C u (C = 10: RK4's weighted stage sum rounds
// about ten times), each sample rounds the measurement and the command, and every parameter
// starts rounded by <= u. These errors have no preferred sign and are not correlated from
// step to step, so N of them add up like a random walk, to about sqrt(N) times one of them
// (the probabilistic rounding-error analysis of Higham & Mary, SIAM J. Sci. Comput. 41(5),
// 2019: lambda sqrt(N) u holds with high probability for a small lambda); in an
// exponentially stable loop each one also decays, which only makes the sum smaller. Hence
//     |x_float - x_double| <= C u sqrt(N) X,
// X the channel's largest magnitude in the double run, N the RK4 steps (samples times
// sub-steps). The worst case C u N X (errors all aligned) is 100 times looser at these N
// and lets a 0.1 % gain error through; this one catches it (InjectedGainErrorIsCaught).
// Nothing in it is fitted to the runs. The commands obey the same bound where they resolve
// the state's scale (gains of order |u|/|x|); where a mechanism of the loop amplifies the
// rounding, its test adds that term, derived the same way:
//   - the modified PID's filtered derivative (N = 5000) turns each sample's rounding of the
//     measurement, u |y|, into a command error of up to G1 u |y| at once, G1 the l1 norm of
//     the impulse response from y to u (about 5e3 N m/rad);
//   - the master-slave pair has a free rigid mode (the bilateral PD acts on theta_s -
//     theta_m only; nothing holds the pair to the ground), so the float plant's rounding of
//     its velocities random-walks the common momentum sum J_i w_i, and the angles
//     integrate it: C u sqrt(N) R more on the rates and C u sqrt(N) R T/sqrt(3) on the
//     angles, R = sum J_i V_i / sum J_i (all-float only: a double plant has no such drift);
//   - the near-minimum-time torques resolve U = U_f - K(eta) dX only to ~u |K| |dX| (a gain
//     bound, see its test), and the joint rates integrate those torque errors through
//     M(q)^-1 over each sample.
// Measured (max over the run; all-float / float controller on the double plant):
//   flexible link theta 7.0e-6 / 7.0e-6 rad, torque 7.7e-5 / 1.4e-4 N m;
//   master-slave drive angles 1.4e-5 / 2.1e-7 rad, slave torque 2.2e-5 / 4.8e-7 N m;
//   armature arm q 2.5e-6 / 6.3e-7 rad, voltage 8.2e-5 / 1.9e-5 V;
//   DH arm q 1.0e-6 / 1.7e-6 rad, torque 2.8e-2 / 1.4e-1 N m (see its test).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "paper_data.hpp"
#include "rtmanip/analysis/master_slave_modes.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/solvers/assumed_modes.hpp"

namespace {

using namespace rtmanip;
namespace e = rtmanip::embedded;

constexpr double kU = 0.5 * static_cast<double>(std::numeric_limits<float>::epsilon());
constexpr double kBudget = 10.0;  // C: rounding operations per sample that reach the state

/// Samples of selected signals of one run (each as double).
struct Trace {
  std::vector<Eigen::VectorXd> samples;
  std::size_t allocations = 0;  ///< heap allocations inside the controller steps
};

/// The loop of core/simulate.hpp written out so that the controller may run in another
/// scalar than the plant: y_k = h(t_k, x_k), u_k = step(y_k, r(t_k)), x_{k+1} = RK4 over h.
template <class PlantT, class ControllerT, class RefFn, class Record>
Trace run_loop(const PlantT& plant, ControllerT& controller, RefFn reference,
               typename PlantT::State x, double h, int substeps, long samples, Record record) {
  using Sp = typename PlantT::Scalar;
  using Sc = typename ControllerT::Scalar;
  Trace tr;
  tr.samples.reserve(static_cast<std::size_t>(samples) + 1);
  for (long k = 0; k < samples; ++k) {
    const Sp t = static_cast<Sp>(static_cast<double>(k) * h);
    const typename ControllerT::Measurement y = plant.output(t, x).template cast<Sc>();
    const typename ControllerT::Reference r = reference(static_cast<Sc>(t));
    typename ControllerT::Command u;
    {
      const test::AllocationCounter count;
      u = controller.step(y, r);
      tr.allocations += count.count();
    }
    const typename PlantT::Input up = u.template cast<Sp>();
    tr.samples.push_back(record(x, up));
    advance<Rk4>(plant, t, x, up, static_cast<Sp>(h), substeps);
  }
  return tr;
}

/// Per channel: max_k |a_k - b_k| and the scale max_k |b_k| of the reference run b.
struct Difference {
  Eigen::VectorXd max_abs, scale;
};

Difference compare(const Trace& a, const Trace& b) {
  const std::size_t n = std::min(a.samples.size(), b.samples.size());
  const Eigen::Index m = b.samples.front().size();
  Difference d{Eigen::VectorXd::Zero(m), Eigen::VectorXd::Zero(m)};
  for (std::size_t k = 0; k < n; ++k) {
    d.max_abs = d.max_abs.cwiseMax((a.samples[k] - b.samples[k]).cwiseAbs());
    d.scale = d.scale.cwiseMax(b.samples[k].cwiseAbs());
  }
  return d;
}

/// The bound of the file header, per channel: C u sqrt(N) X_c.
Eigen::VectorXd random_walk_bound(const Difference& d, double n_steps) {
  return kBudget * kU * std::sqrt(n_steps) * d.scale;
}

void report(const char* what, const char* const* names, const Difference& d,
            const Eigen::VectorXd& bound) {
  for (Eigen::Index c = 0; c < d.max_abs.size(); ++c) {
    std::printf("%-28s %-14s max|diff| %.3e  scale %.3e  bound %.3e  (%.2e of bound)\n", what,
                names[c], d.max_abs(c), d.scale(c), bound(c), d.max_abs(c) / bound(c));
  }
}

void expect_within(const char* what, const char* const* names, const Difference& d,
                   const Eigen::VectorXd& bound) {
  report(what, names, d, bound);
  for (Eigen::Index c = 0; c < d.max_abs.size(); ++c) {
    EXPECT_LE(d.max_abs(c), bound(c)) << what << ": " << names[c];
  }
}

// ---- the four scenarios ----------------------------------------------------------------

/// kp_scale != 1 injects a gain error into the controller (InjectedGainErrorIsCaught).
template <class Sp, class Sc>
Trace flexible_link_run(double kp_scale = 1.0) {
  const FlexibleLink<2, Sp> plant(e::flexible_link_params<Sp>(), e::flexible_link_modal_data<Sp>());
  ModifiedPidParams<Sc> gains = e::flexible_link_pid<Sc>();
  gains.kp = static_cast<Sc>(static_cast<double>(gains.kp) * kp_scale);
  ModifiedPid<Sc> pid(gains, static_cast<Sc>(e::kFlexibleLinkSampleTime));
  const auto r = Vector<Sc, 1>::Constant(static_cast<Sc>(e::kFlexibleLinkSetpoint));
  const long n = std::lround(e::kFlexibleLinkDuration / e::kFlexibleLinkSampleTime);
  return run_loop(
      plant, pid, [r](Sc) { return r; }, FlexibleLink<2, Sp>::State::Zero().eval(),
      e::kFlexibleLinkSampleTime, 1, n,
      [](const auto& x, const auto& u) {
        Eigen::VectorXd s(2);
        s << static_cast<double>(x(0)), static_cast<double>(u(0));
        return s;
      });
}

template <class Sp, class Sc>
Trace master_slave_run() {
  const TendonMasterSlave<Sp> plant(e::master_slave_params<Sp>());
  BilateralPd<Sc> pd(e::master_slave_gains<Sc>(), static_cast<Sc>(e::kMasterSlaveSampleTime));
  typename TendonMasterSlave<Sp>::State x0 = TendonMasterSlave<Sp>::State::Zero();
  x0(0) = static_cast<Sp>(e::kMasterSlaveTheta1Deg * e::kDegToRad);
  const long n = std::lround(e::kMasterSlaveDuration / e::kMasterSlaveSampleTime);
  return run_loop(
      plant, pd, [](Sc) { return typename BilateralPd<Sc>::Reference(); }, x0,
      e::kMasterSlaveSampleTime, e::kMasterSlaveSubsteps, n,
      [](const auto& x, const auto& u) {
        Eigen::VectorXd s(9);  // [theta_m, theta_s, theta_2, tau, w1, wm, ws, w2]
        s << static_cast<double>(x(1)), static_cast<double>(x(2)), static_cast<double>(x(3)),
            static_cast<double>(u(0)), static_cast<double>(u(1)), static_cast<double>(x(4)),
            static_cast<double>(x(5)), static_cast<double>(x(6)), static_cast<double>(x(7));
        return s;
      });
}

template <class Sp, class Sc>
Trace armature_arm_run() {
  const ArmatureArm<Sp> plant(e::armature_arm_params<Sp>());
  FeedbackLinearizationController<ArmatureArmDynamics<Sc>> ctrl(
      ArmatureArmDynamics<Sc>(e::armature_arm_params<Sc>()), e::armature_arm_gains<Sc>(),
      static_cast<Sc>(e::kArmSampleTime));
  const auto traj = e::armature_arm_trajectory<Sc>();
  const auto x0 = plant.holding_state(e::armature_arm_trajectory<Sp>().q_initial);
  const long n = std::lround(e::kArmDuration / e::kArmSampleTime);
  return run_loop(
      plant, ctrl, [traj](Sc tc) { return traj.at(tc); }, x0, e::kArmSampleTime, 4, n,
      [](const auto& x, const auto& u) {
        Eigen::VectorXd s(6);
        for (int j = 0; j < 3; ++j) {
          s(j) = static_cast<double>(x(j));
          s(3 + j) = static_cast<double>(u(j));
        }
        return s;
      });
}

template <class Sp, class Sc>
Trace near_min_time_run() {
  const DhArm<3, Sp> plant(paper_three_link_params<Sp>());
  NearMinTimeController<Sc, 3> ctrl(e::nmt_design<Sc>(), e::nmt_params<Sc>());
  const Vector<Sc, 6> x_f = ctrl.design().x_f;
  const long n = std::lround(e::kNmtDuration / e::kNmtSampleTime);
  return run_loop(
      plant, ctrl, [x_f](Sc) { return x_f; }, e::nmt_initial_state<Sp>(), e::kNmtSampleTime,
      e::kNmtSubsteps, n,
      [](const auto& x, const auto& u) {
        Eigen::VectorXd s(9);  // [q, q_dot, U]
        for (int j = 0; j < 6; ++j) s(j) = static_cast<double>(x(j));
        for (int j = 0; j < 3; ++j) s(6 + j) = static_cast<double>(u(j));
        return s;
      });
}

// ---- the paper data are what the reference computations give ----------------------------

template <class A, class B>
void expect_matrix_near(const A& a, const B& b, double rel, const char* what) {
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), rel * scale) << what;
}

TEST(PaperData, FlexibleLinkMatchesTheReferenceModes) {
  const auto p = solvers::paper_table1(1, 1, Shortening::paper);
  const auto q = e::flexible_link_params<double>();
  EXPECT_EQ(p.rho, q.rho);
  EXPECT_EQ(p.E, q.E);
  EXPECT_EQ(p.I, q.I);
  EXPECT_EQ(p.A, q.A);
  EXPECT_EQ(p.length, q.length);
  EXPECT_EQ(p.hub_inertia, q.hub_inertia);
  EXPECT_EQ(p.end_mass, q.end_mass);
  EXPECT_EQ(p.end_inertia, q.end_inertia);
  EXPECT_EQ(p.g, q.g);
  EXPECT_EQ(p.shortening, q.shortening);
  const auto d = solvers::flexible_link_modal_data<2>(p);
  const auto l = e::flexible_link_modal_data<double>();
  // 17 printed digits round-trip; 1e-13 leaves room for a different libm in the recomputation.
  constexpr double rel = 1e-13;
  expect_matrix_near(l.alpha, d.alpha, rel, "alpha");
  expect_matrix_near(l.coefficients, d.coefficients, rel, "coefficients");
  expect_matrix_near(l.mass, d.mass, rel, "mass");
  expect_matrix_near(l.first_moment, d.first_moment, rel, "first_moment");
  expect_matrix_near(l.mass_integral, d.mass_integral, rel, "mass_integral");
  expect_matrix_near(l.stiffness, d.stiffness, rel, "stiffness");
  expect_matrix_near(l.tip_deflection, d.tip_deflection, rel, "tip_deflection");
  expect_matrix_near(l.tip_slope, d.tip_slope, rel, "tip_slope");
  expect_matrix_near(l.slope_tension, d.slope_tension, rel, "slope_tension");
  expect_matrix_near(l.slope_squared, d.slope_squared, rel, "slope_squared");
  expect_matrix_near(l.chord_shortening, d.chord_shortening, rel, "chord_shortening");
}

TEST(PaperData, NearMinTimeDesignMatchesTheDesignStep) {
  const DhArm<3, double> arm(paper_three_link_params<double>());
  const auto d = design_near_min_time(arm, Vector<double, 3>(0.0, 0.0, std::numbers::pi / 2),
                                      e::kNmtSampleTime, 1e-6);
  ASSERT_TRUE(d.ok) << d.error;
  const auto l = e::nmt_design<double>();
  ASSERT_EQ(l.deadbeat.degree, d.deadbeat.degree);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_EQ(l.deadbeat.indices.mu[j], d.deadbeat.indices.mu[j]);
  // Central differences and the matrix exponential: reproducible to ~1e-15 on one machine.
  constexpr double rel = 1e-10;
  expect_matrix_near(l.x_f, d.x_f, rel, "x_f");
  expect_matrix_near(l.u_f, d.u_f, rel, "u_f");
  for (int p = 0; p <= d.deadbeat.degree; ++p)
    expect_matrix_near(l.deadbeat.coeff[static_cast<std::size_t>(p)],
                       d.deadbeat.coeff[static_cast<std::size_t>(p)], rel, "K_p");
  EXPECT_EQ(l.sample_time, d.sample_time);
}

TEST(PaperData, BilateralGainsFollowEquation18) {
  const auto g = master_slave::design_gains(e::master_slave_params<double>(), 0.1, 2.0,
                                            2.0 * std::numbers::pi * 5.0);
  EXPECT_NEAR(e::master_slave_gains<double>().kp, g.kp, 1e-15 * g.kp);
  EXPECT_NEAR(e::master_slave_gains<double>().kd, g.kd, 1e-15 * g.kd);
}

// ---- float against double ---------------------------------------------------------------

/// G1 of the file header: the l1 norm of the modified PID's impulse response from the
/// measurement to the command, Kp (proportional on y) plus the Tustin derivative of eq.
/// (22), D_k = a D_k-1 - b (y_k - y_k-1): its response -b, -b a^(k-1) (a - 1) sums in
/// absolute value to b (1 + |1 - a| / (1 - |a|)). The integral adds Ki h per sample of a
/// rounding that random-walks; it is covered by the state bound.
double pid_measurement_gain(const ModifiedPidParams<double>& g, double h) {
  const double td = g.kd / g.kp, nh = g.n * h;
  const double a = (2 * td - nh) / (2 * td + nh), b = 2 * g.kp * g.n * td / (2 * td + nh);
  return g.kp + b * (1 + std::abs(1 - a) / (1 - std::abs(a)));
}

Eigen::VectorXd flexible_link_bound(const Difference& d) {
  const double n =
      static_cast<double>(std::lround(e::kFlexibleLinkDuration / e::kFlexibleLinkSampleTime));
  Eigen::VectorXd bound = random_walk_bound(d, n);
  const double g1 =
      pid_measurement_gain(e::flexible_link_pid<double>(), e::kFlexibleLinkSampleTime);
  bound(1) += g1 * kU * d.scale(0);  // the derivative's response to the rounding of theta
  return bound;
}

TEST(FloatVsDouble, ModifiedPidOnFlexibleLink) {
  const Trace d = flexible_link_run<double, double>();
  const Trace f = flexible_link_run<float, float>();
  const Trace m = flexible_link_run<double, float>();
  EXPECT_EQ(f.allocations + m.allocations, 0u);
  const char* names[] = {"theta", "torque"};
  const Difference df = compare(f, d), dm = compare(m, d);
  expect_within("pid/flexible all-float", names, df, flexible_link_bound(df));
  expect_within("pid/flexible float-ctrl", names, dm, flexible_link_bound(dm));
}

// The bound has teeth: a float controller whose Kp is 0.1 % off (a float-only bug, e.g. a
// constant rounded or scaled wrongly) moves the hub angle by far more than rounding can.
TEST(FloatVsDouble, InjectedGainErrorIsCaught) {
  const Trace d = flexible_link_run<double, double>();
  const char* names[] = {"theta", "torque"};
  for (const double scale : {1.001, 0.999}) {
    const Trace bad = flexible_link_run<double, float>(scale);
    const Difference db = compare(bad, d);
    const Eigen::VectorXd bound = flexible_link_bound(db);
    report("pid/flexible Kp off 0.1 %", names, db, bound);
    EXPECT_GT(db.max_abs(0), bound(0)) << "a 0.1 % gain error in float passes the theta bound";
  }
}

TEST(FloatVsDouble, BilateralPdOnMasterSlave) {
  const Trace d = master_slave_run<double, double>();
  const Trace f = master_slave_run<float, float>();
  const Trace m = master_slave_run<double, float>();
  EXPECT_EQ(f.allocations + m.allocations, 0u);
  const char* names[] = {"theta_m", "theta_s", "theta_2", "tau_mc", "tau_sc",
                         "w1",      "wm",      "ws",      "w2"};
  const double n_steps = static_cast<double>(d.samples.size() * e::kMasterSlaveSubsteps);
  const Difference df = compare(f, d), dm = compare(m, d);
  // The free rigid mode of the all-float plant (file header): R = sum J_i V_i / sum J_i with
  // V_i the rates' scales of the double run.
  const auto p = e::master_slave_params<double>();
  const double j[] = {p.j1, p.jm, p.js, p.j2};
  double jv = 0.0, jsum = 0.0;
  for (int i = 0; i < 4; ++i) {
    jv += j[i] * df.scale(5 + i);
    jsum += j[i];
  }
  const double rigid_rate = kBudget * kU * std::sqrt(n_steps) * jv / jsum;
  Eigen::VectorXd bf = random_walk_bound(df, n_steps);
  bf.head(3).array() += rigid_rate * e::kMasterSlaveDuration / std::sqrt(3.0);
  bf.tail(4).array() += rigid_rate;
  expect_within("bilateral/master-slave all-float", names, df, bf);
  expect_within("bilateral/master-slave float-ctrl", names, dm, random_walk_bound(dm, n_steps));
}

TEST(FloatVsDouble, FeedbackLinearizationOnArmatureArm) {
  const Trace d = armature_arm_run<double, double>();
  const Trace f = armature_arm_run<float, float>();
  const Trace m = armature_arm_run<double, float>();
  EXPECT_EQ(f.allocations + m.allocations, 0u);
  const char* names[] = {"q1", "q2", "q3", "u1", "u2", "u3"};
  const double n_steps = static_cast<double>(d.samples.size() * 4);
  const Difference df = compare(f, d), dm = compare(m, d);
  expect_within("fl/armature all-float", names, df, random_walk_bound(df, n_steps));
  expect_within("fl/armature float-ctrl", names, dm, random_walk_bound(dm, n_steps));
}

TEST(FloatVsDouble, NearMinTimeOnDhArm) {
  const Trace d = near_min_time_run<double, double>();
  const Trace f = near_min_time_run<float, float>();
  const Trace m = near_min_time_run<double, float>();
  EXPECT_EQ(f.allocations + m.allocations, 0u);
  const double n_steps = static_cast<double>(d.samples.size() * e::kNmtSubsteps);
  const double n_samples = static_cast<double>(d.samples.size());
  const char* names[] = {"q1", "q2", "q3", "q1_dot", "q2_dot", "q3_dot"};
  const auto states = [](const Trace& t) {
    Trace s;
    for (const auto& v : t.samples) s.samples.push_back(v.head(6));
    return s;
  };
  // U = U_f - K(eta) dX sums terms of size |K| |dX| (K0 ~ 7.4e4 N m/rad) that cancel to
  // |U| <= 226 N m, so float resolves U only to ~C u G |dX|, G = sum_p ||K_p||_inf
  // (>= ||K(eta)||_inf for 0 <= eta <= 1), and a state difference dx moves U by ~G dx.
  const auto design = e::nmt_design<double>();
  double gain = 0.0;
  for (int p = 0; p <= design.deadbeat.degree; ++p)
    gain +=
        design.deadbeat.coeff[static_cast<std::size_t>(p)].cwiseAbs().rowwise().sum().maxCoeff();
  // The joint states: the bound of the file header, plus for the rates the torque rounding
  // C u G max|dX| integrated over each sample T through ||M(q)^-1||_inf (its largest value
  // on the double run) and random-walking over the samples.
  const DhArm<3, double> arm(paper_three_link_params<double>());
  double minv = 0.0, dx_max = 0.0;
  for (const auto& v : d.samples) {
    const Vector<double, 3> q = v.head(3);
    minv = std::max(minv, arm.mass_matrix(q).inverse().cwiseAbs().rowwise().sum().maxCoeff());
    dx_max = std::max(dx_max, (v.head(6) - design.x_f).cwiseAbs().maxCoeff());
  }
  const double torque_rounding = kBudget * kU * gain * dx_max;
  const double rate_term = std::sqrt(n_samples) * e::kNmtSampleTime * minv * torque_rounding;
  for (const Trace* t : {&f, &m}) {
    const Difference dd = compare(states(*t), states(d));
    Eigen::VectorXd bound = random_walk_bound(dd, n_steps);
    bound.tail(3).array() += rate_term;
    expect_within(t == &f ? "nmt/dh all-float" : "nmt/dh float-ctrl", names, dd, bound);
  }
  // The torques are NOT covered by the state argument: per sample the gain argument
  // |U_f - U_d| <= G (|x_f - x_d| + C u |dX|). Float is good enough here only in that sense:
  // the measured torque differences are ~1e-1 N m (6e-4 of u_max), while the joints agree
  // to ~1e-6.
  for (const Trace* t : {&f, &m}) {
    double worst_ratio = 0.0, worst_du = 0.0;
    for (std::size_t k = 0; k < d.samples.size(); ++k) {
      const Eigen::VectorXd& xd = d.samples[k];
      const Eigen::VectorXd& xf = t->samples[k];
      const double dx_state = (xf.head(6) - xd.head(6)).cwiseAbs().maxCoeff();
      const double dX = (xd.head(6) - design.x_f).cwiseAbs().maxCoeff();
      const double du = (xf.tail(3) - xd.tail(3)).cwiseAbs().maxCoeff();
      const double bound = gain * (dx_state + kBudget * kU * dX);
      EXPECT_LE(du, bound) << (t == &f ? "all-float" : "float-ctrl") << " sample " << k;
      worst_ratio = std::max(worst_ratio, du / bound);
      worst_du = std::max(worst_du, du);
    }
    std::printf(
        "%-28s torques: max|diff| %.3e N m (%.2e of u_max), worst %.2e of the gain bound "
        "(G = %.3e N m/rad)\n",
        t == &f ? "nmt/dh all-float" : "nmt/dh float-ctrl", worst_du, worst_du / 225.96,
        worst_ratio, gain);
  }
}

// The design step in float (what a target without precomputed data would run): central
// differences at the float default step 4.9e-3 have a truncation error ~step^2 ~ 2.4e-5 and a
// round-off error ~u / step ~ 1.2e-5 relative in A and B; the ZOH and the deadbeat solve add
// the conditioning of the chain basis. The gains K_p must agree with the double design to
// 1e-3 relative (a stated budget of ~40 times the linearisation error for the conditioning).
TEST(FloatVsDouble, NearMinTimeDesignInFloat) {
  const DhArm<3, float> arm_f(paper_three_link_params<float>());
  const auto df =
      design_near_min_time(arm_f, Vector<float, 3>(0.0f, 0.0f, std::numbers::pi_v<float> / 2),
                           static_cast<float>(e::kNmtSampleTime));
  ASSERT_TRUE(df.ok) << df.error;
  const auto dd = e::nmt_design<double>();
  ASSERT_EQ(df.deadbeat.degree, dd.deadbeat.degree);
  for (int p = 0; p <= dd.deadbeat.degree; ++p) {
    const auto& kd = dd.deadbeat.coeff[static_cast<std::size_t>(p)];
    const Eigen::MatrixXd kf = df.deadbeat.coeff[static_cast<std::size_t>(p)].cast<double>();
    const double rel = (kf - kd).cwiseAbs().maxCoeff() / kd.cwiseAbs().maxCoeff();
    std::printf("near-min-time design in float: K_%d max relative difference %.3e\n", p, rel);
    EXPECT_LE(rel, 1e-3) << "K_" << p;
  }
}

}  // namespace
