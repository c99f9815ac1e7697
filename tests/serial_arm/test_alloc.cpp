// Zero allocations on the real-time path of the serial arm at N = 6 (UR5) and N = 7
// (Panda): every algorithm (the derivatives too), the plant and its linearization, the drive
// layer and the feedback-linearising controller on it; the integrators' implicit friction
// steps (Rk4, SemiImplicitEuler) on the arm and the driven arm with friction, and computed
// torque with friction compensation. tests/support/alloc_counter.hpp counts operator new and,
// through the linker's --wrap, the C allocation calls (Eigen's std::malloc) in any build type.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "arms.hpp"
#include "rtmanip/control/computed_torque.hpp"
#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/core/integrators.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;

using BothCounters = AllocationCounter;

template <int N>
void check_no_allocation(const SerialArmModel<N>& model) {
  SerialArmData<N> d;
  SerialArmDerivativeData<N> dv;
  const SerialArmPlant<N> plant(model);
  SerialArmDrives<N> drives;
  drives.gear_ratio.setConstant(100.0);
  drives.rotor_inertia.setConstant(2e-5);
  const DrivenSerialArm<N> driven(model, drives);
  FeedbackLinearizationController<DrivenSerialArmDynamics<N>> ctl(
      driven, FeedbackLinearizationGains<double, N>{}, 1e-3, AccelerationSource::from_current);
  Random<N> rnd;
  const Vector<double, N> q = rnd(1.0), qd = rnd(1.0), qdd = rnd(1.0), u = rnd(10.0);
  Vector<double, 2 * N> x;
  x << q, qd;
  Vector<double, 3 * N> xd;
  xd << q, qd, u * 0.1;
  const Vector<double, 4 * N> r = Vector<double, 4 * N>::Zero();
  // The same arm with joint friction (the implicit steps of the integrators).
  SerialArmSpec<N> fs = model.spec();
  for (auto& j : fs.joints) j.friction = JointFriction<double>{2.0, 1.0, 0.01};
  const SerialArmModel<N> fmodel(fs);
  const SerialArmPlant<N> fplant(fmodel);
  const DrivenSerialArm<N> fdriven(fmodel, drives);
  ComputedTorqueGains<double, N> ctg;
  ctg.kp.setConstant(400.0);
  ctg.kd.setConstant(40.0);
  ComputedTorqueController<double, N, SerialArmPlant<N>> ct(ctg, 1e-3, fplant);
  Vector<double, 3 * N> rt;
  rt << q, qd, qdd;
  double acc = 0.0;
  {
    const BothCounters guard;
    for (int k = 0; k < 10; ++k) {
      acc += rnea(model, d, q, qd, qdd)(0);
      acc += bias(model, d, q, qd)(0);
      acc += gravity(model, d, q)(0);
      acc += crba(model, d, q)(0, 0);
      acc += aba(model, d, q, qd, u)(0);
      acc += forward_dynamics(model, d, q, qd, u)(0);
      acc += forward_dynamics_crba(model, d, q, qd, u)(0);
      acc += coriolis_matrix(model, d, q, qd)(0, 0);
      acc += joint_friction(model, qd)(0);
      forward_kinematics(model, d, q);
      acc += frame_jacobian(model, d, N / 2, Eigen::Vector3d(0.1, 0.0, 0.0))(0, 0);
      acc += tip_jacobian(model, d)(0, 0);
      acc += kinetic_energy(model, d, q, qd) + potential_energy(model, d, q);
      acc += plant.derivative(0.0, x, u)(N) + plant.energy(x);
      acc += plant.inverse_dynamics(q, qd, qdd)(0) + plant.forward_dynamics(q, qd, u)(0);
      acc += plant.mass_matrix(q)(0, 0) + plant.coriolis_matrix(q, qd)(0, 0) + plant.bias(q, qd)(0);
      acc += driven.derivative(0.0, xd, u)(N) + driven.output(0.0, xd)(2 * N);
      const auto terms = driven.third_order_terms(q, qd, qdd);
      acc += terms.d(0, 0) + terms.p(0);
      acc += driven.total_energy(xd) + driven.holding_state(q)(2 * N);
      acc += ctl.step(driven.output(0.0, xd), r)(0);
      acc += Rk4::step(fplant, 0.0, x, u, 1e-3)(N);
      acc += SemiImplicitEuler::step(fplant, 0.0, x, u, 1e-3)(N);
      acc += Rk4::step(fdriven, 0.0, xd, u, 1e-3)(N) + fplant.friction_slope(qd)(0);
      acc += ct.step(x, rt)(0);
      rnea_derivatives(model, dv, q, qd, qdd);
      acc += dv.dtau_dq(0, 0) + dv.dtau_dv(0, 0);
      aba_derivatives(model, dv, q, qd, u);
      acc += dv.ddq_dq(0, 0) + dv.ddq_dv(0, 0) + dv.Minv(0, 0);
      acc += joint_friction_slope(model, qd)(0) + plant.linearization(x, u).A(N, 0);
    }
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(std::isfinite(acc));
  EXPECT_FALSE(any(ctl.faults().last));
  EXPECT_FALSE(any(ct.faults().last));
}

TEST(SerialArmAllocation, NoneAtSixJoints) { check_no_allocation<6>(ur5_from_urdf()); }
TEST(SerialArmAllocation, NoneAtSevenJoints) { check_no_allocation<7>(panda_from_urdf()); }

TEST(SerialArmAllocation, TheCountersSeeAllocations) {
  // The check is live: one heap vector is seen by the operator-new counter and by the
  // malloc wrapper (count() is the larger of the two, so each is checked on its own).
  const std::size_t news = rtmanip::test::allocation_count(),
                    mallocs = rtmanip::test::c_allocation_count();
  // Through a volatile pointer: an optimiser may elide a new-expression's allocation (a
  // std::vector's, which clang does at -O1), never a call it cannot see through.
  void* (*volatile allocate)(std::size_t) = static_cast<void* (*)(std::size_t)>(&::operator new);
  void* p = allocate(800);
  ASSERT_NE(p, nullptr);
  ::operator delete(p);
  EXPECT_GE(rtmanip::test::allocation_count() - news, 1u);
  EXPECT_GE(rtmanip::test::c_allocation_count() - mallocs, 1u);
}

}  // namespace
