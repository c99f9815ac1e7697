#pragma once
// The serial arm's joint torques are linear in its inertial and joint parameters:
//     tau = rnea(q, q', q'') + tau_f(q') = Y(q, q', q'') pi,
// the basis of identification (Atkeson, An and Hollerbach, IJRR 5(3), 1986; Pinocchio's
// computeJointTorqueRegressor). Header-only, noexcept, allocation-free, any scalar.
//
//   kRegressorColumns<N>                       13 N
//   joint_torque_regressor(model, data, q, qd, qdd)   Y, N x 13 N
//   standard_parameters(model)                 pi of the model, 13 N
//   kLinkParameterNames                        the ten per-link names, in column order
//   spec_with_standard_parameters(model, pi)   the model's spec carrying pi (its inverse)
//
// Columns: first ten per link, in chain order, in the frame of the link the joint moves
// (its URDF frame, the joint on its origin) with the inertia about that frame's origin:
//     m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz
// (Pinocchio's Inertia::toDynamicParameters order), then per joint its armature (the column
// q''_i), its viscous friction (q'_i) and its Coulomb friction (tanh(q'_i / w_i), with the
// model's smoothing width w_i, which is not a parameter): columns 10 N + i, 11 N + i and
// 12 N + i. Gravity is the model's (it enters the links' accelerations, as in rnea()).
//
// Each link's wrench is linear in its ten parameters. With the link's velocity [v; w] and
// its (spatial) acceleration [a; dw] in the link's axes, gravity included as the base's
// acceleration -g, the wrench f = I a + v x* I v of the spatial inertia (m, h = m c, I_o)
// is
//     force  = m (a + w x v) + ([dw]x + [w]x [w]x) h
//     moment = -[a + w x v]x h + L(dw) I + [w]x L(w) I,      L(x) I = I_o x,
// and joint i carries the wrenches of the links from i to the tip, moved to its origin: the
// columns of link j for joint i <= j are joint i's axis component of link j's block of
// wrenches moved from body j to body i.
#include <array>
#include <cmath>

#include "rtmanip/models/serial_arm.hpp"

namespace rtmanip {

template <int N>
inline constexpr int kRegressorColumns = 13 * N;

/// The names of a link's ten columns, in order (the link's frame, about its origin).
inline constexpr std::array<const char*, 10> kLinkParameterNames = {
    "m", "m c_x", "m c_y", "m c_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz"};

/// pi of the model: its links' parameters in the columns' order (each in its link's frame,
/// the inertia about the link's origin), then the armature, viscous and Coulomb friction.
template <int N, class S>
[[nodiscard]] Vector<S, kRegressorColumns<N>> standard_parameters(
    const SerialArmModel<N, S>& model) noexcept {
  // From the model's internal form (body axes, the joint along z): x_link = A x_body with
  // A = link_in_body^T, so h_link = A h and I_link = A I_o A^T.
  const auto& t = model.tree();
  Vector<S, kRegressorColumns<N>> pi;
  for (int j = 0; j < N; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const SquareMatrix<S, 3> A = t.link_in_body[uj].transpose();
    const Vector<S, 3> h = A * t.h[uj];
    const SquareMatrix<S, 3> I = A * t.Io[uj] * A.transpose();
    pi.template segment<10>(10 * j) << t.mass[uj], h(0), h(1), h(2), I(0, 0), I(0, 1), I(1, 1),
        I(0, 2), I(1, 2), I(2, 2);
  }
  pi.template segment<N>(10 * N) = model.armature();
  pi.template segment<N>(11 * N) = model.viscous_friction();
  pi.template segment<N>(12 * N) = model.coulomb_friction();
  return pi;
}

/// The inverse of standard_parameters(): the model's spec with each link's mass, centre of
/// mass and tensor about it, and each joint's armature and friction, taken from pi (the
/// joints, placements, limits and Coulomb widths kept). A link of mass 0 keeps its first
/// moments out (c = 0, the tensor about the origin). Build it with make_serial_arm_model,
/// which checks that pi is physically valid (a projection of
/// solvers/physical_consistency.hpp is).
template <int N, class S>
[[nodiscard]] SerialArmSpec<N, S> spec_with_standard_parameters(
    const SerialArmModel<N, S>& model, const Vector<S, kRegressorColumns<N>>& pi) noexcept {
  SerialArmSpec<N, S> spec = model.spec();
  for (int j = 0; j < N; ++j) {
    SerialArmJoint<S>& joint = spec.joints[static_cast<std::size_t>(j)];
    const auto p = pi.template segment<10>(10 * j);
    LinkInertia<S>& link = joint.link;
    link.mass = p(0);
    link.com = link.mass > S(0) ? Vector<S, 3>(p.template segment<3>(1) / link.mass)
                                : Vector<S, 3>::Zero();
    SquareMatrix<S, 3> Io;
    Io << p(4), p(5), p(7), p(5), p(6), p(8), p(7), p(8), p(9);
    const Vector<S, 3>& c = link.com;  // about c: I_o - m ([c]^T [c])
    link.inertia =
        Io - link.mass * (c.squaredNorm() * SquareMatrix<S, 3>::Identity() - c * c.transpose());
    joint.armature = pi(10 * N + j);
    joint.friction.viscous = pi(11 * N + j);
    joint.friction.coulomb = pi(12 * N + j);
  }
  return spec;
}

namespace detail {

/// L(x) with L(x) [I_xx, I_xy, I_yy, I_xz, I_yz, I_zz] = I x (I symmetric).
template <class S>
[[nodiscard]] Matrix<S, 3, 6> inertia_product_map(const Vector<S, 3>& x) noexcept {
  Matrix<S, 3, 6> L;
  L << x(0), x(1), S(0), x(2), S(0), S(0),  //
      S(0), x(0), x(1), S(0), x(2), S(0),   //
      S(0), S(0), S(0), x(0), x(1), x(2);
  return L;
}

/// R_i X for the columns of a block X (to_parent, column by column, in one pass).
template <int K, int N, class S>
[[nodiscard]] Matrix<S, 3, K> block_to_parent(const SerialArmTree<N, S>& t,
                                              const SerialArmData<N, S>& d, std::size_t i,
                                              const Matrix<S, 3, K>& x) noexcept {
  if (t.permuted[i]) {
    const S c = d.cq[i], s = d.sq[i];
    const auto& P = t.perm[i];
    const auto& g = t.sign[i];
    Matrix<S, 3, K> y;
    y.row(P[0]) = g(0) * (c * x.row(0) - s * x.row(1));
    y.row(P[1]) = g(1) * (s * x.row(0) + c * x.row(1));
    y.row(P[2]) = g(2) * x.row(2);
    return y;
  }
  return d.R[i] * x;
}

}  // namespace detail

/// Y(q, q', q'') with Y pi = rnea(q, q', q'') + joint_friction(q') for every pi (the header
/// comment). `data` is the model's workspace (overwritten: its joint transforms and the
/// links' velocities and accelerations at this state).
template <int N, class S>
[[nodiscard]] Matrix<S, N, kRegressorColumns<N>> joint_torque_regressor(
    const SerialArmModel<N, S>& model, SerialArmData<N, S>& data, const JointVector<N, S>& q,
    const JointVector<N, S>& qd, const JointVector<N, S>& qdd) noexcept {
  using Vec3 = Vector<S, 3>;
  using Block = Matrix<S, 3, 10>;
  const auto& t = model.tree();
  detail::joint_transforms(t, data, q);
  detail::rnea_pass<true, true, true>(t, data, qd, qdd);
  Matrix<S, N, kRegressorColumns<N>> Y = Matrix<S, N, kRegressorColumns<N>>::Zero();
  for (int j = 0; j < N; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    // The link's frame: x_link = A x_body, A = link_in_body^T.
    const SquareMatrix<S, 3> A = t.link_in_body[uj].transpose();
    const Vec3 w = A * data.w[uj], v = A * data.v[uj];
    const Vec3 dw = A * data.dw[uj], a = A * data.dv[uj];
    const Vec3 a_c = a + w.cross(v);
    const SquareMatrix<S, 3> Kw = skew(w), Kdw = skew(dw);
    Block F = Block::Zero(), M = Block::Zero();
    F.col(0) = a_c;
    F.template middleCols<3>(1) = Kdw + Kw * Kw;
    M.template middleCols<3>(1) = -skew(a_c);
    M.template rightCols<6>() =
        detail::inertia_product_map(dw) + Kw * detail::inertia_product_map(w);
    // Back to body j's axes, then down the chain to the base, each joint taking its share.
    F = t.link_in_body[uj] * F;
    M = t.link_in_body[uj] * M;
    for (int i = j; i >= 0; --i) {
      const auto ui = static_cast<std::size_t>(i);
      Y.template block<1, 10>(i, 10 * j) = t.type[ui] == JointType::revolute ? M.row(2) : F.row(2);
      if (i == 0) break;
      // The inertia's six columns exert no force: only their moments turn.
      const Matrix<S, 3, 4> Fp =
          detail::block_to_parent(t, data, ui, Matrix<S, 3, 4>(F.template leftCols<4>()));
      M = detail::block_to_parent(t, data, ui, M);
      M.template leftCols<4>() += skew(data.p[ui]) * Fp;
      F.template leftCols<4>() = Fp;
    }
  }
  using std::tanh;
  for (int i = 0; i < N; ++i) {
    Y(i, 10 * N + i) = qdd(i);
    Y(i, 11 * N + i) = qd(i);
    Y(i, 12 * N + i) = tanh(qd(i) / t.coulomb_width(i));
  }
  return Y;
}

}  // namespace rtmanip
