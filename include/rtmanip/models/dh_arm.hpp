#pragma once
// A serial arm of N revolute joints described by standard (distal) Denavit-Hartenberg
// parameters. Link i carries frame i at its distal end; the transform from frame i-1 to
// frame i is
//     A_i = Rot_z(theta_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i),  theta_i = q_i + offset_i.
// Each link has a mass, a centre of mass given in its own frame i and an inertia tensor about
// that centre of mass, in frame-i axes. Gravity is a constant vector in the base frame.
//
// The equations of motion (seed 003, eq. (1), written in joint space)
//     M(q) q_ddot + C(q, q_dot) q_dot + g(q) = U
// are evaluated by the recursive Newton-Euler algorithm (Luh, Walker and Paul) in link
// frames. The paper derives F_i by the Lagrangian approach; any correct method gives the
// same F, and RNEA is checked against a hand-derived Lagrangian in the tests.
//   - inverse_dynamics(q, qd, qdd): RNEA.
//   - mass_matrix(q): one kinematic pass, then N Newton-Euler passes with unit joint
//     accelerations, zero velocity and no gravity (Walker-Orin, method 1).
//   - coriolis_matrix(q, qd): the Christoffel-symbol matrix C (so that M_dot - 2C is
//     skew-symmetric), obtained exactly by polarisation of the quadratic velocity term
//     h(v) = RNEA(q, v, 0) - g(q):  C e_j = (h(qd + e_j) - h(e_j) - h(qd)) / 2.
//   - forward_dynamics(q, qd, U): LDLT solve of M q_ddot = U - (C q_dot + g).
// State [q, q_dot] (rad, rad/s), input U (N m), output the full state. Offers
// (core/concepts.hpp): the joint state, gravity, the equilibrium at any q, inverse dynamics.
//
// The general serial-arm model reproduces this one: SerialArmPlant<N> on
// serial_arm_spec_from_dh_arm(params) (models/serial_arm_dh.hpp) gives the same M, RNEA,
// gravity and forward dynamics to 1e-12 and the same Table 3 closed loop
// (tests/serial_arm/test_dh.cpp).
#include <array>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>  // cross()

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/dual.hpp"
#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class Scalar>
using Vector3 = Vector<Scalar, 3>;
template <class Scalar>
using Matrix3 = SquareMatrix<Scalar, 3>;

/// One link: DH geometry, mass, centre of mass (frame i, m) and inertia about the centre of
/// mass in frame-i axes (kg m^2).
template <class Scalar = double>
struct DhLink {
  Scalar a = Scalar(0);             ///< m, along x_i
  Scalar alpha = Scalar(0);         ///< rad, about x_i
  Scalar d = Scalar(0);             ///< m, along z_{i-1}
  Scalar theta_offset = Scalar(0);  ///< rad, added to q_i
  Scalar mass = Scalar(0);          ///< kg
  Vector3<Scalar> com = Vector3<Scalar>::Zero();
  Matrix3<Scalar> inertia_com = Matrix3<Scalar>::Zero();

  /// Inertia about the centre of mass from principal radii of gyration (m) along the frame
  /// axes: I = m diag(kx^2, ky^2, kz^2).
  static Matrix3<Scalar> inertia_from_radii(Scalar mass, const Vector3<Scalar>& k) noexcept {
    return (mass * k.cwiseProduct(k)).asDiagonal();
  }
  /// Shifts an inertia tensor given about the frame-i origin to the centre of mass
  /// (parallel-axis theorem): I_c = I_o - m (|c|^2 E - c c^T).
  static Matrix3<Scalar> inertia_origin_to_com(const Matrix3<Scalar>& inertia_origin, Scalar mass,
                                               const Vector3<Scalar>& com) noexcept {
    return inertia_origin -
           mass * (com.squaredNorm() * Matrix3<Scalar>::Identity() - com * com.transpose());
  }
};

template <int N, class Scalar = double>
struct DhArmParams {
  std::array<DhLink<Scalar>, N> links{};
  Vector3<Scalar> gravity = Vector3<Scalar>(Scalar(0), Scalar(0), Scalar(-9.80665));  ///< m/s^2

  /// Whether the parameters describe a physical arm (the first problem otherwise).
  [[nodiscard]] Validation validate() const noexcept {
    if (!gravity.allFinite()) return Validation::failure("gravity", "must be finite");
    for (const auto& l : links) {
      if (!std::isfinite(l.a) || !std::isfinite(l.alpha) || !std::isfinite(l.d) ||
          !std::isfinite(l.theta_offset))
        return Validation::failure("links", "DH parameters must be finite");
      if (!std::isfinite(l.mass) || !(l.mass > Scalar(0)))
        return Validation::failure("links", "link mass must be > 0");
      if (!l.com.allFinite() || !l.inertia_com.allFinite())
        return Validation::failure("links", "link COM/inertia must be finite");
      if ((l.inertia_com - l.inertia_com.transpose()).cwiseAbs().maxCoeff() >
          Scalar(1e-6) * (Scalar(1) + l.inertia_com.cwiseAbs().maxCoeff()))
        return Validation::failure("links", "link inertia must be symmetric");
      // Positive semi-definite with the triangle inequalities of the principal moments.
      const Eigen::SelfAdjointEigenSolver<Matrix3<Scalar>> es(l.inertia_com,
                                                              Eigen::EigenvaluesOnly);
      const Vector3<Scalar> ev = es.eigenvalues();
      const Scalar tol = Scalar(1e-9) * (Scalar(1) + ev.cwiseAbs().maxCoeff());
      if (ev(0) < -tol)
        return Validation::failure("links", "link inertia must be positive semi-definite");
      if (ev(0) + ev(1) < ev(2) - tol)
        return Validation::failure("links", "link inertia violates the triangle inequality");
    }
    return {};
  }
};

/// A homogeneous transform as rotation + translation.
template <class Scalar>
struct Frame {
  Matrix3<Scalar> R = Matrix3<Scalar>::Identity();
  Vector3<Scalar> p = Vector3<Scalar>::Zero();
};

template <int N, class ScalarT = double>
class DhArm : public PlantTypes<ScalarT, 2 * N, N, 2 * N> {
  static_assert(N >= 1, "a DH arm has at least one joint");

 public:
  using Base = PlantTypes<ScalarT, 2 * N, N, 2 * N>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  using Params = DhArmParams<N, Scalar>;
  using Joint = Vector<Scalar, N>;
  using JointMatrix = SquareMatrix<Scalar, N>;
  using Vec3 = Vector3<Scalar>;
  using Mat3 = Matrix3<Scalar>;
  static constexpr int kDof = N;

  /// The parameters are taken as given; call Params::validate() first (the CLI does).
  explicit DhArm(const Params& p) noexcept : p_(p) {
    for (int i = 0; i < N; ++i) {
      const auto& l = p_.links[static_cast<std::size_t>(i)];
      using std::cos;  // and Dual's, by argument-dependent lookup
      using std::sin;
      ca_[idx(i)] = cos(l.alpha);
      sa_[idx(i)] = sin(l.alpha);
      // Origin of frame i seen from origin i-1, in frame-i coordinates: R_i^T (a c, a s, d).
      pstar_[idx(i)] = Vec3(l.a, l.d * sa_[idx(i)], l.d * ca_[idx(i)]);
    }
  }

  // ---- Plant interface -------------------------------------------------------------------
  /// x_dot = [q_dot, M^-1 (U - C q_dot - g)]  (eq. (1)).
  [[nodiscard]] State derivative(Scalar /*t*/, const State& x, const Input& u) const noexcept {
    State dx;
    const Joint q = x.template head<N>();
    const Joint qd = x.template tail<N>();
    dx.template head<N>() = qd;
    dx.template tail<N>() = forward_dynamics(q, qd, u);
    return dx;
  }
  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept { return x; }
  [[nodiscard]] State joint_state(const State& x) const noexcept { return x; }
  /// The rest state [q, 0] and its holding torque g(q).
  [[nodiscard]] EquilibriumPoint<Scalar, 2 * N, N> equilibrium(const Joint& q) const noexcept {
    return rest_equilibrium<Scalar, N>(
        q, gravity(q), "near_min_time: the final state X_f and torque U_f must be finite");
  }

  /// The exact linearization of derivative() at the rest state [q, 0] under the holding
  /// torque g(q) (core/linear_control.hpp, rest_linearization; no friction): dg/dq by one
  /// pass of gravity() per joint on dual numbers. Design time; the near-minimum-time design
  /// uses it instead of finite differences.
  [[nodiscard]] auto rest_linearization(const Joint& q) const noexcept {
    using D = Dual<Scalar>;
    DhArmParams<N, D> pd;
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      const auto& l = p_.links[i];
      auto& o = pd.links[i];
      o.a = D(l.a);
      o.alpha = D(l.alpha);
      o.d = D(l.d);
      o.theta_offset = D(l.theta_offset);
      o.mass = D(l.mass);
      o.com = l.com.template cast<D>();
      o.inertia_com = l.inertia_com.template cast<D>();
    }
    pd.gravity = p_.gravity.template cast<D>();
    const DhArm<N, D> dual(pd);
    const JointMatrix dg =
        dual_jacobian<N>([&](const Vector<D, N>& qk) { return dual.gravity(qk); }, q);
    return rtmanip::rest_linearization(*this, q, mass_matrix(q), dg, Joint(Joint::Zero()),
                                       gravity(q));
  }

  // ---- Dynamics ---------------------------------------------------------------------------
  /// Joint torques U for the motion (q, q_dot, q_ddot), gravity included (RNEA).
  [[nodiscard]] Joint inverse_dynamics(const Joint& q, const Joint& qd,
                                       const Joint& qdd) const noexcept {
    std::array<Mat3, N> R;
    rotations(q, R);
    return newton_euler(R, qd, qdd, -p_.gravity, true);
  }
  /// C(q, q_dot) q_dot + g(q).
  [[nodiscard]] Joint bias(const Joint& q, const Joint& qd) const noexcept {
    return inverse_dynamics(q, qd, Joint::Zero());
  }
  /// g(q): the holding torque at rest.
  [[nodiscard]] Joint gravity(const Joint& q) const noexcept {
    std::array<Mat3, N> R;
    rotations(q, R);
    return newton_euler(R, Joint::Zero(), Joint::Zero(), -p_.gravity, false);
  }
  /// M(q), symmetric positive definite.
  [[nodiscard]] JointMatrix mass_matrix(const Joint& q) const noexcept {
    std::array<Mat3, N> R;
    rotations(q, R);
    return mass_matrix(R);
  }
  /// Christoffel-symbol Coriolis/centrifugal matrix: C(q, qd) qd = h(q, qd), and
  /// M_dot - 2C is skew-symmetric.
  [[nodiscard]] JointMatrix coriolis_matrix(const Joint& q, const Joint& qd) const noexcept {
    std::array<Mat3, N> R;
    rotations(q, R);
    const Vec3 no_gravity = Vec3::Zero();
    const Joint zero = Joint::Zero();
    const Joint h_qd = newton_euler(R, qd, zero, no_gravity, true);
    JointMatrix C;
    for (int j = 0; j < N; ++j) {
      const Joint e = Joint::Unit(j);
      const Joint h_sum = newton_euler(R, Joint(qd + e), zero, no_gravity, true);
      const Joint h_e = newton_euler(R, e, zero, no_gravity, true);
      C.col(j) = Scalar(0.5) * (h_sum - h_e - h_qd);
    }
    return C;
  }
  /// q_ddot = M^-1 (U - C q_dot - g) by an LDLT factorisation of M.
  [[nodiscard]] Joint forward_dynamics(const Joint& q, const Joint& qd,
                                       const Joint& u) const noexcept {
    std::array<Mat3, N> R;
    rotations(q, R);
    const JointMatrix M = mass_matrix(R);
    const Joint b = newton_euler(R, qd, Joint::Zero(), -p_.gravity, true);
    const Eigen::LDLT<JointMatrix> ldlt(M);
    return ldlt.solve(Joint(u - b));
  }

  // ---- Kinematics and energy ----------------------------------------------------------
  /// Frames 1..N in base coordinates.
  [[nodiscard]] std::array<Frame<Scalar>, N> forward_kinematics(const Joint& q) const noexcept {
    std::array<Frame<Scalar>, N> f;
    Mat3 R = Mat3::Identity();
    Vec3 p = Vec3::Zero();
    for (int i = 0; i < N; ++i) {
      const auto& l = p_.links[idx(i)];
      const Scalar th = q(i) + l.theta_offset;
      const Scalar ct = std::cos(th), st = std::sin(th);
      p += R * Vec3(l.a * ct, l.a * st, l.d);
      R = R * rotation(ct, st, ca_[idx(i)], sa_[idx(i)]);
      f[idx(i)] = Frame<Scalar>{R, p};
    }
    return f;
  }
  /// Base-frame position of a point fixed in frame N (e.g. a tool point; default its origin).
  [[nodiscard]] Vec3 end_effector(const Joint& q,
                                  const Vec3& tool_point = Vec3::Zero()) const noexcept {
    const auto f = forward_kinematics(q);
    return f[N - 1].p + f[N - 1].R * tool_point;
  }
  /// Base-frame centre of mass of each link.
  [[nodiscard]] std::array<Vec3, N> com_positions(const Joint& q) const noexcept {
    const auto f = forward_kinematics(q);
    std::array<Vec3, N> c;
    for (int i = 0; i < N; ++i) c[idx(i)] = f[idx(i)].p + f[idx(i)].R * p_.links[idx(i)].com;
    return c;
  }
  [[nodiscard]] Scalar kinetic_energy(const Joint& q, const Joint& qd) const noexcept {
    return Scalar(0.5) * qd.dot(mass_matrix(q) * qd);
  }
  /// V(q) = -sum m_i g . c_i (zero with every COM at the base origin).
  [[nodiscard]] Scalar potential_energy(const Joint& q) const noexcept {
    const auto c = com_positions(q);
    Scalar v = Scalar(0);
    for (int i = 0; i < N; ++i) v -= p_.links[idx(i)].mass * p_.gravity.dot(c[idx(i)]);
    return v;
  }
  [[nodiscard]] Scalar energy(const State& x) const noexcept {
    const Joint q = x.template head<N>();
    const Joint qd = x.template tail<N>();
    return kinetic_energy(q, qd) + potential_energy(q);
  }

  [[nodiscard]] const Params& params() const noexcept { return p_; }

 private:
  static constexpr std::size_t idx(int i) noexcept { return static_cast<std::size_t>(i); }

  /// ^{i-1}R_i = Rot_z(theta) Rot_x(alpha).
  static Mat3 rotation(Scalar ct, Scalar st, Scalar ca, Scalar sa) noexcept {
    Mat3 R;
    R << ct, -st * ca, st * sa,  //
        st, ct * ca, -ct * sa,   //
        Scalar(0), sa, ca;
    return R;
  }
  void rotations(const Joint& q, std::array<Mat3, N>& R) const noexcept {
    for (int i = 0; i < N; ++i) {
      using std::cos;
      using std::sin;
      const Scalar th = q(i) + p_.links[idx(i)].theta_offset;
      R[idx(i)] = rotation(cos(th), sin(th), ca_[idx(i)], sa_[idx(i)]);
    }
  }

  /// Recursive Newton-Euler in link frames. base_accel is the acceleration given to the
  /// base (minus gravity, so that gravity loads appear as inertial forces).
  /// with_velocity = false skips the velocity-product terms (q_dot is then ignored).
  Joint newton_euler(const std::array<Mat3, N>& R, const Joint& qd, const Joint& qdd,
                     const Vec3& base_accel, bool with_velocity) const noexcept {
    std::array<Vec3, N> F, Nm;
    const Vec3 z0 = Vec3::UnitZ();
    Vec3 w = Vec3::Zero();   // angular velocity of link i-1 (frame i-1)
    Vec3 wd = Vec3::Zero();  // angular acceleration
    Vec3 vd = base_accel;    // linear acceleration of origin i-1
    for (int i = 0; i < N; ++i) {
      const auto& l = p_.links[idx(i)];
      const Mat3 Rt = R[idx(i)].transpose();
      const Vec3& ps = pstar_[idx(i)];
      Vec3 w_new, wd_new, vd_new, ac;
      if (with_velocity) {
        w_new = Rt * (w + z0 * qd(i));
        wd_new = Rt * (wd + z0 * qdd(i) + w.cross(z0 * qd(i)));
        vd_new = wd_new.cross(ps) + w_new.cross(w_new.cross(ps)) + Rt * vd;
        ac = vd_new + wd_new.cross(l.com) + w_new.cross(w_new.cross(l.com));
        Nm[idx(i)] = l.inertia_com * wd_new + w_new.cross(l.inertia_com * w_new);
      } else {
        w_new.setZero();
        wd_new = Rt * (wd + z0 * qdd(i));
        vd_new = wd_new.cross(ps) + Rt * vd;
        ac = vd_new + wd_new.cross(l.com);
        Nm[idx(i)] = l.inertia_com * wd_new;
      }
      F[idx(i)] = l.mass * ac;
      w = w_new;
      wd = wd_new;
      vd = vd_new;
    }
    Joint tau;
    Vec3 f = Vec3::Zero();  // force of link i+1 on link i (frame i+1 before rotation)
    Vec3 n = Vec3::Zero();  // moment of link i+1 on link i about origin i
    for (int i = N - 1; i >= 0; --i) {
      const auto& l = p_.links[idx(i)];
      const Vec3& ps = pstar_[idx(i)];
      Vec3 f_next = Vec3::Zero(), n_next = Vec3::Zero();
      if (i + 1 < N) {
        f_next = R[idx(i + 1)] * f;
        n_next = R[idx(i + 1)] * n;
      }
      const Vec3 f_i = f_next + F[idx(i)];
      const Vec3 n_i = n_next + ps.cross(f_next) + (ps + l.com).cross(F[idx(i)]) + Nm[idx(i)];
      // Joint axis z_{i-1} in frame i is the third row of R_i.
      tau(i) = n_i.dot(R[idx(i)].row(2).transpose());
      f = f_i;
      n = n_i;
    }
    return tau;
  }

  JointMatrix mass_matrix(const std::array<Mat3, N>& R) const noexcept {
    JointMatrix M;
    const Vec3 no_gravity = Vec3::Zero();
    const Joint zero = Joint::Zero();
    for (int j = 0; j < N; ++j) {
      M.col(j) = newton_euler(R, zero, Joint::Unit(j), no_gravity, false);
    }
    // Exactly symmetric (the passes agree to round-off).
    return Scalar(0.5) * (M + M.transpose());
  }

  Params p_;
  std::array<Scalar, N> ca_{};
  std::array<Scalar, N> sa_{};
  std::array<Vec3, N> pstar_{};
};

/// Where the radii of gyration of a parameter table are taken about.
enum class GyrationAbout {
  link_origin,  ///< about the axes of frame i through its origin (Uicker/Kahn convention)
  com,          ///< principal radii about the centre of mass, frame-i axes
};

/// The three-link arm of seed 003, Table 2 (the Kahn-Roth arm), in this project's reading
/// of the garbled table (see docs/papers/seed-003-near-min-time.md):
///   row 1  link masses m_i                   13.1339, 10.3320, 6.4443 kg
///   row 2  DH link lengths a_i               0.1568, 0.4443, 0 m      (d_i = 0)
///   row 3  DH twists alpha_i                 pi/2, 0, pi/2 rad
///   row 4  centre of mass x_i (frame i)      -0.0493, -0.1618, 0 m
///   row 5  centre of mass z_i (frame i)      0, 0, 0.2718 m           (y_i = 0)
///   rows 6-8 squared radii of gyration k_xx^2, k_yy^2, k_zz^2 in units of 1e-3 m^2
///          5.6064  8.9196 13.2387 / 3.9290 47.8064 45.4838 / 82.0644 81.9353 1.4000
///   row 9  torque limits (not part of the model) 225.96, 225.96, 112.98 N m
/// Gravity acts along -z_0 (joint 1 vertical).
template <class Scalar = double>
DhArmParams<3, Scalar> paper_three_link_params(GyrationAbout about = GyrationAbout::link_origin,
                                               Scalar g = Scalar(9.80665)) {
  using V = Vector3<Scalar>;
  DhArmParams<3, Scalar> p;
  const Scalar half_pi = Scalar(1.57079632679489661923);
  const Scalar mass[3] = {Scalar(13.1339), Scalar(10.3320), Scalar(6.4443)};
  const Scalar a[3] = {Scalar(0.1568), Scalar(0.4443), Scalar(0)};
  const Scalar alpha[3] = {half_pi, Scalar(0), half_pi};
  const V com[3] = {V(Scalar(-0.0493), 0, 0), V(Scalar(-0.1618), 0, 0), V(0, 0, Scalar(0.2718))};
  const V k2[3] = {V(Scalar(5.6064), Scalar(8.9196), Scalar(13.2387)),
                   V(Scalar(3.9290), Scalar(47.8064), Scalar(45.4838)),
                   V(Scalar(82.0644), Scalar(81.9353), Scalar(1.4000))};
  for (std::size_t i = 0; i < 3; ++i) {
    auto& l = p.links[i];
    l.a = a[i];
    l.alpha = alpha[i];
    l.mass = mass[i];
    l.com = com[i];
    const Matrix3<Scalar> I = (mass[i] * Scalar(1e-3) * k2[i]).asDiagonal();
    l.inertia_com =
        about == GyrationAbout::com ? I : DhLink<Scalar>::inertia_origin_to_com(I, mass[i], com[i]);
  }
  p.gravity = V(0, 0, -g);
  return p;
}

}  // namespace rtmanip
