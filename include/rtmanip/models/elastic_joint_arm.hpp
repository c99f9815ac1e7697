#pragma once
// A planar two-link arm with elastic joints (Spong's reduced model, M. W. Spong, "Modeling
// and control of elastic joint robots", J. Dyn. Sys., Meas., Control 109, 1987): each link
// is driven by a motor through a torsional spring of stiffness k_i, and the rotor's kinetic
// energy is that of its own spin only (the gyroscopic coupling of rotor and link is left
// out, the model's one assumption):
//     M(q) q'' + C(q, q') q' + g(q) = K (theta - q)        (links)
//     J theta'' + B theta' + K (theta - q) = u             (motors)
// q = [q1, q2]: the link angles (q1 from the horizontal, q2 relative to link 1), in the
// vertical plane with gravity g0 along -y; theta = [theta1, theta2]: the motor angles as
// seen at the link side of the gear (J, B, u reflected there). The links: mass m_i, length
// l_i, centre of mass at lc_i along the link, inertia I_i about it. Rotor masses are part
// of the link masses.
//     M = [m1 lc1^2 + I1 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2) + I2,  m2 (lc2^2 + l1 lc2 cos q2) + I2;
//          m2 (lc2^2 + l1 lc2 cos q2) + I2,                           m2 lc2^2 + I2]
//     C q' = [-h q2' (2 q1' + q2'), h q1'^2],  h = m2 l1 lc2 sin q2
//     g = g0 [(m1 lc1 + m2 l1) cos q1 + m2 lc2 cos(q1 + q2), m2 lc2 cos(q1 + q2)]
// With stiff springs the links follow the motors and the arm tends to the rigid two-link
// arm (seed 000's flexibility, lumped in the joints).
//
// State [q1, q2, theta1, theta2, q1', q2', theta1', theta2'] (rad, rad/s); input u (N m,
// the motor torques); output the state. The actuated joints whose state a controller reads
// (joint_state) are the links; the motors are motor_state.
// Offers (core/concepts.hpp): the joint state, the gravity torque g(q) (at rest the motors
// hold the links with u = g(q)), the equilibrium at any link angles, the links' rigid-body
// inverse dynamics (mass_matrix, bias = C q' + g: a rigid-arm law on this model leaves the
// springs out), and the elastic joints (motor state, joint stiffness).
#include <cmath>

#include <Eigen/Cholesky>

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class Scalar = double>
struct ElasticJointArmParams {
  using Pair = Vector<Scalar, 2>;
  Pair mass = Pair(1.0, 1.0);                   ///< m1, m2 (kg)
  Pair length = Pair(1.0, 1.0);                 ///< l1, l2 (m)
  Pair com = Pair(0.5, 0.5);                    ///< lc1, lc2: centre of mass along the link (m)
  Pair inertia = Pair(1.0 / 12.0, 1.0 / 12.0);  ///< I1, I2 about the centre of mass (kg m^2)
  Pair rotor_inertia = Pair(0.5, 0.5);          ///< J1, J2 at the link side of the gear (kg m^2)
  Pair stiffness = Pair(100.0, 100.0);          ///< k1, k2 (N m / rad)
  Pair motor_damping = Pair(0.0, 0.0);          ///< b1, b2, viscous, on the motors (N m s / rad)
  Scalar g = Scalar(9.81);                      ///< g0 (m/s^2), along -y

  [[nodiscard]] Validation validate() const noexcept {
    const auto positive = [](const Pair& v) { return v.allFinite() && (v.array() > 0).all(); };
    const auto non_negative = [](const Pair& v) { return v.allFinite() && (v.array() >= 0).all(); };
    return first_failure(
        require(positive(mass), "mass", "must be > 0 (two values, kg)"),
        require(positive(length), "length", "must be > 0 (two values, m)"),
        require(non_negative(com), "com", "must be >= 0 (two values, m)"),
        require(non_negative(inertia), "inertia", "must be >= 0 (two values, kg m^2)"),
        require(positive(rotor_inertia), "rotor_inertia", "must be > 0 (two values, kg m^2)"),
        require(positive(stiffness), "stiffness", "must be > 0 (two values, N m/rad)"),
        require(non_negative(motor_damping), "motor_damping", "must be >= 0 (two values)"),
        require(std::isfinite(g), "g", "must be finite"));
  }
};

template <class ScalarT = double>
class ElasticJointArm : public PlantTypes<ScalarT, 8, 2, 8> {
 public:
  using Base = PlantTypes<ScalarT, 8, 2, 8>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  static constexpr int kDof = 4;  ///< q1, q2, theta1, theta2
  using Joint = Vector<Scalar, 2>;
  using Params = ElasticJointArmParams<Scalar>;

  explicit ElasticJointArm(const Params& p = {}) noexcept : p_(p) {}

  [[nodiscard]] State derivative(Scalar /*t*/, const State& x, const Input& u) const noexcept {
    const Joint q = x.template segment<2>(0), th = x.template segment<2>(2);
    const Joint qd = x.template segment<2>(4), thd = x.template segment<2>(6);
    const Joint spring = p_.stiffness.cwiseProduct(th - q);  // K (theta - q)
    State dx;
    dx.template segment<2>(0) = qd;
    dx.template segment<2>(2) = thd;
    dx.template segment<2>(4) = mass_matrix(q).ldlt().solve(Joint(spring - bias(q, qd)));
    dx.template segment<2>(6) =
        (u - p_.motor_damping.cwiseProduct(thd) - spring).cwiseQuotient(p_.rotor_inertia);
    return dx;
  }
  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept { return x; }

  /// The links' [q, q'].
  [[nodiscard]] Vector<Scalar, 4> joint_state(const State& x) const noexcept {
    Vector<Scalar, 4> s;
    s << x.template segment<2>(0), x.template segment<2>(4);
    return s;
  }
  /// The motors' [theta, theta'].
  [[nodiscard]] Vector<Scalar, 4> motor_state(const State& x) const noexcept {
    Vector<Scalar, 4> s;
    s << x.template segment<2>(2), x.template segment<2>(6);
    return s;
  }
  [[nodiscard]] const Joint& joint_stiffness() const noexcept { return p_.stiffness; }

  [[nodiscard]] SquareMatrix<Scalar, 2> mass_matrix(const Joint& q) const noexcept {
    const Scalar m1 = p_.mass(0), m2 = p_.mass(1), l1 = p_.length(0);
    const Scalar lc1 = p_.com(0), lc2 = p_.com(1);
    const Scalar c2 = std::cos(q(1));
    const Scalar m22 = m2 * lc2 * lc2 + p_.inertia(1);
    const Scalar m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + p_.inertia(1);
    const Scalar m11 = m1 * lc1 * lc1 + p_.inertia(0) +
                       m2 * (l1 * l1 + lc2 * lc2 + Scalar(2) * l1 * lc2 * c2) + p_.inertia(1);
    SquareMatrix<Scalar, 2> M;
    M << m11, m12, m12, m22;
    return M;
  }
  /// g(q): the links' gravity torque, and at rest the motor torque that holds them at q.
  [[nodiscard]] Joint gravity(const Joint& q) const noexcept {
    const Scalar c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
    const Scalar g2 = p_.g * p_.mass(1) * p_.com(1) * c12;
    return Joint(p_.g * (p_.mass(0) * p_.com(0) + p_.mass(1) * p_.length(0)) * c1 + g2, g2);
  }
  /// C(q, q') q' + g(q) of the links.
  [[nodiscard]] Joint bias(const Joint& q, const Joint& qd) const noexcept {
    const Scalar h = p_.mass(1) * p_.length(0) * p_.com(1) * std::sin(q(1));
    return Joint(-h * qd(1) * (Scalar(2) * qd(0) + qd(1)), h * qd(0) * qd(0)) + gravity(q);
  }

  /// At rest with the links at q: the springs carry g(q), so theta = q + K^-1 g(q) and
  /// u = g(q).
  [[nodiscard]] EquilibriumPoint<Scalar, 8, 2> equilibrium(const Joint& q) const noexcept {
    EquilibriumPoint<Scalar, 8, 2> e;
    e.u = gravity(q);
    e.x.template segment<2>(0) = q;
    e.x.template segment<2>(2) = q + e.u.cwiseQuotient(p_.stiffness);
    e.ok = q.allFinite();
    if (!e.ok) e.error = "elastic_joint_arm: the target angles must be finite";
    return e;
  }

  /// T + V: the links' and rotors' kinetic energy, gravity (0 with both links horizontal
  /// at the base's height) and the springs. Without input and damping it is constant.
  [[nodiscard]] Scalar energy(const State& x) const noexcept {
    const Joint q = x.template segment<2>(0), th = x.template segment<2>(2);
    const Joint qd = x.template segment<2>(4), thd = x.template segment<2>(6);
    const Joint stretch = th - q;
    const Scalar kinetic = Scalar(0.5) * qd.dot(mass_matrix(q) * qd) +
                           Scalar(0.5) * thd.dot(p_.rotor_inertia.cwiseProduct(thd));
    const Scalar s1 = std::sin(q(0)), s12 = std::sin(q(0) + q(1));
    const Scalar gravity_potential =
        p_.g *
        ((p_.mass(0) * p_.com(0) + p_.mass(1) * p_.length(0)) * s1 + p_.mass(1) * p_.com(1) * s12);
    return kinetic + gravity_potential +
           Scalar(0.5) * stretch.dot(p_.stiffness.cwiseProduct(stretch));
  }
  [[nodiscard]] const Params& params() const noexcept { return p_; }

 private:
  Params p_;
};

}  // namespace rtmanip
