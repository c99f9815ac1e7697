#pragma once
// The serial_arm model entry's plants: SerialArmPlant<N> (joint torques in) for N = 1..7
// and DrivenSerialArm<N> (armature voltages in, include/rtmanip/models/serial_arm_drive.hpp)
// for the N listed in RTMANIP_SERIAL_ARM_DRIVEN_DOFS. Each alternative of PlantVariant costs
// every controller entry one instantiation of its loop; see src/runner/plants.hpp.
#include <algorithm>
#include <string>
#include <variant>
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
/// in its metrics and text and, placed in a contact environment (model.contact), the contact
/// per sample (the force on the arm, the normal force, the deepest penetration, in contact)
/// and its metrics (max_contact_force_n, max_penetration_m, time_in_contact_s).
template <int N>
struct SerialArmReport {
  using P = SerialArmPlant<N>;
  explicit SerialArmReport(const RunSpec& spec)
      : build_(serial_arm_build(spec.model())),
        plant_(std::get<P>(spec.model().plant)),
        h_(spec.loop.sample_time) {}
  [[nodiscard]] std::vector<std::string> columns() const {
    if (plant_.contact().empty()) return {};
    return {"contact_fx_n",           "contact_fy_n",          "contact_fz_n",
            "contact_normal_force_n", "contact_penetration_m", "in_contact"};
  }
  void sample(double, const typename P::State& x, const typename P::Input&, double* cols) {
    if (plant_.contact().empty()) return;
    const ContactSummary<double> c = plant_.contact_summary(x);
    for (int i = 0; i < 3; ++i) cols[i] = c.force(i);
    cols[3] = c.normal_force;
    cols[4] = c.penetration;
    cols[5] = c.in_contact ? 1.0 : 0.0;
    max_force_ = std::max(max_force_, c.normal_force);
    max_penetration_ = std::max(max_penetration_, c.penetration);
    if (c.in_contact) ++contact_samples_;
  }
  void finish(const ModelOutcome&, nlohmann::json& metrics, std::ostream& text) {
    if (build_ != nullptr) report_serial_arm_build(*build_, metrics, &text);
    if (plant_.contact().empty()) return;
    metrics["max_contact_force_n"] = max_force_;
    metrics["max_penetration_m"] = max_penetration_;
    metrics["time_in_contact_s"] = static_cast<double>(contact_samples_) * h_;
    text << "  contact: max normal force " << max_force_ << " N, max penetration "
         << max_penetration_ << " m, in contact " << static_cast<double>(contact_samples_) * h_
         << " s\n";
  }

 private:
  const SerialArmBuild* build_;
  P plant_;
  double h_;
  double max_force_ = 0.0, max_penetration_ = 0.0;
  long contact_samples_ = 0;
};

}  // namespace rtmanip::cli
