#pragma once
// The serial_arm model entry's plants: SerialArmPlant<N> (joint torques in) for N = 1..7
// and DrivenSerialArm<N> (armature voltages in, include/rtmanip/models/serial_arm_drive.hpp)
// for the N listed in RTMANIP_SERIAL_ARM_DRIVEN_DOFS. Each alternative of PlantVariant costs
// every controller entry one instantiation of its loop; see src/runner/plants.hpp.
#include <string>
#include <vector>

#include "entries/models/serial_arm_build.hpp"
#include "runner/registry.hpp"
#include "runner/reports.hpp"
#include "rtmanip/models/serial_arm_description.hpp"

namespace rtmanip::cli {

inline constexpr int kSerialArmMaxDof = 7;

/// The arm of a serial_arm model: block (urdf: or dh:, tip:, locked_joints:,
/// drop_beyond_tip:, gravity_m_s2:, armature:, drives:), loaded and checked; bad input fails
/// at the key that caused it.
SerialArmDescription read_serial_arm_description(const io::Scenario& scenario);

/// What every run on a torque-driven serial arm adds: the arm's build (serial_arm_build.hpp)
/// in its metrics and text.
template <int N>
struct SerialArmReport {
  using P = SerialArmPlant<N>;
  explicit SerialArmReport(const RunSpec& spec) : build_(serial_arm_build(spec.model())) {}
  [[nodiscard]] std::vector<std::string> columns() const { return {}; }
  void sample(double, const typename P::State&, const typename P::Input&, double*) {}
  void finish(const ModelOutcome&, nlohmann::json& metrics, std::ostream& text) {
    if (build_ != nullptr) report_serial_arm_build(*build_, metrics, &text);
  }

 private:
  const SerialArmBuild* build_;
};

}  // namespace rtmanip::cli
