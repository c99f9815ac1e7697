// Resolved-rate control (control/resolved_rate.hpp) and two laws in series
// (control/cascade.hpp), against what they must be:
//   - the kinematic loop alone (the command fed back as the measurement) makes every axis of
//     the pose error decay as exp(-k_i t), each at its own rate, on the UR5 (6 joints, the
//     A^T A solve) and the Panda (7, the A A^T solve): Euler's sampled error against the
//     exponential is first order in h (halving h halves it), which it would not be if the
//     rotation's axes were coupled (without G(e)) or the feed-forward missed the target's
//     motion;
//   - a moving target (a line with slerp, minimum jerk) is tracked to an error that also
//     halves with h;
//   - the commanded rate satisfies A q_c' = v at every step (full row rank, lambda = 0), so
//     the Panda's posture term moves its elbow and not its tool;
//   - near the UR5's wrist singularity the damped rate stays within |v| / (2 lambda), the
//     bound of damped least squares, and singular() says so; away from it, it does not;
//   - a velocity limit scales the rate as a whole (its direction kept) and raises
//     Fault::saturated; k h >= 2 is refused;
//   - in series with the joint PD and gravity compensation (Cascade), the Panda's dynamics
//     (RK4 at 1 ms) bring the tool onto the target; a servo with invalid gains holds and the
//     cascade counts one hold per step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "arms.hpp"
#include "rtmanip/control/cascade.hpp"
#include "rtmanip/control/cartesian_impedance.hpp"
#include "rtmanip/control/pid.hpp"
#include "rtmanip/control/resolved_rate.hpp"
#include "rtmanip/core/cartesian_reference.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/simulate.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;
using Vec6 = Vector<double, 6>;

template <int N>
using Law = ResolvedRate<double, N, SerialArmPlant<N>>;

/// The command fed back as the measurement: the kinematic loop without dynamics.
template <int N>
Vector<double, 2 * N> at(const Vector<double, N>& q) {
  Vector<double, 2 * N> y = Vector<double, 2 * N>::Zero();
  y.template head<N>() = q;
  return y;
}

/// The largest deviation of the sampled pose error from e_0 exp(-k_i t), over 1 s at period
/// h, the target held at `target` and the loop starting at q0.
template <int N>
double deviation_from_exponential(const SerialArmPlant<N>& arm, const Vector<double, N>& q0,
                                  const Placement<double>& target, const Vec6& k, double h) {
  ResolvedRateGains<double, N> g;
  g.gain = k;
  g.dls_damping = 0.0;
  Law<N> law(g, h, arm);
  const Vector<double, 12> r = cartesian_impedance_reference(cartesian_hold(target));
  const Vec6 e0 = pose_error(arm.task_frame(q0).pose, target);
  Vector<double, N> q = q0;
  double worst = 0.0;
  const long n = sample_count(1.0, h);
  for (long s = 1; s <= n; ++s) {
    q = law.step(at<N>(q), r).template head<N>();
    const double t = static_cast<double>(s) * h;
    const Vec6 e = pose_error(arm.task_frame(q).pose, target);
    for (int i = 0; i < 6; ++i)
      worst = std::max(worst, std::abs(e(i) - e0(i) * std::exp(-k(i) * t)));
  }
  EXPECT_FALSE(any(law.faults().latched));
  return worst;
}

template <int N>
void expect_exponential_decay(const SerialArmModel<N>& model, std::uint32_t seed) {
  const SerialArmPlant<N> arm(model);
  std::mt19937 gen(seed);
  const Vector<double, N> q_target = random_within(model, gen, 0.3, 2.0);
  Vector<double, N> q0 = q_target;
  for (int j = 0; j < N; ++j) q0(j) += j % 2 == 0 ? 0.08 : -0.06;
  const Placement<double> target = arm.task_frame(q_target).pose;
  Vec6 k;
  k << 2.0, 3.0, 4.0, 5.0, 6.0, 7.0;
  const double e0 = pose_error(arm.task_frame(q0).pose, target).norm();
  ASSERT_GT(e0, 0.05);
  const double d1 = deviation_from_exponential(arm, q0, target, k, 1e-3);
  const double d2 = deviation_from_exponential(arm, q0, target, k, 5e-4);
  const double d4 = deviation_from_exponential(arm, q0, target, k, 2.5e-4);
  // First order: each halving of h halves the deviation (ratios 2 to within 10 %).
  EXPECT_NEAR(d1 / d2, 2.0, 0.2) << d1 << " " << d2;
  EXPECT_NEAR(d2 / d4, 2.0, 0.2) << d2 << " " << d4;
  // And it is Euler's: below the linear part's own bound |e_0| k_max h / (2 e) with room
  // for the curvature of e(q), i.e. 1 % of the start error at 1 ms.
  EXPECT_LT(d1, 0.01 * e0);
}

TEST(ResolvedRate, EveryAxisOfThePoseErrorDecaysAtItsOwnRate) {
  expect_exponential_decay(ur5_from_urdf(), 11u);
  expect_exponential_decay(panda_from_urdf(), 12u);
}

TEST(ResolvedRate, TracksALineWithSlerpToAnErrorFirstOrderInTheSampleTime) {
  const SerialArmPlant<7> arm(panda_from_urdf());
  Vector<double, 7> q0;
  q0 << 0.0, -0.4, 0.0, -2.2, 0.0, 1.9, 0.8;
  const Placement<double> start = arm.task_frame(q0).pose;
  Placement<double> end = start;
  end.p += Eigen::Vector3d(0.15, -0.1, 0.1);
  end.R = rotation_exp(Eigen::Vector3d(0.2, -0.3, 0.25)) * start.R;
  const CartesianLine<double> line(start, end, 0.0, 1.5);
  auto worst_error = [&](double h) {
    ResolvedRateGains<double, 7> g;
    g.gain.setConstant(20.0);
    g.dls_damping = 0.0;
    Law<7> law(g, h, arm);
    Vector<double, 7> q = q0;
    double worst = 0.0;
    const long n = sample_count(2.0, h);
    for (long s = 0; s < n; ++s) {
      const double t = static_cast<double>(s) * h;
      const CartesianSample<double> c = line.at(t);
      q = law.step(at<7>(q), cartesian_impedance_reference(c)).template head<7>();
      const Placement<double> want = line.at(t + h).pose;
      worst = std::max(worst, pose_error(arm.task_frame(q).pose, want).norm());
    }
    return worst;
  };
  const double w1 = worst_error(1e-3), w2 = worst_error(5e-4);
  EXPECT_LT(w1, 1e-4);
  EXPECT_NEAR(w1 / w2, 2.0, 0.3) << w1 << " " << w2;
}

TEST(ResolvedRate, ThePostureMovesThePandasElbowAndNotItsTool) {
  const SerialArmPlant<7> arm(panda_from_urdf());
  Vector<double, 7> q0;
  q0 << 0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7;
  const Placement<double> target = arm.task_frame(q0).pose;
  ResolvedRateGains<double, 7> g;
  g.gain.setConstant(10.0);
  g.dls_damping = 0.0;
  g.posture = q0;
  g.posture(2) += 0.6;  // the elbow's swivel has somewhere to go
  g.nullspace_gain.setConstant(5.0);
  Law<7> law(g, 1e-3, arm);
  const Vector<double, 12> r = cartesian_impedance_reference(cartesian_hold(target));
  Vector<double, 7> q = q0;
  double worst_rate_error = 0.0, worst_pose_error = 0.0;
  for (int s = 0; s < 10000; ++s) {
    const Vec6 e = pose_error(arm.task_frame(q).pose, target);
    const Vector<double, 14> u = law.step(at<7>(q), r);
    // A q_c' = v = K e, with A = G(e) J(q) at the step's own q.
    const Vec6 rate = pose_error_rate_map(e) * arm.task_frame(q).jacobian * u.tail<7>();
    worst_rate_error = std::max(worst_rate_error, (rate - g.gain.cwiseProduct(e)).norm());
    q = u.head<7>();
    worst_pose_error =
        std::max(worst_pose_error, pose_error(arm.task_frame(q).pose, target).norm());
  }
  EXPECT_LT(worst_rate_error, 1e-10);
  // The posture's steps disturb the task at second order only (h^2 |q_c'|^2), and K takes
  // that out: far below the elbow's motion.
  EXPECT_LT(worst_pose_error, 1e-5);
  // The elbow moved towards the posture as far as the self-motion lets it, and stopped
  // there (the projected posture step has vanished).
  EXPECT_GT((q - q0).norm(), 0.1);
  EXPECT_LT((q - g.posture).norm(), (q0 - g.posture).norm() - 0.1);
  const Vector<double, 14> last = law.step(at<7>(q), r);
  EXPECT_LT(last.tail<7>().norm(), 1e-6) << (q - q0).transpose();
}

TEST(ResolvedRate, DampsTheUr5sWristSingularityWithinTheBoundOfDampedLeastSquares) {
  const SerialArmPlant<6> arm(ur5_from_urdf());
  Vector<double, 6> q_singular;
  q_singular << 0.3, -1.2, 1.4, -0.8, 0.0, 0.5;  // q5 = 0: the wrist's axes 4 and 6 align
  Vector<double, 6> q_regular = q_singular;
  q_regular(4) = 1.0;
  for (const auto& [q, singular] : {std::pair{q_singular, true}, std::pair{q_regular, false}}) {
    ResolvedRateGains<double, 6> g;
    g.gain.setConstant(10.0);
    g.dls_damping = 0.05;
    Law<6> law(g, 1e-3, arm);
    Placement<double> target = arm.task_frame(q).pose;
    target.R = rotation_exp(Eigen::Vector3d(0.05, 0.04, -0.03)) * target.R;
    target.p += Eigen::Vector3d(0.01, -0.01, 0.01);
    const Vec6 e = pose_error(arm.task_frame(q).pose, target);
    const Vec6 v = g.gain.cwiseProduct(e);
    const Vector<double, 12> u =
        law.step(at<6>(q), cartesian_impedance_reference(cartesian_hold(target)));
    ASSERT_TRUE(u.allFinite());
    EXPECT_LE(u.tail<6>().norm(), v.norm() / (2.0 * g.dls_damping) * (1.0 + 1e-12));
    EXPECT_EQ(law.singular(), singular);
  }
}

TEST(ResolvedRate, AVelocityLimitScalesTheWholeRateAndIsReported) {
  const SerialArmPlant<7> arm(panda_from_urdf());
  Vector<double, 7> q0;
  q0 << 0.0, -0.4, 0.0, -2.2, 0.0, 1.9, 0.8;
  Placement<double> target = arm.task_frame(q0).pose;
  target.p += Eigen::Vector3d(0.2, 0.1, -0.1);
  const Vector<double, 12> r = cartesian_impedance_reference(cartesian_hold(target));
  ResolvedRateGains<double, 7> g;
  g.gain.setConstant(10.0);
  Law<7> free(g, 1e-3, arm);
  g.velocity_limit.setConstant(0.3);
  Law<7> limited(g, 1e-3, arm);
  const Vector<double, 7> rate_free = free.step(at<7>(q0), r).tail<7>();
  const Vector<double, 7> rate = limited.step(at<7>(q0), r).tail<7>();
  ASSERT_GT(rate_free.cwiseAbs().maxCoeff(), 0.3);
  EXPECT_NEAR(rate.cwiseAbs().maxCoeff(), 0.3, 1e-15);
  const double scale = rate.norm() / rate_free.norm();
  EXPECT_LT((rate - scale * rate_free).norm(), 1e-14);
  EXPECT_TRUE(has(limited.faults().last, Fault::saturated));
  EXPECT_FALSE(has(free.faults().last, Fault::saturated));
  // The command integrates the limited rate.
  EXPECT_LT((limited.commanded_position() - (q0 + 1e-3 * rate)).norm(), 1e-15);
}

TEST(ResolvedRate, AGainTheSampledLoopCannotFollowIsRefused) {
  ResolvedRateGains<double, 6> g;
  g.gain.setConstant(2000.0);  // k h = 2 at 1 ms
  EXPECT_FALSE(g.validate(1e-3).ok);
  EXPECT_STREQ(g.validate(1e-3).key, "gain");
  EXPECT_TRUE(g.validate(0.5e-3 * 0.999).ok);
  const SerialArmPlant<6> arm(ur5_from_urdf());
  Law<6> law(g, 1e-3, arm);
  const Vector<double, 12> u = law.step(at<6>(Vector<double, 6>::Constant(0.3)),
                                        cartesian_impedance_reference(cartesian_hold(
                                            arm.task_frame(Vector<double, 6>::Zero()).pose)));
  EXPECT_TRUE(has(law.faults().last, Fault::invalid_parameters));
  EXPECT_TRUE(u.isZero(0.0));
}

TEST(Cascade, ThePandasServoBringsTheToolOntoTheTarget) {
  const SerialArmPlant<7> arm(panda_from_urdf());
  Vector<double, 7> q0;
  q0 << 0.0, -0.4, 0.0, -2.2, 0.0, 1.9, 0.8;
  Placement<double> target = arm.task_frame(q0).pose;
  target.p += Eigen::Vector3d(0.1, -0.05, 0.05);
  ResolvedRateGains<double, 7> rg;
  rg.gain.setConstant(5.0);
  PidGains<double, 7> pg;
  // A double pole at -20 rad/s for each joint's diagonal inertia near this pose (M_ii of
  // config/serial_arm/panda_pid_gravity.yaml's comment): Kp = M w^2, Kd = 2 M w.
  const Vector<double, 7> m_ii =
      (Vector<double, 7>() << 0.79, 2.08, 1.19, 0.81, 0.025, 0.033, 0.0049).finished();
  pg.kp = 400.0 * m_ii;
  pg.kd = 40.0 * m_ii;
  using Servo = JointPid<double, 7, GravityCompensation<SerialArmPlant<7>>>;
  Cascade<Law<7>, Servo> ctl(Law<7>(rg, 1e-3, arm),
                             Servo(pg, 1e-3, GravityCompensation<SerialArmPlant<7>>{arm, false}));
  const Vector<double, 12> r = cartesian_impedance_reference(cartesian_hold(target));
  Vector<double, 14> x0 = Vector<double, 14>::Zero();
  x0.head<7>() = q0;
  const auto x = simulate(
      arm, ctl, [&](double) { return r; }, FixedStep<Rk4>{1}, 1e-3, x0, 4000, NullSink{});
  const double start = pose_error(arm.task_frame(q0).pose, target).norm();
  const double end = pose_error(arm.task_frame(Vector<double, 7>(x.head<7>())).pose, target).norm();
  // The kinematic loop has converged (exp(-5 x 4) ~ 2e-9); the servo's PD with gravity
  // compensation has no steady error at rest.
  EXPECT_LT(end, 1e-6 * start) << end;
  EXPECT_LT(x.tail<7>().norm(), 1e-5);
  EXPECT_FALSE(any(ctl.faults().latched));
  EXPECT_LT((ctl.outer().commanded_position() - x.head<7>()).norm(), 1e-6);
}

TEST(Cascade, AServoWithInvalidGainsHoldsAndEachStepCountsOnce) {
  const SerialArmPlant<6> arm(ur5_from_urdf());
  ResolvedRateGains<double, 6> rg;
  rg.gain.setConstant(5.0);
  PidGains<double, 6> pg;
  pg.kp.setConstant(-1.0);
  Cascade<Law<6>, JointPid<double, 6>> ctl(Law<6>(rg, 1e-3, arm), JointPid<double, 6>(pg, 1e-3));
  const Vector<double, 12> r =
      cartesian_impedance_reference(cartesian_hold(arm.task_frame(Vector<double, 6>::Zero()).pose));
  for (int k = 0; k < 3; ++k) (void)ctl.step(at<6>(Vector<double, 6>::Constant(0.2)), r);
  EXPECT_TRUE(has(ctl.faults().last, Fault::invalid_parameters));
  EXPECT_EQ(ctl.faults().count, 3u);
  // The outer law ran: its command moved.
  EXPECT_GT((ctl.outer().commanded_position() - Vector<double, 6>::Constant(0.2)).norm(), 0.0);
  ctl.reset();
  EXPECT_EQ(ctl.faults().count, 0u);
  // Different sample times are refused.
  Cascade<Law<6>, JointPid<double, 6>> mixed(Law<6>(rg, 1e-3, arm), JointPid<double, 6>({}, 2e-3));
  (void)mixed.step(at<6>(Vector<double, 6>::Zero()), r);
  EXPECT_TRUE(has(mixed.faults().last, Fault::invalid_parameters));
}

}  // namespace
