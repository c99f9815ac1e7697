// rtmanip dynamics: the joint-space dynamics of a scenario's model at its initial state.
#include <Eigen/Cholesky>

#include "registry.hpp"
#include "rigid_body.hpp"
#include "rtmanip/core/concepts.hpp"
#include "units.hpp"

namespace rtmanip::cli {

namespace {

template <class P>
concept JointSpaceDynamics = InverseDynamicsPlant<P> && GravityPlant<P>;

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
  nlohmann::json out =
      at_initial_state(model, [](const auto& arm, const auto& q, const auto& qd) -> nlohmann::json {
        if constexpr (JointSpaceDynamics<std::decay_t<decltype(arm)>>) {
          return dynamics_at(arm, q, qd);
        } else {
          return nullptr;
        }
      });
  if (out.is_null())
    sc.model.fail("type", "rtmanip dynamics needs a mass matrix, bias and gravity torque; " +
                              model.type + " offers none");
  out["joint_names"] = model.joint_names;
  if (model.describe) model.describe(out);  // e.g. a serial arm's build
  return out;
}

}  // namespace rtmanip::cli
