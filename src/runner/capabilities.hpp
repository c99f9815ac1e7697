#pragma once
// The capabilities a model offers and a controller needs, by name (for `rtmanip list`
// and for refusing an impossible pair), each decided by a concept of core/concepts.hpp.
#include <string>
#include <vector>

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/plant.hpp"

namespace rtmanip::cli {

enum class Capability {
  joint_state,        ///< JointStatePlant
  gravity,            ///< GravityPlant
  linearization,      ///< EquilibriumPlant
  third_order_drive,  ///< DrivePlant
  master_slave,       ///< MasterSlavePlant
  inverse_dynamics,   ///< InverseDynamicsPlant
  joint_friction,     ///< FrictionPlant: tau_f(q_dot) beside the inverse dynamics
  mechanical,         ///< MechanicalPlant: state [q, q_dot] (semi-implicit Euler)
};

inline constexpr Capability kAllCapabilities[] = {
    Capability::joint_state,       Capability::gravity,      Capability::linearization,
    Capability::third_order_drive, Capability::master_slave, Capability::inverse_dynamics,
    Capability::joint_friction,    Capability::mechanical};

/// The name used in `rtmanip list --json`.
[[nodiscard]] constexpr const char* name(Capability c) noexcept {
  switch (c) {
    case Capability::joint_state: return "joint_state";
    case Capability::gravity: return "gravity_torque";
    case Capability::linearization: return "linearization";
    case Capability::third_order_drive: return "third_order_drive";
    case Capability::master_slave: return "master_slave";
    case Capability::inverse_dynamics: return "inverse_dynamics";
    case Capability::joint_friction: return "joint_friction";
    case Capability::mechanical: return "mechanical";
  }
  return "?";
}

/// The phrase used in messages: "<controller> needs <phrase>; <model> has none".
[[nodiscard]] constexpr const char* phrase(Capability c) noexcept {
  switch (c) {
    case Capability::joint_state: return "a measured joint state [q, q_dot]";
    case Capability::gravity: return "a gravity torque";
    case Capability::linearization: return "a linearization (an equilibrium at the target)";
    case Capability::third_order_drive: return "a third-order drive model";
    case Capability::master_slave: return "a master-slave pair";
    case Capability::inverse_dynamics: return "inverse dynamics (mass matrix and bias)";
    case Capability::joint_friction: return "a joint friction model beside its inverse dynamics";
    case Capability::mechanical: return "a mechanical state [q, q_dot]";
  }
  return "?";
}

template <class P>
[[nodiscard]] constexpr bool offers(Capability c) noexcept {
  switch (c) {
    case Capability::joint_state: return JointStatePlant<P>;
    case Capability::gravity: return GravityPlant<P>;
    case Capability::linearization: return EquilibriumPlant<P>;
    case Capability::third_order_drive: return DrivePlant<P>;
    case Capability::master_slave: return MasterSlavePlant<P>;
    case Capability::inverse_dynamics: return InverseDynamicsPlant<P>;
    case Capability::joint_friction: return FrictionPlant<P>;
    case Capability::mechanical: return MechanicalPlant<P>;
  }
  return false;
}

template <class P>
[[nodiscard]] std::vector<Capability> offered() {
  std::vector<Capability> out;
  for (Capability c : kAllCapabilities)
    if (offers<P>(c)) out.push_back(c);
  return out;
}

}  // namespace rtmanip::cli
