// Controller entry `operational_space`: Khatib's operational-space control of the task
// frame, F = Lambda (a_d + K_d e' + K_p e - J' q'), tau = J^T F + C q' + g + N^T tau_0, with a
// null-space posture PD through the dynamically consistent projector and a damped task
// inertia near singularities (include/rtmanip/control/operational_space.hpp). Needs
// task_space and task_acceleration. The target is the scenario's Cartesian reference, or its
// joint reference through the forward kinematics (task_reference.hpp). Keys: kp, kd (6 per
// task axis, a number broadcasts), the null-space stiffness, damping and posture (per joint;
// the posture defaults to the initial q), singular_threshold, u_max.
#include "entries/controllers/task_reference.hpp"
#include "rtmanip/control/operational_space.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace operational_space_entry {

using N = Needs<Capability::task_space, Capability::task_acceleration>;

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& model_plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(model_plant)>;
    constexpr int NJ = P::kInputs;
    const P plant = with_named_task_frame(spec, model_plant);
    OperationalSpaceGains<double, NJ> g;
    g.kp = per_task_axis(c, "kp");
    g.kd = per_task_axis(c, "kd");
    read_posture<NJ>(c, initial_joints(spec, plant), g);
    g.singular_threshold = c.positive("singular_threshold", 0.01);
    g.u_max = per_joint<NJ>(c, "u_max", 0.0);
    if (const Validation v = g.validate(); !v.ok) c.fail(v.key, v.message);
    OperationalSpace<double, NJ, P> ctl(g, spec.loop.sample_time, plant);
    ctl.set_sample_checks(read_sample_checks(c));
    return task_space_job(spec, model_plant, plant, ctl, [](const CartesianSample<double>& s) {
      return operational_space_reference(s);
    });
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample = R"yaml(controller: {type: operational_space, kp: 400.0, kd: 40.0}
)yaml";

RTMANIP_REGISTER(controller,
                 ControllerEntry{"operational_space",
                                 "operational-space control (Khatib) of the task frame with a "
                                 "null-space posture: u = J^T Lambda (a_d + Kd e' + Kp e - J' q') "
                                 "+ C q' + g + N^T tau_0",
                                 N::list(), prepare_job, kExample});

}  // namespace operational_space_entry

}  // namespace rtmanip::cli
