// Model entry `dh_arm`: a serial arm from standard DH rows (include/rtmanip/models/dh_arm.hpp),
// the three-link arm of seed 003 (Table 2 as read in docs/papers/seed-003-near-min-time.md).
#include "runner/registry.hpp"
#include "runner/run.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {

DhArmParams<3, double> read_dh_arm_params(const io::Params& m) {
  DhArmParams<3, double> p;
  const auto g = m.numbers("gravity_m_s2", {0.0, 0.0, -9.80665}, 3);
  p.gravity = Vector3<double>(g[0], g[1], g[2]);
  const std::string about = m.choice("gyration_about", {"link_origin", "com"}, "link_origin");
  const auto links = m.list("links");
  if (links.size() != 3) m.fail("links", "the DH arm has exactly 3 links");
  for (std::size_t i = 0; i < 3; ++i) {
    const io::Params& l = links[i];
    auto& out = p.links[i];
    out.a = l.number("a_m");
    out.alpha = l.number("alpha_deg") * kRadPerDeg;
    out.d = l.number("d_m", 0.0);
    out.theta_offset = l.number("theta_offset_deg", 0.0) * kRadPerDeg;
    out.mass = l.positive("mass_kg");
    out.com = read_vector<3>(l, "com_m");
    const auto k2 = l.numbers("gyration_radius_sq_m2", 3);
    for (double v : k2)
      if (v < 0.0) l.fail("gyration_radius_sq_m2", "squared radii must be >= 0");
    const Matrix3<double> I = (out.mass * Vector3<double>(k2[0], k2[1], k2[2])).asDiagonal();
    out.inertia_com =
        about == "com" ? I : DhLink<double>::inertia_origin_to_com(I, out.mass, out.com);
  }
  if (const Validation v = p.validate(); !v.ok) m.fail(v.key, v.message);
  return p;
}

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace dh_arm_entry {

PreparedModel prepare_model(const io::Scenario& sc, const Options&) {
  const io::Params& m = sc.model;
  const DhArm<3, double> arm(read_dh_arm_params(m));
  // Both read before the state is assembled: a bad value throws from the reader, never
  // from inside an Eigen comma initializer (whose destructor would then assert).
  const Vector<double, 3> q0 =
      read_vector<3>(m, "initial_q_deg", Vector<double, 3>::Zero(), kRadPerDeg);
  const Vector<double, 3> qd0 =
      read_vector<3>(m, "initial_qdot_deg_s", Vector<double, 3>::Zero(), kRadPerDeg);
  Vector<double, 6> x0;
  x0 << q0, qd0;
  PreparedModel out;
  out.type = "dh_arm";
  out.display = "dh_arm";
  out.plant = arm;
  out.x0 = x0;
  out.state_columns = {"q1_rad",        "q2_rad",        "q3_rad",
                       "qd1_rad_per_s", "qd2_rad_per_s", "qd3_rad_per_s"};
  out.joint_names = {"q1", "q2", "q3"};
  out.joint_units = {"rad", "rad", "rad"};
  out.input_columns = {"U1_Nm", "U2_Nm", "U3_Nm"};
  return out;
}

/// The model in a minimal scenario (the pairing test runs it with every controller).
const char* const kExample = R"yaml(model:
  type: dh_arm
  links:
    - {a_m: 0.1568, alpha_deg: 90, mass_kg: 13.1339, com_m: [-0.0493, 0, 0],
       gyration_radius_sq_m2: [5.6064e-3, 8.9196e-3, 13.2387e-3]}
    - {a_m: 0.4443, alpha_deg: 0, mass_kg: 10.3320, com_m: [-0.1618, 0, 0],
       gyration_radius_sq_m2: [3.9290e-3, 47.8064e-3, 45.4838e-3]}
    - {a_m: 0.0, alpha_deg: 90, mass_kg: 6.4443, com_m: [0, 0, 0.2718],
       gyration_radius_sq_m2: [82.0644e-3, 81.9353e-3, 1.4000e-3]}
  initial_q_deg: [-7.7, -24.8, 73.55]
reference: {type: constant, value: [0.0, 0.0, 1.5707963267948966]}
)yaml";

RTMANIP_REGISTER(model, ModelEntry{{"dh_arm",
                                    "three-link arm from standard DH rows (seed 003)",
                                    3,
                                    {"joint torques U1..U3 (N m)"},
                                    {"q1, q2, q3 (rad)"},
                                    offered<DhArm<3, double>>()},
                                   prepare_model,
                                   kExample});

}  // namespace dh_arm_entry

}  // namespace rtmanip::cli

// The runner's per-plant parts (integrators, recorder), compiled here once.
RTMANIP_INSTANTIATE_RUN(rtmanip::DhArm<3, double>)
