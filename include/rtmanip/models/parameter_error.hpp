#pragma once
// The parameter groups of an estimated arm model (seed 001, section IV): a controller's
// estimate has every parameter of a group scaled by (1 + sign * delta). Shared by the seed
// 001 closed form (models/armature_arm.hpp) and the general drive layer
// (models/serial_arm_drive.hpp).

namespace rtmanip {

/// Signs of the relative parameter errors of an estimated model, one per parameter group
/// (+1: the estimate is (1 + delta) times the true value, -1: (1 - delta), 0: exact).
struct ParameterErrorSigns {
  int masses = 1;           ///< link masses (and inertia tensors) and the payload
  int lengths = 1;          ///< link lengths (placements, centres of mass)
  int resistance = 1;       ///< R
  int inductance = 1;       ///< L
  int back_emf = 1;         ///< K_e
  int torque_constant = 1;  ///< K_T
  int rotor_inertia = 1;    ///< J_rotor
};

}  // namespace rtmanip
