#pragma once
// The capabilities a model offers and a controller needs, by name (for `rtmanip list`
// and for refusing an impossible pair), each decided by a concept of core/concepts.hpp
// (or core/plant.hpp). A capability is one line of RTMANIP_CAPABILITIES:
//   X(enumerator, concept, name in `rtmanip list --json`, phrase in messages)
// where the message reads "<controller> needs <phrase>; <model> has none".
#include <string>
#include <vector>

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/plant.hpp"

// clang-format off
#define RTMANIP_CAPABILITIES(X)                                                               \
  X(joint_state, JointStatePlant, "joint_state", "a measured joint state [q, q_dot]")          \
  X(gravity, GravityPlant, "gravity_torque", "a gravity torque")                               \
  X(linearization, EquilibriumPlant, "linearization",                                          \
    "a linearization (an equilibrium at the target)")                                          \
  X(third_order_drive, DrivePlant, "third_order_drive", "a third-order drive model")           \
  X(master_slave, MasterSlavePlant, "master_slave", "a master-slave pair")                     \
  X(inverse_dynamics, InverseDynamicsPlant, "inverse_dynamics",                                \
    "inverse dynamics (mass matrix and bias)")                                                 \
  X(joint_friction, FrictionPlant, "joint_friction",                                           \
    "a joint friction model beside its inverse dynamics")                                      \
  X(mechanical, MechanicalPlant, "mechanical", "a mechanical state [q, q_dot]")                \
  X(elastic_joints, ElasticJointPlant, "elastic_joints",                                       \
    "elastic joints (motor state and joint stiffness)")                                        \
  X(task_space, TaskSpacePlant, "task_space", "a task frame (its pose and Jacobian)")          \
  X(task_acceleration, TaskAccelerationPlant, "task_acceleration",                             \
    "a task frame's bias acceleration J' q'")                                                  \
  X(contact, ContactPlant, "contact", "a contact environment (planes and contact points)")
// clang-format on

namespace rtmanip::cli {

#define RTMANIP_CAPABILITY_ENUMERATOR(e, ...) e,
enum class Capability { RTMANIP_CAPABILITIES(RTMANIP_CAPABILITY_ENUMERATOR) };
inline constexpr Capability kAllCapabilities[] = {
#define RTMANIP_CAPABILITY_VALUE(e, ...) Capability::e,
    RTMANIP_CAPABILITIES(RTMANIP_CAPABILITY_VALUE)
#undef RTMANIP_CAPABILITY_VALUE
};
#undef RTMANIP_CAPABILITY_ENUMERATOR

/// The name used in `rtmanip list --json`.
[[nodiscard]] constexpr const char* name(Capability c) noexcept {
  switch (c) {
#define RTMANIP_CAPABILITY_NAME(e, concept_name, json, phrase_text) \
  case Capability::e: return json;
    RTMANIP_CAPABILITIES(RTMANIP_CAPABILITY_NAME)
#undef RTMANIP_CAPABILITY_NAME
  }
  return "?";
}

/// The phrase used in messages: "<controller> needs <phrase>; <model> has none".
[[nodiscard]] constexpr const char* phrase(Capability c) noexcept {
  switch (c) {
#define RTMANIP_CAPABILITY_PHRASE(e, concept_name, json, phrase_text) \
  case Capability::e: return phrase_text;
    RTMANIP_CAPABILITIES(RTMANIP_CAPABILITY_PHRASE)
#undef RTMANIP_CAPABILITY_PHRASE
  }
  return "?";
}

template <class P>
[[nodiscard]] constexpr bool offers(Capability c) noexcept {
  switch (c) {
#define RTMANIP_CAPABILITY_OFFERED(e, concept_name, json, phrase_text) \
  case Capability::e: return concept_name<P>;
    RTMANIP_CAPABILITIES(RTMANIP_CAPABILITY_OFFERED)
#undef RTMANIP_CAPABILITY_OFFERED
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
