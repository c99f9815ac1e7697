// Controller entry `modified_pid`: the modified PID of seed 000 (eqs. 17-22,
// include/rtmanip/control/modified_pid.hpp), one per joint (core/adapters.hpp PerJoint),
// each parameter a number (every joint) or a list (one per joint).
#include <array>

#include "entries/controllers/common.hpp"
#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/core/adapters.hpp"

namespace rtmanip::cli {

/// The controller: block as one ModifiedPidParams per joint (shared with the experiments).
std::vector<ModifiedPidParams<double>> read_modified_pid(const io::Params& c, std::size_t joints) {
  const auto kp = read_per_joint(c, "kp", joints);
  const auto ki = read_per_joint(c, "ki", joints, 0.0);
  const auto kd = read_per_joint(c, "kd", joints, 0.0);
  const auto b = read_per_joint(c, "b", joints, 1.0);
  const auto n = read_per_joint(c, "n", joints, 10.0);
  const auto u_min = read_per_joint(c, "u_min", joints, -std::numeric_limits<double>::infinity());
  const auto u_max = read_per_joint(c, "u_max", joints, std::numeric_limits<double>::infinity());
  const auto tt = read_per_joint(c, "tracking_time", joints, 0.0);
  const auto u0 = read_per_joint(c, "initial_output", joints, 0.0);
  const bool backward = c.choice("derivative", {"tustin", "backward"}, "tustin") == "backward";
  const std::string aw =
      c.choice("anti_windup", {"none", "conditional", "back_calculation"}, "none");
  const bool bumpless = c.boolean("bumpless", false);
  std::vector<ModifiedPidParams<double>> out(joints);
  for (std::size_t j = 0; j < joints; ++j) {
    ModifiedPidParams<double>& g = out[j];
    g.kp = kp[j];
    g.ki = ki[j];
    g.kd = kd[j];
    g.b = b[j];
    g.n = n[j];
    g.derivative = backward ? PidDerivative::backward : PidDerivative::tustin;
    g.u_min = u_min[j];
    g.u_max = u_max[j];
    g.anti_windup = aw == "conditional"        ? AntiWindup::conditional
                    : aw == "back_calculation" ? AntiWindup::back_calculation
                                               : AntiWindup::none;
    g.tracking_time = tt[j];
    g.bumpless = bumpless;
    g.initial_output = u0[j];
    if (const Validation v = g.validate(); !v.ok) c.fail(v.key, v.message);
  }
  return out;
}

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace modified_pid_entry {

using N = Needs<Capability::joint_state>;

template <int NJ, std::size_t... I>
PerJoint<ModifiedPid<double>, NJ> make_per_joint(const std::vector<ModifiedPidParams<double>>& g,
                                                 double h, std::index_sequence<I...>) {
  return PerJoint<ModifiedPid<double>, NJ>(
      std::array<ModifiedPid<double>, NJ>{ModifiedPid<double>(g[I], h)...});
}

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& plant) {
    using P = std::decay_t<decltype(plant)>;
    constexpr int NJ = P::kInputs;
    const auto params = read_modified_pid(c, NJ);
    auto ctl = make_per_joint<NJ>(params, spec.loop.sample_time, std::make_index_sequence<NJ>{});
    const SampleChecks<double> checks = read_sample_checks(c);
    for (int j = 0; j < NJ; ++j) ctl.joint(j).set_sample_checks(checks);
    return make_job([spec, plant, ctl](io::OutputSet& out) mutable {
      return run_closed_loop(spec, plant, ctl, JointState{}, ValueOf<NJ>{}, out);
    });
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample =
    R"yaml(controller: {type: modified_pid, kp: 1.0, ki: 0.5, kd: 0.2, b: 0.5, n: 10}
)yaml";

RTMANIP_REGISTER(
    controller,
    ControllerEntry{
        "modified_pid",
        "the modified PID of seed 000 (setpoint weight b, filtered derivative on y), per joint",
        N::list(), prepare_job, kExample});

}  // namespace modified_pid_entry

}  // namespace rtmanip::cli
