// Inverse kinematics by SLSQP (see rtmanip/solvers/inverse_kinematics.hpp), over the staged
// NLopt search of optimize.cpp.
#include "rtmanip/solvers/inverse_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "rtmanip/solvers/optimize.hpp"

namespace rtmanip::solvers {

template <int N>
InverseKinematicsResult<N, double> inverse_kinematics_slsqp(
    const SerialArmModel<N, double>& model, const Placement<double>& target,
    const std::type_identity_t<Vector<double, N>>& q0,
    const InverseKinematicsOptions<N, double>& options) {
  using Vec = Vector<double, N>;
  using Vec6 = Vector<double, 6>;
  constexpr double kTwoPi = 6.283185307179586;
  InverseKinematicsResult<N, double> res;
  SerialArmData<N, double> data;
  forward_kinematics(model, data, Vec::Zero().eval());
  const ArmFrame<double> frame = options.frame.link < 0 ? tip_frame(model, data) : options.frame;
  const Vec6 w = options.weights;
  const Vec lo = model.position_lower(), hi = model.position_upper();

  auto error_at = [&](const Vec& q) -> Vec6 {
    forward_kinematics(model, data, q);
    return pose_error(frame_placement(data, frame), target);
  };
  auto finish = [&](const Vec6& e, InverseKinematicsStatus status) {
    res.status = status;
    res.residual = std::sqrt(e.dot(w.cwiseProduct(e)));
    res.position_error = e.template head<3>().norm();
    res.rotation_error = e.template tail<3>().norm();
    res.at_limit = options.joint_limits &&
                   ((res.q.array() <= lo.array()) || (res.q.array() >= hi.array())).any();
    return res;
  };
  const bool valid =
      options.validate().ok && target.R.allFinite() && target.p.allFinite() && q0.allFinite();
  if (!valid) {
    // As inverse_kinematics(): q0 clamped, or the limits' midpoint where q0 is not finite.
    const InverseKinematicsResult<N, double> lm =
        inverse_kinematics(model, data, target, q0, options);
    return lm;
  }

  // The box: the model's limits where they are finite, else q0 +- 2 pi.
  OptimizeProblem p;
  p.lower.resize(N);
  p.upper.resize(N);
  p.x0.resize(N);
  for (int j = 0; j < N; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const bool bounded = options.joint_limits && std::isfinite(lo(j)) && std::isfinite(hi(j));
    p.lower[i] = bounded ? lo(j) : q0(j) - kTwoPi;
    p.upper[i] = bounded ? hi(j) : q0(j) + kTwoPi;
    p.x0[i] = std::clamp(q0(j), p.lower[i], p.upper[i]);
  }
  p.supplies_gradients = true;
  p.evaluate = [&](const std::vector<double>& x, bool gradients) {
    const Vec q = Eigen::Map<const Vec>(x.data());
    const Vec6 e = error_at(q);
    Evaluation ev;
    ev.objective = 0.5 * e.dot(w.cwiseProduct(e));
    ev.ok = e.allFinite();
    if (gradients) {
      // dE/dq = (de/dq)^T W e, de/dq = -G(e) J(q) (data is at q: error_at above).
      const Matrix<double, 6, N> A = pose_error_rate_map(e) * frame_jacobian(model, data, frame);
      const Vec g = -(A.transpose() * w.cwiseProduct(e));
      ev.objective_gradient.assign(g.data(), g.data() + N);
    }
    return ev;
  };
  OptimizeStage stage;
  stage.algorithm = "LD_SLSQP";
  stage.max_evaluations = options.max_iterations;
  stage.xtol_rel = 0.0;
  // Stop once E no longer falls by a fraction of the tolerance's cost: below that the
  // tolerance is met or out of reach.
  stage.ftol_abs = 1e-3 * 0.5 * options.tolerance * options.tolerance;
  OptimizeOptions o;
  o.stages = {stage};
  o.throw_on_failure = false;
  o.what = "inverse kinematics";
  const OptimizeResult r = optimize(p, o);
  res.q = Eigen::Map<const Vec>(r.x.data());
  res.iterations = r.evaluations;
  const Vec6 e = error_at(res.q);
  const bool done = std::sqrt(e.dot(w.cwiseProduct(e))) <= options.tolerance;
  const bool spent = !r.stages.empty() && r.stages.back().status == "NLOPT_MAXEVAL_REACHED";
  return finish(e, done    ? InverseKinematicsStatus::converged
                   : spent ? InverseKinematicsStatus::max_iterations
                           : InverseKinematicsStatus::stalled);
}

#define RTMANIP_IK_SLSQP(N)                                                \
  template InverseKinematicsResult<N, double> inverse_kinematics_slsqp<N>( \
      const SerialArmModel<N, double>&, const Placement<double>&,          \
      const std::type_identity_t<Vector<double, N>>&, const InverseKinematicsOptions<N, double>&);
RTMANIP_IK_SLSQP(1)
RTMANIP_IK_SLSQP(2)
RTMANIP_IK_SLSQP(3)
RTMANIP_IK_SLSQP(4)
RTMANIP_IK_SLSQP(5)
RTMANIP_IK_SLSQP(6)
RTMANIP_IK_SLSQP(7)
#undef RTMANIP_IK_SLSQP

}  // namespace rtmanip::solvers
