// The conformance suite of every controller, typed over the controller types (double and
// float): a bad dt (0, negative, NaN) and a NaN measurement hold the last command, raise
// a fault and leave the state untouched; reset() restores the initial behaviour bit for
// bit; step() allocates nothing (operator new and malloc counted, in every build type).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "rtmanip/control/bilateral_pd.hpp"
#include "rtmanip/control/cartesian_impedance.hpp"
#include "rtmanip/control/cascade.hpp"
#include "rtmanip/control/elastic_joint_pd.hpp"
#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/control/feedback_linearization_integral.hpp"
#include "rtmanip/control/hybrid_force_motion.hpp"
#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/control/operational_space.hpp"
#include "rtmanip/control/pd.hpp"
#include "rtmanip/control/pid.hpp"
#include "rtmanip/control/resolved_rate.hpp"
#include "rtmanip/core/adapters.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/models/elastic_joint_arm.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"

namespace {

using namespace rtmanip;

/// A deterministic pseudo-random sequence of measurements and references for a controller.
template <class C>
struct Stream {
  using S = typename C::Scalar;
  typename C::Measurement y0;
  typename C::Reference r0;
  [[nodiscard]] typename C::Measurement y(int k) const {
    typename C::Measurement y = y0;
    for (int i = 0; i < y.size(); ++i) y(i) += S(0.01) * std::sin(S(0.37) * S(k) + S(i));
    return y;
  }
};

// Each factory makes a configured controller and a measurement / reference stream.
template <class S>
struct PdCase {
  using C = PdController<S, 2>;
  static C make() {
    PdGains<S, 2> g;
    g.kp << S(40), S(20);
    g.kd << S(3), S(2);
    g.u_max << S(5), S(0);
    return C(g, S(1e-3));
  }
  static Stream<C> stream() {
    return {typename C::Measurement(S(0.1), S(-0.2), S(0.0), S(0.1)),
            typename C::Reference(S(0.5), S(0.3), S(0), S(0))};  // set-point [q_d, 0]
  }
};

template <class S>
struct PidCase {
  using C = JointPid<S, 3>;
  static C make() {
    PidGains<S, 3> g;
    g.kp.setConstant(S(30));
    g.ki.setConstant(S(5));
    g.kd.setConstant(S(2));
    g.u_max.setConstant(S(4));
    g.anti_windup = PidAntiWindup::back_calculation;
    g.tracking_time.setConstant(S(0.1));
    return C(g, S(1e-3));
  }
  static Stream<C> stream() {
    typename C::Measurement y;
    y << S(0.1), S(0.2), S(-0.1), S(0), S(0), S(0);
    typename C::Reference r;
    r << S(0.3), S(0.1), S(0.2), S(0), S(0), S(0);
    return {y, r};
  }
};

template <class S>
struct GravityPidCase {
  using C = JointPid<S, 1, GravityCompensation<Pendulum<S>>>;
  static C make() {
    PidGains<S, 1> g;
    g.kp << S(10);
    g.ki << S(1);
    g.kd << S(1);
    return C(g, S(1e-3),
             GravityCompensation<Pendulum<S>>{Pendulum<S>({S(1), S(0.5), S(0.05), S(9.81)})});
  }
  static Stream<C> stream() {
    return {typename C::Measurement(S(0.2), S(0)), typename C::Reference(S(0.8), S(0))};
  }
};

template <class S>
struct ElasticJointPdCase {
  using C = ElasticJointPd<S, 2, ElasticJointArm<S>>;
  static C make() {
    ElasticJointPdGains<S, 2> g;
    g.kp << S(60), S(30);
    g.kd << S(8), S(4);
    g.u_max << S(20), S(0);
    return C(g, S(1e-3), ElasticJointArm<S>());
  }
  static Stream<C> stream() {
    return {typename C::Measurement(S(0.1), S(-0.2), S(0.0), S(0.1)),
            typename C::Reference(S(0.5), S(0.3))};
  }
};

template <class S>
ModifiedPidParams<S> modified_pid_params() {
  ModifiedPidParams<S> p;
  p.kp = S(0.996);
  p.ki = S(2.0462);
  p.kd = S(0.7207);
  p.b = S(0.3);
  p.n = S(5000);
  p.u_min = S(-2);
  p.u_max = S(2);
  p.anti_windup = AntiWindup::conditional;
  return p;
}

template <class S>
struct ModifiedPidCase {
  using C = ModifiedPid<S>;
  static C make() { return C(modified_pid_params<S>(), S(1e-3)); }
  static Stream<C> stream() {
    return {C::Measurement::Constant(S(0.1)), C::Reference::Constant(S(0.785))};
  }
};

template <class S>
struct PerJointCase {
  using C = PerJoint<ModifiedPid<S>, 3>;
  static C make() {
    const ModifiedPid<S> j(modified_pid_params<S>(), S(1e-3));
    return C(std::array<ModifiedPid<S>, 3>{j, j, j});
  }
  static Stream<C> stream() {
    typename C::Measurement y;
    y << S(0.1), S(0.2), S(0.3), S(0), S(0), S(0);
    return {y, typename C::Reference(S(0.5), S(-0.2), S(0.4))};
  }
};

template <class S>
struct LimitedPidCase {
  using C = CommandLimits<JointPid<S, 2>>;
  static C make() {
    PidGains<S, 2> g;
    g.kp.setConstant(S(100));
    g.kd.setConstant(S(2));
    return C(JointPid<S, 2>(g, S(1e-3)), Vector<S, 2>::Constant(S(-3)),
             Vector<S, 2>::Constant(S(3)));
  }
  static Stream<C> stream() {
    typename C::Measurement y;
    y << S(0.1), S(0.2), S(0), S(0);
    typename C::Reference r;
    r << S(0.5), S(-0.5), S(0), S(0);
    return {y, r};
  }
};

template <class S>
struct BilateralCase {
  using C = BilateralPd<S>;
  static C make() {
    BilateralPdParams<S> p;
    p.kp = S(1.32);
    p.kd = S(0.168);
    p.alpha = S(0.1);
    // Measured rates: with differenced rates a held sample's time counts toward the next
    // difference by design (tests/master_slave/test_controller.cpp checks that).
    p.rates = RateSource::measured;
    return C(p, S(1e-3));
  }
  static Stream<C> stream() {
    return {typename C::Measurement(S(0.1), S(0.05), S(0), S(0)), typename C::Reference()};
  }
};

template <class S>
struct FeedbackLinearizationCase {
  using Model = ArmatureArmDynamics<S>;
  using C = FeedbackLinearizationController<Model>;
  static C make() {
    FeedbackLinearizationGains<S, 3> g;
    g.voltage_limit.setConstant(S(40));
    return C(Model(scaled_parameters(ArmatureArmParams<S>{}, S(0.05))), g, S(1e-3));
  }
  static Stream<C> stream() {
    const ArmatureArm<S> arm;
    const Vector<S, 3> q(S(0), S(1), S(0.1));
    BlendedRampTrajectory<S, 3> traj;
    traj.q_initial = q;
    traj.q_final = Vector<S, 3>(S(1.2), S(-0.5), S(1.6));
    return {arm.output(S(0), arm.holding_state(q)), traj(S(0.3))};
  }
};

/// The law with integral action: its integral of e1 is state that a bad sample must not touch.
template <class S>
struct IntegralFeedbackLinearizationCase {
  using Model = ArmatureArmDynamics<S>;
  using C = IntegralFeedbackLinearizationController<Model>;
  static C make() {
    auto g = integral_gains_with_pole<S, 3>(FeedbackLinearizationGains<S, 3>{},
                                            Vector<S, 3>::Constant(S(3.611)));
    g.voltage_limit.setConstant(S(40));
    return C(Model(scaled_parameters(ArmatureArmParams<S>{}, S(0.05))), g, S(1e-3));
  }
  static Stream<C> stream() {  // the plain law's measurements and reference
    const auto st = FeedbackLinearizationCase<S>::stream();
    return {st.y0, st.r0};
  }
};

template <class S>
struct NearMinTimeArmCase {
  using C = NearMinTimeController<S, 3>;
  static C make(EtaSelection selection = EtaSelection::torque_reversal) {
    const DhArm<3, S> arm(paper_three_link_params<S>());
    const auto d = design_near_min_time(arm, Vector<S, 3>(S(0), S(0), S(1.5707963)), S(0.01));
    NearMinTimeParams<S, 3> p;
    p.u_max << S(225.96), S(225.96), S(112.98);
    p.selection = selection;
    return C(d, p);
  }
  static Stream<C> stream() {
    typename C::Measurement x;
    const S k = S(3.14159265358979) / S(180);
    x << S(-7.7) * k, S(-24.8) * k, S(73.55) * k, S(2.03) * k, S(314.55) * k, S(1.41) * k;
    typename C::Reference xf = C::Reference::Zero();
    xf(2) = S(1.5707963);
    return {x, xf};
  }
};

// The receding-horizon rule (selection: minimum_time_plan) on the design's linearisation
// (no predictor): the same controller type, its plan workspace carried between steps.
template <class S>
struct NearMinTimePlanArmCase : NearMinTimeArmCase<S> {
  using C = NearMinTimeController<S, 3>;
  static C make() { return NearMinTimeArmCase<S>::make(EtaSelection::minimum_time_plan); }
};

template <class S>
struct NearMinTimePendulumCase {
  using C = NearMinTimeController<S, 1>;
  static C make() {
    const Pendulum<S> p({S(1), S(0.5), S(0.05), S(9.81)});
    const auto d = design_near_min_time(p, Vector<S, 1>::Constant(S(0.5)), S(0.01));
    NearMinTimeParams<S, 1> np;
    np.u_max << S(8);
    return C(d, np);
  }
  static Stream<C> stream() {
    return {typename C::Measurement(S(0), S(0)), typename C::Reference(S(0.5), S(0))};
  }
};

/// A three-joint spatial arm (standard DH) for the task-space laws, in S.
template <class S>
SerialArmPlant<3, S> task_arm() {
  std::array<DhRow<S>, 3> rows{};
  const S a[3] = {S(0), S(0.4), S(0.35)}, alpha[3] = {S(1.5707963267948966), S(0), S(0)};
  for (std::size_t i = 0; i < 3; ++i) {
    rows[i].a = a[i];
    rows[i].alpha = alpha[i];
    rows[i].d = i == 0 ? S(0.3) : S(0);
    rows[i].link = LinkInertia<S>{S(2), Vector<S, 3>(S(-0.1), S(0), S(0)),
                                  SquareMatrix<S, 3>::Identity() * S(0.02)};
    rows[i].limits = JointLimits<S>{S(100), S(10), S(-6.3), S(6.3)};
  }
  return SerialArmPlant<3, S>(
      make_serial_arm_model_from_dh<3, S>(rows, DhConvention::standard).model);
}

template <class S>
Vector<S, 6> task_measurement() {
  Vector<S, 6> y;
  y << S(0.2), S(0.5), S(-0.8), S(0.1), S(-0.1), S(0.05);
  return y;
}

/// A target 2 cm and a little rotation away from the arm's pose at the measurement.
template <class S>
CartesianSample<S> task_target() {
  CartesianSample<S> t = cartesian_hold(
      task_arm<S>().task_frame(Vector<S, 3>(task_measurement<S>().template head<3>())).pose);
  t.pose.p += Vector<S, 3>(S(0.02), S(-0.01), S(0.015));
  return t;
}

template <class S>
struct CartesianImpedanceCase {
  using C = CartesianImpedance<S, 3, SerialArmPlant<3, S>>;
  static C make() {
    CartesianImpedanceGains<S, 3> g;
    g.stiffness << S(800), S(800), S(800), S(20), S(20), S(20);
    g.nullspace_damping.setConstant(S(0.5));
    g.u_max.setConstant(S(60));
    return C(g, S(1e-3), task_arm<S>());
  }
  static Stream<C> stream() {
    return {task_measurement<S>(), cartesian_impedance_reference(task_target<S>())};
  }
};

template <class S>
struct OperationalSpaceCase {
  using C = OperationalSpace<S, 3, SerialArmPlant<3, S>>;
  static C make() {
    OperationalSpaceGains<S, 3> g;
    g.kp.setConstant(S(400));
    g.kd.setConstant(S(40));
    g.u_max.setConstant(S(60));
    return C(g, S(1e-3), task_arm<S>());
  }
  static Stream<C> stream() {
    return {task_measurement<S>(), operational_space_reference(task_target<S>())};
  }
};

/// The tool pressing about its switching force (1 N along -z in the base): the stream
/// crosses it, so reset() must also undo the latched switch and the integral.
template <class S>
struct HybridForceMotionCase {
  using C = HybridForceMotion<S, 3, SerialArmPlant<3, S>>;
  static C make() {
    HybridForceMotionGains<S, 3> g;
    g.stiffness << S(800), S(800), S(800), S(20), S(20), S(20);
    g.force_kp = S(0.2);
    g.force_ki = S(10);
    g.contact_force = S(1);
    g.force_ramp_time = S(0.05);
    g.u_max.setConstant(S(60));
    return C(g, S(1e-3), task_arm<S>());
  }
  static Stream<C> stream() {
    const SerialArmPlant<3, S> arm = task_arm<S>();
    const Vector<S, 6> x = task_measurement<S>();
    const SquareMatrix<S, 3> R = arm.task_frame(Vector<S, 3>(x.template head<3>())).pose.R;
    typename C::Measurement y;
    // The environment pushes back up with 1 N (in the sensor's axes).
    y << x, R.transpose() * Vector<S, 3>(S(0), S(0), S(1)), Vector<S, 3>::Zero();
    return {y, hybrid_force_motion_reference(task_target<S>(), S(5))};
  }
};

/// Resolved-rate control alone (its command [q_c; q_c'] integrates) and in series with a
/// joint PID with gravity compensation (the servo's integral and the law's q_c must both
/// be undone by reset()).
template <class S>
ResolvedRateGains<S, 3> resolved_rate_gains() {
  ResolvedRateGains<S, 3> g;
  g.gain.setConstant(S(20));
  g.nullspace_gain.setConstant(S(1));
  g.velocity_limit.setConstant(S(2));
  return g;
}

template <class S>
struct ResolvedRateCase {
  using C = ResolvedRate<S, 3, SerialArmPlant<3, S>>;
  static C make() { return C(resolved_rate_gains<S>(), S(1e-3), task_arm<S>()); }
  static Stream<C> stream() {
    return {task_measurement<S>(), cartesian_impedance_reference(task_target<S>())};
  }
};

template <class S>
struct ResolvedRateCascadeCase {
  using Arm = SerialArmPlant<3, S>;
  using Servo = JointPid<S, 3, GravityCompensation<Arm>>;
  using C = Cascade<ResolvedRate<S, 3, Arm>, Servo>;
  static C make() {
    PidGains<S, 3> g;
    g.kp.setConstant(S(100));
    g.ki.setConstant(S(20));
    g.kd.setConstant(S(10));
    g.u_max.setConstant(S(60));
    return C(ResolvedRate<S, 3, Arm>(resolved_rate_gains<S>(), S(1e-3), task_arm<S>()),
             Servo(g, S(1e-3), GravityCompensation<Arm>{task_arm<S>(), false}));
  }
  static Stream<C> stream() {
    return {task_measurement<S>(), cartesian_impedance_reference(task_target<S>())};
  }
};

template <class Case>
class ControllerConformance : public ::testing::Test {};

using Cases = ::testing::Types<
    PdCase<double>, PdCase<float>, PidCase<double>, PidCase<float>, GravityPidCase<double>,
    GravityPidCase<float>, ModifiedPidCase<double>, ModifiedPidCase<float>, PerJointCase<double>,
    PerJointCase<float>, LimitedPidCase<double>, LimitedPidCase<float>, BilateralCase<double>,
    BilateralCase<float>, FeedbackLinearizationCase<double>, FeedbackLinearizationCase<float>,
    IntegralFeedbackLinearizationCase<double>, IntegralFeedbackLinearizationCase<float>,
    NearMinTimeArmCase<double>, NearMinTimeArmCase<float>, NearMinTimePlanArmCase<double>,
    NearMinTimePlanArmCase<float>, NearMinTimePendulumCase<double>, NearMinTimePendulumCase<float>,
    ElasticJointPdCase<double>, ElasticJointPdCase<float>, CartesianImpedanceCase<double>,
    CartesianImpedanceCase<float>, OperationalSpaceCase<double>, OperationalSpaceCase<float>,
    HybridForceMotionCase<double>, HybridForceMotionCase<float>, ResolvedRateCase<double>,
    ResolvedRateCase<float>, ResolvedRateCascadeCase<double>, ResolvedRateCascadeCase<float>>;
TYPED_TEST_SUITE(ControllerConformance, Cases);

template <class V>
bool same_bits(const V& a, const V& b) {
  for (int i = 0; i < a.size(); ++i)
    if (!(a(i) == b(i) || (std::isnan(a(i)) && std::isnan(b(i))))) return false;
  return true;
}

template <class C>
auto command_of(const C& c, const typename C::Command& u) {
  (void)c;
  return u;
}

TYPED_TEST(ControllerConformance, BadSampleTimeAndNanHoldAndRaiseWithoutTouchingTheState) {
  using C = typename TypeParam::C;
  using S = typename C::Scalar;
  const auto st = TypeParam::stream();
  C c = TypeParam::make();
  C twin = TypeParam::make();
  const S h = S(1e-3);
  typename C::Command u{};
  for (int k = 0; k < 5; ++k) {
    u = c.step(st.y(k), st.r0, h);
    (void)twin.step(st.y(k), st.r0, h);
  }
  ASSERT_TRUE(u.allFinite());
  const S nan = std::numeric_limits<S>::quiet_NaN();
  for (S bad : {S(0), S(-1e-3), nan, std::numeric_limits<S>::infinity()}) {
    const typename C::Command held = c.step(st.y(5), st.r0, bad);
    EXPECT_TRUE(same_bits(held, u));
    EXPECT_TRUE(has(c.faults().last, Fault::bad_sample_time));
  }
  typename C::Measurement ynan = st.y(5);
  ynan(0) = nan;
  const typename C::Command held = c.step(ynan, st.r0, h);
  EXPECT_TRUE(same_bits(held, u));
  EXPECT_TRUE(has(c.faults().last, Fault::non_finite_input));
  // The state is untouched: the next good sample gives what the twin gives.
  for (int k = 5; k < 10; ++k) {
    const auto a = c.step(st.y(k), st.r0, h);
    const auto b = twin.step(st.y(k), st.r0, h);
    EXPECT_TRUE(same_bits(a, b)) << "sample " << k;
  }
}

TYPED_TEST(ControllerConformance, ResetRestoresTheInitialBehaviourBitForBit) {
  using C = typename TypeParam::C;
  using S = typename C::Scalar;
  const auto st = TypeParam::stream();
  C c = TypeParam::make();
  std::vector<typename C::Command> first;
  for (int k = 0; k < 50; ++k) first.push_back(c.step(st.y(k), st.r0, S(1e-3)));
  const FaultStatus after_first = c.faults();
  for (int k = 0; k < 30; ++k) (void)c.step(st.y(3 * k + 7), st.r0, S(1.3e-3));
  c.reset();
  for (int k = 0; k < 50; ++k)
    EXPECT_TRUE(same_bits(c.step(st.y(k), st.r0, S(1e-3)), first[static_cast<std::size_t>(k)]))
        << k;
  EXPECT_EQ(c.faults().latched, after_first.latched);
  EXPECT_EQ(c.faults().count, after_first.count);
}

TYPED_TEST(ControllerConformance, StepDoesNotAllocate) {
  using C = typename TypeParam::C;
  using S = typename C::Scalar;
  const auto st = TypeParam::stream();
  C c = TypeParam::make();
  (void)c.step(st.y(0), st.r0);
  typename C::Command sink = C::Command::Zero();
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) sink += c.step(st.y(k), st.r0, S(1e-3));
    sink += c.step(st.y(0), st.r0);
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_TRUE(sink.allFinite());
}

TEST(AllocationCounter, SeesAnEigenHeapAllocationInEveryBuildType) {
  // The counter must be able to fail: a dynamic Eigen vector allocates through malloc
  // (not operator new), which only the wrapped C allocation count sees in Release.
  Eigen::internal::set_is_malloc_allowed(true);
  const std::size_t before = test::c_allocation_count();
  Eigen::VectorXd v(1000);
  v.setOnes();
  EXPECT_GT(test::c_allocation_count(), before);
  EXPECT_EQ(v.sum(), 1000.0);
}

}  // namespace
