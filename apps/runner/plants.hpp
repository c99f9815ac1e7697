#pragma once
// Every plant type the command line can build, listed once (RTMANIP_PLANTS) and made into
// one variant. A model entry (apps/models/<type>.cpp) builds one alternative; a controller
// entry (apps/controllers/<type>.cpp) visits the variant and instantiates the one runner
// for every alternative that offers what it needs (core/concepts.hpp). std::monostate is
// "no plant yet".
#include <variant>

#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_drive.hpp"
#include "rtmanip/models/tendon_master_slave.hpp"

// The lists keep their layout, a plant family per line.
// clang-format off
// The serial_arm entry's plants (apps/models/serial_arm.cpp): torque-driven arms of 1..7
// joints, and voltage-driven arms (drives:) of the joint counts listed here only: 3 (the
// seed 001 class), 6 and 7 (UR5- and Panda-class). Every alternative costs every controller
// entry one more instantiation of its loop (compile time, docs/serial_arm.md).
#define RTMANIP_SERIAL_ARMS(X)                                                          \
  X(::rtmanip::SerialArmPlant<1>) X(::rtmanip::SerialArmPlant<2>)                       \
  X(::rtmanip::SerialArmPlant<3>) X(::rtmanip::SerialArmPlant<4>)                       \
  X(::rtmanip::SerialArmPlant<5>) X(::rtmanip::SerialArmPlant<6>)                       \
  X(::rtmanip::SerialArmPlant<7>)
#define RTMANIP_DRIVEN_SERIAL_ARMS(X)                                                   \
  X(::rtmanip::DrivenSerialArm<3>) X(::rtmanip::DrivenSerialArm<6>)                     \
  X(::rtmanip::DrivenSerialArm<7>)

// The papers' plants (pendulum, flexible link, master-slave, DH arm); the seed 001 arm of
// `armature_arm` is the DrivenSerialArm<3> above.
#define RTMANIP_PAPER_PLANTS(X)                                                         \
  X(::rtmanip::Pendulum<double>)                                                        \
  X(::rtmanip::FlexibleLink<1>) X(::rtmanip::FlexibleLink<2>)                           \
  X(::rtmanip::FlexibleLink<3>) X(::rtmanip::FlexibleLink<4>)                           \
  X(::rtmanip::FlexibleLinkLinearized<1>) X(::rtmanip::FlexibleLinkLinearized<2>)       \
  X(::rtmanip::FlexibleLinkLinearized<3>) X(::rtmanip::FlexibleLinkLinearized<4>)       \
  X(::rtmanip::TendonMasterSlave<double>)                                               \
  X(::rtmanip::DhArm<3, double>)

// X(type) for every plant; the types are spelled in namespace rtmanip.
#define RTMANIP_PLANTS(X) \
  RTMANIP_PAPER_PLANTS(X) RTMANIP_SERIAL_ARMS(X) RTMANIP_DRIVEN_SERIAL_ARMS(X)
// clang-format on

namespace rtmanip::cli {

#define RTMANIP_PLANT_ALTERNATIVE(...) __VA_ARGS__,
using PlantVariant = std::variant<RTMANIP_PLANTS(RTMANIP_PLANT_ALTERNATIVE) std::monostate>;
#undef RTMANIP_PLANT_ALTERNATIVE

}  // namespace rtmanip::cli
