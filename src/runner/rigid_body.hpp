#pragma once
// The rigid-body arm behind a model's plant at its initial state, for the commands that read
// the arm's kinematics and dynamics there (rtmanip dynamics, rtmanip ik): a voltage-driven
// serial arm answers with its rigid-body model (rotors included), every other plant with
// itself.
#include <type_traits>
#include <variant>

#include <nlohmann/json.hpp>

#include "registry.hpp"
#include "rtmanip/core/concepts.hpp"
#include "rtmanip/models/serial_arm.hpp"

namespace rtmanip::cli {

template <class P>
auto torque_level(const P& plant) {
  if constexpr (requires { plant.drive_model().model(); }) {
    return SerialArmPlant<P::kInputs>(plant.drive_model().model());
  } else {
    return plant;
  }
}

/// f(arm, q0, q0') with the rigid-body arm behind the model's plant (torque_level) and its
/// initial joint positions and rates, where the plant has a joint state; f itself returns
/// null for the arms it does not serve. Null where the model built no such plant.
template <class F>
nlohmann::json at_initial_state(const PreparedModel& model, F&& f) {
  return std::visit(
      [&](const auto& p) -> nlohmann::json {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, std::monostate>) {
          return nullptr;
        } else if constexpr (JointStatePlant<P>) {
          constexpr int N = P::kInputs;
          const auto js = p.joint_state(typename P::State(model.x0));
          return f(torque_level(p), Vector<double, N>(js.template head<N>()),
                   Vector<double, N>(js.template tail<N>()));
        } else {
          return nullptr;
        }
      },
      model.plant);
}

/// f(plant, arm) with the model's plant and the torque-level serial arm behind it
/// (torque_level); false, without calling f, where the plant is no serial arm.
template <class F>
bool with_serial_arm(const PreparedModel& model, F&& f) {
  return std::visit(
      [&](const auto& p) -> bool {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, std::monostate> || !JointStatePlant<P>) {
          return false;
        } else {
          using A = std::decay_t<decltype(torque_level(p))>;
          if constexpr (!std::is_same_v<A, SerialArmPlant<A::kInputs>>) {
            return false;
          } else {
            f(p, torque_level(p));
            return true;
          }
        }
      },
      model.plant);
}

}  // namespace rtmanip::cli
