// Controller entries `pd` and `pid`: per-joint PD/PID on the joint state
// (include/rtmanip/control/pid.hpp) with vector gains (a number broadcasts to every joint),
// optional gravity compensation where the model offers a gravity torque (with the model's
// joint friction at the measured rate where it offers one, friction_compensation), a
// constant feed-forward, command limits u_max and (pid) anti-windup.
#include "entries/controllers/pid.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace pid_entry {

using N = Needs<Capability::joint_state>;

template <class P, class Ctl>
std::unique_ptr<Job> job(const RunSpec& spec, const P& plant, Ctl ctl) {
  return make_job([spec, plant, ctl](io::OutputSet& out) mutable {
    return run_closed_loop(spec, plant, ctl, JointState{}, ValueAndRate<P::kInputs>{}, out);
  });
}

std::unique_ptr<Job> prepare_job(const RunSpec& spec, bool integral) {
  return visit_plant<N>(spec, [&](const auto& plant) -> std::unique_ptr<Job> {
    return with_joint_pid(spec, plant, integral, false, [&](auto ctl) {
      ctl.set_sample_checks(read_sample_checks(spec.scenario.controller));
      return job(spec, plant, ctl);
    });
  });
}

RTMANIP_REGISTER(controller,
                 ControllerEntry{"pd",
                                 "per-joint PD: u = Kp e + Kd (q_d' - q') + u_ff "
                                 "[+ g(q) + tau_f(q')]",
                                 N::list(), [](const RunSpec& s) { return prepare_job(s, false); },
                                 R"yaml(controller: {type: pd, kp: 5.0, kd: 0.5}
)yaml"});
RTMANIP_REGISTER(controller,
                 ControllerEntry{"pid",
                                 "per-joint PID with anti-windup: PD + Ki int e "
                                 "[+ g(q) + tau_f(q')]",
                                 N::list(), [](const RunSpec& s) { return prepare_job(s, true); },
                                 R"yaml(controller: {type: pid, kp: 5.0, ki: 1.0, kd: 0.5}
)yaml"});

}  // namespace pid_entry

}  // namespace rtmanip::cli
