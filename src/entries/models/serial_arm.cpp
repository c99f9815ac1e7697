// Model entry `serial_arm`: any serial arm of 1..7 revolute or prismatic joints
// (include/rtmanip/models/serial_arm*.hpp, docs/serial_arm.md), from a URDF file (urdf:,
// relative to the scenario file, src/io/urdf.cpp; tip:, locked_joints:, drop_beyond_tip:) or a
// DH table (dh: rows, dh_convention:).
// Without drives: SerialArmPlant<N>, state [q, q'], joint torques (forces) in. With
// drives: DrivenSerialArm<N>, state [q, q', i], armature voltages in. The joints are named
// by the URDF (q1..qN for a DH table) in every column.
#include "entries/models/serial_arm.hpp"
#include "entries/models/armature_arm.hpp"  // DrivenArmReport

#include <optional>
#include <sstream>
#include <utility>

#include "runner/run.hpp"
#include "runner/units.hpp"
#include "rtmanip/io/urdf.hpp"

namespace rtmanip::cli {

namespace {

template <class T, class V>
struct VariantHas;
template <class T, class... A>
struct VariantHas<T, std::variant<A...>> : std::bool_constant<(std::is_same_v<T, A> || ...)> {};

/// Calls f.template operator()<N>() for n = N in 1..kSerialArmMaxDof.
template <class F, int... I>
void with_dof(int n, F&& f, std::integer_sequence<int, I...>) {
  (void)((n == I + 1 ? (f.template operator()<I + 1>(), true) : false) || ...);
}

Matrix3<double> read_inertia(const io::Params& row) {
  const auto v = row.numbers("inertia_kg_m2", 6);  // ixx, iyy, izz, ixy, ixz, iyz
  Matrix3<double> I;
  I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  return I;
}

SerialArmDescription read_dh(const io::Params& m) {
  const DhConvention conv =
      m.choice("dh_convention", {"standard", "modified"}, "standard") == "standard"
          ? DhConvention::standard
          : DhConvention::modified;
  std::vector<DhRow<double>> rows;
  std::vector<std::string> names;
  for (const io::Params& r : m.list("dh")) {
    DhRow<double> row;
    row.type = r.choice("joint", {"revolute", "prismatic"}, "revolute") == "revolute"
                   ? JointType::revolute
                   : JointType::prismatic;
    row.a = r.number("a_m");
    row.alpha = r.number("alpha_rad");
    row.d = r.number("d_m", 0.0);
    row.theta = r.number("theta_rad", 0.0);
    row.link.mass = r.non_negative("mass_kg");
    row.link.com = read_vector<3>(r, "com_m", Vector<double, 3>::Zero());
    row.link.inertia = r.has("inertia_kg_m2") ? read_inertia(r) : Matrix3<double>::Zero();
    row.friction.viscous = r.non_negative("viscous_friction", 0.0);
    row.friction.coulomb = r.non_negative("coulomb_friction", 0.0);
    const double inf = std::numeric_limits<double>::infinity();
    row.limits.effort = r.has("effort_limit") ? r.positive("effort_limit") : inf;
    row.limits.velocity = r.has("velocity_limit") ? r.positive("velocity_limit") : inf;
    row.limits.lower = r.has("position_lower") ? r.number("position_lower") : -inf;
    row.limits.upper = r.has("position_upper") ? r.number("position_upper") : inf;
    rows.push_back(row);
    names.push_back("q" + std::to_string(rows.size()));
  }
  if (rows.empty()) m.fail("dh", "needs at least one row");
  const Vector<double, 3> g =
      read_vector<3>(m, "gravity_m_s2", Vector<double, 3>(0.0, 0.0, -9.80665));
  return serial_arm_description_from_dh(rows, conv, g, names, "dh");
}

SerialArmDescription read_urdf(const io::Scenario& sc, const io::Params& m) {
  io::UrdfOptions opt;
  opt.tip_link = m.text("tip", "");
  opt.gravity = read_vector<3>(m, "gravity_m_s2", Vector<double, 3>(0.0, 0.0, -9.80665));
  std::optional<io::Params> locked;
  if (m.has("locked_joints")) {
    locked = m.named_entries("locked_joints");
    for (const std::string& joint : locked->keys())
      opt.locked_joints[joint] = locked->number(joint);
  }
  opt.drop_beyond_tip = m.boolean("drop_beyond_tip", false);
  const std::string file = m.text("urdf");
  try {
    return io::load_urdf(std::filesystem::path(sc.file).parent_path(), file, opt);
  } catch (const io::UrdfError& e) {
    // A refused option at its own key (the joint's entry of locked_joints), the file's
    // faults at urdf.
    if (e.option() == "tip_link") m.fail("tip", e.what());
    if (e.option() == "locked_joints" && locked)
      for (const std::string& joint : locked->keys())
        if (e.element() == "joint '" + joint + "'") locked->fail(joint, e.what());
    m.fail("urdf", e.what());
  }
}

/// drives: {resistance_ohm, inductance_h, back_emf_v_s_rad, torque_constant_n_m_a,
/// gear_ratio, rotor_inertia_kg_m2}, each per joint (a number broadcasts).
void read_drives(const io::Params& m, SerialArmDescription& desc) {
  const auto d = m.optional_child("drives");
  if (!d) return;
  const auto n = static_cast<std::size_t>(desc.dof());
  const auto r = read_per_joint(*d, "resistance_ohm", n);
  const auto l = read_per_joint(*d, "inductance_h", n);
  const auto kb = read_per_joint(*d, "back_emf_v_s_rad", n);
  const auto kt = read_per_joint(*d, "torque_constant_n_m_a", n);
  const auto gear = read_per_joint(*d, "gear_ratio", n);
  const auto j = read_per_joint(*d, "rotor_inertia_kg_m2", n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    desc.joints[i].drive = JointDrive<double>{r[i], l[i], kb[i], kt[i], gear[i], j[i]};
}

}  // namespace

SerialArmDescription read_serial_arm_description(const io::Scenario& sc) {
  const io::Params& m = sc.model;
  const bool urdf = m.has("urdf"), dh = m.has("dh");
  if (urdf == dh) m.fail(urdf ? "dh" : "urdf", "give exactly one of urdf: (a file) or dh: (rows)");
  const char* source = urdf ? "urdf" : "dh";
  SerialArmDescription desc = urdf ? read_urdf(sc, m) : read_dh(m);
  if (desc.dof() > kSerialArmMaxDof)
    m.fail(source, desc.name + " has " + std::to_string(desc.dof()) +
                       " joints; serial_arm takes 1.." + std::to_string(kSerialArmMaxDof));
  if (m.has("armature")) {
    const auto a = read_per_joint(m, "armature", static_cast<std::size_t>(desc.dof()));
    for (std::size_t i = 0; i < a.size(); ++i) desc.joints[i].joint.armature = a[i];
  }
  read_drives(m, desc);
  return desc;
}

const SerialArmBuild* serial_arm_build(const PreparedModel& model) noexcept {
  return std::any_cast<SerialArmBuild>(&model.extra);
}

void report_serial_arm_build(const SerialArmBuild& build, nlohmann::json& json,
                             std::ostream* text) {
  nlohmann::json locked = nlohmann::json::object();
  for (const auto& l : build.locked_joints) locked[l.name] = l.value;
  json["locked_joints"] = locked;
  json["merged_links"] = build.merged_links;
  if (text == nullptr) return;
  std::ostringstream line;
  line << "  locked joints:";
  for (std::size_t i = 0; i < build.locked_joints.size(); ++i) {
    const auto& l = build.locked_joints[i];
    line << (i == 0 ? " " : ", ") << l.name << " = " << l.value;
    if (!l.leader.empty()) line << " (follows " << l.leader << ")";
  }
  if (build.locked_joints.empty()) line << " none";
  line << "; merged links: " << build.merged_links << "\n";
  *text << line.str();
}

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace serial_arm_entry {

std::string unit(const SerialArmJointDescription& j, const char* revolute, const char* prismatic) {
  return j.joint.type == JointType::revolute ? revolute : prismatic;
}

/// model.contact: {planes: [{point_m, normal, stiffness_n_m, damping_n_s_m, friction,
/// hunt_crossley}], points: [{link, offset_m}] (default: the tip), slip_velocity_m_s}.
template <int N>
ContactEnvironment<double> read_contact(const io::Scenario& sc, const SerialArmDescription& desc,
                                        const SerialArmModel<N>&) {
  ContactEnvironment<double> env;
  const auto c = sc.model.optional_child("contact");
  if (!c) return env;
  const std::vector<io::Params> planes = c->list("planes");
  if (planes.empty() || planes.size() > env.planes.size())
    c->fail("planes", "give 1 to " + std::to_string(env.planes.size()) + " planes");
  for (const io::Params& p : planes) {
    ContactPlane<double>& plane = env.planes[static_cast<std::size_t>(env.plane_count++)];
    const std::vector<double> point = p.numbers("point_m", 3), normal = p.numbers("normal", 3);
    plane.point = Eigen::Vector3d(point[0], point[1], point[2]);
    plane.normal = Eigen::Vector3d(normal[0], normal[1], normal[2]);
    if (!(plane.normal.norm() > 1e-9)) p.fail("normal", "must be a non-zero vector");
    plane.stiffness = p.positive("stiffness_n_m");
    plane.damping = p.non_negative("damping_n_s_m", 0.0);
    plane.friction = p.non_negative("friction", 0.0);
    plane.hunt_crossley = p.boolean("hunt_crossley", false);
  }
  if (c->has("points")) {
    const std::vector<io::Params> points = c->list("points");
    if (points.empty() || points.size() > env.points.size())
      c->fail("points", "give 1 to " + std::to_string(env.points.size()) + " points");
    for (const io::Params& p : points) {
      ContactPoint<double>& point = env.points[static_cast<std::size_t>(env.point_count++)];
      const std::string link = p.text("link", desc.tip_link);
      point.link = -2;
      if (link == desc.tip_link) point.link = -1;
      for (std::size_t k = 0; k < desc.joints.size() && point.link == -2; ++k)
        if (desc.joints[k].link == link) point.link = static_cast<int>(k);
      if (point.link == -2) {
        std::string known = desc.tip_link + " (the tip)";
        for (const auto& j : desc.joints)
          if (j.link != desc.tip_link) known += ", " + j.link;
        p.fail("link", "no link '" + link + "' of the arm (links: " + known + ")");
      }
      const std::vector<double> o = p.numbers("offset_m", {0.0, 0.0, 0.0}, 3);
      point.offset = Eigen::Vector3d(o[0], o[1], o[2]);
    }
  } else {
    env.point_count = 1;  // the tip
  }
  env.slip_velocity = c->positive("slip_velocity_m_s", 1e-3);
  if (const Validation v = env.validate(); !v.ok) c->fail(v.key, v.message);
  return env;
}

template <int N>
void build(const io::Scenario& sc, const SerialArmDescription& desc, PreparedModel& out) {
  const io::Params& m = sc.model;
  const char* source = m.has("urdf") ? "urdf" : "dh";
  const auto arm = make_serial_arm_model<N>(desc);
  if (!arm.ok)
    m.fail(
        m.has("armature") && arm.error.find("armature") != std::string::npos ? "armature" : source,
        arm.error);
  using Vec = Vector<double, N>;
  const Vec q0 = read_vector<N>(m, "initial_q", Vec::Zero());
  const Vec qd0 = read_vector<N>(m, "initial_qdot", Vec::Zero());
  out.tip_link = desc.tip_link;
  out.base_link = desc.base_link;
  for (const auto& j : desc.joints) {
    const std::string u = unit(j, "rad", "m");
    out.link_names.push_back(j.link);
    out.joint_names.push_back(j.name);
    out.joint_units.push_back(u);
    out.state_columns.push_back(j.name + "_" + u);
  }
  for (const auto& j : desc.joints)
    out.state_columns.push_back(j.name + "_dot_" + unit(j, "rad_s", "m_s"));
  const bool driven = desc.joints.front().drive.has_value();
  if (!driven) {
    const SerialArmPlant<N> plant =
        SerialArmPlant<N>(arm.model).with_contact(read_contact(sc, desc, arm.model));
    out.plant = plant;
    out.report = model_report<SerialArmPlant<N>, SerialArmReport<N>>();
    out.x0 = plant.make_state(q0, qd0);
    for (const auto& j : desc.joints)
      out.input_columns.push_back(j.name + "_tau_" + unit(j, "Nm", "N"));
    return;
  }
  if (m.has("contact"))
    m.fail("contact", "a contact environment is for torque-driven arms (without drives:)");
  if constexpr (VariantHas<DrivenSerialArm<N>, PlantVariant>::value) {
    const auto drives = make_serial_arm_drives<N>(desc);
    if (!drives.ok) m.fail("drives", drives.error);
    const DrivenSerialArm<N> plant(arm.model, drives.drives);
    const bool hold = m.choice("initial_current", {"hold", "zero"}, "hold") == "hold";
    typename DrivenSerialArm<N>::State x0 =
        hold ? plant.holding_state(q0) : DrivenSerialArm<N>::State::Zero();
    x0.template segment<N>(0) = q0;
    x0.template segment<N>(N) = qd0;
    out.plant = plant;
    out.report = model_report<DrivenSerialArm<N>, DrivenArmReport<N>>();
    out.x0 = x0;
    for (const auto& j : desc.joints) out.state_columns.push_back(j.name + "_i_A");
    for (const auto& j : desc.joints) out.input_columns.push_back(j.name + "_u_V");
    out.input_kind = "voltage";
  } else {
    m.fail("drives",
           "drives are compiled in for the driven arms the serial_arm entry instantiates "
           "(src/entries/models/serial_arm_run_6_7_driven.cpp: 3, 6 and 7 joints), not for " +
               std::to_string(N) + " joints");
  }
}

PreparedModel prepare_model(const io::Scenario& sc, const Options&) {
  const SerialArmDescription desc = read_serial_arm_description(sc);
  PreparedModel out;
  const SerialArmBuild arm_build{desc.locked_joints, desc.merged_links};
  out.extra = arm_build;
  out.describe = [arm_build](nlohmann::json& j) { report_serial_arm_build(arm_build, j, nullptr); };
  out.type = "serial_arm";
  out.display = "serial_arm (" + desc.name + ", " + std::to_string(desc.dof()) + " joints)";
  with_dof(
      desc.dof(), [&]<int N>() { build<N>(sc, desc, out); },
      std::make_integer_sequence<int, kSerialArmMaxDof>{});
  return out;
}

/// The model in a minimal scenario (the pairing test runs it with every controller).
const char* const kExample = R"yaml(model:
  type: serial_arm
  dh:
    - {a_m: 0.3, alpha_rad: 1.5707963267948966, mass_kg: 2.0, com_m: [-0.15, 0, 0],
       inertia_kg_m2: [0.01, 0.02, 0.02, 0, 0, 0], effort_limit: 200}
    - {a_m: 0.25, alpha_rad: 0, mass_kg: 1.5, com_m: [-0.12, 0, 0],
       inertia_kg_m2: [0.005, 0.01, 0.01, 0, 0, 0], effort_limit: 200}
  initial_q: [0.1, 0.2]
  contact: {planes: [{point_m: [0, 0, -1.0], normal: [0, 0, 1], stiffness_n_m: 10000}]}
reference: {type: cycloid, to: [0.3, 0.5], duration_s: 0.1}
)yaml";

RTMANIP_REGISTER(model,
                 ModelEntry{{"serial_arm",
                             "serial arm of 1..7 joints from a URDF or a DH table; with drives: "
                             "armature voltages in, state [q, q', i] (feedback_linearization)",
                             "N (1..7, from the URDF or DH table)",
                             {"joint torques (N m; N for prismatic joints), or with drives "
                              "armature voltages (V)"},
                             {"joint positions, named by the URDF (q1..qN for DH)"},
                             offered<SerialArmPlant<6>>()},
                            prepare_model,
                            kExample});

}  // namespace serial_arm_entry

}  // namespace rtmanip::cli

// The runner's per-plant parts (integrators, recorder), compiled here once per plant.
// The runner's per-plant parts for these plants: serial_arm_run_*.cpp.
