// rtmanip dynamics: the joint-space dynamics of a scenario's model at its initial state.
#include <Eigen/Cholesky>

#include "registry.hpp"
#include "rtmanip/core/concepts.hpp"
#include "units.hpp"

namespace rtmanip::cli {

namespace {

template <class P>
concept JointSpaceDynamics = InverseDynamicsPlant<P> && GravityPlant<P>;

/// A voltage-driven serial arm answers with its rigid-body model (rotors included).
template <class P>
auto torque_level(const P& plant) {
  if constexpr (requires { plant.drive_model().model(); }) {
    return SerialArmPlant<P::kInputs>(plant.drive_model().model());
  } else {
    return plant;
  }
}

template <class P>
nlohmann::json dynamics_at(const P& plant, const Vector<double, P::kInputs>& q,
                           const Vector<double, P::kInputs>& qd) {
  constexpr int N = P::kInputs;
  const SquareMatrix<double, N> M = plant.mass_matrix(q);
  const Vector<double, N> g = plant.gravity(q), b = plant.bias(q, qd);
  Vector<double, N> free_acc;
  if constexpr (requires { plant.forward_dynamics(q, qd, q); }) {
    free_acc = plant.forward_dynamics(q, qd, Vector<double, N>::Zero());  // friction included
  } else {
    free_acc = M.ldlt().solve(Vector<double, N>(-b));
  }
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < N; ++i) rows.push_back(to_json(M.row(i)));
  return {{"q", to_json(q)},           {"qdot", to_json(qd)},
          {"mass_matrix", rows},       {"gravity_torque", to_json(g)},
          {"bias_torque", to_json(b)}, {"free_acceleration", to_json(free_acc)}};
}

}  // namespace

nlohmann::json joint_space_dynamics(const io::Scenario& sc, const PreparedModel& model) {
  nlohmann::json out = std::visit(
      [&](const auto& p) -> nlohmann::json {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, std::monostate>) {
          return nullptr;
        } else {
          const auto plant = torque_level(p);
          using T = std::decay_t<decltype(plant)>;
          if constexpr (JointSpaceDynamics<T>) {
            const typename P::State x0 = model.x0;
            const auto js = p.joint_state(x0);
            return dynamics_at(plant, js.template head<P::kInputs>(),
                               js.template tail<P::kInputs>());
          } else {
            return nullptr;
          }
        }
      },
      model.plant);
  if (out.is_null())
    sc.model.fail("type", "rtmanip dynamics needs a mass matrix, bias and gravity torque; " +
                              model.type + " offers none");
  out["joint_names"] = model.joint_names;
  if (model.describe) model.describe(out);  // e.g. a serial arm's build
  return out;
}

}  // namespace rtmanip::cli
