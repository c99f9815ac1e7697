#pragma once
// Hybrid force/motion control of an N-joint arm's task frame: Cartesian impedance
// (cartesian_impedance.hpp) in every direction until the tool touches, then PI control of
// the force it applies along one direction n, with impedance kept in the others (Raibert
// and Craig's selection of force- and motion-controlled directions, IEEE/ASME J. Dyn. Sys.
// 103(2), 1981, here with the impedance wrench as the motion law, as in Siciliano and
// Villani, "Robot Force Control", 1999):
//     F    = K e + D e'                                  (the impedance wrench)
//     f    = -n . f_s                                    (the force applied along n)
//     F_n  = f_r + k_p (f_r - f) + k_i xi - d_n (n . v)   (once f has reached f_contact)
//     F   <- F + n (F_n - n . F)                          (F_n replaces F's part along n)
//     tau  = J^T F + g(q) [+ C q'] + N^T tau_0,     xi <- xi + dt (f_r - f),
// with f_s the force the environment exerts on the tool as the sensor at the task frame
// measures it (the measurement's wrench, in the task frame's axes), v = (J q')_1..3 the
// task frame's velocity, and n a unit direction in the base or, force_in_tool_frame, in
// the task frame (rotating with it). The switch is latched and bumpless: at the first
// sample with f >= f_contact the integral starts where F_n equals the impedance's n . F,
// and f_r ramps from that commanded force (not the measured one, which an impact spikes)
// to the reference force over force_ramp_time. |k_i xi| is held
// within integral_limit (anti-windup by clamping; 0: no limit). At rest in contact the
// integral leaves no steady force error (f = f_r) whatever the environment's stiffness.
//
// Measurement [q, q', f_s, m_s] (2N + 6: the joint state and the sensor's wrench);
// reference [p_d; w_R; v_d; w_d; f_d] (13: cartesian_impedance's target and the force
// reference along n). Command tau (N), clipped to +-u_max where set. Invalid gains, a bad
// dt or a non-finite input hold the last command and raise a fault; noexcept,
// allocation-free, float compiles.
#include <algorithm>
#include <cmath>

#include "rtmanip/control/cartesian_impedance.hpp"
#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/cartesian_reference.hpp"
#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class Scalar, int N>
struct HybridForceMotionGains : CartesianImpedanceGains<Scalar, N> {
  /// n: the force-controlled direction (normalised by the controller; not zero).
  Vector<Scalar, 3> force_direction = Vector<Scalar, 3>(Scalar(0), Scalar(0), Scalar(-1));
  bool force_in_tool_frame = false;  ///< n in the task frame's axes (else the base's)
  Scalar force_kp = Scalar(0);       ///< k_p (N/N)
  Scalar force_ki = Scalar(0);       ///< k_i (1/s)
  /// d_n (N s/m) along n in force control; < 0: the impedance damping's n^T D n.
  Scalar force_damping = Scalar(-1);
  Scalar contact_force = Scalar(1);    ///< f_contact (N, > 0): the switch to force control
  Scalar force_ramp_time = Scalar(0);  ///< s: f_r from the switch's command to f_d (0: a step)
  Scalar integral_limit = Scalar(0);   ///< N: |k_i xi| at most this (0: no limit)

  [[nodiscard]] Validation validate() const noexcept {
    const Scalar n = force_direction.norm();
    return first_failure(
        CartesianImpedanceGains<Scalar, N>::validate(),
        require(force_direction.allFinite() && n > Scalar(0), "force_direction",
                "must be a finite, non-zero vector"),
        require(non_negative_finite(force_kp), "force_kp", "must be finite and >= 0"),
        require(non_negative_finite(force_ki), "force_ki", "must be finite and >= 0"),
        require(std::isfinite(force_damping), "force_damping", "must be finite"),
        require(std::isfinite(contact_force) && contact_force > Scalar(0), "contact_force",
                "must be finite and > 0"),
        require(non_negative_finite(force_ramp_time), "force_ramp_time", "must be finite and >= 0"),
        require(non_negative_finite(integral_limit), "integral_limit", "must be finite and >= 0"));
  }
};

/// The reference vector [p_d; w_R; v_d; w_d; f_d] of a Cartesian sample and a force.
template <class S>
[[nodiscard]] Vector<S, 13> hybrid_force_motion_reference(const CartesianSample<S>& s,
                                                          S force) noexcept {
  Vector<S, 13> r;
  r << cartesian_impedance_reference(s), force;
  return r;
}

template <class ScalarT, int N, class Model>
requires TaskSpacePlant<Model> &&(Model::kInputs == N) class HybridForceMotion
    : public DiscreteController<HybridForceMotion<ScalarT, N, Model>, ScalarT, 2 * N + 6, 13, N> {
  using Base = DiscreteController<HybridForceMotion, ScalarT, 2 * N + 6, 13, N>;
  friend Base;

 public:
  using Scalar = ScalarT;
  using Vec = Vector<Scalar, N>;
  using Vec3 = Vector<Scalar, 3>;
  using Vec6 = Vector<Scalar, 6>;
  using Measurement = Vector<Scalar, 2 * N + 6>;  ///< [q, q', f_s, m_s]
  using Reference = Vector<Scalar, 13>;           ///< [p_d; w_R; v_d; w_d; f_d]
  using Command = Vec;
  using Gains = HybridForceMotionGains<Scalar, N>;

  HybridForceMotion(const Gains& gains, Scalar sample_time, const Model& model) noexcept
      : Base(sample_time, gains.validate().ok && valid_sample_time(sample_time)),
        gains_(gains),
        model_(model) {
    if (this->configured()) direction_ = gains_.force_direction.normalized();
    this->reset();
  }

  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  /// Force control along n has engaged (latched until reset()).
  [[nodiscard]] bool in_force_control() const noexcept { return force_control_; }
  /// The force the tool applied along n at the last step, f = -n . f_s (N).
  [[nodiscard]] Scalar applied_force() const noexcept { return applied_; }
  /// The force reference f_r of the last step (the ramp's value; f_d before the switch).
  [[nodiscard]] Scalar force_reference() const noexcept { return force_ref_; }
  /// n in the base at the last step.
  [[nodiscard]] const Vec3& force_direction_base() const noexcept { return direction_base_; }
  /// The integral xi (N s).
  [[nodiscard]] Scalar force_integral() const noexcept { return xi_; }
  [[nodiscard]] bool singular() const noexcept { return singular_; }

 private:
  [[nodiscard]] Command do_reset() noexcept {
    force_control_ = false;
    xi_ = Scalar(0);
    ramp_from_ = Scalar(0);
    ramp_elapsed_ = Scalar(0);
    applied_ = Scalar(0);
    force_ref_ = Scalar(0);
    direction_base_ = direction_;
    singular_ = false;
    return Command::Zero();
  }

  [[nodiscard]] Command do_step(const Measurement& y, const Reference& r, Scalar dt) noexcept {
    const Vec q = y.template head<N>(), qd = y.template segment<N>(N);
    const Vec3 f_s = y.template segment<3>(2 * N);
    const ImpedanceTerms<Scalar, N> t =
        impedance_terms(model_, static_cast<const CartesianImpedanceGains<Scalar, N>&>(gains_), q,
                        qd, Vector<Scalar, 12>(r.template head<12>()));
    singular_ = t.singular;
    const SquareMatrix<Scalar, 3>& R = t.task.frame.pose.R;
    direction_base_ = gains_.force_in_tool_frame ? Vec3(R * direction_) : direction_;
    const Vec3& n = direction_base_;
    applied_ = Scalar(0) - n.dot(R * f_s);  // +0 out of contact, not -0
    const Scalar f_d = r(12);

    Vec6 F = t.wrench;
    const Scalar impedance_n = n.dot(F.template head<3>());
    const bool switching = !force_control_ && applied_ >= gains_.contact_force;
    if (switching) {
      force_control_ = true;
      ramp_from_ = impedance_n;
      ramp_elapsed_ = Scalar(0);
    }
    if (!force_control_) {
      force_ref_ = f_d;
    } else {
      const Scalar T = gains_.force_ramp_time;
      force_ref_ = ramp_elapsed_ < T ? ramp_from_ + (f_d - ramp_from_) * (ramp_elapsed_ / T) : f_d;
      ramp_elapsed_ += dt;
      const Scalar error = force_ref_ - applied_;
      const Scalar v_n = n.dot(t.task.frame.jacobian.template topRows<3>() * qd);
      const Scalar d_n = gains_.force_damping >= Scalar(0)
                             ? gains_.force_damping
                             : Scalar(n.dot(t.damping.template topLeftCorner<3, 3>() * n));
      if (switching && gains_.force_ki > Scalar(0))
        xi_ = (impedance_n - force_ref_ - gains_.force_kp * error + d_n * v_n) / gains_.force_ki;
      const Scalar f_n = force_ref_ + gains_.force_kp * error + gains_.force_ki * xi_ - d_n * v_n;
      F.template head<3>() += n * (f_n - impedance_n);
      xi_ += dt * error;
      if (gains_.integral_limit > Scalar(0) && gains_.force_ki > Scalar(0)) {
        const Scalar bound = gains_.integral_limit / gains_.force_ki;
        xi_ = std::clamp(xi_, -bound, bound);
      }
    }
    const Command u = impedance_torque(
        model_, static_cast<const CartesianImpedanceGains<Scalar, N>&>(gains_), t, F, q, qd);
    return this->finite_and_limited(u, gains_.u_max, Fault::solver);
  }

  Gains gains_;
  Model model_;
  Vec3 direction_ = Vec3(Scalar(0), Scalar(0), Scalar(-1));
  Vec3 direction_base_ = Vec3(Scalar(0), Scalar(0), Scalar(-1));
  bool force_control_ = false;
  Scalar xi_ = Scalar(0);
  Scalar ramp_from_ = Scalar(0);
  Scalar ramp_elapsed_ = Scalar(0);
  Scalar applied_ = Scalar(0);
  Scalar force_ref_ = Scalar(0);
  bool singular_ = false;
};

}  // namespace rtmanip
