// Cortex-M4 object: the feedback-linearising law of seed 001 with its armature-arm model and
// the blended-ramp reference (float).
#include "mcu_units.hpp"
#include "paper_data.hpp"

namespace rtmanip::mcu {
namespace {
using Controller = FeedbackLinearizationController<ArmatureArmDynamics<float>>;
constinit StaticSlot<Controller> controller;
}  // namespace

void feedback_linearization_init() noexcept {
  controller.emplace(ArmatureArmDynamics<float>(embedded::armature_arm_params<float>()),
                     embedded::armature_arm_gains<float>(), float(embedded::kArmSampleTime));
}
Vector<float, 3> feedback_linearization_step(float t, const Vector<float, 12>& y) noexcept {
  const auto reference = embedded::armature_arm_trajectory<float>().at(t);
  return controller->step(y, reference);
}
std::uint32_t feedback_linearization_fault_count() noexcept { return controller->faults().count; }
}  // namespace rtmanip::mcu
