// Cortex-M4 object: the modified PID of seed 000 with the paper's gains (float).
#include "mcu_units.hpp"
#include "paper_data.hpp"

namespace rtmanip::mcu {
namespace {
constinit StaticSlot<ModifiedPid<float>> pid;
}  // namespace

void modified_pid_init() noexcept {
  pid.emplace(embedded::flexible_link_pid<float>(), float(embedded::kFlexibleLinkSampleTime));
}
float modified_pid_step(float theta, float setpoint) noexcept {
  return pid->step(Vector<float, 1>::Constant(theta), Vector<float, 1>::Constant(setpoint))(0);
}
std::uint32_t modified_pid_fault_count() noexcept { return pid->faults().count; }
}  // namespace rtmanip::mcu
