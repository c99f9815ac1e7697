// Cortex-M4 object: the armature-driven 3-link arm of seed 001, RK4 (float), starting at rest
// at q_i with the holding current. Simulation only.
#include "mcu_units.hpp"
#include "paper_data.hpp"
#include "rtmanip/core/integrators.hpp"

namespace rtmanip::mcu {
namespace {
using Arm = ArmatureArm<float>;
struct Sim {
  Arm plant;
  Arm::State x;
  float t;
};
constinit StaticSlot<Sim> sim;
}  // namespace

void armature_arm_init() noexcept {
  const Arm arm(embedded::armature_arm_params<float>());
  sim.emplace(arm, arm.holding_state(embedded::armature_arm_trajectory<float>().q_initial), 0.0f);
}
Vector<float, 12> armature_arm_output() noexcept { return sim->plant.output(sim->t, sim->x); }
void armature_arm_advance(const Vector<float, 3>& u, float h, int substeps) noexcept {
  advance<Rk4>(sim->plant, sim->t, sim->x, u, h, substeps);
  sim->t += h;
}
}  // namespace rtmanip::mcu
