// Controller entry `resolved_rate`: resolved-rate control (differential inverse kinematics)
// of the task frame for a position-controlled robot, in series with its joint servo
// (include/rtmanip/control/resolved_rate.hpp, control/cascade.hpp): the law commands
// [q_c; q_c'] from the Cartesian error, q_c' = A^+ (G(-e) [v_d; w_d] + K e) + the null-space
// posture, and the joint PD/PID of `pid` (pid.hpp: kp, kd, ki, ...; gravity compensation on
// by default) tracks it. Needs task_space. The target is the scenario's Cartesian
// reference, or its joint reference through the forward kinematics (task_reference.hpp).
// Keys: gain (6 per task axis, 1/s; required), dls_damping (lambda, default 0.01),
// nullspace_gain (per joint, 1/s) and posture (per joint, default the initial q),
// velocity_limit (per joint, rad/s; default the model's velocity limits where it has them),
// and the servo's keys.
#include "entries/controllers/pid.hpp"
#include "entries/controllers/task_reference.hpp"
#include "rtmanip/control/cascade.hpp"
#include "rtmanip/control/resolved_rate.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace resolved_rate_entry {

using N = Needs<Capability::task_space>;

/// The model's joint velocity limits where it declares finite ones (else 0: none).
template <class P>
Vector<double, P::kInputs> model_velocity_limit(const P& plant) {
  Vector<double, P::kInputs> v = Vector<double, P::kInputs>::Zero();
  if constexpr (requires { plant.velocity_limit(); })
    for (int j = 0; j < P::kInputs; ++j)
      if (std::isfinite(plant.velocity_limit()(j)) && plant.velocity_limit()(j) > 0.0)
        v(j) = plant.velocity_limit()(j);
  return v;
}

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& model_plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(model_plant)>;
    constexpr int NJ = P::kInputs;
    const P plant = with_named_task_frame(spec, model_plant);
    ResolvedRateGains<double, NJ> g;
    if (!c.has("gain")) c.fail("gain", "is required: the task-space gain K per axis (1/s)");
    g.gain = per_task_axis(c, "gain");
    g.dls_damping = c.number("dls_damping", g.dls_damping);
    g.nullspace_gain = per_joint<NJ>(c, "nullspace_gain", 0.0);
    g.posture = c.has("posture") ? per_joint<NJ>(c, "posture", 0.0) : initial_joints(spec, plant);
    g.velocity_limit = c.has("velocity_limit") ? per_joint<NJ>(c, "velocity_limit", 0.0)
                                               : model_velocity_limit(plant);
    if (const Validation v = g.validate(spec.loop.sample_time); !v.ok) c.fail(v.key, v.message);
    const ResolvedRate<double, NJ, P> law(g, spec.loop.sample_time, plant);
    return with_joint_pid(spec, plant, true, true, [&](auto servo) {
      Cascade ctl(law, servo);
      ctl.set_sample_checks(read_sample_checks(c));
      return task_space_job(spec, model_plant, plant, ctl, [](const CartesianSample<double>& s) {
        return cartesian_impedance_reference(s);
      });
    });
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample =
    R"yaml(controller: {type: resolved_rate, gain: 10.0, kp: 100.0, kd: 20.0}
)yaml";

RTMANIP_REGISTER(controller,
                 ControllerEntry{"resolved_rate",
                                 "resolved-rate control for a position-controlled arm: "
                                 "q_c' = J^+ (x_d' + K e) feeding the joint PD/PID [+ g(q)]",
                                 N::list(), prepare_job, kExample});

}  // namespace resolved_rate_entry

}  // namespace rtmanip::cli
