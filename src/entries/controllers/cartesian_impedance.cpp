// Controller entry `cartesian_impedance`: the task frame pulled to its target by a spring
// and damper, tau = J^T (K e + D e') + N^T tau_0 + g(q) [+ C q'], with a null-space posture
// PD through the dynamically consistent projector
// (include/rtmanip/control/cartesian_impedance.hpp). Needs task_space. The target is the
// scenario's Cartesian reference, or its joint reference through the forward kinematics
// (task_reference.hpp). Keys: stiffness (6: N/m, N m/rad), damping (6; all 0: modal
// critical damping from damping_ratio and the task inertia), the null-space stiffness,
// damping and posture (per joint; the posture defaults to the initial q), coriolis, u_max.
#include "entries/controllers/task_reference.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace cartesian_impedance_entry {

using N = Needs<Capability::task_space>;

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& model_plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(model_plant)>;
    constexpr int NJ = P::kInputs;
    const P plant = with_named_task_frame(spec, model_plant);
    CartesianImpedanceGains<double, NJ> g;
    read_impedance_gains<NJ>(c, initial_joints(spec, plant), g);
    if (const Validation v = g.validate(); !v.ok) c.fail(v.key, v.message);
    CartesianImpedance<double, NJ, P> ctl(g, spec.loop.sample_time, plant);
    ctl.set_sample_checks(read_sample_checks(c));
    return task_space_job(spec, model_plant, plant, ctl, [](const CartesianSample<double>& s) {
      return cartesian_impedance_reference(s);
    });
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample =
    R"yaml(controller: {type: cartesian_impedance, stiffness: [400, 400, 400, 20, 20, 20]}
)yaml";

RTMANIP_REGISTER(controller,
                 ControllerEntry{"cartesian_impedance",
                                 "Cartesian impedance of the task frame with a null-space posture: "
                                 "u = J^T (K e + D e') + N^T tau_0 + g [+ C q']",
                                 N::list(), prepare_job, kExample});

}  // namespace cartesian_impedance_entry

}  // namespace rtmanip::cli
