// Cortex-M4 object: the flexible link of seed 000 with two assumed modes (modal data as
// literals), advanced with RK4 (float). Simulation only: a real loop reads the encoder.
#include "mcu_units.hpp"
#include "paper_data.hpp"
#include "rtmanip/core/integrators.hpp"

namespace rtmanip::mcu {
namespace {
using Link = FlexibleLink<2, float>;
struct Sim {
  Link plant;
  Link::State x;
  float t;
};
constinit StaticSlot<Sim> sim;
}  // namespace

void flexible_link_init() noexcept {
  sim.emplace(
      Link(embedded::flexible_link_params<float>(), embedded::flexible_link_modal_data<float>()),
      Link::State::Zero(), 0.0f);
}
float flexible_link_theta() noexcept { return sim->plant.output(sim->t, sim->x)(0); }
void flexible_link_advance(float torque, float h) noexcept {
  advance<Rk4>(sim->plant, sim->t, sim->x, Link::Input::Constant(torque), h, 1);
  sim->t += h;
}
}  // namespace rtmanip::mcu
