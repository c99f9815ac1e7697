// Cortex-M4 object: the bilateral PD of seed 002 with simulation 2's gains (float).
#include "mcu_units.hpp"
#include "paper_data.hpp"

namespace rtmanip::mcu {
namespace {
constinit StaticSlot<BilateralPd<float>> pd;
}  // namespace

void bilateral_pd_init() noexcept {
  pd.emplace(embedded::master_slave_gains<float>(), float(embedded::kMasterSlaveSampleTime));
}
Vector<float, 2> bilateral_pd_step(const Vector<float, 4>& y) noexcept {
  return pd->step(y, BilateralPd<float>::Reference());
}
std::uint32_t bilateral_pd_fault_count() noexcept { return pd->faults().count; }
}  // namespace rtmanip::mcu
