#pragma once
// Computed-torque control (inverse-dynamics PD) of an N-joint arm:
//     e = q_d - q,   e' = q_d' - q',
//     u = M(q) (q_d'' + Kd e' + Kp e) + b(q, q'),   clipped to +-u_max where a limit is set,
// with b = C(q, q') q' + g(q) the bias torque of the controller's model. On the exact model
// (and no saturation) the closed loop is N decoupled linear systems e'' + Kd e' + Kp e = 0,
// so Kp = w^2, Kd = 2 zeta w place both poles of each joint. The model is any type with
// mass_matrix(q) and bias(q, q') (core/concepts.hpp, InverseDynamicsPlant), e.g.
// SerialArmPlant<N, S> or DhArm<N, S>; friction is not compensated.
// Measurement [q, q'] (2N), reference [q_d, q_d', q_d''] (3N), command u (N).
//
// Invalid gains, a bad dt or a NaN/Inf input hold the last command and raise a fault
// (core/step_guard.hpp); step() is noexcept and never allocates (the model's algorithms
// are fixed-size).
#include <cmath>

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
  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(
        require(kp.allFinite() && (kp.array() >= Scalar(0)).all(), "kp", "kp must be finite and >= 0"),
        require(kd.allFinite() && (kd.array() >= Scalar(0)).all(), "kd", "kd must be finite and >= 0"),
        require(u_max.allFinite() && (u_max.array() >= Scalar(0)).all(), "u_max",
                "must be finite and >= 0 (0 = no limit)"));
  }
};

template <class ScalarT, int N, class Model>
class ComputedTorqueController {
 public:
  using Scalar = ScalarT;
  using Vec = Vector<Scalar, N>;
  using Measurement = Vector<Scalar, 2 * N>;
  using Reference = Vector<Scalar, 3 * N>;  ///< [q_d, q_d', q_d'']
  using Command = Vec;
  using Gains = ComputedTorqueGains<Scalar, N>;

  ComputedTorqueController(const Gains& gains, Scalar sample_time, const Model& model) noexcept
      : gains_(gains), h_(sample_time), model_(model),
        configured_(gains.validate().ok && valid_sample_time(sample_time)) {
    reset();
  }

  void reset() noexcept {
    u_.setZero();
    faults_.clear();
    guard_.reset();
  }

  /// Dropout and jitter checks (rtmanip/core/sample_monitor.hpp); both off by default.
  void set_sample_checks(const SampleChecks<Scalar>& checks) noexcept { guard_.configure(checks); }
  [[nodiscard]] const SampleChecks<Scalar>& sample_checks() const noexcept { return guard_.checks(); }

  /// One update at the nominal sample time.
  [[nodiscard]] Command step(const Measurement& y, const Reference& r) noexcept { return step(y, r, h_); }

  /// One update with a measured sample time dt.
  [[nodiscard]] Command step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    if (guard_.holds(faults_, configured_, dt, h_, y.allFinite() && r.allFinite(), y)) return u_;
    const Vec q = y.template head<N>();
    const Vec qd = y.template tail<N>();
    const Vec e = r.template head<N>() - q;
    const Vec ed = r.template segment<N>(N) - qd;
    const Vec v = r.template tail<N>() + gains_.kd.cwiseProduct(ed) + gains_.kp.cwiseProduct(e);
    Command u = model_.mass_matrix(q) * v + model_.bias(q, qd);
    if (!u.allFinite()) {  // the model failed at this state: hold
      faults_.hold(Fault::non_finite_input);
      return u_;
    }
    clip_command(u, gains_.u_max, faults_);
    u_ = u;
    return u_;
  }

  [[nodiscard]] const Command& last_command() const noexcept { return u_; }
  [[nodiscard]] const FaultStatus& faults() const noexcept { return faults_; }
  [[nodiscard]] Scalar sample_time() const noexcept { return h_; }
  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }

 private:
  Gains gains_;
  Scalar h_;
  Model model_;
  bool configured_;
  Command u_;
  FaultStatus faults_;
  StepGuard<Scalar, 2 * N> guard_;
};

}  // namespace rtmanip
