#pragma once
// The arm as a stick figure, for drawing it moving (python/rtmanip/_animate.py,
// scripts/animate.py): the points of its links from the forward kinematics at each joint
// vector, and the contact planes of its environment.
#include <array>
#include <string>
#include <vector>

#include "registry.hpp"

namespace rtmanip::cli {

struct ArmFigure {
  /// The figure's points: "base", the origin of the link each joint moves (in joint
  /// order: its name) and "tip" (the model's tip frame).
  std::vector<std::string> points;
  /// Per joint vector, per point, x y z in the base frame (m): rows x points x 3.
  std::vector<double> xyz;
  struct Plane {
    std::array<double, 3> point{}, normal{};
  };
  std::vector<Plane> planes;  ///< model.contact's planes (none without a contact environment)
};

/// The figure of the scenario's arm at each joint vector of `q` (rows of model.joints()
/// values, one after the other). Refuses at model.type a model without a task frame, and
/// (at "q") a length that is no multiple of the joint count or a non-finite angle.
[[nodiscard]] ArmFigure arm_figure(const io::Scenario& scenario, const PreparedModel& model,
                                   const std::vector<double>& q);

}  // namespace rtmanip::cli
