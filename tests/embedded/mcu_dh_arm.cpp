// Cortex-M4 object: the Kahn-Roth 3-link DH arm of seed 003 (Newton-Euler dynamics), RK4
// (float), from case A's X_0. Simulation only.
#include "mcu_units.hpp"
#include "paper_data.hpp"
#include "rtmanip/core/integrators.hpp"

namespace rtmanip::mcu {
namespace {
using Arm = DhArm<3, float>;
struct Sim {
  Arm plant;
  Arm::State x;
  float t;
};
constinit StaticSlot<Sim> sim;
}  // namespace

void dh_arm_init() noexcept {
  sim.emplace(Arm(paper_three_link_params<float>()), embedded::nmt_initial_state<float>(), 0.0f);
}
Vector<float, 6> dh_arm_state() noexcept { return sim->x; }
void dh_arm_advance(const Vector<float, 3>& u, float h, int substeps) noexcept {
  advance<Rk4>(sim->plant, sim->t, sim->x, u, h, substeps);
  sim->t += h;
}
}  // namespace rtmanip::mcu
