// rtmanip ik: the joint angles that place a task frame of the scenario's arm at a pose,
// by the bounded Levenberg-Marquardt of models/serial_arm_inverse_kinematics.hpp (lm, the
// default) or NLopt's SLSQP with the joint limits as bounds (slsqp,
// solvers/inverse_kinematics.hpp), from the initial joint positions, within the limits.
#include "registry.hpp"
#include "rigid_body.hpp"
#include "rtmanip/models/serial_arm_inverse_kinematics.hpp"
#include "rtmanip/solvers/inverse_kinematics.hpp"
#include "units.hpp"

namespace rtmanip::cli {

// Named, not anonymous: the runner builds as one unit (unity).
namespace inverse_kinematics_command {

const char* status_name(InverseKinematicsStatus s) {
  switch (s) {
    case InverseKinematicsStatus::converged: return "converged";
    case InverseKinematicsStatus::stalled: return "stalled";
    case InverseKinematicsStatus::max_iterations: return "max_iterations";
    case InverseKinematicsStatus::invalid_input: return "invalid_input";
  }
  return "?";
}

template <int N>
nlohmann::json solve(const SerialArmPlant<N>& arm, const Vector<double, N>& q0, int link,
                     const IkRequest& req) {
  const std::vector<double>& v = req.pose;
  const Placement<double> target =
      placement_xyz_rpy(Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5]));
  InverseKinematicsOptions<N, double> opt;
  if (link >= 0) opt.frame = ArmFrame<double>{link, Placement<double>::identity()};
  if (req.position_only) opt.weights << 1, 1, 1, 0, 0, 0;
  opt.max_iterations = req.max_iterations;
  SerialArmData<N, double> data;
  const InverseKinematicsResult<N, double> r =
      req.solver == "slsqp" ? solvers::inverse_kinematics_slsqp<N>(arm.model(), target, q0, opt)
                            : inverse_kinematics(arm.model(), data, target, q0, opt);
  return {{"q", to_json(r.q)},
          {"q0", to_json(q0)},
          {"status", status_name(r.status)},
          {"converged", r.converged()},
          {"residual", r.residual},
          {"position_error_m", r.position_error},
          {"rotation_error_rad", r.rotation_error},
          {"iterations", r.iterations},
          {"max_iterations", req.max_iterations},
          {"at_limit", r.at_limit},
          {"solver", req.solver}};
}

}  // namespace inverse_kinematics_command

nlohmann::json task_inverse_kinematics(const io::Scenario& sc, const PreparedModel& model,
                                       const IkRequest& req) {
  if (req.solver != "lm" && req.solver != "slsqp")
    throw io::ScenarioError("--solver", 0, "", "must be lm or slsqp, not '" + req.solver + "'");
  const int link = task_frame_link(model, req.frame);
  if (link == -2)
    throw io::ScenarioError("--frame", 0, "",
                            "no link '" + req.frame + "' of the arm carries a task frame (links: " +
                                task_frame_names(model) + ")");
  nlohmann::json out =
      at_initial_state(model, [&](const auto& arm, const auto& q0, const auto&) -> nlohmann::json {
        using A = std::decay_t<decltype(arm)>;
        if constexpr (std::is_same_v<A, SerialArmPlant<A::kInputs>>) {
          return inverse_kinematics_command::solve<A::kInputs>(arm, q0, link, req);
        } else {
          return nullptr;
        }
      });
  if (out.is_null())
    sc.model.fail("type", "rtmanip ik needs an arm with a task frame; " + model.type + " has none");
  out["joint_names"] = model.joint_names;
  out["frame"] = req.frame.empty() ? model.tip_link : req.frame;
  out["pose"] = req.pose;
  return out;
}

}  // namespace rtmanip::cli
