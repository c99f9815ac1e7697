#pragma once
// A rigid 3-DOF articulated arm driven by armature-controlled DC motors through gears
// (seed paper 001, sections II and V). The drive adds the armature circuit to the rigid
// arm, so the voltage-input model is of third order in the joint angles.
//
// Geometry (the paper's Fig. 2 is missing; this is the reading of the errata):
//   joint 1: waist about the vertical axis (q1, rad);
//   joint 2: shoulder about a horizontal axis, q2 = elevation of link 2 above the
//            horizontal plane (rad);
//   joint 3: elbow about a horizontal axis, q3 = angle of link 3 relative to link 2 (rad).
//   The shoulder lies on the waist axis. Point masses: m2 at the end of link 2 (the
//   elbow), m3 and the payload m_p at the end of link 3. Links are massless otherwise.
//
// Lagrange derivation (also in docs/armature_arm_derivation.md). With M3 = m3 + m_p,
//   r = L2 c2 + L3 c23 (distance of the tip from the waist axis),
//   z = L2 s2 + L3 s23 (height of the tip above the shoulder),
//   T = 1/2 m2 L2^2 (c2^2 q1'^2 + q2'^2)
//     + 1/2 M3 (r^2 q1'^2 + L2^2 q2'^2 + L3^2 (q2'+q3')^2 + 2 L2 L3 c3 q2' (q2'+q3'))
//     + 1/2 sum_i I_ai q_i'^2                    (rotors, I_ai = N_i^2 J_rotor,i)
//   V = g (m2 L2 s2 + M3 z).
// So M(q) = D(q) + diag(I_a) (the paper's D_ij + I_ai of eq. (2-3)) with
//   D11 = m2 L2^2 c2^2 + M3 r^2,      D12 = D13 = 0,
//   D22 = m2 L2^2 + M3 (L2^2 + L3^2 + 2 L2 L3 c3),
//   D23 = M3 (L3^2 + L2 L3 c3),       D33 = M3 L3^2,
// the Christoffel coefficients D_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i), and
// the gravity terms D_i = dV/dq_i:
//   D_1 = 0,  D_2 = g (m2 L2 c2 + M3 r),  D_3 = g M3 L3 c23.
// Equation of motion (2-3):  M(q) q'' + n(q, q') + B q' + G(q) = T,  n_i = D_ijk q_j' q_k'.
// B is an optional viscous joint damping (0 in the paper).
//
// Drive, per joint (eq. 2-1, 2-2): R i + L di/dt + K_e N q' = u,  T = N K_T i.
// In SI units an ideal motor has K_T [N m/A] = K_e [V s/rad].
//
// Third-order form (eq. 2-4): eliminating i = (M q'' + h)/(N K_T), h = n + B q' + G,
//   D3(q) q''' + P3(q, q', q'') = u,
//   D3 = diag(L/(N K_T)) M,
//   P3 = diag(R/(N K_T)) (M q'' + h) + diag(L/(N K_T)) (M' q'' + h') + diag(K_e N) q',
//   h'_i = sum_jk D'_ijk q_j' q_k' + 2 sum_jk D_ijk q_j'' q_k' + D'_i + B q''.
// Departure from the printed (2-4): the first bracket of P_i carries R_i/(N_i K_i^T)
// (printed L_i/(N_i K_i^T)), and the last term is K_e,i N_i q_i' (printed K_i N_i^T q_i').
//
// Two plants share the parameters:
//   ArmatureArm<S>            state [q, q', i] (rad, rad/s, A), input u (V),
//                             output [q, q', q'', i] (q'' from the state, as measured);
//   ArmatureArmThirdOrder<S>  state [q, q', q''], input u (V), output [q, q', q'', i].
//
// ArmatureArm offers (core/concepts.hpp) a third-order drive model (for the feedback-
// linearizing law), the joint state [q, q'], and as "gravity" and "equilibrium" the
// armature voltage R i that holds the arm at rest at q.
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <array>
#include <cmath>

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"
#include "rtmanip/models/parameter_error.hpp"

namespace rtmanip {

template <class Scalar = double>
struct ArmatureArmParams {
  using Vec3 = Vector<Scalar, 3>;
  // Arm (section V).
  Scalar link2_length = Scalar(0.5);  ///< L2 (m)
  Scalar link3_length = Scalar(0.5);  ///< L3 (m)
  Scalar mass2 = Scalar(10);          ///< m2 at the elbow (kg)
  Scalar mass3 = Scalar(8);           ///< m3 at the end of link 3 (kg)
  Scalar payload = Scalar(0);         ///< payload at the end of link 3 (kg)
  Scalar gravity = Scalar(9.81);      ///< g (m/s^2), along -z
  // Drives, per joint (section V; K_T and J_rotor chosen, see
  // docs/papers/seed-001-armature-arm.md).
  Vec3 resistance = Vec3::Constant(Scalar(1.6));                         ///< R (ohm)
  Vec3 inductance = Vec3::Constant(Scalar(0.0048));                      ///< L (H)
  Vec3 back_emf = Vec3::Constant(Scalar(0.19));                          ///< K_e (V s/rad)
  Vec3 torque_constant = Vec3::Constant(Scalar(0.19));                   ///< K_T (N m/A)
  Vec3 rotor_inertia = Vec3::Constant(Scalar(2e-4));                     ///< J_rotor (kg m^2)
  Vec3 gear_ratio = Vec3(Scalar(62.55), Scalar(107.81), Scalar(53.65));  ///< N
  Vec3 joint_damping = Vec3::Zero();                                     ///< B (N m s/rad)

  /// Reflected armature inertia I_a = N^2 J_rotor (eq. 2-3).
  [[nodiscard]] Vec3 reflected_inertia() const noexcept {
    return gear_ratio.cwiseProduct(gear_ratio).cwiseProduct(rotor_inertia);
  }
  /// Lengths and masses m2, m3 positive, payload and damping >= 0, R, J >= 0, L > 0,
  /// N > 0, K_e and K_T >= 0, everything finite.
  [[nodiscard]] Validation validate() const noexcept {
    const auto pos = [](const Vec3& v) { return v.allFinite() && (v.array() > 0).all(); };
    const auto nonneg = [](const Vec3& v) { return v.allFinite() && (v.array() >= 0).all(); };
    return first_failure(require(positive_finite(link2_length), "link2_length_m", "must be > 0"),
                         require(positive_finite(link3_length), "link3_length_m", "must be > 0"),
                         require(positive_finite(mass2), "mass2_kg", "must be > 0"),
                         require(positive_finite(mass3), "mass3_kg", "must be > 0"),
                         require(non_negative_finite(payload), "payload_kg", "must be >= 0"),
                         require(std::isfinite(gravity), "gravity_m_s2", "must be finite"),
                         require(nonneg(resistance), "resistance_ohm", "must be >= 0"),
                         require(pos(inductance), "inductance_h", "must be > 0"),
                         require(nonneg(back_emf), "back_emf_v_s_rad", "must be >= 0"),
                         require(nonneg(torque_constant), "torque_constant_n_m_a", "must be >= 0"),
                         require(nonneg(rotor_inertia), "rotor_inertia_kg_m2", "must be >= 0"),
                         require(pos(gear_ratio), "gear_ratio", "must be > 0"),
                         require(nonneg(joint_damping), "joint_damping_n_m_s_rad", "must be >= 0"));
  }
};

/// The estimated model of section IV: every mass, length and motor constant scaled by
/// (1 + sign * delta). Gear ratios and gravity are taken as exactly known.
template <class Scalar>
[[nodiscard]] ArmatureArmParams<Scalar> scaled_parameters(
    const ArmatureArmParams<Scalar>& p, Scalar delta, const ParameterErrorSigns& s = {}) noexcept {
  const auto f = [delta](int sign) { return Scalar(1) + static_cast<Scalar>(sign) * delta; };
  ArmatureArmParams<Scalar> e = p;
  e.mass2 *= f(s.masses);
  e.mass3 *= f(s.masses);
  e.payload *= f(s.masses);
  e.link2_length *= f(s.lengths);
  e.link3_length *= f(s.lengths);
  e.resistance *= f(s.resistance);
  e.inductance *= f(s.inductance);
  e.back_emf *= f(s.back_emf);
  e.torque_constant *= f(s.torque_constant);
  e.rotor_inertia *= f(s.rotor_inertia);
  return e;
}

/// The rigid-arm dynamics and the drive relations shared by both state forms.
template <class ScalarT = double>
class ArmatureArmDynamics {
 public:
  using Scalar = ScalarT;
  static constexpr int kDof = 3;
  using Vec3 = Vector<Scalar, 3>;
  using Mat3 = SquareMatrix<Scalar, 3>;
  using Params = ArmatureArmParams<Scalar>;

  /// M(q), its first partials dM/dq_k and second partials d2M/dq_k dq_l at one q.
  struct InertiaDerivatives {
    Mat3 m;
    std::array<Mat3, 3> dm;
    std::array<std::array<Mat3, 3>, 3> d2m;
  };

  /// Everything of eq. (2-4) at (q, q', q''): D3 q''' + P3 = u.
  struct ThirdOrderTerms {
    Mat3 d;  ///< D3 = diag(L/(N K_T)) M (V s^3/rad)
    Vec3 p;  ///< P3 (V)
  };

  explicit ArmatureArmDynamics(const Params& p = {}) noexcept : p_(p) {}

  [[nodiscard]] const Params& params() const noexcept { return p_; }
  [[nodiscard]] Scalar tip_mass() const noexcept { return p_.mass3 + p_.payload; }

  /// Link inertia D(q) without the rotors (the paper's D_ij).
  [[nodiscard]] Mat3 link_inertia(const Vec3& q) const noexcept {
    const Scalar l2 = p_.link2_length, l3 = p_.link3_length, m2 = p_.mass2, m3 = tip_mass();
    const Scalar c2 = std::cos(q(1)), c3 = std::cos(q(2)), c23 = std::cos(q(1) + q(2));
    const Scalar r = l2 * c2 + l3 * c23;
    Mat3 d = Mat3::Zero();
    d(0, 0) = m2 * l2 * l2 * c2 * c2 + m3 * r * r;
    d(1, 1) = m2 * l2 * l2 + m3 * (l2 * l2 + l3 * l3 + Scalar(2) * l2 * l3 * c3);
    d(1, 2) = m3 * (l3 * l3 + l2 * l3 * c3);
    d(2, 1) = d(1, 2);
    d(2, 2) = m3 * l3 * l3;
    return d;
  }

  /// M(q) = D(q) + diag(I_a), eq. (2-3).
  [[nodiscard]] Mat3 mass_matrix(const Vec3& q) const noexcept {
    Mat3 m = link_inertia(q);
    m.diagonal() += p_.reflected_inertia();
    return m;
  }

  /// M and its first and second partial derivatives (only q2 and q3 enter M).
  [[nodiscard]] InertiaDerivatives inertia_derivatives(const Vec3& q) const noexcept {
    const Scalar l2 = p_.link2_length, l3 = p_.link3_length, m2 = p_.mass2, m3 = tip_mass();
    const Scalar c2 = std::cos(q(1)), s2 = std::sin(q(1));
    const Scalar c3 = std::cos(q(2)), s3 = std::sin(q(2));
    const Scalar c23 = std::cos(q(1) + q(2)), s23 = std::sin(q(1) + q(2));
    const Scalar r = l2 * c2 + l3 * c23;
    const Scalar z = l2 * s2 + l3 * s23;
    InertiaDerivatives out;
    out.m = mass_matrix(q);
    for (auto& d : out.dm) d.setZero();
    for (auto& row : out.d2m)
      for (auto& d : row) d.setZero();
    const Scalar c22 = c2 * c2 - s2 * s2, s22 = Scalar(2) * s2 * c2;  // cos 2q2, sin 2q2
    // dr/dq2 = -z, dr/dq3 = -L3 s23, d2r/dq2^2 = -r, d2r/dq2dq3 = d2r/dq3^2 = -L3 c23.
    out.dm[1](0, 0) = -m2 * l2 * l2 * s22 - Scalar(2) * m3 * r * z;
    out.dm[2](0, 0) = -Scalar(2) * m3 * r * l3 * s23;
    out.dm[2](1, 1) = -Scalar(2) * m3 * l2 * l3 * s3;
    out.dm[2](1, 2) = -m3 * l2 * l3 * s3;
    out.dm[2](2, 1) = out.dm[2](1, 2);
    out.d2m[1][1](0, 0) = -Scalar(2) * m2 * l2 * l2 * c22 + Scalar(2) * m3 * (z * z - r * r);
    out.d2m[1][2](0, 0) = Scalar(2) * m3 * (l3 * s23 * z - r * l3 * c23);
    out.d2m[2][1](0, 0) = out.d2m[1][2](0, 0);
    out.d2m[2][2](0, 0) = Scalar(2) * m3 * (l3 * l3 * s23 * s23 - r * l3 * c23);
    out.d2m[2][2](1, 1) = -Scalar(2) * m3 * l2 * l3 * c3;
    out.d2m[2][2](1, 2) = -m3 * l2 * l3 * c3;
    out.d2m[2][2](2, 1) = out.d2m[2][2](1, 2);
    return out;
  }

  /// Christoffel coefficient D_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i), eq. (2-3).
  [[nodiscard]] static Scalar christoffel(const InertiaDerivatives& d, int i, int j,
                                          int k) noexcept {
    return Scalar(0.5) * (d.dm[k](i, j) + d.dm[j](i, k) - d.dm[i](j, k));
  }

  /// The Coriolis matrix C(q, q') with C_ij = sum_k D_ijk q_k', so n = C q' and
  /// M' - 2C is skew-symmetric.
  [[nodiscard]] Mat3 coriolis_matrix(const Vec3& q, const Vec3& qd) const noexcept {
    const InertiaDerivatives d = inertia_derivatives(q);
    Mat3 c = Mat3::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) c(i, j) += christoffel(d, i, j, k) * qd(k);
    return c;
  }

  /// Gravity terms D_i = dV/dq_i (eq. 2-3).
  [[nodiscard]] Vec3 gravity_torque(const Vec3& q) const noexcept {
    const Scalar l2 = p_.link2_length, l3 = p_.link3_length, m2 = p_.mass2, m3 = tip_mass();
    const Scalar c2 = std::cos(q(1)), c23 = std::cos(q(1) + q(2));
    return Vec3(Scalar(0), p_.gravity * (m2 * l2 * c2 + m3 * (l2 * c2 + l3 * c23)),
                p_.gravity * m3 * l3 * c23);
  }

  /// dG/dq, for D'_i = (dG/dq) q'.
  [[nodiscard]] Mat3 gravity_jacobian(const Vec3& q) const noexcept {
    const Scalar l2 = p_.link2_length, l3 = p_.link3_length, m2 = p_.mass2, m3 = tip_mass();
    const Scalar s2 = std::sin(q(1)), s23 = std::sin(q(1) + q(2));
    Mat3 j = Mat3::Zero();
    j(1, 1) = -p_.gravity * (m2 * l2 * s2 + m3 * (l2 * s2 + l3 * s23));
    j(1, 2) = -p_.gravity * m3 * l3 * s23;
    j(2, 1) = j(1, 2);
    j(2, 2) = j(1, 2);
    return j;
  }

  /// h(q, q') = n(q, q') + B q' + G(q): every torque except M q'' (eq. 2-3).
  [[nodiscard]] Vec3 bias_torque(const InertiaDerivatives& d, const Vec3& q,
                                 const Vec3& qd) const noexcept {
    Vec3 h = gravity_torque(q) + p_.joint_damping.cwiseProduct(qd);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) h(i) += christoffel(d, i, j, k) * qd(j) * qd(k);
    return h;
  }
  [[nodiscard]] Vec3 bias_torque(const Vec3& q, const Vec3& qd) const noexcept {
    return bias_torque(inertia_derivatives(q), q, qd);
  }

  /// Joint torque T = N K_T i (eq. 2-2).
  [[nodiscard]] Vec3 joint_torque(const Vec3& current) const noexcept {
    return p_.gear_ratio.cwiseProduct(p_.torque_constant).cwiseProduct(current);
  }

  /// q'' from M q'' = N K_T i - h (eq. 2-3), by Cholesky (M is SPD).
  [[nodiscard]] Vec3 joint_acceleration(const Vec3& q, const Vec3& qd,
                                        const Vec3& current) const noexcept {
    const InertiaDerivatives d = inertia_derivatives(q);
    return Eigen::LLT<Mat3>(d.m).solve(joint_torque(current) - bias_torque(d, q, qd));
  }

  /// Armature current that produces q'' at (q, q'): i = (M q'' + h) / (N K_T).
  /// Needs K_T > 0.
  [[nodiscard]] Vec3 armature_current(const Vec3& q, const Vec3& qd,
                                      const Vec3& qdd) const noexcept {
    const InertiaDerivatives d = inertia_derivatives(q);
    return (d.m * qdd + bias_torque(d, q, qd))
        .cwiseQuotient(p_.gear_ratio.cwiseProduct(p_.torque_constant));
  }

  /// di/dt from the armature circuit, eq. (2-1): L di/dt = u - R i - K_e N q'.
  [[nodiscard]] Vec3 current_rate(const Vec3& qd, const Vec3& current,
                                  const Vec3& u) const noexcept {
    return (u - p_.resistance.cwiseProduct(current) -
            p_.back_emf.cwiseProduct(p_.gear_ratio).cwiseProduct(qd))
        .cwiseQuotient(p_.inductance);
  }

  /// D3 and P3 of the third-order form, eq. (2-4) (with the departures noted above).
  [[nodiscard]] ThirdOrderTerms third_order_terms(const Vec3& q, const Vec3& qd,
                                                  const Vec3& qdd) const noexcept {
    const InertiaDerivatives d = inertia_derivatives(q);
    const Vec3 nkt = p_.gear_ratio.cwiseProduct(p_.torque_constant);
    const Vec3 l_over = p_.inductance.cwiseQuotient(nkt);
    const Vec3 r_over = p_.resistance.cwiseQuotient(nkt);
    // M' = sum_l dM/dq_l q_l'.
    Mat3 m_dot = Mat3::Zero();
    for (int l = 0; l < 3; ++l) m_dot += d.dm[l] * qd(l);
    // h' = sum_jk D'_ijk q_j' q_k' + 2 sum_jk D_ijk q_j'' q_k' + D'_i + B q''.
    Vec3 h_dot = gravity_jacobian(q) * qd + p_.joint_damping.cwiseProduct(qdd);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        for (int k = 0; k < 3; ++k) {
          Scalar dijk_dot = Scalar(0);
          for (int l = 0; l < 3; ++l) {
            dijk_dot +=
                Scalar(0.5) * (d.d2m[k][l](i, j) + d.d2m[j][l](i, k) - d.d2m[i][l](j, k)) * qd(l);
          }
          h_dot(i) +=
              dijk_dot * qd(j) * qd(k) + Scalar(2) * christoffel(d, i, j, k) * qdd(j) * qd(k);
        }
      }
    }
    const Vec3 h = bias_torque(d, q, qd);
    ThirdOrderTerms out;
    out.d = l_over.asDiagonal() * d.m;
    out.p = r_over.cwiseProduct(d.m * qdd + h) + l_over.cwiseProduct(m_dot * qdd + h_dot) +
            p_.back_emf.cwiseProduct(p_.gear_ratio).cwiseProduct(qd);
    return out;
  }

  // ---- energies (for tests and reports) ----
  /// Kinetic energy of links and rotors, 1/2 q'^T M q' (J).
  [[nodiscard]] Scalar kinetic_energy(const Vec3& q, const Vec3& qd) const noexcept {
    return Scalar(0.5) * qd.dot(mass_matrix(q) * qd);
  }
  /// Potential energy g (m2 z_elbow + M3 z_tip), zero with both links horizontal (J).
  [[nodiscard]] Scalar potential_energy(const Vec3& q) const noexcept {
    const Scalar z2 = p_.link2_length * std::sin(q(1));
    const Scalar z3 = z2 + p_.link3_length * std::sin(q(1) + q(2));
    return p_.gravity * (p_.mass2 * z2 + tip_mass() * z3);
  }
  /// Magnetic energy of the armature inductances, 1/2 sum L i^2 (J).
  [[nodiscard]] Scalar magnetic_energy(const Vec3& current) const noexcept {
    return Scalar(0.5) * p_.inductance.dot(current.cwiseProduct(current));
  }
  /// Tip position (x, y, z) relative to the shoulder (m).
  [[nodiscard]] Vec3 tip_position(const Vec3& q) const noexcept {
    const Scalar r = p_.link2_length * std::cos(q(1)) + p_.link3_length * std::cos(q(1) + q(2));
    return Vec3(r * std::cos(q(0)), r * std::sin(q(0)),
                p_.link2_length * std::sin(q(1)) + p_.link3_length * std::sin(q(1) + q(2)));
  }

 private:
  Params p_;
};

/// State [q, q', i] (rad, rad/s, A), input u (V), output [q, q', q'', i].
template <class ScalarT = double>
class ArmatureArm : public PlantTypes<ScalarT, 9, 3, 12>, public ArmatureArmDynamics<ScalarT> {
 public:
  using Base = PlantTypes<ScalarT, 9, 3, 12>;
  using Dynamics = ArmatureArmDynamics<ScalarT>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  using Vec3 = typename Dynamics::Vec3;

  explicit ArmatureArm(const ArmatureArmParams<Scalar>& p = {}) noexcept : Dynamics(p) {}

  /// eqs. (2-1)-(2-3): q'' = M^-1 (N K_T i - h), L i' = u - R i - K_e N q'.
  [[nodiscard]] State derivative(Scalar /*t*/, const State& x, const Input& u) const noexcept {
    const Vec3 q = x.template segment<3>(0), qd = x.template segment<3>(3),
               i = x.template segment<3>(6);
    State dx;
    dx.template segment<3>(0) = qd;
    dx.template segment<3>(3) = this->joint_acceleration(q, qd, i);
    dx.template segment<3>(6) = this->current_rate(qd, i, u);
    return dx;
  }

  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept {
    const Vec3 q = x.template segment<3>(0), qd = x.template segment<3>(3),
               i = x.template segment<3>(6);
    Output y;
    y.template segment<3>(0) = q;
    y.template segment<3>(3) = qd;
    y.template segment<3>(6) = this->joint_acceleration(q, qd, i);
    y.template segment<3>(9) = i;
    return y;
  }

  /// Links + rotors + inductances: T + V + 1/2 L i^2. With K_T = K_e (SI), R = 0, B = 0
  /// and u = 0 it is conserved.
  [[nodiscard]] Scalar total_energy(const State& x) const noexcept {
    const Vec3 q = x.template segment<3>(0), qd = x.template segment<3>(3);
    return this->kinetic_energy(q, qd) + this->potential_energy(q) +
           this->magnetic_energy(x.template segment<3>(6));
  }

  /// A state at rest at q with the current that holds the arm against gravity.
  [[nodiscard]] State holding_state(const Vec3& q) const noexcept {
    State x = State::Zero();
    x.template segment<3>(0) = q;
    x.template segment<3>(6) = this->armature_current(q, Vec3::Zero(), Vec3::Zero());
    return x;
  }

  // ---- What the model offers a controller (core/concepts.hpp) ----------------------------
  [[nodiscard]] Vector<Scalar, 6> joint_state(const State& x) const noexcept {
    return x.template head<6>();
  }
  /// The armature voltage R i that holds the arm at rest at q (i' = 0 at rest).
  [[nodiscard]] Vec3 gravity(const Vec3& q) const noexcept {
    return this->params().resistance.cwiseProduct(
        this->armature_current(q, Vec3::Zero(), Vec3::Zero()));
  }
  [[nodiscard]] EquilibriumPoint<Scalar, 9, 3> equilibrium(const Vec3& q) const noexcept {
    EquilibriumPoint<Scalar, 9, 3> e;
    e.x = holding_state(q);
    e.u = gravity(q);
    e.ok = e.x.allFinite() && e.u.allFinite();
    if (!e.ok) e.error = "armature_arm: no finite holding state at that q";
    return e;
  }
  /// The third-order model (eq. 2-4) that the feedback-linearizing law inverts.
  [[nodiscard]] const Dynamics& drive_model() const noexcept { return *this; }
  /// The controller's estimate under a relative parameter error (section IV).
  [[nodiscard]] Dynamics perturbed_drive_model(Scalar delta,
                                               const ParameterErrorSigns& signs) const noexcept {
    return Dynamics(scaled_parameters(this->params(), delta, signs));
  }
};

/// State [q, q', q''] (rad, rad/s, rad/s^2), input u (V), output [q, q', q'', i].
/// q''' = D3^-1 (u - P3), eq. (2-4)/(3-2). Needs K_T > 0.
template <class ScalarT = double>
class ArmatureArmThirdOrder : public PlantTypes<ScalarT, 9, 3, 12>,
                              public ArmatureArmDynamics<ScalarT> {
 public:
  using Base = PlantTypes<ScalarT, 9, 3, 12>;
  using Dynamics = ArmatureArmDynamics<ScalarT>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  using Vec3 = typename Dynamics::Vec3;
  using Mat3 = typename Dynamics::Mat3;

  explicit ArmatureArmThirdOrder(const ArmatureArmParams<Scalar>& p = {}) noexcept : Dynamics(p) {}

  [[nodiscard]] State derivative(Scalar /*t*/, const State& x, const Input& u) const noexcept {
    const Vec3 q = x.template segment<3>(0), qd = x.template segment<3>(3),
               qdd = x.template segment<3>(6);
    const auto terms = this->third_order_terms(q, qd, qdd);
    State dx;
    dx.template segment<3>(0) = qd;
    dx.template segment<3>(3) = qdd;
    dx.template segment<3>(6) = terms.d.lu().solve(u - terms.p);  // eq. (3-2)
    return dx;
  }

  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept {
    Output y;
    y.template segment<9>(0) = x;
    y.template segment<3>(9) = this->armature_current(
        x.template segment<3>(0), x.template segment<3>(3), x.template segment<3>(6));
    return y;
  }

  /// The [q, q', q''] state equivalent to a [q, q', i] state.
  [[nodiscard]] State from_current_form(const Vector<Scalar, 9>& x) const noexcept {
    State z;
    z.template segment<6>(0) = x.template segment<6>(0);
    z.template segment<3>(6) = this->joint_acceleration(
        x.template segment<3>(0), x.template segment<3>(3), x.template segment<3>(6));
    return z;
  }
};

}  // namespace rtmanip
