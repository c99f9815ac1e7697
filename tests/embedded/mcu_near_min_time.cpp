// Cortex-M4 object: the near-minimum-time controller of seed 003, case A, built from the
// precomputed design of paper_data.hpp (no design step on the target; float).
#include "mcu_units.hpp"
#include "paper_data.hpp"

namespace rtmanip::mcu {
namespace {
constinit StaticSlot<NearMinTimeController<float, 3>> controller;
}  // namespace

void near_min_time_init() noexcept {
  controller.emplace(embedded::nmt_design<float>(), embedded::nmt_params<float>());
}
Vector<float, 3> near_min_time_step(const Vector<float, 6>& x) noexcept {
  return controller->step(x, controller->design().x_f);
}
std::uint32_t near_min_time_fault_count() noexcept { return controller->faults().count; }
}  // namespace rtmanip::mcu
