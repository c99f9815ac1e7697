#pragma once
// Serial arms from Denavit-Hartenberg tables, standard (distal) or modified (Craig).
//
//   standard:  A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint i moves about/along
//              z_{i-1}; frame i sits at the distal end of link i.
//   modified:  A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i); joint i moves
//              about/along z_i; frame i sits on joint i. Row i holds (a_{i-1}, alpha_{i-1},
//              d_i, theta_i).
// A revolute joint adds q_i to theta_i, a prismatic one adds q_i to d_i (theta_i, d_i are the
// constant offsets). Each row's link inertia is given in that convention's frame i.
//
// Both build a SerialArmSpec (serial_arm.hpp) whose link frames lie on the joint axes:
//   standard: link i's frame is the DH frame i-1 turned by theta_i + q_i (slid by q_i for a
//             prismatic joint): placement_i = Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1})
//             Rz(theta_i) (Rz(theta_1) for joint 1); the link inertia moves from frame i by
//             Tz(d_i) Tx(a_i) Rx(alpha_i); the tip frame is Tz(d_N) Tx(a_N) Rx(alpha_N)
//             (= the DH frame N);
//   modified: link i's frame is the DH frame i: placement_i = Rx(alpha_{i-1}) Tx(a_{i-1})
//             Rz(theta_i) Tz(d_i); the tip frame is the given tool placement.
// A prismatic joint slides its link frame by q_i along z; the constant d_i sits after the
// joint (Tz commutes with Rz and Tz, so A_i is unchanged).
//
// serial_arm_spec_from_dh_arm() reads the DhArm<N> parameters of models/dh_arm.hpp (standard
// DH, revolute): the seed 003 arm built this way reproduces DhArm<3> (M, RNEA, gravity,
// forward dynamics to 1e-12 and the Table 3 closed loop, tests/serial_arm/test_dh.cpp), so
// DhArm can be retired in favour of SerialArmModel<N>.
#include <array>
#include <cmath>
#include <cstddef>

#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/models/serial_arm.hpp"

namespace rtmanip {

enum class DhConvention { standard, modified };

/// One DH row with the link it moves (inertia in the DH frame i of the chosen convention).
template <class S>
struct DhRow {
  JointType type = JointType::revolute;
  S a = S(0);      ///< m
  S alpha = S(0);  ///< rad
  S d = S(0);      ///< m (offset for a prismatic joint)
  S theta = S(0);  ///< rad (offset for a revolute joint)
  LinkInertia<S> link;
  S armature = S(0);
  JointFriction<S> friction;
  JointLimits<S> limits;
};

namespace detail {
template <class S>
Placement<S> dh_tx_rx(S a, S alpha) noexcept {
  return Placement<S>{rotation_about_x(alpha), Vector<S, 3>(a, S(0), S(0))};
}
template <class S>
Placement<S> dh_rz_tz(S theta, S d) noexcept {
  return Placement<S>{rotation_about_z(theta), Vector<S, 3>(S(0), S(0), d)};
}

/// Fills joints[0..n) and the tip from n DH rows.
template <class S, class Rows>
void dh_to_joints(const Rows& rows, std::size_t n, DhConvention convention,
                  SerialArmJoint<S>* joints, Placement<S>& tip, const Placement<S>& tool) noexcept {
  Placement<S> before = Placement<S>::identity();  // standard: frame i-1 in link i-1
  for (std::size_t i = 0; i < n; ++i) {
    const DhRow<S>& r = rows[i];
    SerialArmJoint<S>& j = joints[i];
    j.type = r.type;
    j.axis = Vector<S, 3>::UnitZ();
    j.armature = r.armature;
    j.friction = r.friction;
    j.limits = r.limits;
    if (convention == DhConvention::standard) {
      j.placement = before * dh_rz_tz(r.theta, S(0));
      // Frame i in link i's frame: Tz(d_i) Tx(a_i) Rx(alpha_i).
      const Placement<S> after = dh_rz_tz(S(0), r.d) * dh_tx_rx(r.a, r.alpha);
      j.link = r.link.transformed(after);
      before = after;
    } else {
      j.placement = dh_tx_rx(r.a, r.alpha) * dh_rz_tz(r.theta, r.d);
      j.link = r.link;
    }
  }
  tip = convention == DhConvention::standard ? before * tool : tool;
}
}  // namespace detail

/// The spec of a DH arm (check it with make_serial_arm_model). `tool` is a further placement
/// after the last DH frame (standard) or the last link frame (modified).
template <int N, class S>
[[nodiscard]] SerialArmSpec<N, S> serial_arm_spec_from_dh(
    const std::array<DhRow<S>, N>& rows, DhConvention convention,
    const Vector<S, 3>& gravity = Vector<S, 3>(S(0), S(0), S(-9.80665)),
    const Placement<S>& tool = Placement<S>::identity()) noexcept {
  SerialArmSpec<N, S> spec;
  detail::dh_to_joints<S>(rows, static_cast<std::size_t>(N), convention, spec.joints.data(),
                          spec.tip, tool);
  spec.gravity = gravity;
  return spec;
}

/// Checked model from a DH table.
template <int N, class S>
[[nodiscard]] SerialArmModelResult<N, S> make_serial_arm_model_from_dh(
    const std::array<DhRow<S>, N>& rows, DhConvention convention,
    const Vector<S, 3>& gravity = Vector<S, 3>(S(0), S(0), S(-9.80665)),
    const Placement<S>& tool = Placement<S>::identity()) noexcept {
  return make_serial_arm_model(serial_arm_spec_from_dh<N, S>(rows, convention, gravity, tool));
}

/// The DH rows of a DhArm<N> (standard DH, revolute joints, inertia about the centre of mass
/// in frame-i axes).
template <int N, class S>
[[nodiscard]] std::array<DhRow<S>, N> dh_rows_from_dh_arm(const DhArmParams<N, S>& p) noexcept {
  std::array<DhRow<S>, N> rows{};
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const auto& l = p.links[i];
    rows[i].a = l.a;
    rows[i].alpha = l.alpha;
    rows[i].d = l.d;
    rows[i].theta = l.theta_offset;
    rows[i].link = LinkInertia<S>{l.mass, l.com, l.inertia_com};
  }
  return rows;
}

/// The spec that reproduces DhArm<N>(p).
template <int N, class S>
[[nodiscard]] SerialArmSpec<N, S> serial_arm_spec_from_dh_arm(const DhArmParams<N, S>& p) noexcept {
  return serial_arm_spec_from_dh<N, S>(dh_rows_from_dh_arm(p), DhConvention::standard, p.gravity);
}

/// The plant that predicts DhArm<N>(p)'s motion for the minimum-time plan
/// (control/near_min_time.hpp, prediction_plant): the serial arm of
/// serial_arm_spec_from_dh_arm, the same dynamics to 1e-12 with the analytical
/// linearization (SerialArmPlant::linearization) and ABA.
template <int N, class S>
[[nodiscard]] SerialArmPlant<N, S> prediction_plant(const DhArm<N, S>& arm) noexcept {
  return SerialArmPlant<N, S>(SerialArmModel<N, S>(serial_arm_spec_from_dh_arm(arm.params())));
}

/// Standard-DH rows rewritten as modified-DH rows of the same arm: the modified row i takes
/// (a_{i-1}, alpha_{i-1}) of standard row i-1 and keeps (d_i, theta_i); each link inertia
/// moves from the distal frame i to the frame on joint i (by Tx(a_i) Rx(alpha_i)). The last
/// (a_N, alpha_N) becomes the returned tool placement.
template <int N, class S>
[[nodiscard]] std::array<DhRow<S>, N> standard_to_modified_dh(
    const std::array<DhRow<S>, N>& rows, Placement<S>* tool = nullptr) noexcept {
  std::array<DhRow<S>, N> out = rows;
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    out[i].a = i == 0 ? S(0) : rows[i - 1].a;
    out[i].alpha = i == 0 ? S(0) : rows[i - 1].alpha;
    out[i].link = rows[i].link.transformed(detail::dh_tx_rx(rows[i].a, rows[i].alpha));
  }
  if (tool) *tool = detail::dh_tx_rx(rows[N - 1].a, rows[N - 1].alpha);
  return out;
}

}  // namespace rtmanip
