// Model entry `elastic_joint_arm`: the planar two-link arm with elastic joints of
// include/rtmanip/models/elastic_joint_arm.hpp (Spong's model). The tracked joints are the
// links; the motors are in the state and in the report (the largest spring deflection).
#include <algorithm>
#include <string>
#include <vector>

#include "rtmanip/models/elastic_joint_arm.hpp"
#include "runner/registry.hpp"
#include "runner/reports.hpp"
#include "runner/run.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace elastic_joint_arm_entry {

using Arm = ElasticJointArm<double>;

/// What every run on the arm adds: the largest deflection |theta_i - q_i| of each spring
/// (max_spring_deflection_rad) and the final motor angles (final_motor_rad).
struct Report {
  explicit Report(const RunSpec&) {}
  [[nodiscard]] std::vector<std::string> columns() const { return {}; }
  void sample(double, const Arm::State& x, const Arm::Input&, double*) {
    const Vector<double, 2> d = x.segment<2>(2) - x.segment<2>(0);
    deflection_ = deflection_.cwiseMax(d.cwiseAbs());
    motors_ = x.segment<2>(2);
  }
  void finish(const ModelOutcome&, nlohmann::json& m, std::ostream& text) {
    m["max_spring_deflection_rad"] = to_json(deflection_);
    m["final_motor_rad"] = to_json(motors_);
    text << "  max spring deflection (rad): " << deflection_.transpose() << "\n";
  }

 private:
  Vector<double, 2> deflection_ = Vector<double, 2>::Zero();
  Vector<double, 2> motors_ = Vector<double, 2>::Zero();
};

Vector<double, 2> pair(const io::Params& m, std::string_view key, double fallback) {
  const std::vector<double> v = read_per_joint(m, key, 2, fallback);
  return Vector<double, 2>(v[0], v[1]);
}

PreparedModel prepare_model(const io::Scenario& sc, const Options&) {
  const io::Params& m = sc.model;
  const ElasticJointArmParams<double> defaults;
  ElasticJointArmParams<double> p;
  p.mass = pair(m, "mass", defaults.mass(0));
  p.length = pair(m, "length", defaults.length(0));
  p.com = pair(m, "com", defaults.com(0));
  p.inertia = pair(m, "inertia", defaults.inertia(0));
  p.rotor_inertia = pair(m, "rotor_inertia", defaults.rotor_inertia(0));
  p.stiffness = pair(m, "stiffness", defaults.stiffness(0));
  p.motor_damping = pair(m, "motor_damping", defaults.motor_damping(0));
  p.g = m.number("g", defaults.g);
  if (const Validation v = p.validate(); !v.ok) m.fail(v.key, v.message);
  const Arm arm(p);
  const Vector<double, 2> q0 = pair(m, "initial_q", 0.0);
  const Vector<double, 2> qd0 = pair(m, "initial_qdot", 0.0);
  // hold: the springs carry the links' weight, theta = q + K^-1 g(q) (the arm's equilibrium
  // at q0); equal: theta = q.
  const bool hold = m.choice("initial_motors", {"hold", "equal"}, "hold") == "hold";
  Arm::State x0 = Arm::State::Zero();
  x0.segment<2>(0) = q0;
  x0.segment<2>(2) = hold ? Vector<double, 2>(arm.equilibrium(q0).x.segment<2>(2)) : q0;
  x0.segment<2>(4) = qd0;
  x0.segment<2>(6) = qd0;
  PreparedModel out;
  out.type = "elastic_joint_arm";
  out.display = "elastic_joint_arm";
  out.plant = arm;
  out.report = model_report<Arm, Report>();
  out.x0 = x0;
  out.state_columns = {"q1_rad",       "q2_rad",       "theta1_rad",       "theta2_rad",
                       "q1_dot_rad_s", "q2_dot_rad_s", "theta1_dot_rad_s", "theta2_dot_rad_s"};
  out.joint_names = {"q1", "q2"};
  out.joint_units = {"rad", "rad"};
  out.input_columns = {"u1_Nm", "u2_Nm"};
  return out;
}

/// The model in a minimal scenario (the pairing test runs it with every controller).
const char* const kExample =
    R"yaml(model: {type: elastic_joint_arm, stiffness: [150, 60], rotor_inertia: [0.35, 0.12],
        motor_damping: 0.2, initial_q: [0.1, -0.2]}
reference: {type: cycloid, to: [0.3, 0.1], duration_s: 0.1}
)yaml";

RTMANIP_REGISTER(model, ModelEntry{{"elastic_joint_arm",
                                    "planar two-link arm with elastic joints (Spong)",
                                    4,
                                    {"motor torques (N m)"},
                                    {"q1, q2: link angles (rad)"},
                                    offered<Arm>()},
                                   prepare_model,
                                   kExample});

}  // namespace elastic_joint_arm_entry

}  // namespace rtmanip::cli

// The runner's per-plant parts (integrators, recorder), compiled here once.
RTMANIP_INSTANTIATE_RUN(rtmanip::ElasticJointArm<double>)
