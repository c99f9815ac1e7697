#pragma once
// Armature-controlled DC drives on any serial arm: seed paper 001's drive (sections II, V;
// models/armature_arm.hpp and docs/armature_arm_derivation.md) generalised from its 3-DOF
// closed form to a SerialArmModel<N>. Per joint (eqs. 2-1, 2-2):
//     R i + L di/dt + K_e N q' = u,      T = N K_T i,
// a rotor of inertia J behind a gear of ratio N (rotor speed N q'), so the rotor adds the
// reflected inertia N^2 J to M's diagonal (eq. 2-3): the drive layer uses the arm's model
// with armature_i + N_i^2 J_i. With h = C q' + g + tau_f (friction = the seed's B q'),
// eq. (2-3) reads M q'' + h = N K_T i, and eliminating i gives the third-order form (2-4)
//     D3 q''' + P3 = u,   D3 = diag(L / (N K_T)) M,
//     P3 = diag(R / (N K_T)) (M q'' + h) + diag(L / (N K_T)) d/dt(M q'' + h)|_{q'' fixed}
//          + diag(K_e N) q'
// with the departures from the printed (2-4) that the seed model documents (R/(N K_T) in
// the first bracket, K_e N q' in the last term). d/dt(M q'' + h) at fixed q'' is
// M' q'' + h' = (d tau/dq) q' + (d tau/dq') q'' for tau(q, q', q'') = RNEA + friction: one
// pass of RNEA on dual numbers (core/dual.hpp) at (q + q' eps, q' + q'' eps, q''), exact to
// round-off and allocation-free (no finite differences).
//
//   DrivenSerialArmDynamics<N, S>  the terms (third_order_terms, joint_acceleration, ...):
//                                  satisfies ThirdOrderManipulatorModel, so it runs the
//                                  feedback-linearising controller of seed 001;
//   DrivenSerialArm<N, S>          plant, state [q, q', i] (rad, rad/s, A), input u (V),
//                                  output [q, q', q'', i] (as ArmatureArm).
#include <array>
#include <cmath>
#include <cstddef>

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/dual.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/models/parameter_error.hpp"
#include "rtmanip/models/serial_arm.hpp"

namespace rtmanip {

/// One joint's drive (SI units).
template <class S>
struct JointDrive {
  S resistance = S(1.6);         ///< R (ohm)
  S inductance = S(0.0048);      ///< L (H)
  S back_emf = S(0.19);          ///< K_e (V s/rad)
  S torque_constant = S(0.19);   ///< K_T (N m/A)
  S gear_ratio = S(1);           ///< N (motor turns per joint turn)
  S rotor_inertia = S(0);        ///< J (kg m^2)
};

template <int N, class S = double>
struct SerialArmDrives {
  using Vec = Vector<S, N>;
  Vec resistance = Vec::Constant(S(1.6));
  Vec inductance = Vec::Constant(S(0.0048));
  Vec back_emf = Vec::Constant(S(0.19));
  Vec torque_constant = Vec::Constant(S(0.19));
  Vec gear_ratio = Vec::Ones();
  Vec rotor_inertia = Vec::Zero();

  [[nodiscard]] static SerialArmDrives from_joints(const std::array<JointDrive<S>, N>& j) noexcept {
    SerialArmDrives d;
    for (int i = 0; i < N; ++i) {
      const auto& x = j[static_cast<std::size_t>(i)];
      d.resistance(i) = x.resistance;
      d.inductance(i) = x.inductance;
      d.back_emf(i) = x.back_emf;
      d.torque_constant(i) = x.torque_constant;
      d.gear_ratio(i) = x.gear_ratio;
      d.rotor_inertia(i) = x.rotor_inertia;
    }
    return d;
  }
  /// N^2 J, eq. (2-3).
  [[nodiscard]] Vec reflected_inertia() const noexcept {
    return gear_ratio.cwiseProduct(gear_ratio).cwiseProduct(rotor_inertia);
  }
  /// N K_T: joint torque per ampere.
  [[nodiscard]] Vec torque_per_ampere() const noexcept {
    return gear_ratio.cwiseProduct(torque_constant);
  }
  /// nullptr when R, K_e, J >= 0, L, K_T, N > 0 and everything is finite.
  [[nodiscard]] const char* first_error() const noexcept {
    if (!resistance.allFinite() || !inductance.allFinite() || !back_emf.allFinite() ||
        !torque_constant.allFinite() || !gear_ratio.allFinite() || !rotor_inertia.allFinite())
      return "drive parameters must be finite";
    if ((resistance.array() < S(0)).any()) return "drive resistance must be >= 0";
    if (!(inductance.array() > S(0)).all()) return "drive inductance must be > 0";
    if ((back_emf.array() < S(0)).any()) return "drive back-EMF constant must be >= 0";
    if (!(torque_constant.array() > S(0)).all()) return "drive torque constant must be > 0";
    if (!(gear_ratio.array() > S(0)).all()) return "drive gear ratio must be > 0";
    if ((rotor_inertia.array() < S(0)).any()) return "drive rotor inertia must be >= 0";
    return nullptr;
  }
  [[nodiscard]] bool valid() const noexcept { return first_error() == nullptr; }
};

/// The arm with its drives: eqs. (2-1)-(2-4) on a SerialArmModel.
template <int N, class ScalarT = double>
class DrivenSerialArmDynamics {
 public:
  using Scalar = ScalarT;
  static constexpr int kDof = N;
  using Vec = Vector<Scalar, N>;
  using Mat = SquareMatrix<Scalar, N>;
  using Model = SerialArmModel<N, Scalar>;
  using Drives = SerialArmDrives<N, Scalar>;
  using DualScalar = Dual<Scalar>;

  struct ThirdOrderTerms {
    Mat d;  ///< D3 = diag(L/(N K_T)) M (V s^3/rad)
    Vec p;  ///< P3 (V)
  };

  /// `arm` without rotors; the drives' N^2 J is added to its armature. Check the drives with
  /// Drives::first_error() first.
  DrivenSerialArmDynamics(const Model& arm, const Drives& drives) noexcept
      : arm_(arm),
        drives_(drives),
        model_(arm.with_armature(Vec(arm.armature() + drives.reflected_inertia()))),
        dual_(model_.template cast<DualScalar>()),
        nkt_(drives.torque_per_ampere()),
        l_over_(drives.inductance.cwiseQuotient(nkt_)),
        r_over_(drives.resistance.cwiseQuotient(nkt_)),
        emf_(drives.back_emf.cwiseProduct(drives.gear_ratio)) {}

  /// The arm as given (no rotors).
  [[nodiscard]] const Model& arm() const noexcept { return arm_; }
  /// The arm with the reflected rotor inertia in its armature: the model of the dynamics.
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  [[nodiscard]] const Drives& drives() const noexcept { return drives_; }

  /// M(q) with rotors, eq. (2-3).
  [[nodiscard]] Mat mass_matrix(const Vec& q) const noexcept {
    SerialArmData<N, Scalar> d;
    return crba(model_, d, q);
  }
  /// h = C q' + g + tau_f: every torque except M q''.
  [[nodiscard]] Vec bias_torque(const Vec& q, const Vec& qd) const noexcept {
    SerialArmData<N, Scalar> d;
    return bias(model_, d, q, qd) + joint_friction(model_, qd);
  }
  /// T = N K_T i, eq. (2-2).
  [[nodiscard]] Vec joint_torque(const Vec& current) const noexcept {
    return nkt_.cwiseProduct(current);
  }
  /// q'' from M q'' + h = N K_T i (eq. 2-3), by the articulated-body algorithm.
  [[nodiscard]] Vec joint_acceleration(const Vec& q, const Vec& qd, const Vec& current) const noexcept {
    SerialArmData<N, Scalar> d;
    return aba(model_, d, q, qd, Vec(joint_torque(current) - joint_friction(model_, qd)));
  }
  /// The current that produces q'' at (q, q'): i = (M q'' + h) / (N K_T).
  [[nodiscard]] Vec armature_current(const Vec& q, const Vec& qd, const Vec& qdd) const noexcept {
    SerialArmData<N, Scalar> d;
    return (rnea(model_, d, q, qd, qdd) + joint_friction(model_, qd)).cwiseQuotient(nkt_);
  }
  /// di/dt from the armature circuit, eq. (2-1): L di/dt = u - R i - K_e N q'.
  [[nodiscard]] Vec current_rate(const Vec& qd, const Vec& current, const Vec& u) const noexcept {
    return (u - drives_.resistance.cwiseProduct(current) - emf_.cwiseProduct(qd))
        .cwiseQuotient(drives_.inductance);
  }

  /// M q'' + h and d/dt (M q'' + h) at fixed q'' (one dual-number RNEA pass).
  void torque_and_rate(const Vec& q, const Vec& qd, const Vec& qdd, Vec& tau,
                       Vec& tau_rate) const noexcept {
    using DVec = Vector<DualScalar, N>;
    DVec qD, qdD, qddD;
    for (int k = 0; k < N; ++k) {
      qD(k) = DualScalar(q(k), qd(k));
      qdD(k) = DualScalar(qd(k), qdd(k));
      qddD(k) = DualScalar(qdd(k), Scalar(0));
    }
    SerialArmData<N, DualScalar> d;
    const DVec t = rnea(dual_, d, qD, qdD, qddD) + joint_friction(dual_, qdD);
    for (int k = 0; k < N; ++k) {
      tau(k) = t(k).a;
      tau_rate(k) = t(k).b;
    }
  }

  /// D3 and P3 of eq. (2-4) (with the departures noted above).
  [[nodiscard]] ThirdOrderTerms third_order_terms(const Vec& q, const Vec& qd,
                                                  const Vec& qdd) const noexcept {
    ThirdOrderTerms out;
    SerialArmData<N, Scalar> d;
    out.d = l_over_.asDiagonal() * crba(model_, d, q);
    Vec tau, tau_rate;
    torque_and_rate(q, qd, qdd, tau, tau_rate);
    out.p = r_over_.cwiseProduct(tau) + l_over_.cwiseProduct(tau_rate) + emf_.cwiseProduct(qd);
    return out;
  }

  /// The controller's estimate under a relative parameter error (seed 001, section IV, on
  /// any arm): link masses and inertia tensors scaled by (1 + s_m delta); link lengths
  /// (joint placements, centres of mass, the tip) by (1 + s_l delta), with the tensors by
  /// its square (a body scaled in size); R, L, K_e, K_T and the rotor inertia (with the
  /// arm's own armature, a reflected rotor inertia) each by its sign. Gear ratios, axes,
  /// friction and gravity are taken as exactly known. Design time (copies the model).
  [[nodiscard]] DrivenSerialArmDynamics perturbed(Scalar delta,
                                                  const ParameterErrorSigns& signs) const noexcept {
    const auto f = [delta](int sign) { return Scalar(1) + static_cast<Scalar>(sign) * delta; };
    const Scalar fm = f(signs.masses), fl = f(signs.lengths), fj = f(signs.rotor_inertia);
    SerialArmSpec<N, Scalar> spec = arm_.spec();
    for (auto& j : spec.joints) {
      j.placement.p *= fl;
      j.link.mass *= fm;
      j.link.com *= fl;
      j.link.inertia *= fm * fl * fl;
      j.armature *= fj;
    }
    spec.tip.p *= fl;
    Drives d = drives_;
    d.resistance *= f(signs.resistance);
    d.inductance *= f(signs.inductance);
    d.back_emf *= f(signs.back_emf);
    d.torque_constant *= f(signs.torque_constant);
    d.rotor_inertia *= fj;
    return DrivenSerialArmDynamics(Model(spec), d);
  }

  // ---- energies -------------------------------------------------------------------------
  /// Links and rotors, 1/2 q'^T M q' (J).
  [[nodiscard]] Scalar kinetic_energy(const Vec& q, const Vec& qd) const noexcept {
    SerialArmData<N, Scalar> d;
    return rtmanip::kinetic_energy(model_, d, q, qd);
  }
  [[nodiscard]] Scalar potential_energy(const Vec& q) const noexcept {
    SerialArmData<N, Scalar> d;
    return rtmanip::potential_energy(model_, d, q);
  }
  /// 1/2 sum L i^2 (J).
  [[nodiscard]] Scalar magnetic_energy(const Vec& current) const noexcept {
    return Scalar(0.5) * drives_.inductance.dot(current.cwiseProduct(current));
  }

 private:
  Model arm_;
  Drives drives_;
  Model model_;
  SerialArmModel<N, DualScalar> dual_;
  Vec nkt_, l_over_, r_over_, emf_;
};

/// State [q, q', i] (rad, rad/s, A), input u (V), output [q, q', q'', i].
template <int N, class ScalarT = double>
class DrivenSerialArm : public PlantTypes<ScalarT, 3 * N, N, 4 * N>,
                        public DrivenSerialArmDynamics<N, ScalarT> {
 public:
  using Base = PlantTypes<ScalarT, 3 * N, N, 4 * N>;
  using Dynamics = DrivenSerialArmDynamics<N, ScalarT>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  using Vec = typename Dynamics::Vec;
  using Dynamics::kDof;

  DrivenSerialArm(const typename Dynamics::Model& arm, const typename Dynamics::Drives& drives) noexcept
      : Dynamics(arm, drives) {}
  explicit DrivenSerialArm(const Dynamics& dynamics) noexcept : Dynamics(dynamics) {}

  /// eqs. (2-1)-(2-3): q'' = M^-1 (N K_T i - h), L i' = u - R i - K_e N q'.
  [[nodiscard]] State derivative(Scalar /*t*/, const State& x, const Input& u) const noexcept {
    const Vec q = x.template segment<N>(0), qd = x.template segment<N>(N),
              i = x.template segment<N>(2 * N);
    State dx;
    dx.template segment<N>(0) = qd;
    dx.template segment<N>(N) = this->joint_acceleration(q, qd, i);
    dx.template segment<N>(2 * N) = this->current_rate(qd, i, u);
    return dx;
  }
  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept {
    const Vec q = x.template segment<N>(0), qd = x.template segment<N>(N),
              i = x.template segment<N>(2 * N);
    Output y;
    y.template segment<N>(0) = q;
    y.template segment<N>(N) = qd;
    y.template segment<N>(2 * N) = this->joint_acceleration(q, qd, i);
    y.template segment<N>(3 * N) = i;
    return y;
  }
  /// Links + rotors + inductances. Conserved with K_T = K_e, R = 0, no friction, u = 0.
  [[nodiscard]] Scalar total_energy(const State& x) const noexcept {
    const Vec q = x.template segment<N>(0), qd = x.template segment<N>(N);
    return this->kinetic_energy(q, qd) + this->potential_energy(q) +
           this->magnetic_energy(x.template segment<N>(2 * N));
  }
  /// At rest at q with the current that holds the arm against gravity.
  [[nodiscard]] State holding_state(const Vec& q) const noexcept {
    State x = State::Zero();
    x.template segment<N>(0) = q;
    x.template segment<N>(2 * N) = this->armature_current(q, Vec::Zero(), Vec::Zero());
    return x;
  }
  [[nodiscard]] static State make_state(const Vec& q, const Vec& qd, const Vec& current) noexcept {
    State x;
    x << q, qd, current;
    return x;
  }

  // ---- what the plant offers a controller (core/concepts.hpp) ------------------------------
  // The joint state, the holding voltage and the third-order drive model. No equilibrium():
  // a linearization of the 3N-state arm (near-minimum-time design) is not offered.
  [[nodiscard]] Vector<Scalar, 2 * N> joint_state(const State& x) const noexcept {
    return x.template head<2 * N>();
  }
  /// The armature voltage R i that holds the arm at rest at q (i' = 0 at rest).
  [[nodiscard]] Vec gravity(const Vec& q) const noexcept {
    return this->drives().resistance.cwiseProduct(this->armature_current(q, Vec::Zero(), Vec::Zero()));
  }
  /// The third-order model (eq. 2-4) that the feedback-linearising law inverts.
  [[nodiscard]] const Dynamics& drive_model() const noexcept { return *this; }
  /// The controller's estimate under a relative parameter error (Dynamics::perturbed).
  [[nodiscard]] Dynamics perturbed_drive_model(Scalar delta,
                                               const ParameterErrorSigns& signs) const noexcept {
    return this->perturbed(delta, signs);
  }
};

}  // namespace rtmanip
