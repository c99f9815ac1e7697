// Operational-space control (control/operational_space.hpp) on the shipped Panda and UR5:
//   - the law evaluated continuously (at every RK4 stage) on the exact model makes the tool's
//     position error obey e'' + K_d e' + K_p e = 0 per axis: the simulated error matches the
//     closed-form response, to the integrator's accuracy, estimated by step halving (RK4:
//     the error at h is 16/15 of the difference between the runs at h and h/2; the bound is
//     twice that), with a null-space posture acting on the Panda, and the orientation held;
//   - the task inertia is the explicit (J M^-1 J^T)^-1 away from singularities;
//   - at the UR5's wrist singularity (q5 = 0) the damping engages, the flag is raised and the
//     command stays finite and bounded, and the damped inverse is continuous as q5 -> 0;
//   - J' q' of a link frame with an offset (the plant's task_bias_acceleration) against a
//     central difference of J q' along q(t) = q0 + t q';
//   - faults, no allocation, float.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "arms.hpp"
#include "rtmanip/control/operational_space.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/pose.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;

/// The arm with the law inside its derivative: the continuous closed loop x' = f(x, u(x)).
template <int N>
struct ContinuousLoop : PlantTypes<double, 2 * N, N, 2 * N> {
  using Base = PlantTypes<double, 2 * N, N, 2 * N>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::State;
  using Law = OperationalSpace<double, N, SerialArmPlant<N>>;
  SerialArmPlant<N> arm;
  mutable Law law;
  Vector<double, 18> r;
  [[nodiscard]] State derivative(double t, const State& x, const Input&) const noexcept {
    return arm.derivative(t, x, law.step(x, r));
  }
  [[nodiscard]] Output output(double, const State& x) const noexcept { return x; }
};

/// The error e(t) of e'' + kd e' + kp e = 0 from e(0) = e0, e'(0) = 0 (under-damped: kd^2 < 4 kp).
double closed_form(double e0, double kp, double kd, double t) {
  const double sigma = kd / 2, wd = std::sqrt(kp - sigma * sigma);
  return e0 * std::exp(-sigma * t) * (std::cos(wd * t) + sigma / wd * std::sin(wd * t));
}

struct Deviation {
  double position = 0.0;     ///< max over t and axes of |e_sim - e_closed| (m)
  double orientation = 0.0;  ///< max |log(R_d R^T)| (rad)
};

/// From rest at q0, the target the start pose moved by dp; kp, kd on every axis; step h to T.
template <int N>
Deviation run_against_closed_form(const SerialArmModel<N>& model, const Vector<double, N>& q0,
                                  const Eigen::Vector3d& dp, double kp, double kd, double h,
                                  double posture_gain) {
  const SerialArmPlant<N> arm(model);
  OperationalSpaceGains<double, N> g;
  g.kp.setConstant(kp);
  g.kd.setConstant(kd);
  g.nullspace_stiffness.setConstant(posture_gain);
  g.nullspace_damping.setConstant(posture_gain / 5);
  // A posture away from q0, so that the null-space term works throughout.
  g.posture = q0 + Vector<double, N>::Constant(0.2);
  ContinuousLoop<N> loop{{}, arm, OperationalSpace<double, N, SerialArmPlant<N>>(g, h, arm), {}};
  const Placement<double> start = arm.task_frame(q0).pose;
  CartesianSample<double> target = cartesian_hold(start);
  target.pose.p += dp;
  loop.r = operational_space_reference(target);
  typename ContinuousLoop<N>::State x = SerialArmPlant<N>::make_state(q0);
  Deviation d;
  const auto steps = static_cast<int>(std::lround(1.0 / h));
  for (int k = 1; k <= steps; ++k) {
    x = Rk4::step(loop, 0.0, x, Vector<double, N>(Vector<double, N>::Zero()), h);
    const Placement<double> now = arm.task_frame(x.template head<N>()).pose;
    const Eigen::Vector3d e = target.pose.p - now.p;
    for (int i = 0; i < 3; ++i)
      d.position = std::max(d.position, std::abs(e(i) - closed_form(dp(i), kp, kd, k * h)));
    d.orientation = std::max(
        d.orientation, rotation_log(Eigen::Matrix3d(target.pose.R * now.R.transpose())).norm());
    EXPECT_FALSE(loop.law.singular()) << "k = " << k;
  }
  return d;
}

template <int N>
void expect_closed_form_response(const SerialArmModel<N>& model, const Vector<double, N>& q0,
                                 double posture_gain) {
  const Eigen::Vector3d dp(0.05, -0.03, 0.04);
  const double kp = 100.0, kd = 10.0;  // w = 10 rad/s, zeta = 0.5: an overshoot to follow
  const Deviation coarse = run_against_closed_form(model, q0, dp, kp, kd, 2e-3, posture_gain);
  const Deviation fine = run_against_closed_form(model, q0, dp, kp, kd, 1e-3, posture_gain);
  // RK4: error(h) ~ c h^4, so error(h) ~ 16/15 |sim(h) - sim(h/2)| <= 16/15 (dev(h) + dev(h/2));
  // the fine run's deviation must be under a sixteenth of the coarse one's, with room.
  EXPECT_LT(fine.position, coarse.position / 8 + 1e-13)
      << "coarse " << coarse.position << ", fine " << fine.position;
  EXPECT_LT(coarse.position, 1e-6);
  EXPECT_LT(fine.orientation, 1e-8);
}

TEST(OperationalSpace, PandaToolErrorIsTheSecondOrderResponseWithAPostureInTheNullSpace) {
  expect_closed_form_response<7>(
      panda_from_urdf(), Vector<double, 7>(0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785), 10.0);
}

TEST(OperationalSpace, Ur5ToolErrorIsTheSecondOrderResponse) {
  expect_closed_form_response<6>(ur5_from_urdf(),
                                 Vector<double, 6>(0.3, -1.2, 1.4, -1.7, -1.4, 0.2), 0.0);
}

TEST(OperationalSpace, TaskInertiaIsTheExplicitInverseAwayFromSingularities) {
  const SerialArmPlant<7> arm(panda_from_urdf());
  OperationalSpaceGains<double, 7> g;
  g.kp.setConstant(100);
  OperationalSpace<double, 7, SerialArmPlant<7>> law(g, 1e-3, arm);
  const Vector<double, 7> q(0.1, -0.6, 0.2, -2.0, 0.3, 1.7, 0.5);
  Vector<double, 14> y;
  y << q, Vector<double, 7>::Constant(0.1);
  (void)law.step(y, operational_space_reference(cartesian_hold(arm.task_frame(q).pose)));
  ASSERT_FALSE(law.singular());
  const TaskFrame<double, 7> f = arm.task_frame(q);
  const Eigen::Matrix<double, 6, 6> explicit_lambda =
      (f.jacobian * arm.mass_matrix(q).inverse() * f.jacobian.transpose()).inverse();
  EXPECT_LT((law.task_inertia() - explicit_lambda).norm(), 1e-9 * explicit_lambda.norm());
}

TEST(OperationalSpace, WristSingularityIsDampedFlaggedAndContinuous) {
  const SerialArmPlant<6> arm(ur5_from_urdf());
  OperationalSpaceGains<double, 6> g;
  g.kp.setConstant(100);
  g.kd.setConstant(20);
  OperationalSpace<double, 6, SerialArmPlant<6>> law(g, 1e-3, arm);
  auto step_at = [&](double q5) {
    const Vector<double, 6> q(0.3, -1.2, 1.4, -1.7, q5, 0.2);
    Vector<double, 12> y;
    y << q, Vector<double, 6>::Zero();
    CartesianSample<double> t = cartesian_hold(arm.task_frame(q).pose);
    t.pose.p += Eigen::Vector3d(0.01, 0.01, 0.01);
    return law.step(y, operational_space_reference(t));
  };
  const Vector<double, 6> far = step_at(-1.4);
  EXPECT_FALSE(law.singular());
  const Vector<double, 6> at = step_at(0.0);
  EXPECT_TRUE(law.singular());
  EXPECT_TRUE(at.allFinite());
  EXPECT_EQ(law.faults().last, Fault::none);
  // The damped inverse is bounded by 1 / (2 lambda) in the singular directions, so the
  // command at the singularity stays of the order of the regular one (the same small move).
  EXPECT_LT(at.norm(), 100 * far.norm());
  // Continuous: approaching q5 = 0 the command converges to the one at it.
  const Vector<double, 6> near = step_at(1e-7);
  EXPECT_LT((near - at).norm(), 1e-3 * (1 + at.norm()));
}

TEST(OperationalSpace, LinkFrameBiasAccelerationIsTheRateOfJqd) {
  const SerialArmPlant<7> panda(panda_from_urdf());
  const Placement<double> offset{rotation_rpy(0.3, -0.2, 0.5), Eigen::Vector3d(0.05, -0.02, 0.1)};
  const SerialArmPlant<7> at_link = panda.with_task_frame(4, offset);
  const Vector<double, 7> q0(0.2, -0.5, 0.3, -1.9, 0.4, 1.5, -0.3);
  const Vector<double, 7> qd(0.5, -0.4, 0.3, 0.6, -0.7, 0.8, 0.2);
  const double e = 1e-6;
  const Vector<double, 6> fd = (at_link.task_frame(Vector<double, 7>(q0 + e * qd)).jacobian * qd -
                                at_link.task_frame(Vector<double, 7>(q0 - e * qd)).jacobian * qd) /
                               (2 * e);
  const Vector<double, 6> exact = at_link.task_bias_acceleration(q0, qd);
  EXPECT_LT((exact - fd).norm(), 1e-7 * (1 + exact.norm())) << exact.transpose() << "\n"
                                                            << fd.transpose();
  // ... and the frame is the link's at the offset.
  SerialArmData<7, double> d;
  forward_kinematics(panda.model(), d, q0);
  const Placement<double> want = d.link_frames[4] * offset;
  EXPECT_LT((at_link.task_frame(q0).pose.p - want.p).norm(), 1e-14);
}

TEST(OperationalSpace, FaultsHoldAndStepAllocatesNothingInDoubleAndFloat) {
  const SerialArmPlant<6> arm(ur5_from_urdf());
  OperationalSpaceGains<double, 6> g;
  g.kp.setConstant(100);
  g.kd.setConstant(20);
  OperationalSpace<double, 6, SerialArmPlant<6>> law(g, 1e-3, arm);
  const Vector<double, 6> q(0.3, -1.2, 1.4, -1.7, -1.4, 0.2);
  Vector<double, 12> y;
  y << q, Vector<double, 6>::Constant(0.05);
  CartesianSample<double> t = cartesian_hold(arm.task_frame(q).pose);
  t.pose.p += Eigen::Vector3d(0.02, 0, 0);
  const Vector<double, 18> r = operational_space_reference(t);
  Vector<double, 6> u;
  {
    const AllocationCounter counter;
    u = law.step(y, r);
    EXPECT_EQ(counter.count(), 0u);
  }
  ASSERT_TRUE(u.allFinite());
  Vector<double, 12> bad = y;
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(law.step(bad, r), u);
  EXPECT_TRUE(has(law.faults().last, Fault::non_finite_input));
  EXPECT_EQ(law.step(y, r, 0.0), u);
  EXPECT_TRUE(has(law.faults().last, Fault::bad_sample_time));
  OperationalSpaceGains<double, 6> invalid = g;
  invalid.singular_threshold = 0;
  EXPECT_FALSE(invalid.validate().ok);

  // float: the same step within 1e-3 of double.
  const SerialArmPlant<6, float> armf(ur5_from_urdf().template cast<float>());
  OperationalSpaceGains<float, 6> gf;
  gf.kp.setConstant(100.0f);
  gf.kd.setConstant(20.0f);
  OperationalSpace<float, 6, SerialArmPlant<6, float>> lawf(gf, 1e-3f, armf);
  const Vector<float, 6> uf = lawf.step(y.cast<float>(), r.cast<float>());
  EXPECT_LT((uf.cast<double>() - u).norm(), 1e-3 * (1 + u.norm()));
}

}  // namespace
