// Controller entry `elastic_joint_pd`: Tomei's PD on the motors with gravity compensation
// at the set-point (include/rtmanip/control/elastic_joint_pd.hpp),
// u = Kp (theta_d - theta) - Kd theta' + g(q_d), theta_d = q_d + K^-1 g(q_d), on any model
// with elastic joints. It reads the motors [theta, theta'] and regulates the links to the
// reference's value q_d (a set-point law: a moving reference is followed sample by sample,
// without feed-forward). Gains per joint (a number broadcasts): kp (N m/rad) and kd
// (N m s/rad), both > 0; u_max limits the command (0: none).
#include "entries/controllers/common.hpp"
#include "rtmanip/control/elastic_joint_pd.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace elastic_joint_pd_entry {

using N = Needs<Capability::elastic_joints>;

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(plant)>;
    constexpr int NJ = P::kInputs;
    ElasticJointPdGains<double, NJ> g;
    g.kp = per_joint<NJ>(c, "kp", 0.0);
    g.kd = per_joint<NJ>(c, "kd", 0.0);
    g.u_max = per_joint<NJ>(c, "u_max", 0.0);
    if (const Validation v = g.validate(); !v.ok) c.fail(v.key, v.message);
    ElasticJointPd<double, NJ, P> ctl(g, spec.loop.sample_time, plant);
    ctl.set_sample_checks(read_sample_checks(c));
    return make_job([spec, plant, ctl](io::OutputSet& out) mutable {
      return run_closed_loop(spec, plant, ctl, MotorState{}, ValueOf<NJ>{}, out);
    });
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample = R"yaml(controller: {type: elastic_joint_pd, kp: 60.0, kd: 8.0}
)yaml";

RTMANIP_REGISTER(controller, ControllerEntry{"elastic_joint_pd",
                                             "PD on the motors of elastic joints with gravity "
                                             "compensation at the set-point (Tomei): "
                                             "u = Kp (theta_d - theta) - Kd theta' + g(q_d)",
                                             N::list(), prepare_job, kExample});

}  // namespace elastic_joint_pd_entry

}  // namespace rtmanip::cli
