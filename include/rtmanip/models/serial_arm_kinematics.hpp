#pragma once
// Task-space kinematics of the serial arm (models/serial_arm.hpp): a frame fixed in a link,
// its pose, velocity and the acceleration J'(q, q') q' that operational-space control
// needs. Free functions over the model and its workspace, after forward_kinematics(model,
// data, q); noexcept and allocation-free.
//
//   ArmFrame<S>                   a frame fixed in a link: the link and the frame's
//                                 placement in the link's frame
//   tip_frame(model, data)        the model's tip as an ArmFrame
//   frame_placement(data, f)      the frame's pose in the base
//   frame_jacobian(model, data, f)  J (6 x N), [v; w] = J q' (base coordinates; rows:
//                                 the linear velocity of the frame's origin, the angular
//                                 velocity)
//   frame_bias_acceleration(model, data, f, qd)
//                                 J' q': the frame's acceleration [a; alpha] when q'' = 0
//                                 (the classical acceleration of its origin, base
//                                 coordinates), so [a; alpha] = J q'' + J' q'
//
// J' q' from the joint axes z_j and origins o_j (data after forward_kinematics): the axis of
// joint j is fixed in body j-1, which turns at w_{j-1} = sum_{k<j, revolute} z_k q'_k, so
// z_j' = w_{j-1} x z_j; o_j moves at sum_{k<j} J_v,k(o_j) q'_k. A revolute column
// [z_j x (x - o_j); z_j] then has the rate [z_j' x (x - o_j) + z_j x (x' - o_j'); z_j'], a
// prismatic column [z_j; 0] the rate [z_j'; 0]. O(N^2), N <= 12 in use.
#include "rtmanip/models/serial_arm.hpp"

namespace rtmanip {

/// A frame fixed in link `link` (0-based), at `offset` in the link's frame.
template <class S>
struct ArmFrame {
  int link = 0;
  Placement<S> offset = Placement<S>::identity();
};

/// The model's tip (its last link's tip frame) as an ArmFrame (data after
/// forward_kinematics at any q: the offset is constant).
template <int N, class S>
[[nodiscard]] ArmFrame<S> tip_frame(const SerialArmModel<N, S>& /*model*/,
                                    const SerialArmData<N, S>& data) noexcept {
  return ArmFrame<S>{N - 1, data.link_frames[N - 1].inverse() * data.tip_frame};
}

/// The frame's pose in the base (data after forward_kinematics).
template <int N, class S>
[[nodiscard]] Placement<S> frame_placement(const SerialArmData<N, S>& data,
                                           const ArmFrame<S>& frame) noexcept {
  return data.link_frames[static_cast<std::size_t>(frame.link)] * frame.offset;
}

/// J of the frame (data after forward_kinematics): [v; w] = J q', base coordinates.
template <int N, class S>
[[nodiscard]] Matrix<S, 6, N> frame_jacobian(const SerialArmModel<N, S>& model,
                                             const SerialArmData<N, S>& data,
                                             const ArmFrame<S>& frame) noexcept {
  return frame_jacobian(model, data, frame.link, frame.offset.p);
}

/// J' q' of the frame (data after forward_kinematics at q): its acceleration [a; alpha]
/// when q'' = 0, base coordinates.
template <int N, class S>
[[nodiscard]] Vector<S, 6> frame_bias_acceleration(const SerialArmModel<N, S>& model,
                                                   const SerialArmData<N, S>& data,
                                                   const ArmFrame<S>& frame,
                                                   const JointVector<N, S>& qd) noexcept {
  using Vec3 = Vector<S, 3>;
  const auto& t = model.tree();
  const auto l = static_cast<std::size_t>(frame.link);
  const Vec3 x = data.link_frames[l].act(frame.offset.p);
  // The velocity of the point x and of each joint origin, and each body's angular velocity.
  std::array<Vec3, N> z, o;
  for (std::size_t j = 0; j <= l; ++j) {
    z[j] = data.oR[j].col(2);
    o[j] = data.op[j];
  }
  auto column_velocity = [&](std::size_t k, const Vec3& point) -> Vec3 {
    return t.type[k] == JointType::revolute ? Vec3(z[k].cross(point - o[k])) : z[k];
  };
  Vec3 xd = Vec3::Zero();
  for (std::size_t k = 0; k <= l; ++k)
    xd += column_velocity(k, x) * qd(static_cast<Eigen::Index>(k));
  Vec3 a = Vec3::Zero(), alpha = Vec3::Zero();
  Vec3 w_parent = Vec3::Zero();  // w_{j-1}
  for (std::size_t j = 0; j <= l; ++j) {
    const S qdj = qd(static_cast<Eigen::Index>(j));
    const Vec3 zd = w_parent.cross(z[j]);
    if (t.type[j] == JointType::revolute) {
      Vec3 od = Vec3::Zero();
      for (std::size_t k = 0; k < j; ++k)
        od += column_velocity(k, o[j]) * qd(static_cast<Eigen::Index>(k));
      a += (zd.cross(x - o[j]) + z[j].cross(xd - od)) * qdj;
      alpha += zd * qdj;
      w_parent += z[j] * qdj;
    } else {
      a += zd * qdj;
    }
  }
  Vector<S, 6> out;
  out << a, alpha;
  return out;
}

}  // namespace rtmanip
