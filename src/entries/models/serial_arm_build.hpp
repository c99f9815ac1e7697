#pragma once
// What the URDF loader did to a serial_arm model's arm (the joints it locked off the chain,
// the links it merged into the moving bodies), for every report on the arm: the run's
// metrics `locked_joints` ({joint: value}) and `merged_links` with a line of its text
// (the model reports of SerialArmPlant<N>, models/serial_arm.hpp, and DrivenSerialArm<N>,
// models/armature_arm.hpp), and `rtmanip dynamics`.
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "runner/registry.hpp"
#include "rtmanip/models/serial_arm_description.hpp"

namespace rtmanip::cli {

/// How the arm was built from its file (SerialArmDescription::locked_joints, merged_links),
/// kept in PreparedModel::extra by the serial_arm entry.
struct SerialArmBuild {
  std::vector<SerialArmLockedJoint> locked_joints;
  int merged_links = 0;
};

/// The build of a serial_arm model; nullptr for any other model.
[[nodiscard]] const SerialArmBuild* serial_arm_build(const PreparedModel& model) noexcept;

/// Adds `locked_joints` ({joint: value, rad or m}) and `merged_links` to `json` and, with
/// `text`, one line naming the locked joints (and the leaders of mimic joints).
void report_serial_arm_build(const SerialArmBuild& build, nlohmann::json& json, std::ostream* text);

}  // namespace rtmanip::cli
