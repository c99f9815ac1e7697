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

/// Relative errors of a controller's estimate of a driven arm, one per joint and parameter
/// (0: exact; the estimate is (1 + error) times the true value). See
/// DrivenSerialArmDynamics::perturbed for what each scales.
template <int N, class S = double>
struct DriveArmErrors {
  using Vec = Vector<S, N>;
  Vec mass = Vec::Zero();    ///< link i's mass and inertia tensor
  Vec length = Vec::Zero();  ///< link i's size (centre of mass, tensor, the placement after it)
  Vec resistance = Vec::Zero();
  Vec inductance = Vec::Zero();
  Vec back_emf = Vec::Zero();
  Vec torque_constant = Vec::Zero();
  Vec rotor_inertia = Vec::Zero();
  /// Every joint's parameter of a group off by sign * delta (seed 001's patterns).
  [[nodiscard]] static DriveArmErrors from_groups(S delta, const ParameterErrorSigns& g) noexcept {
    const auto c = [delta](int sign) { return Vec::Constant(static_cast<S>(sign) * delta); };
    DriveArmErrors e;
    e.mass = c(g.masses);
    e.length = c(g.lengths);
    e.resistance = c(g.resistance);
    e.inductance = c(g.inductance);
    e.back_emf = c(g.back_emf);
    e.torque_constant = c(g.torque_constant);
    e.rotor_inertia = c(g.rotor_inertia);
    return e;
  }
  /// Every error finite and in (-1, 1): each estimated parameter keeps its sign.
  [[nodiscard]] bool valid() const noexcept {
    for (const Vec* v :
         {&mass, &length, &resistance, &inductance, &back_emf, &torque_constant, &rotor_inertia})
      if (!v->allFinite() || !(v->cwiseAbs().array() < S(1)).all()) return false;
    return true;
  }
};

/// One joint's drive (SI units).
template <class S>
struct JointDrive {
  S resistance = S(1.6);        ///< R (ohm)
  S inductance = S(0.0048);     ///< L (H)
  S back_emf = S(0.19);         ///< K_e (V s/rad)
  S torque_constant = S(0.19);  ///< K_T (N m/A)
  S gear_ratio = S(1);          ///< N (motor turns per joint turn)
  S rotor_inertia = S(0);       ///< J (kg m^2)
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
  [[nodiscard]] Vec joint_acceleration(const Vec& q, const Vec& qd,
                                       const Vec& current) const noexcept {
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

  /// The controller's estimate under a relative error of each parameter of each joint
  /// (DriveArmErrors: the estimate is (1 + error) times the true value). Link i's mass
  /// error scales its mass and inertia tensor; its length error its centre of mass, its
  /// tensor (by the square: a body scaled in size) and the placement that follows it (of
  /// joint i+1, or the tip after the last link), with joint 1's placement from the base
  /// going with link 1; the rotor-inertia error scales the drive's rotor and the joint's
  /// own armature. Gear ratios, axes, friction and gravity are taken as exactly known.
  /// Design time (copies the model).
  [[nodiscard]] DrivenSerialArmDynamics perturbed(
      const DriveArmErrors<N, Scalar>& e) const noexcept {
    const Vec one = Vec::Ones();
    const Vec fm = one + e.mass, fl = one + e.length, fj = one + e.rotor_inertia;
    SerialArmSpec<N, Scalar> spec = arm_.spec();
    for (int i = 0; i < N; ++i) {
      auto& j = spec.joints[static_cast<std::size_t>(i)];
      j.placement.p *= fl(i == 0 ? 0 : i - 1);
      j.link.mass *= fm(i);
      j.link.com *= fl(i);
      j.link.inertia *= fm(i) * fl(i) * fl(i);
      j.armature *= fj(i);
    }
    spec.tip.p *= fl(N - 1);
    Drives d = drives_;
    d.resistance = d.resistance.cwiseProduct(one + e.resistance);
    d.inductance = d.inductance.cwiseProduct(one + e.inductance);
    d.back_emf = d.back_emf.cwiseProduct(one + e.back_emf);
    d.torque_constant = d.torque_constant.cwiseProduct(one + e.torque_constant);
    d.rotor_inertia = d.rotor_inertia.cwiseProduct(fj);
    return DrivenSerialArmDynamics(Model(spec), d);
  }

  /// The controller's estimate under one relative error per parameter group (seed 001,
  /// section IV, on any arm): every parameter of a group off by sign * delta.
  [[nodiscard]] DrivenSerialArmDynamics perturbed(Scalar delta,
                                                  const ParameterErrorSigns& signs) const noexcept {
    return perturbed(DriveArmErrors<N, Scalar>::from_groups(delta, signs));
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

  DrivenSerialArm(const typename Dynamics::Model& arm,
                  const typename Dynamics::Drives& drives) noexcept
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
  /// derivative() without the joint friction tau_f (core/plant.hpp, SeparableFrictionPlant):
  /// q'' = M^-1 (N K_T i - C q' - g); the currents' rate is unchanged.
  [[nodiscard]] State frictionless_derivative(Scalar /*t*/, const State& x,
                                              const Input& u) const noexcept {
    const Vec q = x.template segment<N>(0), qd = x.template segment<N>(N),
              i = x.template segment<N>(2 * N);
    SerialArmData<N, Scalar> d;
    State dx;
    dx.template segment<N>(0) = qd;
    dx.template segment<N>(N) = aba(this->model(), d, q, qd, this->joint_torque(i));
    dx.template segment<N>(2 * N) = this->current_rate(qd, i, u);
    return dx;
  }
  /// tau_f and its diagonal slope d tau_f / d q' (the arm's joint friction).
  [[nodiscard]] Vec friction(const Vec& qd) const noexcept {
    return joint_friction(this->model(), qd);
  }
  [[nodiscard]] Vec friction_slope(const Vec& qd) const noexcept {
    return joint_friction_slope(this->model(), qd);
  }
  [[nodiscard]] bool has_friction() const noexcept { return has_joint_friction(this->model()); }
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
  // The joint state, the holding voltage, the rest equilibrium (a linearization of the
  // 3N-state arm by central differences, for the near-minimum-time design) and the
  // third-order drive model.
  [[nodiscard]] Vector<Scalar, 2 * N> joint_state(const State& x) const noexcept {
    return x.template head<2 * N>();
  }
  /// The armature voltage R i that holds the arm at rest at q (i' = 0 at rest).
  [[nodiscard]] Vec gravity(const Vec& q) const noexcept {
    return this->drives().resistance.cwiseProduct(
        this->armature_current(q, Vec::Zero(), Vec::Zero()));
  }
  /// At rest at q, held there by the voltage R i.
  [[nodiscard]] EquilibriumPoint<Scalar, 3 * N, N> equilibrium(const Vec& q) const noexcept {
    EquilibriumPoint<Scalar, 3 * N, N> e;
    e.x = holding_state(q);
    e.u = gravity(q);
    e.ok = e.x.allFinite() && e.u.allFinite();
    if (!e.ok) e.error = "driven serial arm: no finite holding state at that q";
    return e;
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
