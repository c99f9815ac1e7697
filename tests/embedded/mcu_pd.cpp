// Cortex-M4 object: the plain PD of control/pd.hpp (float, one axis).
#include "mcu_units.hpp"
#include "rtmanip/control/pd.hpp"

namespace rtmanip::mcu {
namespace {
constinit StaticSlot<PdController<float, 1>> pd;
}  // namespace

void pd_init() noexcept {
  PdGains<float, 1> g;
  g.kp << 40.0f;
  g.kd << 3.0f;
  pd.emplace(g, 1e-3f);
}
float pd_step(float q, float q_dot, float setpoint) noexcept {
  return pd->step(Vector<float, 2>(q, q_dot), Vector<float, 1>::Constant(setpoint))(0);
}
}  // namespace rtmanip::mcu
