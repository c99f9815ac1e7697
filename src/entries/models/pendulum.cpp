// Model entry `pendulum`: the damped pendulum of include/rtmanip/models/pendulum.hpp.
#include "entries/models/pendulum.hpp"

#include "runner/registry.hpp"
#include "runner/run.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace pendulum_entry {

PreparedModel prepare_model(const io::Scenario& sc, const Options&) {
  const io::Params& m = sc.model;
  PendulumParams<double> p;
  p.mass = m.positive("mass");
  p.length = m.positive("length");
  p.damping = m.non_negative("damping", 0.0);
  p.g = m.number("g", 9.81);
  if (const Validation v = p.validate(); !v.ok) m.fail(v.key, v.message);
  PreparedModel out;
  out.type = "pendulum";
  out.display = "pendulum";
  out.plant = Pendulum<double>(p);
  out.report = model_report<Pendulum<double>, PendulumReport>();
  out.x0 = Eigen::Vector2d(m.number("theta0", 0.0), m.number("omega0", 0.0));
  out.state_columns = {"theta_rad", "omega_rad_per_s"};
  out.joint_names = {"theta"};
  out.joint_units = {"rad"};
  out.input_columns = {"torque_Nm"};
  return out;
}

/// The model in a minimal scenario (the pairing test runs it with every controller).
const char* const kExample =
    R"yaml(model: {type: pendulum, mass: 1.0, length: 0.5, damping: 0.05, theta0: 0.2}
reference: {type: constant, value: [0.5]}
)yaml";

RTMANIP_REGISTER(model, ModelEntry{{"pendulum",
                                    "damped pendulum, a point mass on a light rod",
                                    1,
                                    {"hinge torque (N m)"},
                                    {"theta (rad)"},
                                    offered<Pendulum<double>>()},
                                   prepare_model,
                                   kExample});

}  // namespace pendulum_entry

}  // namespace rtmanip::cli

// The runner's per-plant parts (integrators, recorder), compiled here once.
RTMANIP_INSTANTIATE_RUN(rtmanip::Pendulum<double>)
