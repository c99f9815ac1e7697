// Cortex-M4 object: the PD of control/pd.hpp (float, one axis) at a set-point [q_d, 0].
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
  return pd->step(Vector<float, 2>(q, q_dot), Vector<float, 2>(setpoint, 0.0f))(0);  // [q_d, 0]
}
}  // namespace rtmanip::mcu
