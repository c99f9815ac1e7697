#pragma once
// Serial arms from URDF files (urdfdom, linked privately by rtmanip::io; no urdfdom type
// appears here). docs/serial_arm.md#urdf has the rules with examples.
//
// The chain runs from the URDF root to one tip: with UrdfOptions::tip_link empty, the tree
// must not branch into more than one subtree with movable joints (else give the tip; the
// message lists candidates); with a tip, the path root -> tip is taken.
//   * revolute, continuous (revolute without position limits) and prismatic joints on the
//     chain become the joints, in chain order from the root, with their URDF names;
//   * every body of the file is carried: a link attached by a fixed joint to a moving link
//     (a flange, a hand, a tool) is merged into it; a movable joint off the chain (a finger,
//     a second arm, a wheel, a head) is locked and its subtree merged, as a rigid body at
//     that configuration, into the moving link it hangs from (Pinocchio's
//     buildReducedModel does the same). Links before the first movable joint belong to the
//     base and carry no dynamics (their joints are locked too);
//   * the lock position is UrdfOptions::locked_joints[name] (rad or m), by default 0, or the
//     joint's lower limit where 0 lies outside its limits; a mimic joint off the chain
//     follows its leader (multiplier * value + offset); floating and planar joints off the
//     chain are locked at identity;
//   * UrdfOptions::drop_beyond_tip: the subtrees off the chain that contain a movable joint
//     are left out instead (fixed-only subtrees are still merged), and nothing is locked;
//   * <inertial>: mass, <origin xyz rpy> (the inertia frame, rotation honoured) and the
//     tensor about the centre of mass. A link without <inertial>, or with mass 0 and a zero
//     tensor, is a massless frame; mass 0 with a non-zero tensor is taken as given. Every
//     <inertial> of the file must pass the model's check (detail::check_link: mass >= 0,
//     finite, tensor positive semi-definite with I1 + I2 >= I3), so point masses load;
//   * <dynamics damping friction>: viscous and Coulomb friction (Coulomb smoothed over
//     UrdfOptions::coulomb_width);
//   * <limit effort velocity lower upper>: the joint limits (continuous joints: no position
//     limits).
// The description reports the locked joints (SerialArmDescription::locked_joints) and the
// links merged into the moving bodies (merged_links). A moving body may have no mass: the
// model's check that M(0) is positive definite (make_serial_arm_model) is the guard.
//
// Refused with a UrdfError naming the file, the line of the element, the link or joint and
// the reason: malformed XML (the XML parser's line and reason) or URDF (urdfdom's messages,
// located at the element they name), a second root, a link with two parents, a cycle, a
// branching tree without a tip, an unknown tip link or one that leaves no movable joint,
// floating, planar or unknown joints and mimic joints on the chain, an off-chain mimic joint
// whose leader is on the chain or missing, an <inertial> that fails the check above, a zero
// joint axis, and a bad UrdfOptions::locked_joints entry (no such joint, fixed, on the chain,
// a mimic or floating joint, a value not finite or outside the limits).
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "rtmanip/models/serial_arm_description.hpp"

namespace rtmanip::io {

/// what() reads "<file>:<line>: <element>: <reason>", element e.g. "joint 'elbow'" or
/// "link 'hand'" (the line left out where unknown, the element where the whole file is
/// concerned).
class UrdfError : public std::runtime_error {
 public:
  /// `line` 1-based, 0 if unknown; `option` the UrdfOptions member whose value is refused
  /// ("tip_link", "locked_joints", "coulomb_width"), empty when the file is at fault.
  UrdfError(std::string file, int line, std::string element, std::string reason,
            std::string option = {});
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] const std::string& element() const noexcept { return element_; }
  [[nodiscard]] const std::string& reason() const noexcept { return reason_; }
  [[nodiscard]] const std::string& option() const noexcept { return option_; }

 private:
  std::string file_;
  int line_;
  std::string element_;
  std::string reason_;
  std::string option_;
};

struct UrdfOptions {
  std::string tip_link;         ///< empty: the chain must not branch
  double coulomb_width = 0.01;  ///< rad/s (m/s), the tanh smoothing of <dynamics friction>
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.80665);  ///< base frame (m/s^2)
  /// Positions of joints off the chain (rad or m); the others take 0, or their lower limit
  /// where 0 lies outside their limits.
  std::map<std::string, double> locked_joints;
  /// Leave out the subtrees off the chain that contain a movable joint (the bare chain).
  bool drop_beyond_tip = false;
};

/// Parses URDF text; `source` names it in errors.
[[nodiscard]] SerialArmDescription parse_urdf(const std::string& xml,
                                              const std::string& source = "<string>",
                                              const UrdfOptions& options = {});

/// Reads and parses a URDF file.
[[nodiscard]] SerialArmDescription load_urdf(const std::filesystem::path& file,
                                             const UrdfOptions& options = {});

/// The URDF of a description, which parse_urdf() reads back to the same arm: a base link,
/// then per joint its <joint> (origin, axis, <limit>, <dynamics damping friction>) and the
/// link it moves, with one <inertial> (its mass, centre of mass and tensor about it: the
/// merged bodies and locked subtrees of the description are in it), then a fixed joint to
/// a massless tip link where the tip is not the last link's frame. Numbers have 17
/// significant digits, so they read back exactly. A revolute joint without position
/// limits is written as continuous. `comment` (lines without "--") opens the file, and a
/// joint's armature, which URDF has no element for, is given in it. Throws
/// std::invalid_argument for what URDF cannot hold: a prismatic joint without position
/// limits, or a limited joint without an effort or a velocity limit.
[[nodiscard]] std::string to_urdf(const SerialArmDescription& description,
                                  const std::string& comment = {});

/// Reads `file` relative to `directory` (an absolute `file` is used as is), e.g. the
/// directory of the scenario that names it.
[[nodiscard]] SerialArmDescription load_urdf(const std::filesystem::path& directory,
                                             const std::filesystem::path& file,
                                             const UrdfOptions& options);

}  // namespace rtmanip::io
