#pragma once
// What a model can offer a controller, as concepts over the model's own API. A controller
// that needs a capability states it with these concepts; the command line refuses a pair
// whose model lacks one (see docs/scenarios.md, "Composition").
//
//   JointStatePlant      joint_state(x) -> [q, q_dot] of the actuated joints (kInputs of
//                        each): what a per-joint PD/PID reads.
//   GravityPlant         gravity(q) -> the input that holds the actuated joints still
//                        against gravity at q (N m), for gravity compensation.
//   EquilibriumPlant     equilibrium(q_target) -> a rest state x* and its holding input u*
//                        with the actuated joints at q_target: the operating point of a
//                        linearization (near-minimum-time design).
//   DrivePlant           a third-order (voltage-driven) drive model: output
//                        [q, q_dot, q_ddot, i] and drive_model() -> the
//                        ThirdOrderManipulatorModel the feedback-linearizing law inverts.
//   MasterSlavePlant     a teleoperator pair whose joint_state() is the master and slave
//                        drives [th_m, th_s, th_m', th_s'] (bilateral PD).
//   InverseDynamicsPlant mass_matrix(q) and bias(q, q_dot) of the actuated joints
//                        (computed torque).
//   FrictionPlant        an InverseDynamicsPlant whose bias leaves out a joint friction
//                        tau_f(q_dot) that it offers apart: friction(q_dot) in the
//                        command's units, its diagonal slope friction_slope(q_dot) and
//                        has_friction() (friction compensation).
//   EffortLimitedPlant   effort_limit() -> |u_i| limits declared by the model (0 = none).
//   TaskSpacePlant       an InverseDynamicsPlant and GravityPlant with a task frame:
//                        task_frame(q) -> its pose and Jacobian (TaskFrame, core/pose.hpp)
//                        (Cartesian impedance).
//   TaskAccelerationPlant  a TaskSpacePlant with the task frame's J'(q, q') q':
//                        task_bias_acceleration(q, q') (operational-space control).
//   ContactPlant         a plant that can be placed among contact planes:
//                        contact_summary(x) -> the contact force, penetration, energy
//                        (models/contact.hpp; the serial arm's model.contact), and
//                        sensed_wrench(x) -> a force-torque sensor's wrench at the task
//                        frame (force control).
//   ElasticJointPlant    a GravityPlant whose joints are driven through springs:
//                        motor_state(x) -> [theta, theta_dot] of the motors and
//                        joint_stiffness() -> K (elastic-joint PD, Tomei).
#include <concepts>

#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip {

template <class P>
using JointVectorOf = Vector<typename P::Scalar, P::kInputs>;

template <class P>
concept JointStatePlant = Plant<P> && requires(const P& p, const typename P::State& x) {
  { p.joint_state(x) } -> std::same_as<Vector<typename P::Scalar, 2 * P::kInputs>>;
};

template <class P>
concept GravityPlant = JointStatePlant<P> && requires(const P& p, const JointVectorOf<P>& q) {
  { p.gravity(q) } -> std::same_as<JointVectorOf<P>>;
};

/// The result of EquilibriumPlant::equilibrium(): a rest state and its holding input.
template <class Scalar, int NStates, int NInputs>
struct EquilibriumPoint {
  Vector<Scalar, NStates> x = Vector<Scalar, NStates>::Zero();
  Vector<Scalar, NInputs> u = Vector<Scalar, NInputs>::Zero();
  bool ok = false;
  const char* error = nullptr;
};
template <class P>
using Equilibrium = EquilibriumPoint<typename P::Scalar, P::kStates, P::kInputs>;

/// An arm's rest state [q, 0] with its holding input u (ok when both are finite).
template <class Scalar, int N>
[[nodiscard]] EquilibriumPoint<Scalar, 2 * N, N> rest_equilibrium(const Vector<Scalar, N>& q,
                                                                  const Vector<Scalar, N>& u,
                                                                  const char* error) noexcept {
  EquilibriumPoint<Scalar, 2 * N, N> e;
  e.x << q, Vector<Scalar, N>::Zero();
  e.u = u;
  e.ok = q.allFinite() && u.allFinite();
  if (!e.ok) e.error = error;
  return e;
}

template <class P>
concept EquilibriumPlant = JointStatePlant<P> && requires(const P& p, const JointVectorOf<P>& q) {
  { p.equilibrium(q) } -> std::same_as<Equilibrium<P>>;
};

template <class P>
concept DrivePlant = Plant<P> && requires(const P& p) {
  {p.drive_model()};
  requires P::kOutputs == 4 * P::kInputs;
};

template <class P>
concept MasterSlavePlant = JointStatePlant<P> && P::kInputs == 2 && requires {
  requires P::kMasterSlave;
};

template <class P>
concept InverseDynamicsPlant = JointStatePlant<P> &&
    requires(const P& p, const JointVectorOf<P>& q) {
  { p.mass_matrix(q) } -> std::convertible_to<SquareMatrix<typename P::Scalar, P::kInputs>>;
  { p.bias(q, q) } -> std::convertible_to<JointVectorOf<P>>;
};

template <class P>
concept TaskSpacePlant = InverseDynamicsPlant<P> && GravityPlant<P> &&
    requires(const P& p, const JointVectorOf<P>& q) {
  { p.task_frame(q) } -> std::convertible_to<TaskFrame<typename P::Scalar, P::kInputs>>;
};

template <class P>
concept TaskAccelerationPlant = TaskSpacePlant<P> &&
    requires(const P& p, const JointVectorOf<P>& q) {
  { p.task_bias_acceleration(q, q) } -> std::convertible_to<Vector<typename P::Scalar, 6>>;
};

template <class P>
concept ContactPlant = JointStatePlant<P> && requires(const P& p, const typename P::State& x) {
  { p.contact_summary(x).normal_force } -> std::convertible_to<typename P::Scalar>;
  { p.sensed_wrench(x) } -> std::convertible_to<Vector<typename P::Scalar, 6>>;
};

template <class P>
concept FrictionPlant = InverseDynamicsPlant<P> && requires(const P& p, const JointVectorOf<P>& v) {
  { p.friction(v) } -> std::convertible_to<JointVectorOf<P>>;
  { p.friction_slope(v) } -> std::convertible_to<JointVectorOf<P>>;
  { p.has_friction() } -> std::convertible_to<bool>;
};

template <class P>
concept EffortLimitedPlant = Plant<P> && requires(const P& p) {
  { p.effort_limit() } -> std::convertible_to<JointVectorOf<P>>;
};

template <class P>
concept ElasticJointPlant = GravityPlant<P> && requires(const P& p, const typename P::State& x) {
  { p.motor_state(x) } -> std::same_as<Vector<typename P::Scalar, 2 * P::kInputs>>;
  { p.joint_stiffness() } -> std::convertible_to<JointVectorOf<P>>;
};

}  // namespace rtmanip
