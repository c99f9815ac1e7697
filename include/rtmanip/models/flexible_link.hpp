#pragma once
// A flexible one-link arm moving in a vertical plane (seed paper 000): a uniform
// Euler-Bernoulli link of length l clamped to a hub of inertia J_h, an end mass Me with
// rotary inertia Je at the tip, gravity g, hub torque Q. The elastic deflection is
// w(x, t) = a^T phi(x) with N assumed modes phi_i, the comparison functions of a cantilever
// with the end mass (eqs. 5-6, computed by rtmanip::solvers::flexible_modes).
//
// Coordinates: theta is the hub angle from the downward vertical (theta = 0 hangs), x runs
// along the undeformed link from the hub, w is the deflection perpendicular to it. A point
// of the link is at X = x sin(theta) + w cos(theta), Y = -x cos(theta) + w sin(theta) in
// the base frame (origin at the hub, X horizontal, Y up).
//
// State [theta, a_1..a_N, theta_dot, a_1_dot..a_N_dot] (rad, m, rad/s, m/s); input [Q]
// (N m); output [theta] (rad), the hub encoder the controller measures. Tip position:
// tip_position(x).
//
// Equations of motion from Lagrange's equation (10) with T and Pi of eqs. (7)-(8):
//   M(a) q'' + c(q, q') + dPi/dq = [Q, 0]
//   M_tt = J_h + int rho A x^2 + Me l^2 + Je + a^T C a,
//          C = int rho A phi phi^T + Me phi_l phi_l^T
//   M_ta = int rho A x phi + Me l phi_l + Je phi'_l
//   M_aa = int rho A phi phi^T + Me phi_l phi_l^T + Je phi'_l phi'_l^T
//   c_t  = 2 theta' a^T C a',   c_a = -theta'^2 C a          (eqs. 11-12)
//   Pi   = 1/2 a^T K a + g [sin(theta) v^T a - cos(theta) m_x] + g cos(theta) 1/2 a^T S a
//          with K = int EI phi'' phi''^T, v = int rho A phi + Me phi_l, m_x = int rho A x + Me l,
//          and S the shortening term (below). Pi is shifted by g m_x so that the hanging rest
//          position has zero energy.
// Departures from the printed equations (see docs/papers/seed-000-flexible-link.md):
//   - eqs. (7), (11), (12): the rotary inertia Je multiplies the tip slope phi'(l), not phi(l);
//   - eq. (12): the strain term is int EI phi'' phi''^T a (printed phi'' phi'^T).
//
// Shortening (eqs. 14-15): a point at x moves by h(x) towards the hub, so its height is
// -(x - h) cos(theta) + w sin(theta); this adds g cos(theta) [int rho A h + Me h(l)] to Pi.
//   none:  h = 0 (eqs. 7-12 as printed);
//   paper: h = w_1^2 / (2 x) with w_1 = phi_1 a_1, the paper's chord approximation applied
//          to the first mode only (Table 5): S_11 = int rho A phi_1^2 / x + Me phi_1(l)^2 / l;
//   exact: h(x) = 1/2 int_0^x (w')^2, all modes: S = int (rho A (l - x) + Me) phi' phi'^T.
// The shortening enters the potential energy only (and the tip kinematics), so T + Pi is
// conserved with Q = 0 in every option.
//
// Offers (core/concepts.hpp): the joint state [theta, theta_dot] of the hub, and the
// equilibrium at a hub angle (with the static deflection), the operating point of eq. (13).
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <cstdint>
#include <limits>

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

enum class Shortening : std::uint8_t { none, paper, exact };

[[nodiscard]] constexpr const char* to_string(Shortening s) noexcept {
  switch (s) {
    case Shortening::none: return "none";
    case Shortening::paper: return "paper";
    case Shortening::exact: return "exact";
  }
  return "?";
}

/// Physical data of the link (uniform beam), SI units.
template <class Scalar = double>
struct FlexibleLinkParams {
  Scalar rho = Scalar(7.9e3);      ///< density, kg/m^3
  Scalar E = Scalar(1.93e11);      ///< modulus of elasticity, Pa
  Scalar I = Scalar(6.6133e-12);   ///< area moment of inertia, m^4
  Scalar A = Scalar(0.3723e-4);    ///< cross-section area, m^2
  Scalar length = Scalar(1);       ///< m
  Scalar hub_inertia = Scalar(0);  ///< J_h, kg m^2
  Scalar end_mass = Scalar(0);     ///< Me, kg
  Scalar end_inertia = Scalar(0);  ///< Je, kg m^2
  Scalar g = Scalar(9.81);         ///< m/s^2 (0 for a horizontal plane)
  Shortening shortening = Shortening::paper;

  [[nodiscard]] Scalar mass_per_length() const noexcept { return rho * A; }
  [[nodiscard]] Scalar flexural_rigidity() const noexcept { return E * I; }

  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(
        require(positive_finite(rho), "rho", "flexible_link: rho (density) must be finite and > 0"),
        require(positive_finite(E), "E",
                "flexible_link: E (modulus of elasticity) must be finite and > 0"),
        require(positive_finite(I), "I",
                "flexible_link: I (area moment of inertia) must be finite and > 0"),
        require(positive_finite(A), "A",
                "flexible_link: A (cross-section area) must be finite and > 0"),
        require(positive_finite(length), "length", "flexible_link: length must be finite and > 0"),
        require(non_negative_finite(hub_inertia), "hub_inertia",
                "flexible_link: hub_inertia must be finite and >= 0"),
        require(non_negative_finite(end_mass), "end_mass",
                "flexible_link: end_mass must be finite and >= 0"),
        require(non_negative_finite(end_inertia), "end_inertia",
                "flexible_link: end_inertia must be finite and >= 0"),
        require(std::isfinite(g), "g", "flexible_link: g must be finite"),
        require(positive_finite(E * I), "E", "flexible_link: EI must be > 0"));
  }
};

/// The modal integrals the model needs, computed once off the real-time path (by
/// rtmanip::solvers::flexible_link_modal_data) or loaded as plain numbers on a target.
/// Each phi_i is normalised as in the paper: C1 = 1.
template <int N, class Scalar = double>
struct FlexibleLinkModalData {
  Vector<Scalar, N> alpha;                ///< alpha_i of eq. (5), 1/m
  Matrix<Scalar, 4, N> coefficients;      ///< column i: C1..C4 of mode i (eq. 5)
  SquareMatrix<Scalar, N> mass;           ///< int rho A phi phi^T dx, kg
  Vector<Scalar, N> first_moment;         ///< int rho A x phi dx, kg
  Vector<Scalar, N> mass_integral;        ///< int rho A phi dx, kg/m
  SquareMatrix<Scalar, N> stiffness;      ///< int EI phi'' phi''^T dx, N/m
  Vector<Scalar, N> tip_deflection;       ///< phi_i(l), 1
  Vector<Scalar, N> tip_slope;            ///< phi_i'(l), 1/m
  SquareMatrix<Scalar, N> slope_tension;  ///< int rho A (l - x) phi' phi'^T dx, kg/m
  SquareMatrix<Scalar, N> slope_squared;  ///< int phi' phi'^T dx, 1/m
  Vector<Scalar, N> chord_shortening;     ///< int rho A phi_i^2 / x dx, kg/m^2

  [[nodiscard]] Validation validate() const noexcept {
    if (!alpha.allFinite() || !coefficients.allFinite() || !mass.allFinite() ||
        !first_moment.allFinite() || !mass_integral.allFinite() || !stiffness.allFinite() ||
        !tip_deflection.allFinite() || !tip_slope.allFinite() || !slope_tension.allFinite() ||
        !slope_squared.allFinite() || !chord_shortening.allFinite()) {
      return Validation::failure("modal_data", "flexible_link: modal data contain NaN or Inf");
    }
    if ((alpha.array() <= Scalar(0)).any()) {
      return Validation::failure("modal_data", "flexible_link: modal data: alpha must be > 0");
    }
    return {};
  }

  /// The first M modes of these data (M <= N).
  template <int M>
  [[nodiscard]] FlexibleLinkModalData<M, Scalar> head() const noexcept {
    static_assert(M >= 1 && M <= N, "head<M>() needs 1 <= M <= N");
    FlexibleLinkModalData<M, Scalar> d;
    d.alpha = alpha.template head<M>();
    d.coefficients = coefficients.template leftCols<M>();
    d.mass = mass.template topLeftCorner<M, M>();
    d.first_moment = first_moment.template head<M>();
    d.mass_integral = mass_integral.template head<M>();
    d.stiffness = stiffness.template topLeftCorner<M, M>();
    d.tip_deflection = tip_deflection.template head<M>();
    d.tip_slope = tip_slope.template head<M>();
    d.slope_tension = slope_tension.template topLeftCorner<M, M>();
    d.slope_squared = slope_squared.template topLeftCorner<M, M>();
    d.chord_shortening = chord_shortening.template head<M>();
    return d;
  }

  /// Casts every number to another scalar type (e.g. double data for a float target).
  template <class Other>
  [[nodiscard]] FlexibleLinkModalData<N, Other> cast() const noexcept {
    FlexibleLinkModalData<N, Other> d;
    d.alpha = alpha.template cast<Other>();
    d.coefficients = coefficients.template cast<Other>();
    d.mass = mass.template cast<Other>();
    d.first_moment = first_moment.template cast<Other>();
    d.mass_integral = mass_integral.template cast<Other>();
    d.stiffness = stiffness.template cast<Other>();
    d.tip_deflection = tip_deflection.template cast<Other>();
    d.tip_slope = tip_slope.template cast<Other>();
    d.slope_tension = slope_tension.template cast<Other>();
    d.slope_squared = slope_squared.template cast<Other>();
    d.chord_shortening = chord_shortening.template cast<Other>();
    return d;
  }
};

template <class Scalar>
[[nodiscard]] FlexibleLinkParams<Scalar> cast_params(const FlexibleLinkParams<double>& p) noexcept {
  FlexibleLinkParams<Scalar> q;
  q.rho = static_cast<Scalar>(p.rho);
  q.E = static_cast<Scalar>(p.E);
  q.I = static_cast<Scalar>(p.I);
  q.A = static_cast<Scalar>(p.A);
  q.length = static_cast<Scalar>(p.length);
  q.hub_inertia = static_cast<Scalar>(p.hub_inertia);
  q.end_mass = static_cast<Scalar>(p.end_mass);
  q.end_inertia = static_cast<Scalar>(p.end_inertia);
  q.g = static_cast<Scalar>(p.g);
  q.shortening = p.shortening;
  return q;
}

/// Rigid-link coefficients of eq. (23): Delta theta / Delta Q = 1 / (xi1 s^2 + xi2).
template <class Scalar>
struct RigidLinkCoefficients {
  Scalar xi1;  ///< J_h + rho A l^3 / 3 + Me l^2 (+ Je, which the paper leaves out), kg m^2
  Scalar xi2;  ///< (rho A g l^2 / 2 + Me g l) cos(theta*), N m/rad
};

/// eq. (23): the rigid model at theta*. `include_end_inertia` adds Je to xi1 (the paper's
/// xi1 omits it; with Table 1's Je the difference is below 1e-7 relative).
template <class Scalar>
[[nodiscard]] RigidLinkCoefficients<Scalar> rigid_link_coefficients(
    const FlexibleLinkParams<Scalar>& p, Scalar theta_star,
    bool include_end_inertia = false) noexcept {
  const Scalar l = p.length, ra = p.mass_per_length();
  RigidLinkCoefficients<Scalar> c;
  c.xi1 = p.hub_inertia + ra * l * l * l / Scalar(3) + p.end_mass * l * l +
          (include_end_inertia ? p.end_inertia : Scalar(0));
  c.xi2 = (ra * p.g * l * l / Scalar(2) + p.end_mass * p.g * l) * std::cos(theta_star);
  return c;
}

/// Result of an equilibrium solve (Newton on the static equations dPi/dq = [Q, 0]).
template <int N, class Scalar>
struct FlexibleLinkEquilibrium {
  Vector<Scalar, N + 1> q = Vector<Scalar, N + 1>::Zero();  ///< [theta*, a*]
  Scalar torque = Scalar(0);                                ///< Q*, N m
  int iterations = 0;
  Scalar residual = Scalar(0);
  bool ok = false;
  const char* error = nullptr;
};

/// Linearization of eq. (13) about an equilibrium: M dq'' + K dq = [dQ, 0].
template <int N, class Scalar>
struct FlexibleLinkLinearization {
  SquareMatrix<Scalar, N + 1> M;               ///< mass matrix at q*
  SquareMatrix<Scalar, N + 1> K;               ///< stiffness: Hessian of Pi at q*
  Matrix<Scalar, 2 * (N + 1), 2 * (N + 1)> A;  ///< eq. (27): [[0, I], [-M^-1 K, 0]]
  Matrix<Scalar, 2 * (N + 1), 1> B;            ///< eq. (27): [0; M^-1 e_1]
  Vector<Scalar, 2 * (N + 1)> x0;              ///< the equilibrium state
  Scalar u0 = Scalar(0);                       ///< the equilibrium torque
  bool ok = false;
  const char* error = nullptr;
};

template <int N, class ScalarT = double>
class FlexibleLink : public PlantTypes<ScalarT, 2 * (N + 1), 1, 1> {
  static_assert(N >= 1, "FlexibleLink<N>: N (the number of assumed modes) must be >= 1");

 public:
  using Base = PlantTypes<ScalarT, 2 * (N + 1), 1, 1>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  static constexpr int kDof = N + 1;
  static constexpr int kModes = N;
  using Coordinates = Vector<Scalar, N + 1>;
  using Modal = Vector<Scalar, N>;
  using ModalMatrix = SquareMatrix<Scalar, N>;
  using DofMatrix = SquareMatrix<Scalar, N + 1>;
  using Params = FlexibleLinkParams<Scalar>;
  using ModalData = FlexibleLinkModalData<N, Scalar>;

  FlexibleLink(const Params& params, const ModalData& modal) noexcept : p_(params), d_(modal) {
    const Scalar l = p_.length, ra = p_.mass_per_length(), me = p_.end_mass;
    const Modal& phl = d_.tip_deflection;
    const Modal& dphl = d_.tip_slope;
    centrifugal_ = d_.mass + me * phl * phl.transpose();
    mass_aa_ = centrifugal_ + p_.end_inertia * dphl * dphl.transpose();
    mass_ta_ = d_.first_moment + me * l * phl + p_.end_inertia * dphl;
    rigid_inertia_ = p_.hub_inertia + ra * l * l * l / Scalar(3) + me * l * l + p_.end_inertia;
    gravity_modal_ = d_.mass_integral + me * phl;
    gravity_moment_ = ra * l * l / Scalar(2) + me * l;
    shortening_.setZero();
    tip_shortening_.setZero();
    switch (p_.shortening) {
      case Shortening::none: break;
      case Shortening::paper:  // eq. (15) with h = w_1^2 / (2x), first mode only
        shortening_(0, 0) = d_.chord_shortening(0) + me * phl(0) * phl(0) / l;
        tip_shortening_(0, 0) = phl(0) * phl(0) / l;
        break;
      case Shortening::exact:  // h(x) = 1/2 int_0^x (w')^2
        shortening_ = d_.slope_tension + me * d_.slope_squared;
        tip_shortening_ = d_.slope_squared;
        break;
    }
  }

  /// Checks the physical and modal data (call once after construction).
  [[nodiscard]] Validation validate() const noexcept {
    const Validation pc = p_.validate();
    if (!pc.ok) return pc;
    const Validation mc = d_.validate();
    if (!mc.ok) return mc;
    const Eigen::LLT<DofMatrix> llt(mass_matrix(Coordinates::Zero()));
    if (llt.info() != Eigen::Success) {
      return Validation::failure("", "flexible_link: the mass matrix is not positive definite");
    }
    return {};
  }

  /// [theta, theta_dot]: the actuated hub.
  [[nodiscard]] Vector<Scalar, 2> joint_state(const State& x) const noexcept {
    return Vector<Scalar, 2>(x(0), x(N + 1));
  }
  /// The rest state at hub angle theta* with its static deflection and holding torque.
  [[nodiscard]] EquilibriumPoint<Scalar, 2 * (N + 1), 1> equilibrium(
      const Vector<Scalar, 1>& theta) const noexcept {
    EquilibriumPoint<Scalar, 2 * (N + 1), 1> e;
    const auto eq = equilibrium_at_angle(theta(0));
    e.ok = eq.ok;
    e.error = eq.error;
    e.x.template head<N + 1>() = eq.q;
    e.u(0) = eq.torque;
    return e;
  }

  /// M(q) of the equations of motion (eqs. 11-12).
  [[nodiscard]] DofMatrix mass_matrix(const Coordinates& q) const noexcept {
    const Modal a = q.template tail<N>();
    DofMatrix m;
    m(0, 0) = rigid_inertia_ + a.dot(centrifugal_ * a);
    m.template block<1, N>(0, 1) = mass_ta_.transpose();
    m.template block<N, 1>(1, 0) = mass_ta_;
    m.template bottomRightCorner<N, N>() = mass_aa_;
    return m;
  }

  /// dPi/dq: the static (gravity, elastic, shortening) generalised forces.
  [[nodiscard]] Coordinates potential_gradient(const Coordinates& q) const noexcept {
    const Scalar th = q(0), s = std::sin(th), c = std::cos(th), g = p_.g;
    const Modal a = q.template tail<N>();
    const Modal sa = shortening_ * a;
    Coordinates f;
    f(0) = g * (c * gravity_modal_.dot(a) + s * gravity_moment_) -
           g * s * Scalar(0.5) * a.dot(sa);                                         // eq. (11)
    f.template tail<N>() = d_.stiffness * a + g * s * gravity_modal_ + g * c * sa;  // eq. (12)
    return f;
  }

  /// d^2 Pi / dq^2: the stiffness matrix K of eq. (13) at q.
  [[nodiscard]] DofMatrix stiffness_matrix(const Coordinates& q) const noexcept {
    const Scalar th = q(0), s = std::sin(th), c = std::cos(th), g = p_.g;
    const Modal a = q.template tail<N>();
    const Modal sa = shortening_ * a;
    DofMatrix k;
    k(0, 0) =
        g * (-s * gravity_modal_.dot(a) + c * gravity_moment_) - g * c * Scalar(0.5) * a.dot(sa);
    const Modal kta = g * c * gravity_modal_ - g * s * sa;
    k.template block<1, N>(0, 1) = kta.transpose();
    k.template block<N, 1>(1, 0) = kta;
    k.template bottomRightCorner<N, N>() = d_.stiffness + g * c * shortening_;
    return k;
  }

  /// x' = [q', M(q)^-1 ([Q, 0] - c(q, q') - dPi/dq)], eqs. (11)-(12).
  [[nodiscard]] State derivative(Scalar /*t*/, const State& x, const Input& u) const noexcept {
    const Coordinates q = x.template head<N + 1>();
    const Coordinates qd = x.template tail<N + 1>();
    const Modal a = q.template tail<N>();
    const Modal ad = qd.template tail<N>();
    const Scalar thd = qd(0);
    const Modal ca = centrifugal_ * a;
    Coordinates rhs = -potential_gradient(q);
    rhs(0) += u(0) - Scalar(2) * thd * ad.dot(ca);  // Coriolis, eq. (11)
    rhs.template tail<N>() += thd * thd * ca;       // centrifugal, eq. (12)
    const Eigen::LDLT<DofMatrix> ldlt(mass_matrix(q));
    State dx;
    dx.template head<N + 1>() = qd;
    dx.template tail<N + 1>() = ldlt.solve(rhs);
    return dx;
  }

  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept {
    Output y;
    y(0) = x(0);
    return y;
  }

  [[nodiscard]] Scalar kinetic_energy(const State& x) const noexcept {  // eq. (7)
    const Coordinates q = x.template head<N + 1>();
    const Coordinates qd = x.template tail<N + 1>();
    return Scalar(0.5) * qd.dot(mass_matrix(q) * qd);
  }

  /// eq. (8) plus the shortening term, zero at the hanging rest position (theta = 0, a = 0).
  [[nodiscard]] Scalar potential_energy(const State& x) const noexcept {
    const Scalar th = x(0), s = std::sin(th), c = std::cos(th), g = p_.g;
    const Modal a = x.template segment<N>(1);
    return Scalar(0.5) * a.dot(d_.stiffness * a) +
           g * (s * gravity_modal_.dot(a) + (Scalar(1) - c) * gravity_moment_) +
           g * c * Scalar(0.5) * a.dot(shortening_ * a);
  }

  [[nodiscard]] Scalar energy(const State& x) const noexcept {
    return kinetic_energy(x) + potential_energy(x);
  }

  /// Tip [X, Y] in the base frame (m), with the elastic deflection and the shortening.
  [[nodiscard]] Vector<Scalar, 2> tip_position(const State& x) const noexcept {
    const Scalar th = x(0), s = std::sin(th), c = std::cos(th);
    const Modal a = x.template segment<N>(1);
    const Scalar w = d_.tip_deflection.dot(a);
    const Scalar along = p_.length - Scalar(0.5) * a.dot(tip_shortening_ * a);
    return Vector<Scalar, 2>(along * s + w * c, -along * c + w * s);
  }

  /// Elastic tip deflection w(l) = a^T phi(l), m.
  [[nodiscard]] Scalar tip_deflection(const State& x) const noexcept {
    return d_.tip_deflection.dot(x.template segment<N>(1));
  }

  /// Static equilibrium with the hub at theta* (the hub torque is the unknown), by Newton
  /// on dPi/da = 0 (linear in a, so Newton ends after one step), then Q* = dPi/dtheta.
  [[nodiscard]] FlexibleLinkEquilibrium<N, Scalar> equilibrium_at_angle(
      Scalar theta_star, int max_iterations = 20) const noexcept {
    FlexibleLinkEquilibrium<N, Scalar> e;
    if (!std::isfinite(theta_star)) {
      e.error = "flexible_link: equilibrium angle must be finite";
      return e;
    }
    e.q.setZero();
    e.q(0) = theta_star;
    const Scalar tol = tolerance();
    for (int it = 0; it < max_iterations; ++it) {
      const Modal r = potential_gradient(e.q).template tail<N>();
      e.residual = r.norm();
      e.iterations = it;
      if (e.residual <= tol * force_scale()) break;
      const ModalMatrix kaa = stiffness_matrix(e.q).template bottomRightCorner<N, N>();
      const Eigen::PartialPivLU<ModalMatrix> lu(kaa);
      const Modal step = lu.solve(r);
      if (!step.allFinite()) {
        e.error = "flexible_link: singular stiffness in the equilibrium solve";
        return e;
      }
      e.q.template tail<N>() -= step;
    }
    const Coordinates f = potential_gradient(e.q);
    e.residual = f.template tail<N>().norm();
    e.torque = f(0);
    e.ok = e.residual <= Scalar(100) * tol * force_scale();
    if (!e.ok) e.error = "flexible_link: equilibrium Newton did not converge";
    return e;
  }

  /// Static equilibrium for a given hub torque Q (theta and a unknown), by damped Newton on
  /// dPi/dq = [Q, 0], starting from the rigid link's sin(theta) = Q / (g m_x) on the
  /// hanging branch.
  [[nodiscard]] FlexibleLinkEquilibrium<N, Scalar> equilibrium_for_torque(
      Scalar torque, int max_iterations = 50) const noexcept {
    FlexibleLinkEquilibrium<N, Scalar> e;
    if (!std::isfinite(torque)) {
      e.error = "flexible_link: equilibrium torque must be finite";
      return e;
    }
    e.q.setZero();
    const Scalar gm = p_.g * gravity_moment_;
    if (gm > Scalar(0)) {
      const Scalar ratio = torque / gm;
      if (std::abs(ratio) >= Scalar(1)) {
        e.error = "flexible_link: the torque exceeds the largest static gravity torque";
        return e;
      }
      e.q(0) = std::asin(ratio);
    }
    const Scalar tol = tolerance();
    Coordinates target = Coordinates::Zero();
    target(0) = torque;
    for (int it = 0; it < max_iterations; ++it) {
      const Coordinates r = potential_gradient(e.q) - target;
      e.residual = r.norm();
      e.iterations = it;
      if (e.residual <= tol * force_scale()) break;
      const Eigen::PartialPivLU<DofMatrix> lu(stiffness_matrix(e.q));
      const Coordinates step = lu.solve(r);
      if (!step.allFinite()) {
        e.error = "flexible_link: singular stiffness in the equilibrium solve";
        return e;
      }
      Scalar lambda = Scalar(1);  // backtracking keeps Newton on the branch it started on
      for (int k = 0; k < 30; ++k) {
        const Coordinates trial = e.q - lambda * step;
        if ((potential_gradient(trial) - target).norm() < e.residual) break;
        lambda *= Scalar(0.5);
      }
      e.q -= lambda * step;
    }
    e.residual = (potential_gradient(e.q) - target).norm();
    e.torque = torque;
    e.ok = e.residual <= Scalar(100) * tol * force_scale();
    if (!e.ok) e.error = "flexible_link: equilibrium Newton did not converge";
    return e;
  }

  /// eq. (13) and eq. (27) about the equilibrium configuration q* with torque Q*.
  [[nodiscard]] FlexibleLinkLinearization<N, Scalar> linearize_at(
      const Coordinates& q_star, Scalar torque_star) const noexcept {
    FlexibleLinkLinearization<N, Scalar> lin;
    lin.M = mass_matrix(q_star);
    lin.K = stiffness_matrix(q_star);
    lin.x0.setZero();
    lin.x0.template head<N + 1>() = q_star;
    lin.u0 = torque_star;
    const Eigen::LDLT<DofMatrix> ldlt(lin.M);
    if (ldlt.info() != Eigen::Success) {
      lin.error = "flexible_link: mass matrix factorisation failed";
      return lin;
    }
    lin.A.setZero();
    lin.A.template topRightCorner<N + 1, N + 1>().setIdentity();
    lin.A.template bottomLeftCorner<N + 1, N + 1>() = -ldlt.solve(lin.K);
    lin.B.setZero();
    lin.B.template bottomRows<N + 1>() = ldlt.solve(Coordinates::Unit(0));
    lin.ok = lin.A.allFinite() && lin.B.allFinite();
    if (!lin.ok) lin.error = "flexible_link: linearization is not finite";
    return lin;
  }

  [[nodiscard]] const Params& params() const noexcept { return p_; }
  [[nodiscard]] const ModalData& modal_data() const noexcept { return d_; }
  /// M_aa (hub clamped mass matrix of the elastic coordinates).
  [[nodiscard]] const ModalMatrix& modal_mass() const noexcept { return mass_aa_; }
  /// The shortening matrix S of the potential energy (zero for Shortening::none).
  [[nodiscard]] const ModalMatrix& shortening_matrix() const noexcept { return shortening_; }

 private:
  [[nodiscard]] static constexpr Scalar tolerance() noexcept {
    return Scalar(64) * std::numeric_limits<Scalar>::epsilon();
  }
  [[nodiscard]] Scalar force_scale() const noexcept {
    const Scalar gs = std::abs(p_.g) * (gravity_moment_ + gravity_modal_.cwiseAbs().sum());
    return gs > Scalar(0) ? gs : Scalar(1);
  }

  Params p_;
  ModalData d_;
  ModalMatrix centrifugal_;
  ModalMatrix mass_aa_;
  Modal mass_ta_;
  Scalar rigid_inertia_;
  Modal gravity_modal_;
  Scalar gravity_moment_;
  ModalMatrix shortening_;
  ModalMatrix tip_shortening_;
};

/// The linearized plant of eq. (27) as an affine model about the equilibrium (x0, Q*):
/// x' = A (x - x0) + B (u - Q*), so that it is driven by the same absolute hub torque and
/// measured in the same absolute angle as the nonlinear plant. Output [theta].
template <int N, class ScalarT = double>
class FlexibleLinkLinearized : public PlantTypes<ScalarT, 2 * (N + 1), 1, 1> {
 public:
  using Base = PlantTypes<ScalarT, 2 * (N + 1), 1, 1>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  static constexpr int kDof = N + 1;

  explicit FlexibleLinkLinearized(const FlexibleLinkLinearization<N, Scalar>& lin) noexcept
      : a_(lin.A), b_(lin.B), x0_(lin.x0), u0_(lin.u0) {}

  [[nodiscard]] State derivative(Scalar /*t*/, const State& x, const Input& u) const noexcept {
    return a_ * (x - x0_) + b_ * (u(0) - u0_);  // eq. (27)
  }
  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept {
    Output y;
    y(0) = x(0);
    return y;
  }
  [[nodiscard]] Vector<Scalar, 2> joint_state(const State& x) const noexcept {
    return Vector<Scalar, 2>(x(0), x(N + 1));
  }
  /// The rest state of eq. (27) at hub angle theta: G dq + b du = 0 with G = -M^-1 K and
  /// b = M^-1 e_1 (the lower blocks of A and B), dq_0 = theta - theta*, solved for the
  /// deflections and the torque.
  [[nodiscard]] EquilibriumPoint<Scalar, 2 * (N + 1), 1> equilibrium(
      const Vector<Scalar, 1>& theta) const noexcept {
    EquilibriumPoint<Scalar, 2 * (N + 1), 1> e;
    const SquareMatrix<Scalar, N + 1> G = a_.template bottomLeftCorner<N + 1, N + 1>();
    const Vector<Scalar, N + 1> b = b_.template tail<N + 1>();
    SquareMatrix<Scalar, N + 1> lhs;
    lhs.template leftCols<N>() = G.template rightCols<N>();
    lhs.col(N) = b;
    const Scalar dtheta = theta(0) - x0_(0);
    const Eigen::FullPivLU<SquareMatrix<Scalar, N + 1>> lu(lhs);
    if (!std::isfinite(dtheta) || !lu.isInvertible()) {
      e.error = "flexible_link (linearized): no equilibrium at that angle";
      return e;
    }
    const Vector<Scalar, N + 1> sol = lu.solve(Vector<Scalar, N + 1>(-G.col(0) * dtheta));
    e.x = x0_;
    e.x(0) += dtheta;
    e.x.template segment<N>(1) += sol.template head<N>();
    e.x.template tail<N + 1>().setZero();
    e.u(0) = u0_ + sol(N);
    e.ok = e.x.allFinite() && e.u.allFinite();
    return e;
  }

 private:
  Matrix<Scalar, 2 * (N + 1), 2 * (N + 1)> a_;
  Matrix<Scalar, 2 * (N + 1), 1> b_;
  State x0_;
  Scalar u0_;
};

}  // namespace rtmanip
