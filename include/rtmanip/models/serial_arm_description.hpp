#pragma once
// Runtime description of a serial arm (std::vector based, with joint and link names and
// optional drives), as a URDF loader (rtmanip/io/urdf.hpp) or a scenario reader
// produces it, and its checked conversion to the fixed-N model:
//
//   SerialArmDescription desc = io::load_urdf("config/serial_arm/ur5.urdf");
//   auto arm = make_serial_arm_model<6>(desc);          // arm.ok, arm.error, arm.model
//   auto drives = make_serial_arm_drives<6>(desc);      // when every joint has a drive
//
// A registry dispatches desc.dof() = 1..7 to make_serial_arm_model<N> at compile time.
// Design-time only (allocates); the fixed model is what the real-time path uses.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"
#include "rtmanip/models/serial_arm_drive.hpp"

namespace rtmanip {

struct SerialArmJointDescription {
  std::string name;  ///< joint name (reports)
  std::string link;  ///< the link it moves
  SerialArmJoint<double> joint;
  std::optional<JointDrive<double>> drive;
};

/// A joint off the chain held at one position by the loader (reference/urdf.hpp): the
/// subtree below it moves rigidly with the link it hangs from.
struct SerialArmLockedJoint {
  std::string name;
  double value = 0.0;  ///< rad or m (0 for a floating or planar joint: identity)
  std::string leader;  ///< the joint it mimics (value = multiplier * leader's + offset), or empty
};

struct SerialArmDescription {
  std::string name;
  std::string base_link;
  std::string tip_link;                           ///< the link that carries the tip frame
  std::vector<SerialArmJointDescription> joints;  ///< chain order from the base
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.80665);
  Placement<double> tip;                            ///< tip frame in the last moving link's frame
  std::vector<SerialArmLockedJoint> locked_joints;  ///< off the chain, in file order
  /// Links merged into the moving bodies besides each body's own link (fixed to it, or
  /// below a locked joint), of any mass.
  int merged_links = 0;

  [[nodiscard]] int dof() const noexcept { return static_cast<int>(joints.size()); }
  [[nodiscard]] std::vector<std::string> joint_names() const {
    std::vector<std::string> n;
    n.reserve(joints.size());
    for (const auto& j : joints) n.push_back(j.name);
    return n;
  }
  /// Index of the joint named `name`, -1 if none.
  [[nodiscard]] int joint_index(std::string_view joint_name) const noexcept {
    for (std::size_t i = 0; i < joints.size(); ++i)
      if (joints[i].name == joint_name) return static_cast<int>(i);
    return -1;
  }
};

template <int N, class S = double>
struct SerialArmFromDescription {
  SerialArmModel<N, S> model;
  bool ok = false;
  std::string error;  ///< "<arm>: joint '<name>': <reason>" when !ok
};

template <int N, class S = double>
struct SerialArmDrivesFromDescription {
  SerialArmDrives<N, S> drives;
  bool ok = false;
  std::string error;
};

namespace detail {
inline std::string describe_joint(const SerialArmDescription& d, int joint) {
  std::string s = d.name.empty() ? std::string("serial arm") : d.name;
  if (joint >= 0 && joint < d.dof()) {
    const auto& j = d.joints[static_cast<std::size_t>(joint)];
    s += ": joint '" + (j.name.empty() ? std::to_string(joint + 1) : j.name) + "'";
  }
  return s;
}
}  // namespace detail

/// The fixed-N model of a description, checked (make_serial_arm_model on its spec); the
/// error names the arm and the joint.
template <int N, class S = double>
[[nodiscard]] SerialArmFromDescription<N, S> make_serial_arm_model(
    const SerialArmDescription& desc) {
  SerialArmFromDescription<N, S> out;
  if (desc.dof() != N) {
    out.error = detail::describe_joint(desc, -1) + ": has " + std::to_string(desc.dof()) +
                " joints, the model was asked for " + std::to_string(N);
    return out;
  }
  SerialArmSpec<N, double> spec;
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i)
    spec.joints[i] = desc.joints[i].joint;
  spec.gravity = desc.gravity;
  spec.tip = desc.tip;
  const auto checked = make_serial_arm_model(spec);
  if (!checked.ok) {
    out.error = detail::describe_joint(desc, checked.joint) + ": " + checked.error;
    return out;
  }
  if constexpr (std::is_same_v<S, double>) {
    out.model = checked.model;
  } else {
    out.model = checked.model.template cast<S>();
  }
  out.ok = true;
  return out;
}

/// The inverse of make_serial_arm_model: `desc`'s names (arm, links, joints) and drives
/// with the joints, gravity and tip of `spec` (e.g. an identified model's,
/// spec_with_standard_parameters of models/serial_arm_regressor.hpp). `desc` has N joints.
template <int N>
[[nodiscard]] SerialArmDescription with_spec(SerialArmDescription desc,
                                             const SerialArmSpec<N, double>& spec) {
  desc.joints.resize(static_cast<std::size_t>(N));
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i)
    desc.joints[i].joint = spec.joints[i];
  desc.gravity = spec.gravity;
  desc.tip = spec.tip;
  return desc;
}

/// The drives of a description: every joint must have one.
template <int N, class S = double>
[[nodiscard]] SerialArmDrivesFromDescription<N, S> make_serial_arm_drives(
    const SerialArmDescription& desc) {
  SerialArmDrivesFromDescription<N, S> out;
  if (desc.dof() != N) {
    out.error = detail::describe_joint(desc, -1) + ": has " + std::to_string(desc.dof()) +
                " joints, the drives were asked for " + std::to_string(N);
    return out;
  }
  std::array<JointDrive<S>, N> j{};
  for (int i = 0; i < N; ++i) {
    const auto& dj = desc.joints[static_cast<std::size_t>(i)];
    if (!dj.drive) {
      out.error = detail::describe_joint(desc, i) + ": has no drive";
      return out;
    }
    const auto& x = *dj.drive;
    j[static_cast<std::size_t>(i)] =
        JointDrive<S>{S(x.resistance),      S(x.inductance), S(x.back_emf),
                      S(x.torque_constant), S(x.gear_ratio), S(x.rotor_inertia)};
    SerialArmDrives<1, S> one =
        SerialArmDrives<1, S>::from_joints({j[static_cast<std::size_t>(i)]});
    if (const char* e = one.first_error()) {
      out.error = detail::describe_joint(desc, i) + ": " + e;
      return out;
    }
  }
  out.drives = SerialArmDrives<N, S>::from_joints(j);
  out.ok = true;
  return out;
}

/// A description from DH rows (names default to joint1.., link1..).
inline SerialArmDescription serial_arm_description_from_dh(
    const std::vector<DhRow<double>>& rows, DhConvention convention,
    const Eigen::Vector3d& gravity = Eigen::Vector3d(0.0, 0.0, -9.80665),
    const std::vector<std::string>& joint_names = {}, std::string name = "dh_arm",
    const Placement<double>& tool = Placement<double>::identity()) {
  SerialArmDescription d;
  d.name = std::move(name);
  d.base_link = "base";
  d.gravity = gravity;
  std::vector<SerialArmJoint<double>> joints(rows.size());
  detail::dh_to_joints<double>(rows, rows.size(), convention, joints.data(), d.tip, tool);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SerialArmJointDescription j;
    j.name = i < joint_names.size() ? joint_names[i] : "joint" + std::to_string(i + 1);
    j.link = "link" + std::to_string(i + 1);
    j.joint = joints[i];
    d.joints.push_back(std::move(j));
  }
  d.tip_link = d.joints.empty() ? d.base_link : d.joints.back().link;
  return d;
}

}  // namespace rtmanip
