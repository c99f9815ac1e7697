#pragma once
// Computed-torque control (inverse-dynamics PD) of an N-joint arm:
//     e = q_d - q,   e' = q_d' - q',   v = q_d'' + Kd e' + Kp e,
//     u = M(q) v + b(q, q') [+ tau_f(q' + psi h v)],   clipped to +-u_max where a limit is set,
// with b = C(q, q') q' + g(q) the bias torque of the controller's model and tau_f its joint
// friction where the model offers one (core/concepts.hpp, FrictionPlant: SerialArmPlant) and
// Gains::friction_compensation is set (the default). On the exact model (and no saturation)
// the closed loop is N decoupled linear systems e'' + Kd e' + Kp e = 0, so Kp = w^2,
// Kd = 2 zeta w place both poles of each joint. The model is any type with mass_matrix(q)
// and bias(q, q') (core/concepts.hpp, InverseDynamicsPlant), e.g. SerialArmPlant<N, S> or
// DhArm<N, S>.
//
// Friction compensation. The friction is taken at the measured q', not the desired q_d':
// only then is u the model's inverse dynamics at the measured state, so that the error
// equation above holds; at q_d' the difference tau_f(q_d') - tau_f(q') stays in the loop as
// a disturbance that depends on the velocity error and on M(q) joint by joint (the joints
// are no longer decoupled, the poles move), and at a set point (q_d' = 0) nothing would be
// compensated. The price is that noise on a measured q' passes through the Coulomb slope
// coulomb / width near q' = 0.
// It is taken at the measured q' advanced by the part psi of the velocity change h v that
// the held command asks for over the sample (h the step's dt), because the friction changes
// within the sample as q' does and a held torque cannot follow it: for joint i with the
// friction linearised at q' (slope D_i, friction_slope) and M, b frozen over the sample,
// u_i = (M v)_i + b_i + tau_f,i(q') + Delta_i accelerates the joint as
// M_ii s' = M_ii v_i + Delta_i - D_i s (s = the change of q'_i since the sample), so that
// s(h) = h v_i (the velocity change the design assumes) needs Delta_i = D_i h psi(x_i) v_i,
//     psi(x) = 1 / (1 - e^-x) - 1 / x,   x_i = h D_i / M_ii,
// and tau_f,i(q'_i) + D_i psi h v_i is tau_f,i at q'_i + psi h v_i to first order. psi runs
// from 1/2 (x -> 0: the friction at the sample's mean velocity) to 1 (x -> infinity: a joint
// whose friction time constant M_ii / D_i is far below h reaches its new velocity at once,
// and the friction there is what the held command must pay), and h -> 0 leaves tau_f(q').
// On the xArm 7's URDF (wrist x = 14 moving, 730 at rest; config/serial_arm/
// xarm7_computed_torque.yaml, integrated by CVODE) tau_f(q') alone leaves the wrist up to
// 0.107 rad behind its 0.8 rad move, with psi 6.2e-5 rad, as little as the other joints
// (3.5e-5..6.1e-5) and the same arm without friction (7.1e-5) (docs/serial_arm.md, "Joint
// friction").
// Measurement [q, q'] (2N), reference [q_d, q_d', q_d''] (3N), command u (N).
//
// Invalid gains, a bad dt or a NaN/Inf input hold the last command and raise a fault
// (core/step_guard.hpp); step() is noexcept and never allocates (the model's algorithms
// are fixed-size). The skeleton (faults, holds, sample checks, reset()) is
// DiscreteController's (control/discrete_controller.hpp).
#include <cmath>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/step_guard.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class Scalar, int N>
struct ComputedTorqueGains {
  Vector<Scalar, N> kp = Vector<Scalar, N>::Zero();     ///< 1/s^2
  Vector<Scalar, N> kd = Vector<Scalar, N>::Zero();     ///< 1/s
  Vector<Scalar, N> u_max = Vector<Scalar, N>::Zero();  ///< 0 = no limit on that joint
  /// Add the model's tau_f at the measured q' advanced over the sample (a FrictionPlant
  /// model; ignored otherwise).
  bool friction_compensation = true;
  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(require(kp.allFinite() && (kp.array() >= Scalar(0)).all(), "kp",
                                 "kp must be finite and >= 0"),
                         require(kd.allFinite() && (kd.array() >= Scalar(0)).all(), "kd",
                                 "kd must be finite and >= 0"),
                         require(u_max.allFinite() && (u_max.array() >= Scalar(0)).all(), "u_max",
                                 "must be finite and >= 0 (0 = no limit)"));
  }
};

/// psi(x) = 1 / (1 - e^-x) - 1 / x for x >= 0 (see above): 1/2 at 0, 1 at infinity; the
/// series 1/2 + x/12 - x^3/720 + x^5/30240 below x = 0.1 (truncation < 1e-13, where the
/// closed form would cancel).
template <class Scalar>
[[nodiscard]] Scalar held_friction_fraction(Scalar x) noexcept {
  if (!(x >= Scalar(0))) return Scalar(0.5);
  if (x < Scalar(0.1)) {
    const Scalar x2 = x * x;
    return Scalar(0.5) +
           x * (Scalar(1) / Scalar(12) - x2 * (Scalar(1) / Scalar(720) - x2 / Scalar(30240)));
  }
  return Scalar(1) / -std::expm1(-x) - Scalar(1) / x;
}

template <class ScalarT, int N, class Model>
class ComputedTorqueController
    : public DiscreteController<ComputedTorqueController<ScalarT, N, Model>, ScalarT, 2 * N, 3 * N,
                                N> {
  using Base = DiscreteController<ComputedTorqueController, ScalarT, 2 * N, 3 * N, N>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Vec = Vector<Scalar, N>;
  using Measurement = Vector<Scalar, 2 * N>;
  using Reference = Vector<Scalar, 3 * N>;  ///< [q_d, q_d', q_d'']
  using Command = Vec;
  using Gains = ComputedTorqueGains<Scalar, N>;

  ComputedTorqueController(const Gains& gains, Scalar sample_time, const Model& model) noexcept
      : Base(sample_time, gains.validate().ok && valid_sample_time(sample_time)),
        gains_(gains),
        model_(model) {
    this->reset();
  }

  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }

 private:
  /// One accepted update with the measured sample time dt (the guard has passed; see
  /// DiscreteController::step).
  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    const Vec q = y.template head<N>();
    const Vec qd = y.template tail<N>();
    const Vec e = r.template head<N>() - q;
    const Vec ed = r.template segment<N>(N) - qd;
    const Vec v = r.template tail<N>() + gains_.kd.cwiseProduct(ed) + gains_.kp.cwiseProduct(e);
    const SquareMatrix<Scalar, N> M = model_.mass_matrix(q);
    Command u = M * v + model_.bias(q, qd);
    if constexpr (FrictionPlant<Model>) {
      if (gains_.friction_compensation && model_.has_friction()) {
        const Vec slope = model_.friction_slope(qd);
        Vec ahead;
        for (int i = 0; i < N; ++i)
          ahead(i) = qd(i) + held_friction_fraction(dt * slope(i) / M(i, i)) * dt * v(i);
        u += model_.friction(ahead);
      }
    }
    // The model failed at this state: hold.
    return this->finite_and_limited(u, gains_.u_max, Fault::non_finite_input);
  }

  Gains gains_;
  Model model_;
};

}  // namespace rtmanip
