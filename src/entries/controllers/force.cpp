// Controller entry `force`: hybrid force/motion control of the task frame
// (include/rtmanip/control/hybrid_force_motion.hpp). Cartesian impedance in every direction
// until the tool presses with contact_force_n, then PI control of the force it applies along
// force_direction (the base's axes, or the task frame's with force_frame: tool), impedance
// in the others. It reads the joint state and a force-torque sensor at the task frame (the
// contact wrench on the links it carries, SerialArmPlant::sensed_wrench). Needs task_space
// and contact, and a model.contact whose planes can push along the direction. The motion
// target is the scenario's Cartesian reference (task_reference.hpp); the force reference is
// force_n. Keys: cartesian_impedance's (stiffness, damping, damping_ratio, the null-space
// keys, coriolis, u_max) and force_direction (3), force_frame (base | tool), force_n,
// force_kp, force_ki (1/s), force_damping_n_s_m (absent: the impedance damping along the
// direction), contact_force_n, force_ramp_s, integral_limit_n.
#include <cmath>
#include <limits>

#include "entries/controllers/task_reference.hpp"
#include "rtmanip/control/hybrid_force_motion.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace force_entry {

using N = Needs<Capability::task_space, Capability::contact>;

/// y = [q, q', the wrench of a force-torque sensor at the task frame of `sensor`].
template <class P>
struct SensedWrench {
  P sensor;  ///< the model's plant with the controller's task frame
  template <Plant Q>
  static constexpr int outputs = 2 * Q::kInputs + 6;
  [[nodiscard]] Vector<double, 2 * P::kInputs + 6> operator()(
      const P& plant, double, const typename P::State& x) const noexcept {
    Vector<double, 2 * P::kInputs + 6> y;
    y << plant.joint_state(x), sensor.sensed_wrench(x);
    return y;
  }
};

/// The task report and the force along the direction: the columns force_applied_n,
/// force_ref_n and force_control (1 once the law has switched); the metrics
/// force_control_at_s (the switch; -1: never), force_error_rms_n and max_force_error_n
/// (|f_r - f| over the samples in force control, f_r the ramped reference) and
/// final_force_error_n.
template <class P>
class ForceReport {
 public:
  ForceReport(const RunSpec& spec, TaskTarget<P> target)
      : task_(spec, std::move(target)), offset_(task_.columns().size()) {}

  [[nodiscard]] std::vector<std::string> columns() const {
    std::vector<std::string> c = task_.columns();
    for (const char* name : {"force_applied_n", "force_ref_n", "force_control"})
      c.emplace_back(name);
    return c;
  }
  template <class C, class X>
  void sample(const C& c, double t, const X& x, const Vector<double, P::kInputs>& q, double* cols) {
    task_.sample(c, t, x, q, cols);
    double* f = cols + offset_;  // after the task report's columns
    f[0] = c.applied_force();
    f[1] = c.force_reference();
    f[2] = c.in_force_control() ? 1.0 : 0.0;
    if (!c.in_force_control()) return;
    if (samples_ == 0) switched_at_ = t;
    const double e = c.force_reference() - c.applied_force();
    ++samples_;
    sum_squares_ += e * e;
    max_error_ = std::max(max_error_, std::abs(e));
    final_error_ = std::abs(e);
  }
  template <class C>
  void finish(const C& c, nlohmann::json& m, std::ostream& text) const {
    task_.finish(c, m, text);
    const double rms = samples_ > 0 ? std::sqrt(sum_squares_ / static_cast<double>(samples_))
                                    : std::numeric_limits<double>::quiet_NaN();
    m["force_control_at_s"] = switched_at_;
    m["force_error_rms_n"] = number(rms);
    m["max_force_error_n"] = max_error_;
    m["final_force_error_n"] = final_error_;
    text << "  force control: ";
    if (samples_ == 0) {
      text << "never engaged (the tool never pressed with contact_force_n)\n";
    } else {
      text << "from " << switched_at_ << " s, |f_r - f| rms " << rms << " N, max " << max_error_
           << " N, final " << final_error_ << " N\n";
    }
  }

 private:
  TaskReport<P> task_;
  std::size_t offset_;  ///< the task report's column count
  long samples_ = 0;
  double switched_at_ = -1.0, sum_squares_ = 0.0, max_error_ = 0.0, final_error_ = 0.0;
};

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& model_plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(model_plant)>;
    constexpr int NJ = P::kInputs;
    const P plant = with_named_task_frame(spec, model_plant);
    const Vector<double, NJ> q0 = initial_joints(spec, plant);
    HybridForceMotionGains<double, NJ> g;
    read_impedance_gains<NJ>(c, q0, g);
    const std::vector<double> n = c.numbers("force_direction", std::vector<double>{0, 0, -1}, 3);
    g.force_direction = Eigen::Vector3d(n[0], n[1], n[2]);
    g.force_in_tool_frame = c.choice("force_frame", {"base", "tool"}, "base") == "tool";
    const double f_d = c.number("force_n");
    if (!std::isfinite(f_d)) c.fail("force_n", "must be finite");
    g.force_kp = c.non_negative("force_kp", 0.0);
    g.force_ki = c.non_negative("force_ki", 0.0);
    g.force_damping =
        c.has("force_damping_n_s_m") ? c.non_negative("force_damping_n_s_m", 0.0) : -1.0;
    g.contact_force = c.positive("contact_force_n", 1.0);
    g.force_ramp_time = c.non_negative("force_ramp_s", 0.0);
    g.integral_limit = c.non_negative("integral_limit_n", 0.0);
    if (const Validation v = g.validate(); !v.ok) c.fail(v.key, v.message);

    // The environment must be able to push back along the direction (at the start, for a
    // direction in the tool's axes): some plane's normal within 60 degrees of -n.
    const auto& env = plant.contact();
    if (env.empty())
      c.fail("type",
             "force control needs a contact environment: give model.contact with a plane "
             "to press on");
    const Eigen::Vector3d n0 =
        g.force_in_tool_frame ? Eigen::Vector3d(plant.task_frame(q0).pose.R * g.force_direction)
                              : g.force_direction;
    double best = -1.0;
    for (int j = 0; j < env.plane_count; ++j)
      best = std::max(best, -n0.normalized().dot(env.planes[static_cast<std::size_t>(j)].normal));
    if (best < 0.5)
      c.fail("force_direction",
             "no contact plane can push back along it (every plane's normal is more than 60 "
             "degrees from the opposite direction): force control along it has nothing to "
             "press on");

    HybridForceMotion<double, NJ, P> ctl(g, spec.loop.sample_time, plant);
    ctl.set_sample_checks(read_sample_checks(c));
    return task_space_job<ForceReport>(
        spec, model_plant, plant, ctl,
        [f_d](const CartesianSample<double>& s) { return hybrid_force_motion_reference(s, f_d); },
        SensedWrench<P>{plant});
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample =
    R"yaml(controller: {type: force, stiffness: [400, 400, 400, 20, 20, 20], force_n: 5.0, force_ki: 10.0}
)yaml";

RTMANIP_REGISTER(controller,
                 ControllerEntry{
                     "force",
                     "hybrid force/motion control: Cartesian impedance until contact, "
                     "then PI force control along a direction, impedance in the others: "
                     "u = J^T F + N^T tau_0 + g",
                     N::list(), prepare_job, kExample});

}  // namespace force_entry

}  // namespace rtmanip::cli
