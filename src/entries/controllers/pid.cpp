// Controller entries `pd` and `pid`: per-joint PD/PID on the joint state
// (include/rtmanip/control/pid.hpp) with vector gains (a number broadcasts to every joint),
// optional gravity compensation where the model offers a gravity torque (with the model's
// joint friction at the measured rate where it offers one, friction_compensation), a
// constant feed-forward, command limits u_max and (pid) anti-windup.
#include "entries/controllers/common.hpp"
#include "rtmanip/control/pid.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace pid_entry {

using N = Needs<Capability::joint_state>;

template <int NJ>
PidGains<double, NJ> read_gains(const io::Params& c, bool integral) {
  PidGains<double, NJ> g;
  g.kp = per_joint<NJ>(c, "kp", 0.0);
  g.kd = per_joint<NJ>(c, "kd", 0.0);
  g.feedforward = per_joint<NJ>(c, "feedforward", 0.0);
  g.u_max = per_joint<NJ>(c, "u_max", 0.0);
  if (integral) {
    g.ki = per_joint<NJ>(c, "ki", 0.0);
    const std::string aw =
        c.choice("anti_windup", {"none", "conditional", "back_calculation"}, "conditional");
    g.anti_windup = aw == "none"          ? PidAntiWindup::none
                    : aw == "conditional" ? PidAntiWindup::conditional
                                          : PidAntiWindup::back_calculation;
    g.tracking_time = per_joint<NJ>(c, "tracking_time", 1.0);
  } else {
    g.anti_windup = PidAntiWindup::none;
  }
  if (const Validation v = g.validate(); !v.ok) c.fail(v.key, v.message);
  return g;
}

template <class P, class Ctl>
std::unique_ptr<Job> job(const RunSpec& spec, const P& plant, Ctl ctl) {
  return make_job([spec, plant, ctl](io::OutputSet& out) mutable {
    return run_closed_loop(spec, plant, ctl, JointState{}, ValueAndRate<P::kInputs>{}, out);
  });
}

std::unique_ptr<Job> prepare_job(const RunSpec& spec, bool integral) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(plant)>;
    constexpr int NJ = P::kInputs;
    const PidGains<double, NJ> gains = read_gains<NJ>(c, integral);
    const bool gravity = c.boolean("gravity_compensation", false);
    const SampleChecks<double> checks = read_sample_checks(c);
    const double h = spec.loop.sample_time;
    if (!gravity) {
      if (c.boolean("friction_compensation", false))
        c.fail("friction_compensation",
               "is part of the model-based term: needs gravity_compensation: true");
      JointPid<double, NJ> ctl(gains, h);
      ctl.set_sample_checks(checks);
      return job(spec, plant, ctl);
    }
    if constexpr (GravityPlant<P>) {
      const bool friction = read_friction_compensation(spec, plant);
      JointPid<double, NJ, GravityCompensation<P>> ctl(gains, h,
                                                       GravityCompensation<P>{plant, friction});
      ctl.set_sample_checks(checks);
      return job(spec, plant, ctl);
    } else {
      c.fail("gravity_compensation",
             spec.scenario.controller_type + " with gravity_compensation needs " +
                 phrase(Capability::gravity) + "; " + spec.model().type + " has none");
    }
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
