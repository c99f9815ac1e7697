#pragma once
// The seed papers' arms as serial-arm models:
//   seed001_arm_spec / seed001_drives / seed001_arm   the 3-DOF point-mass arm of seed 001
//       (models/armature_arm.hpp): waist about the vertical axis (q1), shoulder on the
//       waist axis about a horizontal axis with q2 the elevation of link 2, elbow q3
//       relative to link 2; point masses m2 at the elbow and m3 + payload at the tip;
//       massless links; joint damping B as viscous friction; rotors N^2 J through the
//       drives. DrivenSerialArm<3> built from it (seed001_plant) reproduces ArmatureArm and
//       the feedback-linearising law (tests/serial_arm/test_drive.cpp); it is the model the
//       command line and the seed 001 tests run on, ArmatureArm their closed-form oracle.
//   The seed 003 arm: serial_arm_spec_from_dh_arm(paper_three_link_params()) in
//       serial_arm_dh.hpp.
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_drive.hpp"

namespace rtmanip {

template <class S>
[[nodiscard]] SerialArmSpec<3, S> seed001_arm_spec(const ArmatureArmParams<S>& p) noexcept {
  SerialArmSpec<3, S> s;
  // Joint 1: waist, about the base z (vertical) axis, massless link.
  s.joints[0].placement = Placement<S>::identity();
  // Joint 2: shoulder, on the waist axis; its frame is link 1's turned by +90 deg about x,
  // so its z axis is horizontal (-y of link 1) and its y axis vertical: rotating link 2's
  // x axis by q2 about z lifts it by the elevation q2.
  s.joints[1].placement.R << S(1), S(0), S(0), S(0), S(0), S(-1), S(0), S(1), S(0);
  s.joints[1].link.mass = p.mass2;  // point mass at the elbow
  s.joints[1].link.com = Vector<S, 3>(p.link2_length, S(0), S(0));
  // Joint 3: elbow at the end of link 2, parallel to the shoulder axis.
  s.joints[2].placement.p = Vector<S, 3>(p.link2_length, S(0), S(0));
  s.joints[2].link.mass = p.mass3 + p.payload;  // point mass at the tip
  s.joints[2].link.com = Vector<S, 3>(p.link3_length, S(0), S(0));
  for (int i = 0; i < 3; ++i)
    s.joints[static_cast<std::size_t>(i)].friction.viscous = p.joint_damping(i);
  s.tip.p = Vector<S, 3>(p.link3_length, S(0), S(0));
  s.gravity = Vector<S, 3>(S(0), S(0), -p.gravity);
  return s;
}

template <class S>
[[nodiscard]] SerialArmDrives<3, S> seed001_drives(const ArmatureArmParams<S>& p) noexcept {
  SerialArmDrives<3, S> d;
  d.resistance = p.resistance;
  d.inductance = p.inductance;
  d.back_emf = p.back_emf;
  d.torque_constant = p.torque_constant;
  d.gear_ratio = p.gear_ratio;
  d.rotor_inertia = p.rotor_inertia;
  return d;
}

/// The seed 001 arm and drives as a DrivenSerialArmDynamics<3> (ArmatureArmParams::valid()
/// and K_T > 0 assumed, as for ArmatureArm).
template <class S>
[[nodiscard]] DrivenSerialArmDynamics<3, S> seed001_arm(const ArmatureArmParams<S>& p) noexcept {
  return DrivenSerialArmDynamics<3, S>(SerialArmModel<3, S>(seed001_arm_spec(p)),
                                       seed001_drives(p));
}

/// The seed 001 plant, state [q, q', i], armature voltages in: the model the `armature_arm`
/// command-line entry and the seed 001 tests run on.
template <class S>
[[nodiscard]] DrivenSerialArm<3, S> seed001_plant(const ArmatureArmParams<S>& p) noexcept {
  return DrivenSerialArm<3, S>(seed001_arm(p));
}

}  // namespace rtmanip
