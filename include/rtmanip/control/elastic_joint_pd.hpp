#pragma once
// PD on the motors with gravity compensation at the set-point, for arms with elastic joints
// (P. Tomei, "A simple PD controller for robots with elastic joints", IEEE Trans. Automatic
// Control 36(10), 1991):
//     u = Kp (theta_d - theta) - Kd theta' + g(q_d),   theta_d = q_d + K^-1 g(q_d)
// where q_d is the links' set-point, K the joint stiffness and g the links' gravity torque.
// At q = q_d at rest the springs carry g(q_d) with theta = theta_d, so u = g(q_d) holds the
// arm there. Tomei proves the rest state globally asymptotically stable for Kp, Kd > 0 when
// the smallest eigenvalue of [[K, -K], [-K, K + Kp]] exceeds a bound alpha of the gravity
// torque's gradient (|dg/dq| <= alpha): stiff enough springs and a stiff enough PD.
// The law reads the motors only (collocated), not the links.
//
// Measurement [theta, theta'] (2N, the motors), reference q_d (N), command u (N), clipped
// to u_max where given. The model is any type with gravity(q) and joint_stiffness()
// (rtmanip/models/elastic_joint_arm.hpp). The faults, holds, sample checks and reset() are
// DiscreteController's (control/discrete_controller.hpp).
#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/step_guard.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class Scalar, int N>
struct ElasticJointPdGains {
  Vector<Scalar, N> kp = Vector<Scalar, N>::Zero();     ///< on the motor angle (N m / rad)
  Vector<Scalar, N> kd = Vector<Scalar, N>::Zero();     ///< on the motor rate (N m s / rad)
  Vector<Scalar, N> u_max = Vector<Scalar, N>::Zero();  ///< 0 = no limit on that motor
  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(
        require(kp.allFinite() && (kp.array() > 0).all(), "kp", "must be finite and > 0"),
        require(kd.allFinite() && (kd.array() > 0).all(), "kd", "must be finite and > 0"),
        require(u_max.allFinite() && (u_max.array() >= 0).all(), "u_max",
                "must be finite and >= 0 (0 = no limit)"));
  }
};

/// A model the law can compensate: the links' gravity torque and the joints' stiffness.
template <class M, class Scalar, int N>
concept ElasticJointModel = requires(const M& m, const Vector<Scalar, N>& q) {
  { m.gravity(q) } -> std::convertible_to<Vector<Scalar, N>>;
  { m.joint_stiffness() } -> std::convertible_to<Vector<Scalar, N>>;
};

template <class ScalarT, int N, class Model>
requires ElasticJointModel<Model, ScalarT, N>
class ElasticJointPd
    : public DiscreteController<ElasticJointPd<ScalarT, N, Model>, ScalarT, 2 * N, N, N> {
  using Base = DiscreteController<ElasticJointPd, ScalarT, 2 * N, N, N>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Vec = Vector<Scalar, N>;
  using Measurement = Vector<Scalar, 2 * N>;  ///< [theta, theta']
  using Reference = Vec;                      ///< q_d
  using Command = Vec;
  using Gains = ElasticJointPdGains<Scalar, N>;

  ElasticJointPd(const Gains& gains, Scalar sample_time, const Model& model) noexcept
      : Base(sample_time, gains.validate().ok && valid_sample_time(sample_time) &&
                              model.joint_stiffness().allFinite() &&
                              (model.joint_stiffness().array() > 0).all()),
        gains_(gains),
        model_(model) {
    this->reset();
  }

  /// theta_d: the motor angles that hold the links at q_d.
  [[nodiscard]] Vec motor_setpoint(const Reference& q_d) const noexcept {
    return q_d + model_.gravity(q_d).cwiseQuotient(model_.joint_stiffness());
  }
  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }

 private:
  /// One accepted update (the guard has passed; see DiscreteController::step).
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& q_d,
                                Scalar /*dt*/) noexcept {
    const Vec g_d = model_.gravity(q_d);
    const Vec theta_d = q_d + g_d.cwiseQuotient(model_.joint_stiffness());
    Command u = gains_.kp.cwiseProduct(theta_d - y.template head<N>()) -
                gains_.kd.cwiseProduct(y.template tail<N>()) + g_d;
    return this->finite_and_limited(u, gains_.u_max, Fault::solver);
  }

  Gains gains_;
  Model model_;
};

}  // namespace rtmanip
