#pragma once
// What the task-space laws (cartesian_impedance.hpp, operational_space.hpp) share: the pose
// and twist errors of the task frame, and the posture PD acting in the task's null space
// through the dynamically consistent projector. noexcept, allocation-free.
//
//   e     = pose_error(x(q), x_d) = [p_d - p; log(R_d R^T)]   (core/pose.hpp)
//   e'    = [v_d; w_d] - J(q) q'
//   tau_0 = K_n (q_n - q) - D_n q'
//   N^T tau_0 = tau_0 - J^T Lambda (J M^-1 tau_0),   Lambda = (J M^-1 J^T)^-1,
// so that J M^-1 N^T tau_0 = 0: the posture torque gives the task frame no acceleration, it
// only moves the arm's self-motion (a 7-joint arm's elbow) towards the posture q_n.
#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

/// The null-space posture PD of a task-space law's gains (its keys nullspace_stiffness,
/// nullspace_damping and posture).
template <class Scalar, int N>
struct NullSpacePostureGains {
  Vector<Scalar, N> nullspace_stiffness = Vector<Scalar, N>::Zero();  ///< K_n (N m/rad)
  Vector<Scalar, N> nullspace_damping = Vector<Scalar, N>::Zero();    ///< D_n (N m s/rad)
  Vector<Scalar, N> posture = Vector<Scalar, N>::Zero();              ///< q_n

  [[nodiscard]] Validation validate_posture() const noexcept {
    auto non_negative = [](const auto& v) {
      return v.allFinite() && (v.array() >= Scalar(0)).all();
    };
    return first_failure(
        require(non_negative(nullspace_stiffness), "nullspace_stiffness",
                "must be finite and >= 0"),
        require(non_negative(nullspace_damping), "nullspace_damping", "must be finite and >= 0"),
        require(posture.allFinite(), "posture", "must be finite"));
  }
  /// tau_0 = K_n (q_n - q) - D_n q'.
  [[nodiscard]] Vector<Scalar, N> posture_torque(const Vector<Scalar, N>& q,
                                                 const Vector<Scalar, N>& qd) const noexcept {
    return nullspace_stiffness.cwiseProduct(posture - q) - nullspace_damping.cwiseProduct(qd);
  }
};

/// The task frame at q and its errors against the target of a reference whose first 12
/// entries are [p_d; w_R; v_d; w_d] (the rotation as a rotation vector, R_d = exp([w_R]x)).
template <class S, int N>
struct TaskError {
  TaskFrame<S, N> frame;
  Vector<S, 6> e;      ///< [p_d - p; log(R_d R^T)]
  Vector<S, 6> e_dot;  ///< [v_d; w_d] - J q'
};

template <TaskSpacePlant Model, class R>
[[nodiscard]] TaskError<typename Model::Scalar, Model::kInputs> task_error(
    const Model& model, const JointVectorOf<Model>& q, const JointVectorOf<Model>& qd,
    const R& r) noexcept {
  using S = typename Model::Scalar;
  const Placement<S> target{rotation_exp(Vector<S, 3>(r.template segment<3>(3))),
                            r.template head<3>()};
  TaskError<S, Model::kInputs> out{model.task_frame(q), {}, {}};
  out.e = pose_error(out.frame.pose, target);
  out.e_dot = r.template segment<6>(6) - out.frame.jacobian * qd;
  return out;
}

/// N^T tau_0 = tau_0 - J^T Lambda (J M^-1 tau_0), with m_inv_jt = M^-1 J^T and
/// `apply_lambda(v)` = Lambda v (the law's own task inertia: solved, or damped).
template <class S, int N, class ApplyLambda>
[[nodiscard]] Vector<S, N> null_space_projection(const Matrix<S, 6, N>& J,
                                                 const Matrix<S, N, 6>& m_inv_jt,
                                                 const Vector<S, N>& tau0,
                                                 ApplyLambda&& apply_lambda) noexcept {
  return tau0 - J.transpose() * apply_lambda(Vector<S, 6>(m_inv_jt.transpose() * tau0));
}

}  // namespace rtmanip
