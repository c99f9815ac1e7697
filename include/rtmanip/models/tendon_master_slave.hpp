#pragma once
// Tendon-driven master-slave teleoperator (seed 002: Kang and Yoon, "Tendon design for a
// master-slave manipulator in consideration of a constrained force-reflection control
// structure", 2009).
//
// Two models live here.
//
// 1. TendonJoint: one tendon-driven joint of eq. (1). A motor pulley (J_m, radius r_m) drives
//    a reducer pulley (J_r, radii r_a, r_b) through a pre-tensioned tendon loop of stiffness
//    k_a per strand, and the reducer drives the link pulley (J_l, radius r_l) through a second
//    loop of stiffness k_b. Both strands of a loop stay in tension, so each loop acts as a
//    torsional spring 2 k r r'. Tendon mass is neglected.
//        J_m th_m'' + 2 k_a r_m (r_m th_m - r_a th_r)                            = tau_m
//        J_r th_r'' + 2 k_a r_a (r_a th_r - r_m th_m) + 2 k_b r_b (r_b th_r - r_l th_l) = 0
//        J_l th_l'' + 2 k_b r_l (r_l th_l - r_b th_r)                            = 0
//    State [th_m, th_r, th_l, rates] (rad, rad/s); input [tau_m] (N m); output = state.
//    As J_r -> 0 the reducer is condensed statically; with equal radii r this gives eq. (2)
//    with the equivalent stiffness K = 2 r^2 k_a k_b / (k_a + k_b) (N m/rad).
//
// 2. TendonMasterSlave: the master-slave pair of eq. (3), each side an eq. (2) joint:
//        J1 th1'' + Km (th1 - thm) + cm (th1' - thm') = tau_h      master link
//        Jm thm'' + Km (thm - th1) + cm (thm' - th1') = tau_mc     master drive
//        Js ths'' + Ks (ths - th2) + cs (ths' - th2') = tau_sc     slave drive
//        J2 th2'' + Ks (th2 - ths) + cs (th2' - ths') = tau_e      slave link
//    State x = [th1, thm, ths, th2, th1', thm', ths', th2'] (rad, rad/s), kDof = 4.
//    Input u = [tau_mc, tau_sc] (N m): the two drive torques from the controller.
//    Output y = [thm, ths, thm', ths'] (rad, rad/s): the only measured variables (sec. 3.1).
//    The tendon damping cm, cs (N m s/rad) is optional and zero by default, as in the paper.
//
//    Operator (tau_h on the master link), one of
//      - torque:            tau_h = `operator_torque` for t >= `onset_time`, else 0;
//      - prescribed_motion: th1(t) is imposed (the master link is driven kinematically, as in
//        the paper's simulation 3): a step of `step_amplitude` at `onset_time` filtered by a
//        low-pass of -3 dB bandwidth `filter_bandwidth_hz`, of order 1 (w/(s + w)) or 2
//        (Butterworth, w^2/(s^2 + sqrt(2) w s + w^2)). The th1 entries of the state then only
//        record the imposed motion; the master drive sees th1(t) exactly. The operator
//        torque this takes is prescribed_operator_torque(t, x).
//
//    Environment (tau_e on the slave link): an optional unilateral wall at th2 = th_wall that
//    blocks motion towards larger th2. With penetration d = th2 - th_wall, the contact is a
//    Kelvin-Voigt spring-damper that only pushes:
//        tau_e = -max(0, Kc d + Cc d')  for d > 0,   tau_e = 0  for d <= 0.
//    At the contact instant (d = 0, d' = v > 0) the contact torque therefore jumps from 0 to
//    Cc v: the impact peak of the paper's Fig. 8. The model never pulls: when Kc d + Cc d'
//    turns negative during a rebound the torque is clipped at zero. Both switching surfaces
//    are declared as events for CVODE's root finding: g0 = d (contact starts or ends) and
//    g1 = Kc d + Cc d' (the no-pull clip engages or releases; harmless when d < 0).
//
#include <cmath>

#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/reference.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

// ------------------------------------------------------------------------------------------
// One tendon-driven joint, eq. (1).

template <class Scalar = double>
struct TendonJointParams {
  Scalar motor_inertia = Scalar(1152e-6);  ///< J_m (kg m^2)
  Scalar reducer_inertia = Scalar(1e-6);   ///< J_r (kg m^2), > 0 for the 3-DOF model
  Scalar link_inertia = Scalar(318.5e-6);  ///< J_l (kg m^2)
  Scalar k_a = Scalar(1e5);                ///< motor-reducer tendon stiffness per strand (N/m)
  Scalar k_b = Scalar(1e5);                ///< reducer-link tendon stiffness per strand (N/m)
  Scalar r_motor = Scalar(0.02);           ///< r_m (m)
  Scalar r_a = Scalar(0.02);               ///< reducer radius on the motor side (m)
  Scalar r_b = Scalar(0.02);               ///< reducer radius on the link side (m)
  Scalar r_link = Scalar(0.02);            ///< r_l (m)

  [[nodiscard]] Validation validate() const noexcept {
    if (!positive_finite(motor_inertia))
      return Validation::failure("motor_inertia", "motor_inertia must be finite and > 0");
    if (!positive_finite(reducer_inertia))
      return Validation::failure("reducer_inertia", "reducer_inertia must be finite and > 0");
    if (!positive_finite(link_inertia))
      return Validation::failure("link_inertia", "link_inertia must be finite and > 0");
    if (!positive_finite(k_a)) return Validation::failure("k_a", "k_a must be finite and > 0");
    if (!positive_finite(k_b)) return Validation::failure("k_b", "k_b must be finite and > 0");
    if (!positive_finite(r_motor) || !positive_finite(r_a) || !positive_finite(r_b) ||
        !positive_finite(r_link))
      return Validation::failure("r_motor", "pulley radii must be finite and > 0");
    return {};
  }

  /// The 3x3 stiffness matrix of eq. (1) in [th_m, th_r, th_l].
  [[nodiscard]] SquareMatrix<Scalar, 3> stiffness_matrix() const noexcept {
    const Scalar ka = Scalar(2) * k_a, kb = Scalar(2) * k_b;
    SquareMatrix<Scalar, 3> k;
    k << ka * r_motor * r_motor, -ka * r_motor * r_a, Scalar(0), -ka * r_a * r_motor,
        ka * r_a * r_a + kb * r_b * r_b, -kb * r_b * r_link, Scalar(0), -kb * r_link * r_b,
        kb * r_link * r_link;
    return k;
  }
  [[nodiscard]] SquareMatrix<Scalar, 3> mass_matrix() const noexcept {
    return Vector<Scalar, 3>(motor_inertia, reducer_inertia, link_inertia).asDiagonal();
  }

  /// The J_r -> 0 limit of eq. (1): static condensation of th_r, any radii. The result is
  /// the 2x2 stiffness matrix in [th_m, th_l]; with equal radii it is [[K, -K], [-K, K]].
  [[nodiscard]] SquareMatrix<Scalar, 2> condensed_stiffness() const noexcept {
    const SquareMatrix<Scalar, 3> k = stiffness_matrix();
    SquareMatrix<Scalar, 2> kc;
    const Scalar krr = k(1, 1);
    kc(0, 0) = k(0, 0) - k(0, 1) * k(1, 0) / krr;
    kc(0, 1) = k(0, 2) - k(0, 1) * k(1, 2) / krr;
    kc(1, 0) = k(2, 0) - k(2, 1) * k(1, 0) / krr;
    kc(1, 1) = k(2, 2) - k(2, 1) * k(1, 2) / krr;
    return kc;
  }
};

/// Equivalent stiffness of eq. (2), K = 2 r^2 k_a k_b / (k_a + k_b) (equal radii r).
template <class Scalar>
[[nodiscard]] constexpr Scalar equivalent_tendon_stiffness(Scalar k_a, Scalar k_b,
                                                           Scalar r) noexcept {
  return Scalar(2) * r * r * k_a * k_b / (k_a + k_b);
}

/// The joint of eq. (1) as a plant: state [th_m, th_r, th_l, rates], input [tau_m].
template <class ScalarT = double>
class TendonJoint : public PlantTypes<ScalarT, 6, 1, 6> {
 public:
  using Base = PlantTypes<ScalarT, 6, 1, 6>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  static constexpr int kDof = 3;

  explicit TendonJoint(const TendonJointParams<Scalar>& p = {}) noexcept
      : p_(p), k_(p.stiffness_matrix()) {}

  // eq. (1)
  [[nodiscard]] State derivative(Scalar /*t*/, const State& x, const Input& u) const noexcept {
    const Vector<Scalar, 3> q = x.template head<3>();
    const Vector<Scalar, 3> f = Vector<Scalar, 3>(u(0), Scalar(0), Scalar(0)) - k_ * q;
    State dx;
    dx.template head<3>() = x.template tail<3>();
    dx(3) = f(0) / p_.motor_inertia;
    dx(4) = f(1) / p_.reducer_inertia;
    dx(5) = f(2) / p_.link_inertia;
    return dx;
  }
  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept { return x; }

  /// T + V: kinetic energy of the three pulleys plus the strain energy of both loops.
  [[nodiscard]] Scalar energy(const State& x) const noexcept {
    const Vector<Scalar, 3> q = x.template head<3>();
    const Vector<Scalar, 3> w = x.template tail<3>();
    return Scalar(0.5) * (w.dot(p_.mass_matrix() * w) + q.dot(k_ * q));
  }
  [[nodiscard]] const TendonJointParams<Scalar>& params() const noexcept { return p_; }

 private:
  TendonJointParams<Scalar> p_;
  SquareMatrix<Scalar, 3> k_;
};

// ------------------------------------------------------------------------------------------
// The master-slave pair, eq. (3).

/// Inertias and tendon stiffnesses of one master-slave joint pair (Table 1 by default).
template <class Scalar = double>
struct MasterSlaveParams {
  Scalar j1 = Scalar(318.5e-6);  ///< master link inertia J1 (kg m^2)
  Scalar jm = Scalar(1152e-6);   ///< master drive inertia Jm (kg m^2)
  Scalar js = Scalar(1152e-6);   ///< slave drive inertia Js (kg m^2)
  Scalar j2 = Scalar(318.5e-6);  ///< slave link inertia J2 (kg m^2)
  Scalar km = Scalar(70.6);      ///< master tendon equivalent stiffness Km (N m/rad)
  Scalar ks = Scalar(70.6);      ///< slave tendon equivalent stiffness Ks (N m/rad)
  Scalar cm = Scalar(0);         ///< master tendon damping (N m s/rad), optional
  Scalar cs = Scalar(0);         ///< slave tendon damping (N m s/rad), optional

  [[nodiscard]] Validation validate() const noexcept {
    if (!positive_finite(j1))
      return Validation::failure("j1", "j1 (master link inertia) must be finite and > 0");
    if (!positive_finite(jm))
      return Validation::failure("jm", "jm (master drive inertia) must be finite and > 0");
    if (!positive_finite(js))
      return Validation::failure("js", "js (slave drive inertia) must be finite and > 0");
    if (!positive_finite(j2))
      return Validation::failure("j2", "j2 (slave link inertia) must be finite and > 0");
    if (!positive_finite(km))
      return Validation::failure("km", "km (master tendon stiffness) must be finite and > 0");
    if (!positive_finite(ks))
      return Validation::failure("ks", "ks (slave tendon stiffness) must be finite and > 0");
    if (!non_negative_finite(cm))
      return Validation::failure("cm", "cm (master tendon damping) must be >= 0");
    if (!non_negative_finite(cs))
      return Validation::failure("cs", "cs (slave tendon damping) must be >= 0");
    return {};
  }
};

enum class OperatorMode { torque, prescribed_motion };

/// What the operator does at the master link.
template <class Scalar = double>
struct OperatorParams {
  OperatorMode mode = OperatorMode::torque;
  Scalar torque = Scalar(0);               ///< tau_h (N m), torque mode
  Scalar onset_time = Scalar(0);           ///< t at which the torque or the step starts (s)
  Scalar step_amplitude = Scalar(0);       ///< prescribed motion: final th1 (rad)
  Scalar filter_bandwidth_hz = Scalar(1);  ///< prescribed motion: -3 dB bandwidth (Hz)
  int filter_order = 1;                    ///< prescribed motion: 1 or 2 (Butterworth)

  [[nodiscard]] Validation validate() const noexcept {
    if (!std::isfinite(torque))
      return Validation::failure("torque", "operator torque must be finite");
    if (!std::isfinite(onset_time))
      return Validation::failure("onset_time_s", "operator onset_time must be finite");
    if (mode == OperatorMode::prescribed_motion) {
      if (!std::isfinite(step_amplitude))
        return Validation::failure("step_amplitude", "step_amplitude must be finite");
      if (!positive_finite(filter_bandwidth_hz))
        return Validation::failure("filter_bandwidth_hz",
                                   "filter_bandwidth_hz must be finite and > 0");
      if (filter_order != 1 && filter_order != 2)
        return Validation::failure("filter_order", "filter_order must be 1 or 2");
    }
    return {};
  }
};

/// A unilateral wall at the slave link (blocks th2 > position).
template <class Scalar = double>
struct WallParams {
  bool enabled = false;
  Scalar position = Scalar(0);   ///< th_wall (rad)
  Scalar stiffness = Scalar(0);  ///< Kc (N m/rad)
  Scalar damping = Scalar(0);    ///< Cc (N m s/rad)

  [[nodiscard]] Validation validate() const noexcept {
    if (!enabled) return {};
    if (!std::isfinite(position))
      return Validation::failure("position_deg", "wall position must be finite");
    if (!positive_finite(stiffness))
      return Validation::failure("stiffness", "wall stiffness must be finite and > 0");
    if (!non_negative_finite(damping))
      return Validation::failure("damping", "wall damping must be >= 0");
    return {};
  }
};

/// The low-pass filtered step th1_ref(t) and its first two derivatives (rad, rad/s, rad/s^2).
template <class Scalar>
struct FilteredStep {
  Scalar position;
  Scalar rate;
  Scalar acceleration;
};

template <class Scalar>
[[nodiscard]] FilteredStep<Scalar> filtered_step(const OperatorParams<Scalar>& op,
                                                 Scalar t) noexcept {
  // Right-continuous at the onset: for a first-order filter the rate jumps to a w there.
  const Scalar w = Scalar(2) * Scalar(3.14159265358979323846) * op.filter_bandwidth_hz;
  const FilteredStepValue<Scalar> f =
      filtered_step_response(op.step_amplitude, w, op.filter_order, t - op.onset_time);
  return {f.value, f.rate, f.acceleration};
}

template <class ScalarT = double>
class TendonMasterSlave : public PlantTypes<ScalarT, 8, 2, 4> {
 public:
  using Base = PlantTypes<ScalarT, 8, 2, 4>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  static constexpr int kDof = 4;
  static constexpr int kEvents = 2;
  static constexpr bool kMasterSlave = true;  ///< a teleoperator pair (core/concepts.hpp)
  // Indices into the state.
  static constexpr int kTheta1 = 0, kThetaM = 1, kThetaS = 2, kTheta2 = 3;

  TendonMasterSlave() noexcept = default;
  TendonMasterSlave(const MasterSlaveParams<Scalar>& p, const OperatorParams<Scalar>& op = {},
                    const WallParams<Scalar>& wall = {}) noexcept
      : p_(p), op_(op), wall_(wall) {}

  /// All parameters together; check this before simulating.
  [[nodiscard]] Validation validate() const noexcept {
    if (const Validation c = p_.validate(); !c.ok) return c;
    if (const Validation c = op_.validate(); !c.ok) return c;
    return wall_.validate();
  }

  /// Contact torque the wall exerts, as a positive push magnitude (N m): tau_e = -this.
  [[nodiscard]] Scalar contact_torque(const State& x) const noexcept {
    if (!wall_.enabled) return Scalar(0);
    const Scalar d = x(kTheta2) - wall_.position;
    if (!(d > Scalar(0))) return Scalar(0);
    const Scalar f = wall_.stiffness * d + wall_.damping * x(4 + kTheta2);
    return f > Scalar(0) ? f : Scalar(0);  // pushes only, never pulls
  }

  /// tau_h in torque mode (N m).
  [[nodiscard]] Scalar operator_torque(Scalar t) const noexcept {
    return (op_.mode == OperatorMode::torque && t >= op_.onset_time) ? op_.torque : Scalar(0);
  }

  /// Prescribed mode: the torque the operator applies so that th1 follows the filtered step,
  /// from the first row of eq. (3.1): tau_h = J1 th1'' + Km (th1 - thm) + cm (th1' - thm').
  [[nodiscard]] Scalar prescribed_operator_torque(Scalar t, const State& x) const noexcept {
    const FilteredStep<Scalar> r = filtered_step(op_, t);
    return p_.j1 * r.acceleration + p_.km * (r.position - x(kThetaM)) +
           p_.cm * (r.rate - x(4 + kThetaM));
  }

  // eq. (3.1), (3.2)
  [[nodiscard]] State derivative(Scalar t, const State& x, const Input& u) const noexcept {
    Scalar th1 = x(kTheta1), w1 = x(4 + kTheta1);
    Scalar a1 = Scalar(0);
    const bool prescribed = op_.mode == OperatorMode::prescribed_motion;
    if (prescribed) {
      const FilteredStep<Scalar> r = filtered_step(op_, t);
      th1 = r.position;
      w1 = r.rate;
      a1 = r.acceleration;
    }
    const Scalar thm = x(kThetaM), ths = x(kThetaS), th2 = x(kTheta2);
    const Scalar wm = x(4 + kThetaM), ws = x(4 + kThetaS), w2 = x(4 + kTheta2);
    const Scalar master_tendon = p_.km * (th1 - thm) + p_.cm * (w1 - wm);  // torque on drive
    const Scalar slave_tendon = p_.ks * (ths - th2) + p_.cs * (ws - w2);   // torque on link
    const Scalar tau_e = -contact_torque(x);
    State dx;
    dx(kTheta1) = w1;
    dx(kThetaM) = wm;
    dx(kThetaS) = ws;
    dx(kTheta2) = w2;
    dx(4 + kTheta1) = prescribed ? a1 : (operator_torque(t) - master_tendon) / p_.j1;
    dx(4 + kThetaM) = (u(0) + master_tendon) / p_.jm;
    dx(4 + kThetaS) = (u(1) - slave_tendon) / p_.js;
    dx(4 + kTheta2) = (tau_e + slave_tendon) / p_.j2;
    return dx;
  }

  /// The measured variables: drive angles and rates [thm, ths, thm', ths'].
  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept {
    return Output(x(kThetaM), x(kThetaS), x(4 + kThetaM), x(4 + kThetaS));
  }
  /// The actuated joints are the two drives: [thm, ths, thm', ths'].
  [[nodiscard]] Output joint_state(const State& x) const noexcept { return output(Scalar(0), x); }

  /// Switching functions for CVODE's root finding (see the header comment).
  [[nodiscard]] Vector<double, kEvents> events(double /*t*/, const State& x) const {
    if (!wall_.enabled) return Vector<double, kEvents>(1.0, 1.0);
    const double d = static_cast<double>(x(kTheta2) - wall_.position);
    return Vector<double, kEvents>(
        d, static_cast<double>(wall_.stiffness) * d +
               static_cast<double>(wall_.damping) * static_cast<double>(x(4 + kTheta2)));
  }

  /// T + V of the mechanism: kinetic energy of the four bodies, strain energy of the two
  /// tendons and of the wall spring while it is compressed.
  [[nodiscard]] Scalar energy(const State& x) const noexcept {
    const Scalar dm = x(kTheta1) - x(kThetaM), ds = x(kThetaS) - x(kTheta2);
    Scalar e = Scalar(0.5) * (p_.j1 * x(4) * x(4) + p_.jm * x(5) * x(5) + p_.js * x(6) * x(6) +
                              p_.j2 * x(7) * x(7) + p_.km * dm * dm + p_.ks * ds * ds);
    if (wall_.enabled) {
      const Scalar d = x(kTheta2) - wall_.position;
      if (d > Scalar(0)) e += Scalar(0.5) * wall_.stiffness * d * d;
    }
    return e;
  }

  /// A state consistent with the operator model: in prescribed mode th1, th1' are set to the
  /// imposed motion at t (at the onset of a first-order filter, the right-hand rate a w).
  [[nodiscard]] State consistent_state(Scalar t, State x) const noexcept {
    if (op_.mode == OperatorMode::prescribed_motion) {
      const FilteredStep<Scalar> r = filtered_step(op_, t);
      x(kTheta1) = r.position;
      x(4 + kTheta1) = r.rate;
    }
    return x;
  }

  [[nodiscard]] const MasterSlaveParams<Scalar>& params() const noexcept { return p_; }
  [[nodiscard]] const OperatorParams<Scalar>& operator_params() const noexcept { return op_; }
  [[nodiscard]] const WallParams<Scalar>& wall() const noexcept { return wall_; }

 private:
  MasterSlaveParams<Scalar> p_{};
  OperatorParams<Scalar> op_{};
  WallParams<Scalar> wall_{};
};

}  // namespace rtmanip
