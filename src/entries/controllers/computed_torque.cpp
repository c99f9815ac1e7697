// Controller entry `computed_torque`: inverse-dynamics PD on the reference trajectory
// (include/rtmanip/control/computed_torque.hpp), u = M(q) (q_d'' + Kd e' + Kp e) + b(q, q'),
// with the model's own mass matrix and bias torque, on any model that offers them, plus its
// joint friction where it offers one (friction_compensation, default on when the model has
// friction). Gains per joint (a number broadcasts): kp (1/s^2), kd (1/s); u_max limits the
// command (0: none). model: {urdf, armature}: the controller's model is another URDF's (an
// identified or a wrong one) on the plant's joints (common.hpp).
#include "entries/controllers/common.hpp"
#include "rtmanip/control/computed_torque.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace computed_torque_entry {

using N = Needs<Capability::inverse_dynamics>;

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(plant)>;
    constexpr int NJ = P::kInputs;
    ComputedTorqueGains<double, NJ> g;
    g.kp = per_joint<NJ>(c, "kp", 0.0);
    g.kd = per_joint<NJ>(c, "kd", 0.0);
    g.u_max = per_joint<NJ>(c, "u_max", 0.0);
    const P estimate = read_controller_model(spec, plant);
    g.friction_compensation = read_friction_compensation(spec, estimate);
    if (const Validation v = g.validate(); !v.ok) c.fail(v.key, v.message);
    ComputedTorqueController<double, NJ, P> ctl(g, spec.loop.sample_time, estimate);
    ctl.set_sample_checks(read_sample_checks(c));
    return make_job([spec, plant, ctl](io::OutputSet& out) mutable {
      return run_closed_loop(spec, plant, ctl, JointState{}, ValueRateAcceleration<NJ>{}, out);
    });
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample = R"yaml(controller: {type: computed_torque, kp: 100.0, kd: 20.0}
)yaml";

RTMANIP_REGISTER(controller, ControllerEntry{"computed_torque",
                                             "computed torque (inverse-dynamics PD): "
                                             "u = M(q)(q_d'' + Kd e' + Kp e) + C q' + g [+ tau_f]",
                                             N::list(), prepare_job, kExample});

}  // namespace computed_torque_entry

}  // namespace rtmanip::cli
