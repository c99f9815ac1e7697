#pragma once
// A general serial arm: N one-degree-of-freedom joints (revolute or prismatic about any unit
// axis), each followed by a rigid link, on a fixed base. Immutable model, preallocated
// workspace and free functions over both, as in Pinocchio's rnea(model, data, q, v, a):
//
//   SerialArmModel<N, S>   the arm (built from a SerialArmSpec by make_serial_arm_model,
//                          from DH tables in serial_arm_dh.hpp, from a runtime description
//                          or a URDF in serial_arm_description.hpp / reference/urdf.hpp)
//   SerialArmData<N, S>    workspace: joint transforms, velocities, forces, M, ...
//   rnea, crba, aba, forward_dynamics, gravity, bias, coriolis_matrix, joint_friction,
//   forward_kinematics, frame_jacobian, kinetic_energy, potential_energy
//   SerialArmPlant<N, S>   the arm as an rtmanip::MechanicalPlant, state [q, q'], input tau
// and, in serial_arm_derivatives.hpp (included at the end), rnea_derivatives and
// aba_derivatives with SerialArmPlant::linearization(x, u).
//
// Every algorithm is noexcept and allocation-free, templated on N and the scalar (double,
// float, and the Dual<S> of core/dual.hpp for exact time derivatives).
//
// Conventions
//   * Link frames follow URDF: joint i's placement is the pose of link i's frame in link
//     i-1's frame (the base for i = 0) at q_i = 0; the joint turns about (revolute) or slides
//     along (prismatic) its unit axis, given in link i's frame, which passes through link i's
//     origin. Link i's mass, centre of mass c_i (link frame) and inertia tensor about c_i
//     (link-frame axes) describe the rigid body between joint i and joint i+1.
//   * Internally each body frame is the link frame rotated so that the joint axis is its z
//     axis (body = link * A_i with A_i e_z = axis_i; A_i = I for z axes). Placement
//     rotations within 1e-12 of a signed permutation (right-angle twists) are snapped to it
//     and applied without multiplications. The algorithms work in body frames (RNEA, CRBA)
//     or in base coordinates (ABA, Coriolis matrix); outputs (link frames, Jacobians,
//     energies) are in link and base terms.
//   * Joint-space equation of motion (seed 003, eq. (1); seed 001, eq. (2-3)):
//         (M(q) + diag(armature)) q'' + C(q, q') q' + g(q) + tau_f(q') = tau
//     armature is the reflected rotor inertia of each joint (added to M's diagonal), and
//     tau_f = viscous q' + coulomb tanh(q' / coulomb_width) is the joint friction, with the
//     Coulomb sign smoothed over coulomb_width (rad/s or m/s).
//     rnea() and bias() are the rigid-body (and armature) terms without friction, like
//     Pinocchio's; the plant adds tau_f.
//   * Gravity is a constant base-frame vector (m/s^2), (0, 0, -9.80665) by default.
//
// Forward dynamics: aba() is the articulated-body algorithm in base coordinates (one forward
// pass for velocities and bias terms, one backward pass of rank-1 articulated-inertia
// updates that needs no spatial transforms, one forward pass for the accelerations;
// Featherstone, Rigid Body Dynamics Algorithms, ch. 7, in the world-frame form Pinocchio
// also uses). forward_dynamics_crba() is CRBA + RNEA bias + an unrolled Cholesky solve.
// forward_dynamics() calls aba(). Measured (release, CPU time, minimum over interleaved
// batches on the UR5 and Panda models of config/serial_arm/): ABA 586 ns against 654 ns for
// CRBA + Cholesky at N = 6 and 685 ns against 802 ns at N = 7 (0.90 and 0.85 of the time),
// about 180 ns each at N = 3. CRBA + Cholesky pays for the whole mass matrix, a bias RNEA and
// the factorisation; ABA's backward pass is N rank-1 updates of 6x6 articulated inertias with
// no spatial transforms (base coordinates).
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/dual.hpp"
#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/models/contact.hpp"

namespace rtmanip {

enum class JointType : std::uint8_t { revolute, prismatic };

/// Mass (kg), centre of mass (link frame, m) and inertia tensor about the centre of mass
/// in link-frame axes (kg m^2).
template <class S>
struct LinkInertia {
  S mass = S(0);
  Vector<S, 3> com = Vector<S, 3>::Zero();
  SquareMatrix<S, 3> inertia = SquareMatrix<S, 3>::Zero();

  /// The same body seen from another frame: `frame` is the pose of this body's current
  /// frame in the new one.
  [[nodiscard]] LinkInertia transformed(const Placement<S>& frame) const noexcept {
    return LinkInertia{mass, frame.act(com),
                       SquareMatrix<S, 3>(frame.R * inertia * frame.R.transpose())};
  }
  /// Two rigidly joined bodies as one (both in the same frame).
  [[nodiscard]] LinkInertia merged(const LinkInertia& o) const noexcept {
    const S m = mass + o.mass;
    if (!(m > S(0))) return LinkInertia{m, com, SquareMatrix<S, 3>(inertia + o.inertia)};
    const Vector<S, 3> c = (mass * com + o.mass * o.com) / m;
    return LinkInertia{m, c, SquareMatrix<S, 3>(shifted(c) + o.shifted(c))};
  }
  /// Inertia about the point x (link-frame axes): I_c + m ([d]^T [d]), d = c - x.
  [[nodiscard]] SquareMatrix<S, 3> shifted(const Vector<S, 3>& x) const noexcept {
    const Vector<S, 3> d = com - x;
    return inertia + mass * (d.squaredNorm() * SquareMatrix<S, 3>::Identity() - d * d.transpose());
  }
  template <class T>
  [[nodiscard]] LinkInertia<T> cast() const noexcept {
    return LinkInertia<T>{T(mass), com.template cast<T>(), inertia.template cast<T>()};
  }
};

/// tau_f = viscous q' + coulomb tanh(q' / coulomb_width).
template <class S>
struct JointFriction {
  S viscous = S(0);           ///< N m s/rad (N s/m for prismatic joints)
  S coulomb = S(0);           ///< N m (N)
  S coulomb_width = S(0.01);  ///< rad/s (m/s): tanh(q'/width) reaches 0.76 at q' = width
};

/// Limits (infinite by default). Positions in rad (m), velocities in rad/s (m/s), efforts in
/// N m (N). Kept for reports and controllers; the dynamics do not enforce them.
template <class S>
struct JointLimits {
  S effort = std::numeric_limits<S>::infinity();
  S velocity = std::numeric_limits<S>::infinity();
  S lower = -std::numeric_limits<S>::infinity();
  S upper = std::numeric_limits<S>::infinity();
};

/// One joint and the link it moves.
template <class S>
struct SerialArmJoint {
  JointType type = JointType::revolute;
  Vector<S, 3> axis = Vector<S, 3>::UnitZ();  ///< in the link frame; normalised on build
  Placement<S> placement;                     ///< link frame in the parent link frame at q = 0
  LinkInertia<S> link;
  S armature = S(0);  ///< reflected rotor inertia added to M_ii (kg m^2 or kg)
  JointFriction<S> friction;
  JointLimits<S> limits;
};

/// Everything that defines a fixed-N arm.
template <int N, class S = double>
struct SerialArmSpec {
  std::array<SerialArmJoint<S>, N> joints{};
  Vector<S, 3> gravity = Vector<S, 3>(S(0), S(0), S(-9.80665));  ///< base frame, m/s^2
  Placement<S> tip;  ///< tool/flange frame in the last link frame
};

/// The model in its internal form: body i's frame is link i's frame with the joint axis
/// turned onto z, so every joint moves along or about its body z axis.
template <int N, class S>
struct SerialArmTree {
  using Vec3 = Vector<S, 3>;
  using Mat3 = SquareMatrix<S, 3>;
  using Vec = Vector<S, N>;
  std::array<JointType, N> type{};
  std::array<Mat3, N> R0{};  ///< body i in body i-1 at q_i = 0
  std::array<Vec3, N> p0{};
  /// R0_i is a signed permutation (a right-angle placement, the common DH/URDF case):
  /// R0 e_k = sign_k e_{perm_k}; it is then applied without multiplications.
  std::array<bool, N> permuted{};
  std::array<std::array<std::uint8_t, 3>, N> perm{};
  std::array<Vec3, N> sign{};
  /// The inverse permutation and its signs: R0 x = (isign_r x_{iperm_r})_r.
  std::array<std::array<std::uint8_t, 3>, N> iperm{};
  std::array<Vec3, N> isign{};
  /// Where body i's origin lies in body i-1 (revolute joints, for which p_i = p0_i at every
  /// q): kOriginAtParent (p0 = 0), 0, 1 or 2 (p0 on that axis of body i-1, the common
  /// DH/URDF case) or kOriginGeneral (also every prismatic joint). CRBA uses it to skip
  /// the products by the zero coordinates.
  std::array<std::uint8_t, N> origin_axis{};
  static constexpr std::uint8_t kOriginAtParent = 3;
  static constexpr std::uint8_t kOriginGeneral = 4;
  std::array<S, N> mass{};
  std::array<Vec3, N> com{};           ///< body frame
  std::array<Vec3, N> h{};             ///< mass * com, body frame
  std::array<Mat3, N> Ic{};            ///< about the centre of mass, body axes
  std::array<Mat3, N> Io{};            ///< about the body origin, body axes
  std::array<Mat3, N> link_in_body{};  ///< A_i^T: link i's axes in body i (link = body A_i^T)
  Vec armature = Vec::Zero();
  Vec viscous = Vec::Zero();
  Vec coulomb = Vec::Zero();
  Vec coulomb_width = Vec::Ones();
  Vec3 gravity = Vec3::Zero();
  Placement<S> tip;  ///< in body N-1

  template <class T>
  [[nodiscard]] SerialArmTree<N, T> cast() const noexcept {
    SerialArmTree<N, T> t;
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      t.type[i] = type[i];
      t.R0[i] = R0[i].template cast<T>();
      t.p0[i] = p0[i].template cast<T>();
      t.permuted[i] = permuted[i];
      t.perm[i] = perm[i];
      t.sign[i] = sign[i].template cast<T>();
      t.origin_axis[i] = origin_axis[i];
      t.iperm[i] = iperm[i];
      t.isign[i] = isign[i].template cast<T>();
      t.mass[i] = T(mass[i]);
      t.com[i] = com[i].template cast<T>();
      t.h[i] = h[i].template cast<T>();
      t.Ic[i] = Ic[i].template cast<T>();
      t.Io[i] = Io[i].template cast<T>();
      t.link_in_body[i] = link_in_body[i].template cast<T>();
    }
    t.armature = armature.template cast<T>();
    t.viscous = viscous.template cast<T>();
    t.coulomb = coulomb.template cast<T>();
    t.coulomb_width = coulomb_width.template cast<T>();
    t.gravity = gravity.template cast<T>();
    t.tip = tip.template cast<T>();
    return t;
  }
};

namespace detail {
/// A rotation A with A e_z = a (a unit). Cardinal axes give exact signed permutations
/// (A = I for +z).
template <class S>
SquareMatrix<S, 3> align_z_with(const Vector<S, 3>& a) noexcept {
  using std::abs;
  int k = 0;  // the coordinate axis least aligned with a
  for (int j = 1; j < 3; ++j)
    if (abs(a(j)) < abs(a(k))) k = j;
  const Vector<S, 3> t = Vector<S, 3>::Unit(k);
  const Vector<S, 3> x = (t - t.dot(a) * a).normalized();
  SquareMatrix<S, 3> A;
  A.col(0) = x;
  A.col(1) = a.cross(x);
  A.col(2) = a;
  return A;
}
}  // namespace detail

/// The immutable arm. Construct it through make_serial_arm_model (checked) or from a spec
/// you have checked yourself.
template <int N, class S = double>
class SerialArmModel {
  static_assert(N >= 1, "a serial arm has at least one joint");

 public:
  using Scalar = S;
  static constexpr int kDof = N;
  using Vec = Vector<S, N>;
  using Vec3 = Vector<S, 3>;
  using Mat3 = SquareMatrix<S, 3>;
  using Spec = SerialArmSpec<N, S>;
  using Tree = SerialArmTree<N, S>;

  SerialArmModel() noexcept : SerialArmModel(default_spec()) {}

  /// Takes the spec as given (axes are normalised); make_serial_arm_model checks it first.
  explicit SerialArmModel(const Spec& spec) noexcept : spec_(spec) {
    Mat3 parent_link_in_body = Mat3::Identity();  // A_{i-1}^T (base: identity)
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      auto& j = spec_.joints[i];
      const S norm = j.axis.norm();
      if (norm > S(0)) j.axis /= norm;
      const Mat3 A = detail::align_z_with<S>(j.axis);
      const Mat3 At = A.transpose();
      tree_.type[i] = j.type;
      // body_{i-1} -> link_{i-1} -> link_i(q=0) -> body_i
      tree_.R0[i] = parent_link_in_body * j.placement.R * A;
      tree_.p0[i] = parent_link_in_body * j.placement.p;
      snap_to_permutation(i);
      classify_origin(i);
      tree_.mass[i] = j.link.mass;
      tree_.com[i] = At * j.link.com;
      tree_.h[i] = j.link.mass * tree_.com[i];
      tree_.Ic[i] = At * j.link.inertia * A;
      const Vec3& c = tree_.com[i];
      tree_.Io[i] =
          tree_.Ic[i] + j.link.mass * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
      tree_.link_in_body[i] = At;
      tree_.armature(static_cast<Eigen::Index>(i)) = j.armature;
      tree_.viscous(static_cast<Eigen::Index>(i)) = j.friction.viscous;
      tree_.coulomb(static_cast<Eigen::Index>(i)) = j.friction.coulomb;
      tree_.coulomb_width(static_cast<Eigen::Index>(i)) = j.friction.coulomb_width;
      effort_(static_cast<Eigen::Index>(i)) = j.limits.effort;
      velocity_(static_cast<Eigen::Index>(i)) = j.limits.velocity;
      lower_(static_cast<Eigen::Index>(i)) = j.limits.lower;
      upper_(static_cast<Eigen::Index>(i)) = j.limits.upper;
      parent_link_in_body = At;
    }
    tree_.gravity = spec_.gravity;
    tree_.tip = Placement<S>{Mat3(parent_link_in_body * spec_.tip.R),
                             Vec3(parent_link_in_body * spec_.tip.p)};
  }

  [[nodiscard]] const Spec& spec() const noexcept { return spec_; }
  [[nodiscard]] const Tree& tree() const noexcept { return tree_; }
  [[nodiscard]] JointType joint_type(int i) const noexcept { return spec_.joints[idx(i)].type; }
  [[nodiscard]] const Vec3& gravity_vector() const noexcept { return spec_.gravity; }
  [[nodiscard]] const Vec& armature() const noexcept { return tree_.armature; }
  [[nodiscard]] const Vec& viscous_friction() const noexcept { return tree_.viscous; }
  [[nodiscard]] const Vec& coulomb_friction() const noexcept { return tree_.coulomb; }
  [[nodiscard]] const Vec& coulomb_width() const noexcept { return tree_.coulomb_width; }
  [[nodiscard]] const Vec& effort_limit() const noexcept { return effort_; }
  [[nodiscard]] const Vec& velocity_limit() const noexcept { return velocity_; }
  [[nodiscard]] const Vec& position_lower() const noexcept { return lower_; }
  [[nodiscard]] const Vec& position_upper() const noexcept { return upper_; }

  /// The same arm with another gravity vector, armature or with armature added.
  [[nodiscard]] SerialArmModel with_gravity(const Vec3& g) const noexcept {
    Spec s = spec_;
    s.gravity = g;
    return SerialArmModel(s);
  }
  [[nodiscard]] SerialArmModel with_armature(const Vec& armature) const noexcept {
    Spec s = spec_;
    for (int i = 0; i < N; ++i) s.joints[idx(i)].armature = armature(i);
    return SerialArmModel(s);
  }
  [[nodiscard]] SerialArmModel with_viscous_friction(const Vec& viscous) const noexcept {
    Spec s = spec_;
    for (int i = 0; i < N; ++i) s.joints[idx(i)].friction.viscous = viscous(i);
    return SerialArmModel(s);
  }

  /// The model in another scalar (float, or Dual<S> for derivatives). The internal form
  /// is converted entry by entry, so it is not recomputed in the new scalar.
  template <class T>
  [[nodiscard]] SerialArmModel<N, T> cast() const noexcept {
    SerialArmModel<N, T> m;
    m.tree_ = tree_.template cast<T>();
    m.effort_ = effort_.template cast<T>();
    m.velocity_ = velocity_.template cast<T>();
    m.lower_ = lower_.template cast<T>();
    m.upper_ = upper_.template cast<T>();
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      const auto& a = spec_.joints[i];
      auto& b = m.spec_.joints[i];
      b.type = a.type;
      b.axis = a.axis.template cast<T>();
      b.placement = a.placement.template cast<T>();
      b.link = a.link.template cast<T>();
      b.armature = T(a.armature);
      b.friction = JointFriction<T>{T(a.friction.viscous), T(a.friction.coulomb),
                                    T(a.friction.coulomb_width)};
      b.limits = JointLimits<T>{T(a.limits.effort), T(a.limits.velocity), T(a.limits.lower),
                                T(a.limits.upper)};
    }
    m.spec_.gravity = spec_.gravity.template cast<T>();
    m.spec_.tip = spec_.tip.template cast<T>();
    return m;
  }

 private:
  template <int, class>
  friend class SerialArmModel;
  static constexpr std::size_t idx(int i) noexcept { return static_cast<std::size_t>(i); }

  /// A rotation within 1e-12 of a signed permutation (e.g. a twist of exactly +-90 deg given
  /// as 1.5707963267948966, whose cosine is 6e-17) is made exactly that permutation.
  void snap_to_permutation(std::size_t i) noexcept {
    using std::abs;
    Mat3& R = tree_.R0[i];
    const S tol = S(1e-12);
    std::array<std::uint8_t, 3> perm{};
    Vec3 sign;
    for (int k = 0; k < 3; ++k) {
      int row = -1;
      for (int r = 0; r < 3; ++r) {
        const S x = abs(R(r, k));
        if (abs(x - S(1)) <= tol) {
          if (row >= 0) return;
          row = r;
        } else if (!(x <= tol)) {
          return;
        }
      }
      if (row < 0) return;
      perm[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(row);
      sign(k) = R(row, k) > S(0) ? S(1) : S(-1);
    }
    if (perm[0] == perm[1] || perm[0] == perm[2] || perm[1] == perm[2]) return;
    R.setZero();
    for (int k = 0; k < 3; ++k) R(perm[static_cast<std::size_t>(k)], k) = sign(k);
    tree_.permuted[i] = true;
    tree_.perm[i] = perm;
    tree_.sign[i] = sign;
    for (int k = 0; k < 3; ++k) {
      const std::uint8_t r = perm[static_cast<std::size_t>(k)];
      tree_.iperm[i][r] = static_cast<std::uint8_t>(k);
      tree_.isign[i](r) = sign(k);
    }
  }

  /// Tree::origin_axis of joint i: which coordinates of p0_i are exactly zero.
  void classify_origin(std::size_t i) noexcept {
    const Vec3& p = tree_.p0[i];
    int nonzero = 0, axis = 0;
    for (int k = 0; k < 3; ++k) {
      if (p(k) != S(0)) {
        ++nonzero;
        axis = k;
      }
    }
    if (tree_.type[i] != JointType::revolute || nonzero > 1)
      tree_.origin_axis[i] = Tree::kOriginGeneral;
    else if (nonzero == 0)
      tree_.origin_axis[i] = Tree::kOriginAtParent;
    else
      tree_.origin_axis[i] = static_cast<std::uint8_t>(axis);
  }

  static Spec default_spec() noexcept {
    Spec s;
    for (auto& j : s.joints) {
      j.link.mass = S(1);
      j.link.inertia = SquareMatrix<S, 3>::Identity();
    }
    return s;
  }

  Spec spec_;
  Tree tree_;
  Vec effort_ = Vec::Zero();
  Vec velocity_ = Vec::Zero();
  Vec lower_ = Vec::Zero();
  Vec upper_ = Vec::Zero();
};

/// Preallocated workspace of the algorithms (one per thread of use). Every member is
/// fixed-size; nothing allocates.
template <int N, class S = double>
struct SerialArmData {
  using Vec3 = Vector<S, 3>;
  using Mat3 = SquareMatrix<S, 3>;
  using Vec6 = Vector<S, 6>;
  using Mat6 = SquareMatrix<S, 6>;
  // Joint transforms at the last q: body i in body i-1, R_i = R0_i Rz(q_i) (R_i is formed
  // only for joints whose R0 is not a signed permutation; cq, sq = cos q_i, sin q_i, 1 and 0
  // for prismatic joints).
  std::array<Mat3, N> R;
  std::array<Vec3, N> p;
  std::array<S, N> cq, sq;
  // Body-frame velocities, accelerations (gravity included), forces (RNEA).
  std::array<Vec3, N> w, v, dw, dv, f, n;
  // Base-frame body poses (CRBA, ABA, kinematics) and joint motion subspaces [lin; ang].
  std::array<Mat3, N> oR;
  std::array<Vec3, N> op;
  std::array<Vec6, N> S6;
  // Composite inertias (m, h, I about the origin): body axes in CRBA, base in coriolis_matrix.
  std::array<S, N> Ym;
  std::array<Vec3, N> Yh;
  std::array<Mat3, N> YI;
  // Composite body Coriolis terms (coriolis_matrix).
  std::array<Vec3, N> Bf;
  std::array<Mat3, N> BZ;
  // Articulated-body quantities in base coordinates (ABA).
  std::array<Mat6, N> Ia;
  std::array<Vec6, N> pa, c, U, ov;
  std::array<S, N> Dinv, u;
  // Results.
  SquareMatrix<S, N> M;
  Vector<S, N> tau, ddq;
  // Link frames and the tip frame in the base (forward_kinematics).
  std::array<Placement<S>, N> link_frames;
  Placement<S> tip_frame;
};

// ---------------------------------------------------------------------------------------
namespace detail {

template <int N, class S>
inline void joint_transforms(const SerialArmTree<N, S>& t, SerialArmData<N, S>& d,
                             const Vector<S, N>& q) noexcept {
  using std::cos;
  using std::sin;
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const S qi = q(static_cast<Eigen::Index>(i));
    const SquareMatrix<S, 3>& R0 = t.R0[i];
    if (t.type[i] == JointType::revolute) {
      const S c = cos(qi), s = sin(qi);
      d.cq[i] = c;
      d.sq[i] = s;
      d.p[i] = t.p0[i];
      if (!t.permuted[i]) {
        // R0 Rz(q): only the first two columns turn.
        d.R[i].col(0) = c * R0.col(0) + s * R0.col(1);
        d.R[i].col(1) = c * R0.col(1) - s * R0.col(0);
        d.R[i].col(2) = R0.col(2);
      }
    } else {
      d.cq[i] = S(1);
      d.sq[i] = S(0);
      d.p[i] = t.p0[i] + qi * R0.col(2);
      if (!t.permuted[i]) d.R[i] = R0;
    }
  }
}

/// R_i x: a body-i vector in body i-1's axes.
template <int N, class S>
inline Vector<S, 3> to_parent(const SerialArmTree<N, S>& t, const SerialArmData<N, S>& d,
                              std::size_t i, const Vector<S, 3>& x) noexcept {
  if (t.permuted[i]) {
    const S c = d.cq[i], s = d.sq[i];
    const auto& P = t.perm[i];
    const auto& g = t.sign[i];
    Vector<S, 3> y;
    y(P[0]) = g(0) * (c * x(0) - s * x(1));
    y(P[1]) = g(1) * (s * x(0) + c * x(1));
    y(P[2]) = g(2) * x(2);
    return y;
  }
  return d.R[i] * x;
}

/// R_i^T x: a body-(i-1) vector in body i's axes.
template <int N, class S>
inline Vector<S, 3> to_child(const SerialArmTree<N, S>& t, const SerialArmData<N, S>& d,
                             std::size_t i, const Vector<S, 3>& x) noexcept {
  if (t.permuted[i]) {
    const S c = d.cq[i], s = d.sq[i];
    const auto& P = t.perm[i];
    const auto& g = t.sign[i];
    const S z0 = g(0) * x(P[0]), z1 = g(1) * x(P[1]);
    return Vector<S, 3>(c * z0 + s * z1, c * z1 - s * z0, g(2) * x(P[2]));
  }
  return d.R[i].transpose() * x;
}

/// R_i I R_i^T for a symmetric I.
template <int N, class S>
inline SquareMatrix<S, 3> rotate_to_parent(const SerialArmTree<N, S>& t,
                                           const SerialArmData<N, S>& d, std::size_t i,
                                           const SquareMatrix<S, 3>& I) noexcept {
  SquareMatrix<S, 3> out;
  if (t.permuted[i]) {
    // B = Rz I Rz^T, then the permutation moves (and signs) the entries.
    const S c = d.cq[i], s = d.sq[i];
    const S cc = c * c, ss = s * s, cs = c * s;
    SquareMatrix<S, 3> B;
    B(0, 0) = cc * I(0, 0) - S(2) * cs * I(0, 1) + ss * I(1, 1);
    B(1, 1) = ss * I(0, 0) + S(2) * cs * I(0, 1) + cc * I(1, 1);
    B(0, 1) = cs * (I(0, 0) - I(1, 1)) + (cc - ss) * I(0, 1);
    B(0, 2) = c * I(0, 2) - s * I(1, 2);
    B(1, 2) = s * I(0, 2) + c * I(1, 2);
    B(2, 2) = I(2, 2);
    // (R0 B R0^T)(P_a, P_b) = g_a g_b B(a, b); B is symmetric: six entries.
    const auto& P = t.perm[i];
    const auto& g = t.sign[i];
    const S g01 = g(0) * g(1), g02 = g(0) * g(2), g12 = g(1) * g(2);
    out(P[0], P[0]) = B(0, 0);
    out(P[1], P[1]) = B(1, 1);
    out(P[2], P[2]) = B(2, 2);
    out(P[0], P[1]) = out(P[1], P[0]) = g01 * B(0, 1);
    out(P[0], P[2]) = out(P[2], P[0]) = g02 * B(0, 2);
    out(P[1], P[2]) = out(P[2], P[1]) = g12 * B(1, 2);
    return out;
  }
  const SquareMatrix<S, 3> T = d.R[i] * I;
  for (int r = 0; r < 3; ++r) {
    for (int k = r; k < 3; ++k) {
      out(r, k) = T.row(r).dot(d.R[i].row(k));
      out(k, r) = out(r, k);
    }
  }
  return out;
}

/// w x e_z k = (w_y k, -w_x k, 0).
template <class S>
inline Vector<S, 3> cross_z(const Vector<S, 3>& w, const S& k) noexcept {
  return Vector<S, 3>(w(1) * k, -w(0) * k, S(0));
}

/// Recursive Newton-Euler (Luh, Walker and Paul; Featherstone ch. 5) on the transforms in
/// d, body frames. Gravity enters as a base acceleration -g. kVelocity = false ignores qd,
/// kAcceleration = false ignores qdd, kGravity = false drops gravity.
template <bool kVelocity, bool kAcceleration, bool kGravity, int N, class S>
inline void rnea_pass(const SerialArmTree<N, S>& t, SerialArmData<N, S>& d, const Vector<S, N>& qd,
                      const Vector<S, N>& qdd) noexcept {
  using Vec3 = Vector<S, 3>;
  Vec3 w_par = Vec3::Zero(), v_par = Vec3::Zero(), dw_par = Vec3::Zero();
  Vec3 dv_par;
  if constexpr (kGravity)
    dv_par = -t.gravity;
  else
    dv_par.setZero();
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const auto ei = static_cast<Eigen::Index>(i);
    const Vec3& p = d.p[i];
    Vec3 w, v, dw, dv;
    if constexpr (kVelocity) {
      w = to_child(t, d, i, w_par);
      v = to_child(t, d, i, Vec3(v_par + w_par.cross(p)));
    }
    if constexpr (kAcceleration || kVelocity) {
      dw = to_child(t, d, i, dw_par);
      dv = to_child(t, d, i, Vec3(dv_par + dw_par.cross(p)));
    } else {
      dw.setZero();
      dv = to_child(t, d, i, dv_par);
    }
    if (t.type[i] == JointType::revolute) {
      if constexpr (kVelocity) {
        w(2) += qd(ei);
        dw += cross_z(w, qd(ei));
        dv += cross_z(v, qd(ei));
      }
      if constexpr (kAcceleration) dw(2) += qdd(ei);
    } else {
      if constexpr (kVelocity) {
        v(2) += qd(ei);
        dv += cross_z(w, qd(ei));
      }
      if constexpr (kAcceleration) dv(2) += qdd(ei);
    }
    const S m = t.mass[i];
    const Vec3& h = t.h[i];
    const auto& I = t.Io[i];
    // f = I a + v x* I v with I = (m, h, I_o):  momentum (m v - h x w, I_o w + h x v).
    if constexpr (kVelocity) {
      const Vec3 pl = m * v - h.cross(w);
      const Vec3 pa = I * w + h.cross(v);
      d.f[i] = m * dv - h.cross(dw) + w.cross(pl);
      d.n[i] = I * dw + h.cross(dv) + w.cross(pa) + v.cross(pl);
      d.w[i] = w;
      d.v[i] = v;
    } else if constexpr (kAcceleration) {
      d.f[i] = m * dv - h.cross(dw);
      d.n[i] = I * dw + h.cross(dv);
    } else {
      d.f[i] = m * dv;
      d.n[i] = h.cross(dv);
    }
    d.dw[i] = dw;
    d.dv[i] = dv;
    if constexpr (kVelocity) {
      w_par = w;
      v_par = v;
    }
    dw_par = dw;
    dv_par = dv;
  }
  for (std::size_t i = static_cast<std::size_t>(N); i-- > 0;) {
    const auto ei = static_cast<Eigen::Index>(i);
    S tau = t.type[i] == JointType::revolute ? d.n[i](2) : d.f[i](2);
    if constexpr (kAcceleration) tau += t.armature(ei) * qdd(ei);
    d.tau(ei) = tau;
    if (i > 0) {
      const Vec3 fp = to_parent(t, d, i, d.f[i]);
      d.f[i - 1] += fp;
      d.n[i - 1] += to_parent(t, d, i, d.n[i]) + d.p[i].cross(fp);
    }
  }
}

/// Base-frame body poses from the joint transforms in d: oR_i = oR_{i-1} R0_i Rz(q_i).
template <int N, class S>
inline void body_poses(const SerialArmTree<N, S>& t, SerialArmData<N, S>& d) noexcept {
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    SquareMatrix<S, 3>& oR = d.oR[i];
    if (t.permuted[i]) {
      // oR_{i-1} R0: signed columns of oR_{i-1}; then the turn about z.
      const auto& P = t.perm[i];
      const auto& g = t.sign[i];
      SquareMatrix<S, 3> A;
      if (i == 0) {
        A = t.R0[0];
      } else {
        for (int k = 0; k < 3; ++k)
          A.col(k) = g(k) * d.oR[i - 1].col(P[static_cast<std::size_t>(k)]);
      }
      const S c = d.cq[i], s = d.sq[i];
      oR.col(0) = c * A.col(0) + s * A.col(1);
      oR.col(1) = c * A.col(1) - s * A.col(0);
      oR.col(2) = A.col(2);
    } else if (i == 0) {
      oR = d.R[0];
    } else {
      oR.noalias() = d.oR[i - 1] * d.R[i];
    }
    if (i == 0) {
      d.op[0] = d.p[0];
    } else {
      d.op[i].noalias() = d.oR[i - 1] * d.p[i];
      d.op[i] += d.op[i - 1];
    }
  }
}

/// Base-frame joint motion subspace [linear at the base origin; angular].
template <int N, class S>
inline void motion_subspaces(const SerialArmTree<N, S>& t, SerialArmData<N, S>& d) noexcept {
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const auto z = d.oR[i].col(2);
    if (t.type[i] == JointType::revolute) {
      d.S6[i].template head<3>() = d.op[i].cross(z);
      d.S6[i].template tail<3>() = z;
    } else {
      d.S6[i].template head<3>() = z;
      d.S6[i].template tail<3>().setZero();
    }
  }
}

/// Body i's inertia about the base origin in base axes: (m, m c, I_c + m [c]^T[c]).
template <int N, class S>
inline void world_inertia(const SerialArmTree<N, S>& t, const SerialArmData<N, S>& d, std::size_t i,
                          S& m, Vector<S, 3>& h, SquareMatrix<S, 3>& I) noexcept {
  m = t.mass[i];
  const Vector<S, 3> c = d.op[i] + d.oR[i] * t.com[i];
  h = m * c;
  const SquareMatrix<S, 3> T = d.oR[i] * t.Ic[i];
  // I = T oR^T + m (|c|^2 E - c c^T), symmetric: compute the upper triangle.
  const S cc = c.squaredNorm();
  for (int r = 0; r < 3; ++r) {
    for (int k = r; k < 3; ++k) {
      S v = T.row(r).dot(d.oR[i].row(k)) - m * c(r) * c(k);
      if (r == k) v += m * cc;
      I(r, k) = v;
      I(k, r) = v;
    }
  }
}

/// The composite inertias of CRBA, leaf to root: Y_i (bodies i..N-1; mass, first moment h
/// and inertia about body i's origin, body axes) into d.Ym, d.Yh, d.YI. The composite being
/// built is carried in locals and each Y_i stored once (storing entries one by one and
/// reading them back as pairs in the next step stalled on store forwarding). Moving Y_i to
/// body i-1 is (m, R h + m p, R I R^T - [p]x[R h]x - [R h + m p]x[p]x).
template <int N, class S>
inline void crba_composites(const SerialArmTree<N, S>& t, SerialArmData<N, S>& d) noexcept {
  std::size_t i = static_cast<std::size_t>(N) - 1;
  S m = t.mass[i];
  S h[3] = {t.h[i](0), t.h[i](1), t.h[i](2)};
  S Y[3][3];
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) Y[r][k] = t.Io[i](r, k);
  for (;; --i) {
    d.Ym[i] = m;
    for (int r = 0; r < 3; ++r) {
      d.Yh[i](r) = h[r];
      for (int k = 0; k < 3; ++k) d.YI[i](r, k) = Y[r][k];
    }
    if (i == 0) break;
    // hr = R h and Z = R Y R^T (upper triangle), R = R0 Rz(q).
    S hr[3], Z[3][3];
    if (t.permuted[i]) {
      // Turn about z, then gather through the inverse permutation: entry r of R x is
      // isign_r (Rz x)_iperm_r.
      const S c = d.cq[i], s = d.sq[i];
      const S u[3] = {c * h[0] - s * h[1], s * h[0] + c * h[1], h[2]};
      const S cc = c * c, ss = s * s, cs = c * s;
      const S b01 = cs * (Y[0][0] - Y[1][1]) + (cc - ss) * Y[0][1];
      const S b02 = c * Y[0][2] - s * Y[1][2], b12 = s * Y[0][2] + c * Y[1][2];
      const S B[3][3] = {{cc * Y[0][0] - S(2) * cs * Y[0][1] + ss * Y[1][1], b01, b02},
                         {b01, ss * Y[0][0] + S(2) * cs * Y[0][1] + cc * Y[1][1], b12},
                         {b02, b12, Y[2][2]}};
      const auto& Q = t.iperm[i];
      const Vector<S, 3>& gq = t.isign[i];
      for (int r = 0; r < 3; ++r) {
        hr[r] = gq(r) * u[Q[r]];
        for (int k = r; k < 3; ++k) Z[r][k] = gq(r) * gq(k) * B[Q[r]][Q[k]];
      }
    } else {
      const SquareMatrix<S, 3>& R = d.R[i];
      S T[3][3];  // R Y
      for (int r = 0; r < 3; ++r) {
        hr[r] = R(r, 0) * h[0] + R(r, 1) * h[1] + R(r, 2) * h[2];
        for (int k = 0; k < 3; ++k)
          T[r][k] = R(r, 0) * Y[0][k] + R(r, 1) * Y[1][k] + R(r, 2) * Y[2][k];
      }
      for (int r = 0; r < 3; ++r)
        for (int k = r; k < 3; ++k)
          Z[r][k] = T[r][0] * R(k, 0) + T[r][1] * R(k, 1) + T[r][2] * R(k, 2);
    }
    const Vector<S, 3>& p = d.p[i];
    const std::uint8_t axis = t.origin_axis[i];
    if (axis == SerialArmTree<N, S>::kOriginGeneral) {
      const S diag = m * p.squaredNorm() + S(2) * (p(0) * hr[0] + p(1) * hr[1] + p(2) * hr[2]);
      for (int r = 0; r < 3; ++r) {
        for (int k = r; k < 3; ++k) {
          Z[r][k] -= m * p(r) * p(k) + hr[r] * p(k) + p(r) * hr[k];
        }
        Z[r][r] += diag;
      }
      for (int r = 0; r < 3; ++r) hr[r] += m * p(r);
    } else if (axis != SerialArmTree<N, S>::kOriginAtParent) {
      // p = a e_x (x = axis, then y, z cyclic): the parallel-axis terms are
      // a (m a + 2 hr_x) on the y and z diagonal and -a hr_y, -a hr_z in row x.
      const int x = axis, y = x == 2 ? 0 : x + 1, z = x == 0 ? 2 : x - 1;
      const S a = p(x);
      const S dd = a * (m * a + S(2) * hr[x]);
      Z[y][y] += dd;
      Z[z][z] += dd;
      Z[std::min(x, y)][std::max(x, y)] -= a * hr[y];
      Z[std::min(x, z)][std::max(x, z)] -= a * hr[z];
      hr[x] += m * a;
    }
    // Add body i-1 itself.
    const std::size_t b = i - 1;
    m += t.mass[b];
    for (int r = 0; r < 3; ++r) {
      h[r] = hr[r] + t.h[b](r);
      for (int k = r; k < 3; ++k) Y[r][k] = Z[r][k] + t.Io[b](r, k);
    }
    Y[1][0] = Y[0][1];
    Y[2][0] = Y[0][2];
    Y[2][1] = Y[1][2];
  }
}

/// Composite-rigid-body algorithm (Featherstone, ch. 6) on the transforms in d, in body
/// frames. First the composite inertias Y_i of bodies i..N-1 (m, h, I about body i's
/// origin), leaf to root (crba_composites). Then, for each k, the force
/// F_k = Y_k S_k is carried towards the root in registers, F <- X_j^* F, and
/// M_(j-1)k = S_(j-1) . F is a component of F in frame j-1 (the joint axes are body z
/// axes). The N chains are independent of each other, and no force is stored: an earlier
/// form carried all the columns together as a 3 x N block in memory, whose rows, loaded as
/// pairs right after single entries were written, stalled on store forwarding. M without
/// the armature (added by the callers).
template <int N, class S>
inline void crba_pass(const SerialArmTree<N, S>& t, SerialArmData<N, S>& d) noexcept {
  using Vec3 = Vector<S, 3>;
  using Mat3 = SquareMatrix<S, 3>;
  constexpr auto n = static_cast<std::size_t>(N);
  crba_composites(t, d);
  // The joint rotations R_j = R0_j Rz(q_j) as matrices (joint_transforms forms them only
  // for the joints whose R0 is not a signed permutation).
  std::array<Mat3, N> R;
  for (std::size_t j = 1; j < n; ++j) {
    if (t.permuted[j]) {
      const S c = d.cq[j], s = d.sq[j];
      const Mat3& R0 = t.R0[j];
      R[j].col(0) = c * R0.col(0) + s * R0.col(1);
      R[j].col(1) = c * R0.col(1) - s * R0.col(0);
      R[j].col(2) = R0.col(2);
    } else {
      R[j] = d.R[j];
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    const auto ek = static_cast<Eigen::Index>(k);
    const Vec3& h = d.Yh[k];
    Vec3 f, nn;
    if (t.type[k] == JointType::revolute) {
      f = Vec3(-h(1), h(0), S(0));
      nn = d.YI[k].col(2);
    } else {
      f = Vec3(S(0), S(0), d.Ym[k]);
      nn = Vec3(h(1), -h(0), S(0));
    }
    d.M(ek, ek) = t.type[k] == JointType::revolute ? nn(2) : f(2);
    for (std::size_t j = k; j > 0; --j) {
      const Vec3 fr = R[j] * f;
      nn = R[j] * nn + d.p[j].cross(fr);
      f = fr;
      d.M(static_cast<Eigen::Index>(j - 1), ek) =
          t.type[j - 1] == JointType::revolute ? nn(2) : f(2);
    }
  }
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < i; ++j) d.M(i, j) = d.M(j, i);
}

/// In-place Cholesky M = L L^T (lower triangle of M overwritten) and solve of M x = b.
/// False (x untouched) when M is not positive definite.
template <int N, class S>
inline bool cholesky_solve(SquareMatrix<S, N>& M, Vector<S, N>& x) noexcept {
  using std::sqrt;
  for (int j = 0; j < N; ++j) {
    S djj = M(j, j);
    for (int k = 0; k < j; ++k) djj -= M(j, k) * M(j, k);
    if (!(djj > S(0))) return false;
    const S ljj = sqrt(djj);
    M(j, j) = ljj;
    const S inv = S(1) / ljj;
    for (int i = j + 1; i < N; ++i) {
      S s = M(i, j);
      for (int k = 0; k < j; ++k) s -= M(i, k) * M(j, k);
      M(i, j) = s * inv;
    }
  }
  for (int i = 0; i < N; ++i) {
    S s = x(i);
    for (int k = 0; k < i; ++k) s -= M(i, k) * x(k);
    x(i) = s / M(i, i);
  }
  for (int i = N - 1; i >= 0; --i) {
    S s = x(i);
    for (int k = i + 1; k < N; ++k) s -= M(k, i) * x(k);
    x(i) = s / M(i, i);
  }
  return true;
}

/// Spatial cross products on [linear; angular] six-vectors.
template <class S>
inline Vector<S, 6> motion_cross(const Vector<S, 6>& a, const Vector<S, 6>& b) noexcept {
  Vector<S, 6> r;
  r.template head<3>() = a.template tail<3>().cross(b.template head<3>()) +
                         a.template head<3>().cross(b.template tail<3>());
  r.template tail<3>() = a.template tail<3>().cross(b.template tail<3>());
  return r;
}
template <class S>
inline Vector<S, 6> force_cross(const Vector<S, 6>& a, const Vector<S, 6>& f) noexcept {
  Vector<S, 6> r;
  r.template head<3>() = a.template tail<3>().cross(f.template head<3>());
  r.template tail<3>() = a.template tail<3>().cross(f.template tail<3>()) +
                         a.template head<3>().cross(f.template head<3>());
  return r;
}

/// Y x for a spatial inertia Y = (m, h, I about the origin) on [linear; angular]:
/// (m x_l + x_w x h, I x_w + h x x_l).
template <class S>
inline Vector<S, 6> inertia_times(const S& m, const Vector<S, 3>& h, const SquareMatrix<S, 3>& I,
                                  const Vector<S, 6>& x) noexcept {
  const Vector<S, 3> xl = x.template head<3>(), xw = x.template tail<3>();
  Vector<S, 6> r;
  r.template head<3>() = m * xl + xw.cross(h);
  r.template tail<3>() = I * xw + h.cross(xl);
  return r;
}

/// One body's momentum (f, n) = Y V and its Coriolis factor B(Y, V) of coriolis_matrix
/// (Echeandia and Wensing 2021), B x = (-f x x_w, Z x_w), returned as f, n and Z/2 (zhalf):
///   Z = 2 (v.h) E - h v^T - v h^T + K + K^T - [n]x,  K = [w]x I,  V = (v, w).
template <class S>
inline void coriolis_body_term(const S& m, const Vector<S, 3>& h, const SquareMatrix<S, 3>& I,
                               const Vector<S, 6>& V, Vector<S, 3>& f, Vector<S, 3>& n,
                               SquareMatrix<S, 3>& zhalf) noexcept {
  using Vec3 = Vector<S, 3>;
  using Mat3 = SquareMatrix<S, 3>;
  const Vec3 v = V.template head<3>(), w = V.template tail<3>();
  f = m * v - h.cross(w);
  n = I * w + h.cross(v);
  Mat3 K;  // [w]x I
  for (int k = 0; k < 3; ++k) K.col(k) = w.cross(I.col(k));
  Mat3 Z = K + K.transpose() - h * v.transpose() - v * h.transpose();
  Z.diagonal().array() += S(2) * v.dot(h);
  Z(0, 1) += n(2);
  Z(1, 0) -= n(2);
  Z(0, 2) -= n(1);
  Z(2, 0) += n(1);
  Z(1, 2) += n(0);
  Z(2, 1) -= n(0);
  zhalf = S(0.5) * Z;
}

}  // namespace detail

// ---------------------------------------------------------------------------------------
/// A joint vector argument of the algorithms: not used to deduce N and S, so Eigen
/// expressions convert (the model and data fix N and S).
template <int N, class S>
using JointVector = std::type_identity_t<Vector<S, N>>;

// Algorithms. Each returns a reference into data (valid until the next call).

/// Inverse dynamics: tau = (M + diag(armature)) qdd + C qd + g (RNEA, body frames). No
/// friction.
template <int N, class S>
const Vector<S, N>& rnea(const SerialArmModel<N, S>& model, SerialArmData<N, S>& data,
                         const JointVector<N, S>& q, const JointVector<N, S>& qd,
                         const JointVector<N, S>& qdd) noexcept {
  detail::joint_transforms(model.tree(), data, q);
  detail::rnea_pass<true, true, true>(model.tree(), data, qd, qdd);
  return data.tau;
}

/// C(q, qd) qd + g(q): RNEA at zero acceleration.
template <int N, class S>
const Vector<S, N>& bias(const SerialArmModel<N, S>& model, SerialArmData<N, S>& data,
                         const JointVector<N, S>& q, const JointVector<N, S>& qd) noexcept {
  detail::joint_transforms(model.tree(), data, q);
  detail::rnea_pass<true, false, true>(model.tree(), data, qd, qd);
  return data.tau;
}

/// g(q): the torque that holds the arm at rest.
template <int N, class S>
const Vector<S, N>& gravity(const SerialArmModel<N, S>& model, SerialArmData<N, S>& data,
                            const JointVector<N, S>& q) noexcept {
  detail::joint_transforms(model.tree(), data, q);
  detail::rnea_pass<false, false, true>(model.tree(), data, q, q);
  return data.tau;
}

/// M(q) + diag(armature), symmetric positive definite (CRBA: one forward pass for the
/// body poses, one backward pass of composite inertias).
template <int N, class S>
const SquareMatrix<S, N>& crba(const SerialArmModel<N, S>& model, SerialArmData<N, S>& data,
                               const JointVector<N, S>& q) noexcept {
  detail::joint_transforms(model.tree(), data, q);
  detail::crba_pass(model.tree(), data);
  data.M.diagonal() += model.tree().armature;
  return data.M;
}

/// Forward dynamics by the articulated-body algorithm: qdd with
/// (M + diag(armature)) qdd + C qd + g = tau (no friction; the plant subtracts it from tau).
template <int N, class S>
const Vector<S, N>& aba(const SerialArmModel<N, S>& model, SerialArmData<N, S>& data,
                        const JointVector<N, S>& q, const JointVector<N, S>& qd,
                        const JointVector<N, S>& tau) noexcept {
  using Vec6 = Vector<S, 6>;
  using Mat6 = SquareMatrix<S, 6>;
  const auto& t = model.tree();
  detail::joint_transforms(t, data, q);
  detail::body_poses(t, data);
  detail::motion_subspaces(t, data);
  // Pass 1: velocities, velocity-product accelerations c_i, bias forces, body inertias.
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const auto ei = static_cast<Eigen::Index>(i);
    const Vec6 vj = data.S6[i] * qd(ei);
    if (i == 0) {
      data.ov[i] = vj;
      data.c[i].setZero();
    } else {
      data.ov[i] = data.ov[i - 1] + vj;
      data.c[i] = detail::motion_cross(data.ov[i - 1], vj);
    }
    S m;
    Vector<S, 3> h;
    SquareMatrix<S, 3> I;
    detail::world_inertia(t, data, i, m, h, I);
    Mat6& Y = data.Ia[i];
    // [[m E, -[h]x], [[h]x, I]] on [linear; angular].
    Y.template topLeftCorner<3, 3>() = m * SquareMatrix<S, 3>::Identity();
    SquareMatrix<S, 3> hx;
    hx << S(0), -h(2), h(1), h(2), S(0), -h(0), -h(1), h(0), S(0);
    Y.template topRightCorner<3, 3>() = -hx;
    Y.template bottomLeftCorner<3, 3>() = hx;
    Y.template bottomRightCorner<3, 3>() = I;
    // Momentum Y v and bias force v x* (Y v).
    const Vec6 mom = Y * data.ov[i];
    data.pa[i] = detail::force_cross(data.ov[i], mom);
  }
  // Pass 2: articulated inertias and bias forces, leaf to root (no transforms: base frame).
  for (std::size_t i = static_cast<std::size_t>(N); i-- > 0;) {
    const auto ei = static_cast<Eigen::Index>(i);
    Mat6& Ia = data.Ia[i];
    data.U[i].noalias() = Ia * data.S6[i];
    const S D = data.S6[i].dot(data.U[i]) + t.armature(ei);
    data.Dinv[i] = S(1) / D;
    data.u[i] = tau(ei) - data.S6[i].dot(data.pa[i]);
    if (i > 0) {
      const Vec6 UD = data.U[i] * data.Dinv[i];
      Ia.noalias() -= UD * data.U[i].transpose();
      Vec6 pa = data.pa[i];
      pa.noalias() += Ia * data.c[i];
      pa += UD * data.u[i];
      data.Ia[i - 1] += Ia;
      data.pa[i - 1] += pa;
    }
  }
  // Pass 3: accelerations, root to leaf; the base accelerates at -g.
  Vec6 a_par;
  a_par.template head<3>() = -t.gravity;
  a_par.template tail<3>().setZero();
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const auto ei = static_cast<Eigen::Index>(i);
    const Vec6 a = a_par + data.c[i];
    const S qddi = data.Dinv[i] * (data.u[i] - data.U[i].dot(a));
    data.ddq(ei) = qddi;
    a_par = a + data.S6[i] * qddi;
  }
  return data.ddq;
}

/// Forward dynamics by CRBA + RNEA bias + Cholesky (the alternative to aba(); NaN if M is
/// not positive definite).
template <int N, class S>
const Vector<S, N>& forward_dynamics_crba(const SerialArmModel<N, S>& model,
                                          SerialArmData<N, S>& data, const JointVector<N, S>& q,
                                          const JointVector<N, S>& qd,
                                          const JointVector<N, S>& tau) noexcept {
  const auto& t = model.tree();
  detail::joint_transforms(t, data, q);
  detail::rnea_pass<true, false, true>(t, data, qd, qd);
  detail::crba_pass(t, data);
  data.M.diagonal() += t.armature;
  data.ddq = tau - data.tau;
  if (!detail::cholesky_solve(data.M, data.ddq))
    data.ddq.setConstant(std::numeric_limits<S>::quiet_NaN());
  return data.ddq;
}

/// The forward dynamics used by the plant: aba() (see the header comment for why).
template <int N, class S>
const Vector<S, N>& forward_dynamics(const SerialArmModel<N, S>& model, SerialArmData<N, S>& data,
                                     const JointVector<N, S>& q, const JointVector<N, S>& qd,
                                     const JointVector<N, S>& tau) noexcept {
  return aba(model, data, q, qd, tau);
}

/// tau_f = viscous qd + coulomb tanh(qd / width).
template <int N, class S>
[[nodiscard]] Vector<S, N> joint_friction(const SerialArmModel<N, S>& model,
                                          const JointVector<N, S>& qd) noexcept {
  using std::tanh;
  const auto& t = model.tree();
  Vector<S, N> f;
  for (int i = 0; i < N; ++i) {
    f(i) = t.viscous(i) * qd(i);
    if (t.coulomb(i) != S(0)) f(i) += t.coulomb(i) * tanh(qd(i) / t.coulomb_width(i));
  }
  return f;
}

/// d tau_f / d qd, diagonal: viscous + coulomb / width sech^2(qd / width), with
/// sech^2 = (1 - tanh)(1 + tanh) (no overflow far out on the tanh, where it is 0).
template <int N, class S>
[[nodiscard]] Vector<S, N> joint_friction_slope(const SerialArmModel<N, S>& model,
                                                const JointVector<N, S>& qd) noexcept {
  using std::tanh;
  const auto& t = model.tree();
  Vector<S, N> d;
  for (int i = 0; i < N; ++i) {
    d(i) = t.viscous(i);
    if (t.coulomb(i) != S(0)) {
      const S th = tanh(qd(i) / t.coulomb_width(i));
      d(i) += t.coulomb(i) / t.coulomb_width(i) * ((S(1) - th) * (S(1) + th));
    }
  }
  return d;
}

/// True when some joint has viscous or Coulomb friction.
template <int N, class S>
[[nodiscard]] bool has_joint_friction(const SerialArmModel<N, S>& model) noexcept {
  const auto& t = model.tree();
  for (int i = 0; i < N; ++i)
    if (t.viscous(i) != S(0) || t.coulomb(i) != S(0)) return true;
  return false;
}

/// The Coriolis/centrifugal matrix with C(q, qd) qd = the velocity terms of RNEA and
/// M' - 2C skew-symmetric, in base coordinates (Echeandia and Wensing, "Numerical methods to
/// compute the Coriolis matrix and Christoffel symbols for rigid-body systems", J. Comput.
/// Nonlinear Dyn. 16(9), 2021):
///     C = sum_k J_k^T (I_k Jdot_k + B(I_k, V_k) J_k),
///     B(I, V) = 1/2 ((V x*) I - I (V x) + (I V) xbar),  (F xbar) V = V x* F,
/// with J_k the base-frame Jacobian of body k (columns S_j, j <= k), Sdot_j = V_j x S_j and
/// V_k the body velocity. With I = (m, h, I_O) and I V = (f, n) on [linear; angular],
///     B = [[0, -[f]x], [0, Z]],  Z = 1/2 (2 (v.h) E - h v^T - v h^T + K + K^T - [n]x),
///     K = [w]x I_O,
/// so the composite sums I^c_k, B^c_k over bodies k.. give
///     C_ij = S_i . (I^c_j Sdot_j + B^c_j S_j)            (i <= j),
///     C_ij = (I^c_i S_i) . Sdot_j + (B^c_i^T S_i) . S_j   (i > j),
/// O(N^2) after O(N) body terms.
template <int N, class S>
const SquareMatrix<S, N>& coriolis_matrix(const SerialArmModel<N, S>& model,
                                          SerialArmData<N, S>& data, const JointVector<N, S>& q,
                                          const JointVector<N, S>& qd) noexcept {
  using Vec3 = Vector<S, 3>;
  using Mat3 = SquareMatrix<S, 3>;
  using Vec6 = Vector<S, 6>;
  const auto& t = model.tree();
  detail::joint_transforms(t, data, q);
  detail::body_poses(t, data);
  detail::motion_subspaces(t, data);
  // Body velocities, Sdot, inertias, momenta and the Z blocks, in base coordinates.
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const Vec6 vj = data.S6[i] * qd(static_cast<Eigen::Index>(i));
    if (i == 0) {
      data.ov[i] = vj;
      data.c[i].setZero();
    } else {
      data.ov[i] = data.ov[i - 1] + vj;
      data.c[i] = detail::motion_cross(data.ov[i - 1], data.S6[i]);  // = V_i x S_i
    }
    S m;
    Vec3 h;
    Mat3 I;
    detail::world_inertia(t, data, i, m, h, I);
    Vec3 n;
    detail::coriolis_body_term(m, h, I, data.ov[i], data.Bf[i], n, data.BZ[i]);
    data.Ym[i] = m;
    data.Yh[i] = h;
    data.YI[i] = I;
  }
  for (std::size_t i = static_cast<std::size_t>(N) - 1; i > 0; --i) {
    data.Ym[i - 1] += data.Ym[i];
    data.Yh[i - 1] += data.Yh[i];
    data.YI[i - 1] += data.YI[i];
    data.Bf[i - 1] += data.Bf[i];
    data.BZ[i - 1] += data.BZ[i];
  }
  const auto inertia_times = [&data](std::size_t k, const Vec6& x) {
    return detail::inertia_times(data.Ym[k], data.Yh[k], data.YI[k], x);
  };
  for (std::size_t j = 0; j < static_cast<std::size_t>(N); ++j) {
    const auto ej = static_cast<Eigen::Index>(j);
    const Vec6& Sj = data.S6[j];
    const Vec3 sl = Sj.template head<3>(), sw = Sj.template tail<3>();
    // w_j = I^c_j Sdot_j + B^c_j S_j, B S = (-f x s_w, Z s_w).
    Vec6 wj = inertia_times(j, data.c[j]);
    wj.template head<3>() -= data.Bf[j].cross(sw);
    wj.template tail<3>() += data.BZ[j] * sw;
    for (std::size_t i = 0; i <= j; ++i)
      data.M(static_cast<Eigen::Index>(i), ej) = data.S6[i].dot(wj);
    // Row j left of the diagonal: a = I^c_j S_j, b = B^c_j^T S_j = (0, f x s_l + Z^T s_w).
    const Vec6 a = inertia_times(j, Sj);
    const Vec3 b = data.Bf[j].cross(sl) + data.BZ[j].transpose() * sw;
    for (std::size_t k = 0; k < j; ++k)
      data.M(ej, static_cast<Eigen::Index>(k)) =
          a.dot(data.c[k]) + b.dot(data.S6[k].template tail<3>());
  }
  return data.M;
}

/// Link frames (data.link_frames) and the tip frame (data.tip_frame) in the base.
template <int N, class S>
void forward_kinematics(const SerialArmModel<N, S>& model, SerialArmData<N, S>& data,
                        const JointVector<N, S>& q) noexcept {
  const auto& t = model.tree();
  detail::joint_transforms(t, data, q);
  detail::body_poses(t, data);
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    data.link_frames[i].R.noalias() = data.oR[i] * t.link_in_body[i];
    data.link_frames[i].p = data.op[i];
  }
  data.tip_frame.R.noalias() = data.oR[N - 1] * t.tip.R;
  data.tip_frame.p.noalias() = data.oR[N - 1] * t.tip.p;
  data.tip_frame.p += data.op[N - 1];
}

/// Jacobian of a point fixed in link `link` (at `point`, link frame; default its origin),
/// after forward_kinematics: rows [linear velocity; angular velocity] in base coordinates,
/// so [v; w] = J qd. Columns after `link` are zero.
template <int N, class S>
[[nodiscard]] Matrix<S, 6, N> frame_jacobian(
    const SerialArmModel<N, S>& model, const SerialArmData<N, S>& data, int link,
    const Vector<S, 3>& point = Vector<S, 3>::Zero()) noexcept {
  const auto& t = model.tree();
  Matrix<S, 6, N> J = Matrix<S, 6, N>::Zero();
  const auto l = static_cast<std::size_t>(link);
  const Vector<S, 3> x = data.link_frames[l].act(point);
  for (std::size_t j = 0; j <= l; ++j) {
    const Vector<S, 3> z = data.oR[j].col(2);
    const auto ej = static_cast<Eigen::Index>(j);
    if (t.type[j] == JointType::revolute) {
      J.col(ej).template head<3>() = z.cross(x - data.op[j]);
      J.col(ej).template tail<3>() = z;
    } else {
      J.col(ej).template head<3>() = z;
    }
  }
  return J;
}

/// Jacobian of the tip frame's origin (after forward_kinematics).
template <int N, class S>
[[nodiscard]] Matrix<S, 6, N> tip_jacobian(const SerialArmModel<N, S>& model,
                                           const SerialArmData<N, S>& data) noexcept {
  const Vector<S, 3> point_in_link =
      data.link_frames[N - 1].R.transpose() * (data.tip_frame.p - data.link_frames[N - 1].p);
  return frame_jacobian(model, data, N - 1, point_in_link);
}

/// 1/2 qd^T (M + diag(armature)) qd, from the body velocities (no mass matrix needed).
template <int N, class S>
[[nodiscard]] S kinetic_energy(const SerialArmModel<N, S>& model, SerialArmData<N, S>& data,
                               const JointVector<N, S>& q, const JointVector<N, S>& qd) noexcept {
  const auto& t = model.tree();
  detail::joint_transforms(t, data, q);
  using Vec3 = Vector<S, 3>;
  Vec3 w_par = Vec3::Zero(), v_par = Vec3::Zero();
  S twice = S(0);
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const auto ei = static_cast<Eigen::Index>(i);
    Vec3 w = detail::to_child(t, data, i, w_par);
    Vec3 v = detail::to_child(t, data, i, Vec3(v_par + w_par.cross(data.p[i])));
    if (t.type[i] == JointType::revolute)
      w(2) += qd(ei);
    else
      v(2) += qd(ei);
    // V^T Y V = m |v|^2 + 2 w . (h x v) + w^T I_o w.
    twice += t.mass[i] * v.squaredNorm() + S(2) * w.dot(t.h[i].cross(v)) + w.dot(t.Io[i] * w) +
             t.armature(ei) * qd(ei) * qd(ei);
    w_par = w;
    v_par = v;
  }
  return S(0.5) * twice;
}

/// -sum m_i g . c_i (zero with every centre of mass at the base origin).
template <int N, class S>
[[nodiscard]] S potential_energy(const SerialArmModel<N, S>& model, SerialArmData<N, S>& data,
                                 const JointVector<N, S>& q) noexcept {
  const auto& t = model.tree();
  detail::joint_transforms(t, data, q);
  detail::body_poses(t, data);
  S v = S(0);
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i)
    v -= t.mass[i] * t.gravity.dot(data.op[i] + data.oR[i] * t.com[i]);
  return v;
}

// ---------------------------------------------------------------------------------------

template <int N, class S>
struct SerialArmModelResult {
  SerialArmModel<N, S> model;
  bool ok = false;
  const char* error = nullptr;  ///< the first problem, when !ok
  int joint = -1;               ///< the joint it concerns (-1: the arm as a whole)
};

namespace detail {
template <class S>
const char* check_rotation(const SquareMatrix<S, 3>& R) noexcept {
  if (!R.allFinite()) return "placement rotation must be finite";
  const S tol = S(1e3) * std::numeric_limits<S>::epsilon();
  if ((R.transpose() * R - SquareMatrix<S, 3>::Identity()).cwiseAbs().maxCoeff() > tol)
    return "placement rotation must be orthonormal";
  if (!(R.determinant() > S(0))) return "placement rotation must be proper (det = +1)";
  return nullptr;
}

/// Whether the symmetric A is positive semi-definite: every principal minor >= 0, a k x k
/// one to within tol s^(k-1) (s the scale of A's entries, tol that of the rounding of one
/// entry). Minors are well conditioned where the closed-form eigenvalues are not: near a
/// double eigenvalue those move by about sqrt(eps) (a rod, or two point masses joined,
/// has the moments (0, I, I)).
template <class S>
bool positive_semi_definite(const SquareMatrix<S, 3>& A, S tol, S s) noexcept {
  for (int i = 0; i < 3; ++i) {
    if (A(i, i) < -tol) return false;
    for (int j = i + 1; j < 3; ++j)
      if (A(i, i) * A(j, j) - A(i, j) * A(i, j) < -tol * s) return false;
  }
  return !(A.determinant() < -tol * s * s);
}

/// nullptr when the link is a physical rigid body: mass >= 0, inertia about the centre of
/// mass symmetric, positive semi-definite and obeying the triangle inequality of its
/// principal moments (I1 + I2 >= I3).
template <class S>
const char* check_link(const LinkInertia<S>& l) noexcept {
  if (!std::isfinite(l.mass) || !(l.mass >= S(0))) return "link mass must be finite and >= 0";
  if (!l.com.allFinite() || !l.inertia.allFinite())
    return "link centre of mass and inertia must be finite";
  const S scale = S(1) + l.inertia.cwiseAbs().maxCoeff();
  const S tol = S(1e3) * std::numeric_limits<S>::epsilon() * scale;
  if ((l.inertia - l.inertia.transpose()).cwiseAbs().maxCoeff() > tol)
    return "link inertia must be symmetric";
  const SquareMatrix<S, 3>& A = l.inertia;
  if (!positive_semi_definite(A, tol, scale)) return "link inertia must be positive semi-definite";
  // I1 + I2 >= I3 for every order of the principal moments: the second moments of the mass,
  // tr(I)/2 E - I (eigenvalues (I2 + I3 - I1)/2, ...), are positive semi-definite.
  const SquareMatrix<S, 3> second_moments = A.trace() / S(2) * SquareMatrix<S, 3>::Identity() - A;
  if (!positive_semi_definite(second_moments, tol, scale))
    return "link inertia violates the triangle inequality (I1 + I2 >= I3)";
  return nullptr;
}
}  // namespace detail

/// Checks a spec and builds the model: finite placements with proper rotations, non-zero
/// axes, physical links (detail::check_link), armature and friction >= 0, Coulomb width
/// > 0 where Coulomb friction is set, limits lower <= upper and effort, velocity > 0,
/// finite gravity, and a positive-definite mass matrix at q = 0 (a joint that moves no
/// mass and has no armature would make M singular).
template <int N, class S>
[[nodiscard]] SerialArmModelResult<N, S> make_serial_arm_model(
    const SerialArmSpec<N, S>& spec) noexcept {
  SerialArmModelResult<N, S> res;
  const auto fail = [&res](const char* e, int j) {
    res.error = e;
    res.joint = j;
    return res;
  };
  if (!spec.gravity.allFinite()) return fail("gravity must be finite", -1);
  if (const char* e = detail::check_rotation(spec.tip.R)) return fail(e, -1);
  if (!spec.tip.p.allFinite()) return fail("tip translation must be finite", -1);
  for (int i = 0; i < N; ++i) {
    const auto& j = spec.joints[static_cast<std::size_t>(i)];
    if (j.type != JointType::revolute && j.type != JointType::prismatic)
      return fail("joint type must be revolute or prismatic", i);
    if (!j.axis.allFinite() || !(j.axis.norm() > S(1e-6)))
      return fail("joint axis must be finite and non-zero", i);
    if (const char* e = detail::check_rotation(j.placement.R)) return fail(e, i);
    if (!j.placement.p.allFinite()) return fail("placement translation must be finite", i);
    if (const char* e = detail::check_link(j.link)) return fail(e, i);
    if (!std::isfinite(j.armature) || j.armature < S(0))
      return fail("armature must be finite and >= 0", i);
    const auto& f = j.friction;
    if (!std::isfinite(f.viscous) || f.viscous < S(0))
      return fail("viscous friction must be finite and >= 0", i);
    if (!std::isfinite(f.coulomb) || f.coulomb < S(0))
      return fail("Coulomb friction must be finite and >= 0", i);
    if (!std::isfinite(f.coulomb_width) || !(f.coulomb_width > S(0)))
      return fail("Coulomb smoothing width must be finite and > 0", i);
    const auto& l = j.limits;
    if (std::isnan(l.lower) || std::isnan(l.upper) || !(l.lower <= l.upper))
      return fail("position limits need lower <= upper", i);
    if (std::isnan(l.effort) || !(l.effort > S(0))) return fail("effort limit must be > 0", i);
    if (std::isnan(l.velocity) || !(l.velocity > S(0)))
      return fail("velocity limit must be > 0", i);
  }
  res.model = SerialArmModel<N, S>(spec);
  SerialArmData<N, S> d;
  SquareMatrix<S, N> M = crba(res.model, d, Vector<S, N>(Vector<S, N>::Zero()));
  Vector<S, N> x = Vector<S, N>::Zero();
  if (!detail::cholesky_solve(M, x))
    return fail(
        "the mass matrix is not positive definite at q = 0 (a joint moves no mass "
        "and has no armature)",
        -1);
  res.ok = true;
  return res;
}

// ---------------------------------------------------------------------------------------

/// A frame fixed in a link (models/serial_arm_kinematics.hpp).
template <class S>
struct ArmFrame;

/// The arm as a plant: state [q, q'] (rad or m, rad/s or m/s), input joint torques/forces
/// tau, output the state. q'' = FD(q, q', tau - tau_f(q')) with the friction included.
template <int N, class ScalarT = double>
class SerialArmPlant : public PlantTypes<ScalarT, 2 * N, N, 2 * N> {
 public:
  using Base = PlantTypes<ScalarT, 2 * N, N, 2 * N>;
  using typename Base::Input;
  using typename Base::Output;
  using typename Base::Scalar;
  using typename Base::State;
  using Model = SerialArmModel<N, ScalarT>;
  using Data = SerialArmData<N, ScalarT>;
  using Joint = Vector<Scalar, N>;
  using JointMatrix = SquareMatrix<Scalar, N>;
  using Environment = ContactEnvironment<Scalar>;
  static constexpr int kDof = N;

  explicit SerialArmPlant(const Model& model) noexcept : model_(model) {}

  [[nodiscard]] State derivative(Scalar /*t*/, const State& x, const Input& u) const noexcept {
    Data d;
    const Joint q = x.template head<N>();
    const Joint qd = x.template tail<N>();
    State dx;
    dx.template head<N>() = qd;
    Joint tau = u - joint_friction(model_, qd);
    if (!contact_.empty()) tau += contact_torque(q, qd);
    dx.template tail<N>() = aba(model_, d, q, qd, tau);
    return dx;
  }
  [[nodiscard]] Output output(Scalar /*t*/, const State& x) const noexcept { return x; }

  // ---- what the plant offers a controller (core/concepts.hpp) ----------------------------
  [[nodiscard]] State joint_state(const State& x) const noexcept { return x; }
  /// The rest state [q, 0] and its holding torque g(q) (friction vanishes at rest).
  [[nodiscard]] EquilibriumPoint<Scalar, 2 * N, N> equilibrium(const Joint& q) const noexcept {
    return rest_equilibrium<Scalar, N>(q, gravity(q),
                                       "serial arm: no finite holding torque at that q");
  }

  /// The exact linearization of derivative() at the rest state [q, 0] under the holding
  /// torque g(q) (core/linear_control.hpp, rest_linearization): dg/dq by one dual-number
  /// gravity pass per joint, the damping d tau_f/dq' = viscous + coulomb / width at q' = 0.
  /// Design time (a dual copy of the model on the stack); the near-minimum-time design uses
  /// it instead of finite differences.
  [[nodiscard]] auto rest_linearization(const Joint& q) const noexcept {
    using D = Dual<Scalar>;
    const SerialArmModel<N, D> dual = model_.template cast<D>();
    SerialArmData<N, D> dd;
    const JointMatrix dg = dual_jacobian<N>(
        [&](const Vector<D, N>& qk) { return Vector<D, N>(rtmanip::gravity(dual, dd, qk)); }, q);
    const Joint damping =
        model_.viscous_friction() + model_.coulomb_friction().cwiseQuotient(model_.coulomb_width());
    return rtmanip::rest_linearization(*this, q, mass_matrix(q), dg, damping, gravity(q));
  }

  /// The exact linearization of derivative() about any state and input (not only rest),
  /// friction included, from the analytical derivatives of aba (serial_arm_linearization in
  /// serial_arm_derivatives.hpp, which this header includes at its end).
  [[nodiscard]] auto linearization(const State& x, const Input& u) const noexcept {
    return serial_arm_linearization(*this, x, u);
  }

  // ---- dynamics in joint space -------------------------------------------------------
  /// tau for the motion (q, q', q''), friction included.
  [[nodiscard]] Joint inverse_dynamics(const Joint& q, const Joint& qd,
                                       const Joint& qdd) const noexcept {
    Data d;
    return rnea(model_, d, q, qd, qdd) + joint_friction(model_, qd);
  }
  /// q'' under tau, friction included.
  [[nodiscard]] Joint forward_dynamics(const Joint& q, const Joint& qd,
                                       const Joint& tau) const noexcept {
    Data d;
    return aba(model_, d, q, qd, Joint(tau - joint_friction(model_, qd)));
  }
  [[nodiscard]] Joint gravity(const Joint& q) const noexcept {
    Data d;
    return rtmanip::gravity(model_, d, q);
  }
  /// C(q, q') q' + g(q) (no friction).
  [[nodiscard]] Joint bias(const Joint& q, const Joint& qd) const noexcept {
    Data d;
    return rtmanip::bias(model_, d, q, qd);
  }
  /// The task frame at q: its pose and Jacobian (TaskSpacePlant, core/concepts.hpp). The
  /// tip, unless with_task_frame() chose another.
  [[nodiscard]] TaskFrame<Scalar, N> task_frame(const Joint& q) const noexcept {
    Data d;
    forward_kinematics(model_, d, q);
    if (task_link_ < 0) return TaskFrame<Scalar, N>{d.tip_frame, tip_jacobian(model_, d)};
    const auto l = static_cast<std::size_t>(task_link_);
    return TaskFrame<Scalar, N>{d.link_frames[l] * task_offset_,
                                frame_jacobian(model_, d, task_link_, task_offset_.p)};
  }
  /// The same plant with its task frame fixed in link `link` (0-based, the body moved by
  /// joint `link`) at `offset` in the link's frame; `link` < 0 or >= N: the tip.
  [[nodiscard]] SerialArmPlant with_task_frame(
      int link, const Placement<Scalar>& offset = Placement<Scalar>::identity()) const noexcept {
    SerialArmPlant p = *this;
    p.task_link_ = link >= 0 && link < N ? link : -1;
    p.task_offset_ = offset;
    return p;
  }
  /// The link of the task frame (-1: the tip).
  [[nodiscard]] int task_link() const noexcept { return task_link_; }

  // ---- contact (models/contact.hpp) -------------------------------------------------------
  /// The same plant placed in `environment` (its normals normalised): derivative() adds
  /// the joint torque of the contact forces, sum_i J_i^T f_i over the contact points.
  [[nodiscard]] SerialArmPlant with_contact(const Environment& environment) const noexcept {
    SerialArmPlant p = *this;
    p.contact_ = environment.normalized();
    return p;
  }
  [[nodiscard]] const Environment& contact() const noexcept { return contact_; }
  /// sum_i J_v,i^T f_i: the joint torque of the contact forces at (q, q').
  [[nodiscard]] Joint contact_torque(const Joint& q, const Joint& qd) const noexcept {
    Joint tau = Joint::Zero();
    visit_contacts(q, qd, [&](const Matrix<Scalar, 3, N>& jv, const ContactForce<Scalar>& f) {
      tau.noalias() += jv.transpose() * f.force;
    });
    return tau;
  }
  /// The contact at state x: the total force on the arm (base frame), the largest
  /// penetration, whether any point touches, the total normal force and the springs' energy.
  [[nodiscard]] ContactSummary<Scalar> contact_summary(const State& x) const noexcept {
    ContactSummary<Scalar> s;
    const Joint q = x.template head<N>(), qd = x.template tail<N>();
    visit_contacts(q, qd, [&](const Matrix<Scalar, 3, N>&, const ContactForce<Scalar>& f) {
      s.force += f.force;
      s.normal_force += f.normal_force;
      s.penetration = std::max(s.penetration, f.penetration);
      s.in_contact = s.in_contact || f.in_contact;
    });
    if (!contact_.empty()) {
      Data d;
      forward_kinematics(model_, d, q);
      for (int i = 0; i < contact_.point_count; ++i)
        for (int j = 0; j < contact_.plane_count; ++j)
          s.energy += contact_energy(contact_.planes[static_cast<std::size_t>(j)],
                                     contact_point_position(d, i));
    }
    return s;
  }
  /// What a force-torque sensor at the task frame measures: the wrench [f; m] the contacts
  /// exert on the links from the task frame's link to the tip (the bodies the sensor
  /// carries), the moment about the task frame's origin, both in the task frame's axes.
  /// Zero without an environment.
  [[nodiscard]] Vector<Scalar, 6> sensed_wrench(const State& x) const noexcept {
    Vector<Scalar, 6> w = Vector<Scalar, 6>::Zero();
    if (contact_.empty()) return w;
    const Joint q = x.template head<N>(), qd = x.template tail<N>();
    Data d;
    forward_kinematics(model_, d, q);
    const int sensor_link = task_link_ < 0 || task_link_ >= N ? N - 1 : task_link_;
    const Placement<Scalar> sensor =
        task_link_ < 0 ? d.tip_frame
                       : d.link_frames[static_cast<std::size_t>(task_link_)] * task_offset_;
    int i = 0;
    visit_contacts(q, qd, [&](const Matrix<Scalar, 3, N>&, const ContactForce<Scalar>& f) {
      // visit_contacts calls once per (point, plane), points outermost.
      const int point = i++ / contact_.plane_count;
      const ContactPoint<Scalar>& c = contact_.points[static_cast<std::size_t>(point)];
      const int link = c.link < 0 || c.link >= N ? N - 1 : c.link;
      if (link < sensor_link) return;
      const Vector<Scalar, 3> r = contact_point_position(d, point) - sensor.p;
      w.template head<3>() += f.force;
      w.template tail<3>() += r.cross(f.force);
    });
    w.template head<3>() = sensor.R.transpose() * Vector<Scalar, 3>(w.template head<3>());
    w.template tail<3>() = sensor.R.transpose() * Vector<Scalar, 3>(w.template tail<3>());
    return w;
  }
  /// J'(q, q') q' of the task frame: its acceleration [a; alpha] when q'' = 0, base
  /// coordinates (TaskAccelerationPlant; frame_bias_acceleration, serial_arm_kinematics.hpp).
  [[nodiscard]] Vector<Scalar, 6> task_bias_acceleration(const Joint& q,
                                                         const Joint& qd) const noexcept {
    Data d;
    forward_kinematics(model_, d, q);
    const ArmFrame<Scalar> f =
        task_link_ < 0 ? tip_frame(model_, d) : ArmFrame<Scalar>{task_link_, task_offset_};
    return frame_bias_acceleration(model_, d, f, qd);
  }
  [[nodiscard]] Joint friction(const Joint& qd) const noexcept {
    return joint_friction(model_, qd);
  }
  /// d tau_f / d q', diagonal (core/plant.hpp, SeparableFrictionPlant).
  [[nodiscard]] Joint friction_slope(const Joint& qd) const noexcept {
    return joint_friction_slope(model_, qd);
  }
  [[nodiscard]] bool has_friction() const noexcept { return has_joint_friction(model_); }
  /// derivative() without tau_f: the part Rk4 and SemiImplicitEuler integrate explicitly.
  [[nodiscard]] State frictionless_derivative(Scalar /*t*/, const State& x,
                                              const Input& u) const noexcept {
    Data d;
    const Joint q = x.template head<N>();
    const Joint qd = x.template tail<N>();
    State dx;
    dx.template head<N>() = qd;
    if (contact_.empty()) {
      dx.template tail<N>() = aba(model_, d, q, qd, u);
    } else {
      dx.template tail<N>() = aba(model_, d, q, qd, Joint(u + contact_torque(q, qd)));
    }
    return dx;
  }
  /// M(q) + diag(armature).
  [[nodiscard]] JointMatrix mass_matrix(const Joint& q) const noexcept {
    Data d;
    return crba(model_, d, q);
  }
  [[nodiscard]] JointMatrix coriolis_matrix(const Joint& q, const Joint& qd) const noexcept {
    Data d;
    return rtmanip::coriolis_matrix(model_, d, q, qd);
  }

  // ---- energy (no friction, torque or drives: conserved) --------------------------------
  [[nodiscard]] Scalar kinetic_energy(const Joint& q, const Joint& qd) const noexcept {
    Data d;
    return rtmanip::kinetic_energy(model_, d, q, qd);
  }
  [[nodiscard]] Scalar potential_energy(const Joint& q) const noexcept {
    Data d;
    return rtmanip::potential_energy(model_, d, q);
  }
  [[nodiscard]] Scalar energy(const State& x) const noexcept {
    return kinetic_energy(x.template head<N>(), x.template tail<N>()) +
           potential_energy(x.template head<N>());
  }

  // ---- limits and state ------------------------------------------------------------------
  [[nodiscard]] const Joint& effort_limit() const noexcept { return model_.effort_limit(); }
  [[nodiscard]] const Joint& velocity_limit() const noexcept { return model_.velocity_limit(); }
  [[nodiscard]] const Joint& position_lower() const noexcept { return model_.position_lower(); }
  [[nodiscard]] const Joint& position_upper() const noexcept { return model_.position_upper(); }
  [[nodiscard]] static State make_state(const Joint& q, const Joint& qd = Joint::Zero()) noexcept {
    State x;
    x << q, qd;
    return x;
  }
  [[nodiscard]] const Model& model() const noexcept { return model_; }

 private:
  /// The i-th contact point in the base (data after forward_kinematics).
  [[nodiscard]] Vector<Scalar, 3> contact_point_position(const Data& d, int i) const noexcept {
    const ContactPoint<Scalar>& c = contact_.points[static_cast<std::size_t>(i)];
    if (c.link < 0 || c.link >= N) return d.tip_frame.act(c.offset);
    return d.link_frames[static_cast<std::size_t>(c.link)].act(c.offset);
  }
  /// f(J_v, force) for every point and plane (nothing without an environment).
  template <class F>
  void visit_contacts(const Joint& q, const Joint& qd, F&& f) const noexcept {
    if (contact_.empty()) return;
    Data d;
    forward_kinematics(model_, d, q);
    for (int i = 0; i < contact_.point_count; ++i) {
      const ContactPoint<Scalar>& c = contact_.points[static_cast<std::size_t>(i)];
      const int link = c.link < 0 || c.link >= N ? N - 1 : c.link;
      const Vector<Scalar, 3> p = contact_point_position(d, i);
      const auto l = static_cast<std::size_t>(link);
      const Matrix<Scalar, 3, N> jv =
          frame_jacobian(
              model_, d, link,
              Vector<Scalar, 3>(d.link_frames[l].R.transpose() * (p - d.link_frames[l].p)))
              .template topRows<3>();
      const Vector<Scalar, 3> v = jv * qd;
      for (int j = 0; j < contact_.plane_count; ++j)
        f(jv, contact_force(contact_.planes[static_cast<std::size_t>(j)], p, v,
                            contact_.slip_velocity));
    }
  }

  Model model_;
  int task_link_ = -1;  ///< -1: the tip
  Placement<Scalar> task_offset_ = Placement<Scalar>::identity();
  Environment contact_{};  ///< empty: no contact
};

}  // namespace rtmanip

// The derivatives (rnea_derivatives, aba_derivatives) and SerialArmPlant::linearization.
#include "rtmanip/models/serial_arm_derivatives.hpp"
// Frame kinematics (ArmFrame, frame_bias_acceleration) and SerialArmPlant::task_bias_acceleration.
#include "rtmanip/models/serial_arm_kinematics.hpp"
