#pragma once
// Rigid placements (poses) and rotations. Header-only, noexcept, allocation-free, any scalar
// (double, float; the Dual<S> of core/dual.hpp for Placement and the axis rotations).
//
//   Placement<S>                 a pose: rotation R and position p, x_parent = R x_child + p
//   TaskFrame<S, N>              a frame of an N-joint arm at q: its pose and Jacobian
//   rotation_about_x/_y/_z, rotation_rpy, placement_xyz_rpy   (URDF's roll-pitch-yaw)
//   rpy_of(R)                    roll, pitch, yaw with rotation_rpy(roll, pitch, yaw) = R
//   skew(w)                      [w]x, the cross-product matrix: [w]x v = w x v
//   rotation_exp(w)              exp([w]x) (Rodrigues): the rotation by |w| about w / |w|
//   rotation_log(R)              the rotation vector w, |w| <= pi, with exp([w]x) = R
//   rotation_log_jacobian_inverse(w)
//                                J_r^-1(w), the inverse right Jacobian of SO(3):
//                                log(exp([w]x) exp([d]x)) = w + J_r^-1(w) d + O(|d|^2)
//   pose_error(pose, target)     e = [p_t - p; log(R_t R^T)], a 6-vector in base coordinates
//   pose_error_rate_map(e)       G(e) = diag(I, J_r^-1(e_R)): de/dt = -G(e) [v; w] for a
//                                frame moving with linear and angular velocity [v; w] (base)
//   interpolate(a, b, s)         the position linearly, the rotation along the geodesic
//                                (slerp): R = R_a exp(s log(R_a^T R_b)), s in [0, 1]
//
// The rotation part of pose_error is the rotation that takes the pose's orientation onto the
// target's, as a rotation vector in base coordinates: zero exactly when the orientations
// agree, and |e_R| is the angle between them (at most pi). With E = R_t R^T and the frame's
// angular velocity w (base), R' = [w]x R gives E' = -E [w]x, so E moves by the right factor
// exp(-[w]x dt) and e_R' = -J_r^-1(e_R) w: pose_error_rate_map. J_r^-1 stays finite up to
// |e_R| = pi, but the log is not continuous there: the shortest rotation flips.
//
// rotation_log is accurate to round-off for every angle: the angle from atan2 of the
// antisymmetric and symmetric parts of R, the axis from the antisymmetric part, or from the
// symmetric part where sin(angle) is small (the angle within about 0.14 rad of pi).
#include <algorithm>
#include <cmath>
#include <limits>

#include "rtmanip/core/types.hpp"

namespace rtmanip {

/// A rigid placement (rotation R, translation p): x_parent = R x_child + p.
template <class S>
struct Placement {
  using Mat3 = SquareMatrix<S, 3>;
  using Vec3 = Vector<S, 3>;
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();

  [[nodiscard]] static Placement identity() noexcept { return Placement{}; }
  [[nodiscard]] Vec3 act(const Vec3& x) const noexcept { return R * x + p; }
  [[nodiscard]] Placement operator*(const Placement& o) const noexcept {
    return Placement{Mat3(R * o.R), Vec3(R * o.p + p)};
  }
  [[nodiscard]] Placement inverse() const noexcept {
    return Placement{Mat3(R.transpose()), Vec3(-(R.transpose() * p))};
  }
  template <class T>
  [[nodiscard]] Placement<T> cast() const noexcept {
    return Placement<T>{R.template cast<T>(), p.template cast<T>()};
  }
};

/// Rotations about the coordinate axes and from URDF roll-pitch-yaw angles,
/// R = Rz(yaw) Ry(pitch) Rx(roll).
template <class S>
[[nodiscard]] SquareMatrix<S, 3> rotation_about_x(S angle) noexcept {
  const S c = std::cos(angle), s = std::sin(angle);
  SquareMatrix<S, 3> r;
  r << S(1), S(0), S(0), S(0), c, -s, S(0), s, c;
  return r;
}
template <class S>
[[nodiscard]] SquareMatrix<S, 3> rotation_about_y(S angle) noexcept {
  const S c = std::cos(angle), s = std::sin(angle);
  SquareMatrix<S, 3> r;
  r << c, S(0), s, S(0), S(1), S(0), -s, S(0), c;
  return r;
}
template <class S>
[[nodiscard]] SquareMatrix<S, 3> rotation_about_z(S angle) noexcept {
  const S c = std::cos(angle), s = std::sin(angle);
  SquareMatrix<S, 3> r;
  r << c, -s, S(0), s, c, S(0), S(0), S(0), S(1);
  return r;
}
template <class S>
[[nodiscard]] SquareMatrix<S, 3> rotation_rpy(S roll, S pitch, S yaw) noexcept {
  return rotation_about_z(yaw) * rotation_about_y(pitch) * rotation_about_x(roll);
}
/// The roll, pitch and yaw of a rotation, R = R_z(yaw) R_y(pitch) R_x(roll), pitch in
/// [-pi/2, pi/2]. At pitch = +-pi/2 only yaw -+ roll is defined: roll is then 0.
template <class S>
[[nodiscard]] Vector<S, 3> rpy_of(const SquareMatrix<S, 3>& R) noexcept {
  using std::atan2;
  using std::sqrt;
  const S cp = sqrt(R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0));
  const S pitch = atan2(-R(2, 0), cp);
  if (cp > S(64) * std::numeric_limits<S>::epsilon())
    return Vector<S, 3>(atan2(R(2, 1), R(2, 2)), pitch, atan2(R(1, 0), R(0, 0)));
  // cos(pitch) = 0: R(0, 1) = -sin(yaw -+ roll), R(1, 1) = cos(yaw -+ roll).
  return Vector<S, 3>(S(0), pitch, atan2(-R(0, 1), R(1, 1)));
}
/// The placement of a URDF <origin xyz rpy>.
template <class S>
[[nodiscard]] Placement<S> placement_xyz_rpy(const Vector<S, 3>& xyz,
                                             const Vector<S, 3>& rpy) noexcept {
  return Placement<S>{rotation_rpy(rpy(0), rpy(1), rpy(2)), xyz};
}

/// A frame of an N-joint arm at some q: its pose and its Jacobian J ([v; w] = J q', rows
/// the frame origin's linear velocity and the angular velocity, base coordinates).
template <class S, int N>
struct TaskFrame {
  Placement<S> pose;
  Matrix<S, 6, N> jacobian = Matrix<S, 6, N>::Zero();
};

/// [w]x: skew(w) v = w x v.
template <class S>
[[nodiscard]] SquareMatrix<S, 3> skew(const Vector<S, 3>& w) noexcept {
  SquareMatrix<S, 3> m;
  m << S(0), -w(2), w(1), w(2), S(0), -w(0), -w(1), w(0), S(0);
  return m;
}

/// exp([w]x) = I + (sin t / t) [w]x + ((1 - cos t) / t^2) [w]x^2, t = |w|; the series for
/// t < 1e-4.
template <class S>
[[nodiscard]] SquareMatrix<S, 3> rotation_exp(const Vector<S, 3>& w) noexcept {
  const S t2 = w.squaredNorm();
  const S t = std::sqrt(t2);
  S a, b;
  if (t < S(1e-4)) {
    a = S(1) - t2 / S(6);
    b = S(0.5) - t2 / S(24);
  } else {
    a = std::sin(t) / t;
    b = (S(1) - std::cos(t)) / t2;
  }
  const SquareMatrix<S, 3> k = skew(w);
  return SquareMatrix<S, 3>::Identity() + a * k + b * (k * k);
}

/// The rotation vector of R (a rotation matrix): angle |w| in [0, pi], axis w / |w|.
template <class S>
[[nodiscard]] Vector<S, 3> rotation_log(const SquareMatrix<S, 3>& R) noexcept {
  // R = I + sin t [k]x + (1 - cos t) [k]x^2: the antisymmetric part gives sin t k, the
  // trace 1 + 2 cos t.
  const Vector<S, 3> v(S(0.5) * (R(2, 1) - R(1, 2)), S(0.5) * (R(0, 2) - R(2, 0)),
                       S(0.5) * (R(1, 0) - R(0, 1)));
  const S c = S(0.5) * (R.trace() - S(1));
  const S s = v.norm();
  const S t = std::atan2(s, c);
  if (c > S(-0.99)) {
    // t / sin t, by its series where t is small.
    const S t2 = t * t;
    const S f = t < S(1e-4) ? S(1) + t2 / S(6) + S(7) * t2 * t2 / S(360) : t / s;
    return f * v;
  }
  // Near pi: (R + R^T) / 2 - cos t I = (1 - cos t) k k^T. The largest diagonal entry gives
  // the best-conditioned column; the sign of k is that of the antisymmetric part.
  const SquareMatrix<S, 3> B =
      (S(0.5) * (R + R.transpose()) - c * SquareMatrix<S, 3>::Identity()) / (S(1) - c);
  Eigen::Index i = 0;
  B.diagonal().maxCoeff(&i);
  Vector<S, 3> k = B.col(i) / std::sqrt(std::max(B(i, i), S(0)));
  k.normalize();
  if (k.dot(v) < S(0)) k = -k;
  return t * k;
}

/// J_r^-1(w) = I + [w]x / 2 + (1 / t^2 - (1 + cos t) / (2 t sin t)) [w]x^2, t = |w|, with
/// (1 + cos t) / sin t written as 1 / tan(t / 2) (no cancellation near pi, where it is 0);
/// the series 1/12 + t^2/720 for t < 1e-4.
template <class S>
[[nodiscard]] SquareMatrix<S, 3> rotation_log_jacobian_inverse(const Vector<S, 3>& w) noexcept {
  const S t2 = w.squaredNorm();
  const S t = std::sqrt(t2);
  const S f = t < S(1e-4) ? S(1) / S(12) + t2 / S(720)
                          : S(1) / t2 - S(1) / (S(2) * t * std::tan(S(0.5) * t));
  const SquareMatrix<S, 3> k = skew(w);
  return SquareMatrix<S, 3>::Identity() + S(0.5) * k + f * (k * k);
}

/// e = [p_t - p; log(R_t R^T)] (base coordinates): the target's position less the pose's,
/// and the rotation that takes the pose's orientation onto the target's.
template <class S>
[[nodiscard]] Vector<S, 6> pose_error(const Placement<S>& pose,
                                      const Placement<S>& target) noexcept {
  Vector<S, 6> e;
  e.template head<3>() = target.p - pose.p;
  e.template tail<3>() = rotation_log(SquareMatrix<S, 3>(target.R * pose.R.transpose()));
  return e;
}

/// G(e) = diag(I, J_r^-1(e_R)): de/dt = -G(e) [v; w] for the pose moving with [v; w] (base
/// coordinates) and the target fixed.
template <class S>
[[nodiscard]] SquareMatrix<S, 6> pose_error_rate_map(const Vector<S, 6>& e) noexcept {
  SquareMatrix<S, 6> g = SquareMatrix<S, 6>::Identity();
  g.template bottomRightCorner<3, 3>() =
      rotation_log_jacobian_inverse(Vector<S, 3>(e.template tail<3>()));
  return g;
}

/// The pose a fraction s of the way from a to b: p = p_a + s (p_b - p_a), and
/// R = R_a exp(s log(R_a^T R_b)), the geodesic of SO(3) (slerp), s in [0, 1].
template <class S>
[[nodiscard]] Placement<S> interpolate(const Placement<S>& a, const Placement<S>& b, S s) noexcept {
  const Vector<S, 3> w = rotation_log(SquareMatrix<S, 3>(a.R.transpose() * b.R));
  return Placement<S>{SquareMatrix<S, 3>(a.R * rotation_exp(Vector<S, 3>(s * w))),
                      Vector<S, 3>(a.p + s * (b.p - a.p))};
}

}  // namespace rtmanip
