// DiscreteController: the skeleton itself through a tiny law (a hand-computed step, the
// holds of the step guard and their faults, reset() and its hook, the sample checks), and
// that every controller of rtmanip/control derives from it.
#include <gtest/gtest.h>

#include <limits>
#include <type_traits>

#include "rtmanip/control/bilateral_pd.hpp"
#include "rtmanip/control/computed_torque.hpp"
#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/control/elastic_joint_pd.hpp"
#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/control/feedback_linearization_integral.hpp"
#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/control/pd.hpp"
#include "rtmanip/control/pid.hpp"
#include "rtmanip/models/elastic_joint_arm.hpp"

namespace {
using namespace rtmanip;

/// u = k (r - y0) + y1 dt + s, with s the sum of the accepted dts (the law's state); counts
/// its reset hook and the held steps it was told of. A negative r asks the law to hold on its
/// own (raising Fault::solver).
template <class Scalar>
class TinyLaw : public DiscreteController<TinyLaw<Scalar>, Scalar, 2, 1, 1> {
  using Base = DiscreteController<TinyLaw, Scalar, 2, 1, 1>;
  friend Base;

 public:
  using typename Base::Command;
  using typename Base::Measurement;
  using typename Base::Reference;

  TinyLaw(Scalar k, Scalar sample_time, bool configured = true) noexcept
      : Base(sample_time, configured && valid_sample_time(sample_time)), k_(k) {
    this->reset();
  }

  [[nodiscard]] Scalar state() const noexcept { return s_; }
  [[nodiscard]] int resets() const noexcept { return resets_; }
  [[nodiscard]] int holds_seen() const noexcept { return holds_seen_; }

 private:
  [[nodiscard]] Command do_reset() noexcept {
    ++resets_;
    s_ = Scalar(0);
    return Command::Constant(Scalar(-1));  // the command after reset
  }
  void on_hold(Scalar /*dt*/) noexcept { ++holds_seen_; }
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    if (r(0) < Scalar(0)) {
      this->fault_status().hold(Fault::solver);
      return this->last_command();
    }
    const Command u = Command::Constant(k_ * (r(0) - y(0)) + y(1) * dt + s_);
    s_ += dt;
    return u;
  }

  Scalar k_;
  Scalar s_ = Scalar(0);
  int resets_ = 0;
  int holds_seen_ = 0;
};

using Law = TinyLaw<double>;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(DiscreteController, HandComputedStep) {
  Law law(2.0, 0.01);
  EXPECT_EQ(law.resets(), 1);
  EXPECT_EQ(law.sample_time(), 0.01);
  EXPECT_EQ(law.last_command()(0), -1.0);  // do_reset's command
  const Law::Measurement y(0.25, 3.0);
  const Law::Reference r = Law::Reference::Constant(1.0);
  const auto u = law.step(y, r);  // at the nominal h
  EXPECT_DOUBLE_EQ(u(0), 2.0 * 0.75 + 3.0 * 0.01 + 0.0);
  EXPECT_EQ(law.last_command(), u);
  EXPECT_DOUBLE_EQ(law.state(), 0.01);
  const auto u2 = law.step(y, r, 0.02);  // a measured dt
  EXPECT_DOUBLE_EQ(u2(0), 2.0 * 0.75 + 3.0 * 0.02 + 0.01);
  EXPECT_FALSE(any(law.faults().latched));
  EXPECT_EQ(law.faults().count, 0u);
  EXPECT_EQ(law.holds_seen(), 0);
}

TEST(DiscreteController, BadSampleTimeAndNanInputHold) {
  Law law(2.0, 0.01);
  const Law::Measurement y(0.25, 3.0);
  const Law::Reference r = Law::Reference::Constant(1.0);
  const auto u0 = law.step(y, r);
  const double s0 = law.state();
  std::uint32_t count = 0;
  for (double dt : {0.0, -0.01, kNan, std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(law.step(Law::Measurement(9, 9), r, dt), u0);
    EXPECT_EQ(law.faults().last, Fault::bad_sample_time);
    EXPECT_EQ(law.faults().count, ++count);
  }
  EXPECT_EQ(law.step(Law::Measurement(kNan, 0.0), r), u0);
  EXPECT_EQ(law.faults().last, Fault::non_finite_input);
  EXPECT_EQ(law.step(y, Law::Reference::Constant(kNan)), u0);
  EXPECT_EQ(law.faults().last, Fault::non_finite_input);
  EXPECT_EQ(law.faults().count, count + 2);
  EXPECT_EQ(law.holds_seen(), 6);  // on_hold at every guard hold
  EXPECT_EQ(law.state(), s0);      // the law untouched
  EXPECT_EQ(law.last_command(), u0);
  // A hold of the law's own: its fault, the last command, and no on_hold.
  EXPECT_EQ(law.step(y, Law::Reference::Constant(-1.0)), u0);
  EXPECT_EQ(law.faults().last, Fault::solver);
  EXPECT_EQ(law.holds_seen(), 6);
  // The next good step clears faults().last; the latched set keeps them all.
  (void)law.step(y, r);
  EXPECT_EQ(law.faults().last, Fault::none);
  EXPECT_EQ(law.faults().latched, Fault::bad_sample_time | Fault::non_finite_input | Fault::solver);
}

TEST(DiscreteController, InvalidConfigurationHoldsAtEveryStep) {
  for (const Law& made : {Law(2.0, 0.01, false), Law(2.0, 0.0), Law(2.0, kNan)}) {
    Law law = made;
    for (int k = 1; k <= 3; ++k) {
      const auto u = law.step(Law::Measurement(0.25, 3.0), Law::Reference::Constant(1.0), 0.01);
      EXPECT_EQ(u(0), -1.0);  // the command after reset, held
      EXPECT_EQ(law.faults().last, Fault::invalid_parameters);
      EXPECT_EQ(law.faults().count, static_cast<std::uint32_t>(k));
    }
    EXPECT_EQ(law.state(), 0.0);
  }
}

TEST(DiscreteController, ResetClearsFaultsAndCallsTheLawsHook) {
  Law law(2.0, 0.01);
  const Law::Measurement y(0.25, 3.0);
  const Law::Reference r = Law::Reference::Constant(1.0);
  (void)law.step(y, r);
  (void)law.step(y, r, kNan);
  ASSERT_TRUE(any(law.faults().latched));
  ASSERT_NE(law.state(), 0.0);
  law.reset();
  EXPECT_EQ(law.resets(), 2);
  EXPECT_EQ(law.state(), 0.0);
  EXPECT_EQ(law.last_command()(0), -1.0);
  EXPECT_EQ(law.faults().last, Fault::none);
  EXPECT_EQ(law.faults().latched, Fault::none);
  EXPECT_EQ(law.faults().count, 0u);
  EXPECT_DOUBLE_EQ(law.step(y, r)(0), 2.0 * 0.75 + 3.0 * 0.01);  // as after construction
}

TEST(DiscreteController, StaleSampleHolds) {
  Law law(2.0, 0.01);
  SampleChecks<double> checks;
  checks.stale_limit = 1;
  checks.stale_hold_max = 5;
  law.set_sample_checks(checks);
  EXPECT_EQ(law.sample_checks().stale_limit, 1);
  EXPECT_EQ(law.sample_checks().stale_hold_max, 5);
  const Law::Measurement y(0.25, 3.0);
  const Law::Reference r = Law::Reference::Constant(1.0);
  const auto u0 = law.step(y, r);
  const double s0 = law.state();
  const auto u1 = law.step(y, r);  // the same measurement again: stale
  EXPECT_EQ(u1, u0);
  EXPECT_TRUE(has(law.faults().last, Fault::stale_measurement));
  EXPECT_EQ(law.state(), s0);
  EXPECT_EQ(law.holds_seen(), 1);
  (void)law.step(Law::Measurement(0.5, 3.0), r);  // a fresh one goes through
  EXPECT_FALSE(has(law.faults().last, Fault::stale_measurement));
  EXPECT_GT(law.state(), s0);
  // reset() keeps the checks but forgets the last measurement.
  law.reset();
  EXPECT_EQ(law.sample_checks().stale_limit, 1);
  (void)law.step(Law::Measurement(0.5, 3.0), r);
  EXPECT_EQ(law.faults().last, Fault::none);
}

TEST(DiscreteController, FloatCompiles) {
  TinyLaw<float> law(2.0f, 0.01f);
  const auto u =
      law.step(TinyLaw<float>::Measurement(0.25f, 3.0f), TinyLaw<float>::Reference::Constant(1.0f));
  EXPECT_FLOAT_EQ(u(0), 2.0f * 0.75f + 3.0f * 0.01f);
}

// Every controller of rtmanip/control is a DiscreteController. The models need only make
// the class types complete (no member of theirs is called here).
struct InverseDynamicsModel {
  [[nodiscard]] SquareMatrix<double, 2> mass_matrix(const Vector<double, 2>&) const noexcept {
    return SquareMatrix<double, 2>::Identity();
  }
  [[nodiscard]] Vector<double, 2> bias(const Vector<double, 2>&,
                                       const Vector<double, 2>&) const noexcept {
    return Vector<double, 2>::Zero();
  }
};
struct ThirdOrderModel {
  using Scalar = double;
  static constexpr int kDof = 2;
  struct Terms {
    SquareMatrix<double, 2> d;
    Vector<double, 2> p;
  };
  [[nodiscard]] Terms third_order_terms(const Vector<double, 2>&, const Vector<double, 2>&,
                                        const Vector<double, 2>&) const noexcept {
    return {SquareMatrix<double, 2>::Identity(), Vector<double, 2>::Zero()};
  }
  [[nodiscard]] Vector<double, 2> joint_acceleration(const Vector<double, 2>&,
                                                     const Vector<double, 2>&,
                                                     const Vector<double, 2>&) const noexcept {
    return Vector<double, 2>::Zero();
  }
};
static_assert(ThirdOrderManipulatorModel<ThirdOrderModel>);

template <class C>
constexpr bool kIsDiscreteController = std::is_base_of_v<
    DiscreteController<C, typename C::Scalar, C::Measurement::SizeAtCompileTime,
                       C::Reference::SizeAtCompileTime, C::Command::SizeAtCompileTime>,
    C>;
static_assert(kIsDiscreteController<PdController<double, 2>>);
static_assert(kIsDiscreteController<PdController<float, 1>>);
static_assert(kIsDiscreteController<JointPid<double, 2>>);
static_assert(kIsDiscreteController<ComputedTorqueController<double, 2, InverseDynamicsModel>>);
static_assert(kIsDiscreteController<BilateralPd<double>>);
static_assert(kIsDiscreteController<BilateralPd<float>>);
static_assert(kIsDiscreteController<FeedbackLinearizationController<ThirdOrderModel>>);
static_assert(kIsDiscreteController<IntegralFeedbackLinearizationController<ThirdOrderModel>>);
static_assert(kIsDiscreteController<ModifiedPid<double>>);
static_assert(kIsDiscreteController<ModifiedPid<float>>);
static_assert(kIsDiscreteController<NearMinTimeController<double, 2>>);
static_assert(kIsDiscreteController<ElasticJointPd<double, 2, ElasticJointArm<double>>>);
static_assert(kIsDiscreteController<ElasticJointPd<float, 2, ElasticJointArm<float>>>);
static_assert(std::is_base_of_v<DiscreteController<Law, double, 2, 1, 1>, Law>);

}  // namespace
