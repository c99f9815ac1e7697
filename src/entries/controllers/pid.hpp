#pragma once
// The joint PD/PID of the entries `pd` and `pid` (pid.cpp, include/rtmanip/control/pid.hpp),
// also the servo of the laws that command joint positions (resolved_rate.cpp): its gain keys
// and its gravity and friction compensation.
//   kp, kd, feedforward, u_max (per joint; a number broadcasts), and with integral action
//   ki, anti_windup (none | conditional | back_calculation), tracking_time;
//   gravity_compensation (where the model offers a gravity torque) and
//   friction_compensation (with it, where the model has joint friction).
#include <memory>
#include <string>

#include "entries/controllers/common.hpp"
#include "rtmanip/control/pid.hpp"

namespace rtmanip::cli {

template <int NJ>
PidGains<double, NJ> read_pid_gains(const io::Params& c, bool integral) {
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

/// The joint PID of the controller block's keys on `plant`, with gravity compensation where
/// gravity_compensation (default `gravity_default`) asks for it, handed to `use(pid)`; the
/// sample checks are the caller's.
template <class P, class Use>
std::unique_ptr<Job> with_joint_pid(const RunSpec& spec, const P& plant, bool integral,
                                    bool gravity_default, Use&& use) {
  const io::Params& c = spec.scenario.controller;
  constexpr int NJ = P::kInputs;
  const PidGains<double, NJ> gains = read_pid_gains<NJ>(c, integral);
  const double h = spec.loop.sample_time;
  if (!c.boolean("gravity_compensation", gravity_default)) {
    if (c.boolean("friction_compensation", false))
      c.fail("friction_compensation",
             "is part of the model-based term: needs gravity_compensation: true");
    return use(JointPid<double, NJ>(gains, h));
  }
  if constexpr (GravityPlant<P>) {
    const bool friction = read_friction_compensation(spec, plant);
    return use(JointPid<double, NJ, GravityCompensation<P>>(
        gains, h, GravityCompensation<P>{plant, friction}));
  } else {
    c.fail("gravity_compensation",
           spec.scenario.controller_type + " with gravity_compensation needs " +
               phrase(Capability::gravity) + "; " + spec.model().type + " has none");
  }
}

}  // namespace rtmanip::cli
