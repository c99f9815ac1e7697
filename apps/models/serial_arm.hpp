#pragma once
// The serial_arm model entry's plants: SerialArmPlant<N> (joint torques in) for N = 1..7
// and DrivenSerialArm<N> (armature voltages in, include/rtmanip/models/serial_arm_drive.hpp)
// for the N listed in RTMANIP_SERIAL_ARM_DRIVEN_DOFS. Each alternative of PlantVariant costs
// every controller entry one instantiation of its loop; see apps/runner/plants.hpp.
#include <string>
#include <vector>

#include "runner/registry.hpp"
#include "rtmanip/models/serial_arm_description.hpp"

namespace rtmanip::cli {

inline constexpr int kSerialArmMaxDof = 7;

/// The arm of a serial_arm model: block (urdf: or dh:, tip:, gravity_m_s2:, armature:,
/// drives:), loaded and checked; bad input fails at the key that caused it.
SerialArmDescription read_serial_arm_description(const io::Scenario& scenario);

}  // namespace rtmanip::cli
