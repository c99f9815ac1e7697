// Model entry `armature_arm`: the 3-link arm with armature-controlled DC motors of seed 001,
// state [q, q', i], armature voltages in. Its parameters are the paper's
// (ArmatureArmParams, include/rtmanip/models/armature_arm.hpp); the plant is the general
// serial arm with drives built from them (seed001_plant, models/serial_arm_seeds.hpp), the
// same DrivenSerialArm<3> a three-joint `serial_arm` with `drives:` builds. The closed-form
// ArmatureArm agrees with it to round-off (tests/serial_arm/test_drive.cpp) and is not
// compiled into the command line.
#include "entries/models/armature_arm.hpp"

#include "runner/registry.hpp"
#include "runner/run.hpp"
#include "runner/units.hpp"
#include "rtmanip/models/serial_arm_seeds.hpp"

namespace rtmanip::cli {

ArmatureArmParams<double> read_armature_arm_params(const io::Params& m) {
  using Vec3 = Vector<double, 3>;
  ArmatureArmParams<double> p;
  p.link2_length = m.positive("link2_length_m", p.link2_length);
  p.link3_length = m.positive("link3_length_m", p.link3_length);
  p.mass2 = m.positive("mass2_kg", p.mass2);
  p.mass3 = m.positive("mass3_kg", p.mass3);
  p.payload = m.non_negative("payload_kg", p.payload);
  p.gravity = m.number("gravity_m_s2", p.gravity);
  p.resistance = read_vector<3>(m, "resistance_ohm", Vec3(p.resistance));
  p.inductance = read_vector<3>(m, "inductance_h", Vec3(p.inductance));
  p.back_emf = read_vector<3>(m, "back_emf_v_s_rad", Vec3(p.back_emf));
  p.torque_constant = read_vector<3>(m, "torque_constant_n_m_a", Vec3(p.torque_constant));
  p.rotor_inertia = read_vector<3>(m, "rotor_inertia_kg_m2", Vec3(p.rotor_inertia));
  p.gear_ratio = read_vector<3>(m, "gear_ratio", Vec3(p.gear_ratio));
  p.joint_damping = read_vector<3>(m, "joint_damping_n_m_s_rad", Vec3(p.joint_damping));
  if (const Validation v = p.validate(); !v.ok) m.fail(v.key, v.message);
  return p;
}

ArmaturePaperRow read_armature_paper_row(const io::Scenario& sc) {
  ArmaturePaperRow row;
  if (auto p = sc.root.optional_child("paper")) {
    row.present = true;
    row.max_error_deg = read_vector<3>(*p, "max_error_deg");
    row.final_error_deg = read_vector<3>(*p, "final_error_deg");
  }
  return row;
}

ArmatureAnalysis read_armature_analysis(const io::Scenario& sc) {
  ArmatureAnalysis s;
  if (auto an = sc.root.optional_child("analysis")) {
    s.a = an->positive("margin_a", s.a);
    s.b = an->non_negative("margin_b", s.a);
    s.sweep_max = an->positive("sweep_max", s.sweep_max);
    s.samples = an->integer("samples", s.samples);
    if (s.b > s.a) an->fail("margin_b", "must not exceed margin_a");
    if (s.samples < 2) an->fail("samples", "must be >= 2");
  }
  return s;
}

std::vector<Table1Case> read_table1_cases(const io::Params& t1) {
  std::vector<Table1Case> cases;
  for (const auto& c : t1.list("cases")) {
    Table1Case tc;
    tc.name = c.text("name");
    tc.delta = c.number("parameter_error");
    if (!(std::abs(tc.delta) < 1.0)) c.fail("parameter_error", "must lie in (-1, 1)");
    tc.payload = c.non_negative("payload_kg");
    tc.paper.present = true;
    tc.paper.max_error_deg = read_vector<3>(c, "paper_max_error_deg");
    tc.paper.final_error_deg = read_vector<3>(c, "paper_final_error_deg");
    cases.push_back(std::move(tc));
  }
  if (cases.empty()) t1.fail("cases", "needs at least one case");
  return cases;
}

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace armature_arm_entry {

PreparedModel prepare_model(const io::Scenario& sc, const Options&) {
  (void)read_armature_paper_row(sc);  // the optional sections are checked by every command
  (void)read_armature_analysis(sc);
  using Vec3 = Vector<double, 3>;
  const io::Params& m = sc.model;
  const ArmatureArmParams<double> p = read_armature_arm_params(m);
  const DrivenSerialArm<3> arm = seed001_plant(p);
  const Vec3 q0 = read_vector<3>(m, "q0_rad", Vec3(0.0, 1.0, 0.1));
  const Vec3 qd0 = read_vector<3>(m, "qd0_rad_s", Vec3::Zero());
  const bool hold = m.choice("initial_current", {"hold", "zero"}, "hold") == "hold";
  DrivenSerialArm<3>::State x0 = hold ? arm.holding_state(q0) : DrivenSerialArm<3>::State::Zero();
  x0.segment<3>(0) = q0;
  x0.segment<3>(3) = qd0;
  PreparedModel out;
  out.type = "armature_arm";
  out.display = "armature_arm";
  out.plant = arm;
  out.report = model_report<DrivenSerialArm<3>, DrivenArmReport<3>>();
  out.x0 = x0;
  out.state_columns = {"q1_rad",    "q2_rad", "q3_rad", "qd1_rad_s", "qd2_rad_s",
                       "qd3_rad_s", "i1_A",   "i2_A",   "i3_A"};
  out.joint_names = {"q1", "q2", "q3"};
  out.joint_units = {"rad", "rad", "rad"};
  out.input_columns = {"u1_V", "u2_V", "u3_V"};
  out.input_kind = "voltage";
  return out;
}

/// The model in a minimal scenario (the pairing test runs it with every controller).
const char* const kExample = R"yaml(model: {type: armature_arm}
reference: {type: cycloid, to: [0.2, 0.9, 0.3], duration_s: 0.1}
)yaml";

RTMANIP_REGISTER(model, ModelEntry{{"armature_arm",
                                    "3-link arm with armature-controlled DC motors (seed 001)",
                                    3,
                                    {"armature voltage u1 (V)", "u2 (V)", "u3 (V)"},
                                    {"q1, q2, q3 (rad)"},
                                    offered<DrivenSerialArm<3>>()},
                                   prepare_model,
                                   kExample});

}  // namespace armature_arm_entry

}  // namespace rtmanip::cli

// The runner's parts for DrivenSerialArm<3> are compiled with the serial arms'
// (src/entries/models/serial_arm_run_6_7_driven.cpp).
