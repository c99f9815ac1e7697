// Controller entry `none`: open loop, the command held at zero (or `command:` per input).
#include "entries/controllers/common.hpp"
#include "rtmanip/control/constant_command.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace none_entry {

using N = Needs<Capability::joint_state>;

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& plant) {
    using P = std::decay_t<decltype(plant)>;
    using Ctl = ConstantCommand<double, P::kInputs, P::kOutputs, 0>;
    typename Ctl::Command u = Ctl::Command::Zero();
    if (c.has("command")) u = per_joint<P::kInputs>(c, "command", 0.0);
    return make_job([spec, plant, u](io::OutputSet& out) {
      Ctl ctl(u);
      return run_closed_loop(spec, plant, ctl, PlantOutput{}, NoReference<P::kInputs>{}, out,
                             NoControllerReport{}, "none");
    });
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample = R"yaml(controller: {type: none}
)yaml";

RTMANIP_REGISTER(controller,
                 ControllerEntry{"none", "open loop: a constant command (0 by default)",
                                 Needs<Capability::joint_state>::list(), prepare_job, kExample});

}  // namespace none_entry

}  // namespace rtmanip::cli
