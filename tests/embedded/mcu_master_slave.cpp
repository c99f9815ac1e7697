// Cortex-M4 object: the tendon-driven master-slave pair of seed 002 (simulation 2), RK4
// (float). Simulation only.
#include "mcu_units.hpp"
#include "paper_data.hpp"
#include "rtmanip/core/integrators.hpp"

namespace rtmanip::mcu {
namespace {
using Pair = TendonMasterSlave<float>;
struct Sim {
  Pair plant;
  Pair::State x;
  float t;
};
constinit StaticSlot<Sim> sim;
}  // namespace

void master_slave_init() noexcept {
  Pair::State x0 = Pair::State::Zero();
  x0(Pair::kTheta1) = float(embedded::kMasterSlaveTheta1Deg * embedded::kDegToRad);
  sim.emplace(Pair(embedded::master_slave_params<float>()), x0, 0.0f);
}
Vector<float, 4> master_slave_output() noexcept { return sim->plant.output(sim->t, sim->x); }
void master_slave_advance(const Vector<float, 2>& u, float h, int substeps) noexcept {
  advance<Rk4>(sim->plant, sim->t, sim->x, u, h, substeps);
  sim->t += h;
}
}  // namespace rtmanip::mcu
