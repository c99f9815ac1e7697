#pragma once
// The base parameters of a serial arm: the combinations of its standard parameters (the
// columns of joint_torque_regressor, models/serial_arm_regressor.hpp) that the joint torques
// determine, found numerically (Gautier, "Numerical calculation of the base inertial
// parameters of robots", J. Robotic Systems 8(4), 1991). Compiled in
// src/solvers/base_parameters.cpp (it allocates: design time).
//
// The regressor is stacked at random states W = [Y(q_k, q'_k, q''_k)], k = 1..samples, and
// factorised by QR with column pivoting (Eigen's ColPivHouseholderQR); its rank r is the
// number of pivots above `tolerance` times the largest. The r pivoted columns, in the
// standard order, are the base columns; every other column of W is a combination of them,
// W_d = W_b beta (a least-squares solve, exact up to round-off where W_d lies in their span,
// beta = 0 for a column that is zero at every state, and an entry below 1e-10, a round-off
// of a zero, set to 0). The base parameters are then
//     pi_b = K pi,   K = [I beta] (in the standard columns' order),
// and Y pi = Y_b pi_b at every state. A state is q within the joint limits (+-pi where a
// joint has none), q' and q'' uniform in +-velocity_range and +-acceleration_range.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rtmanip/models/serial_arm_regressor.hpp"

namespace rtmanip::solvers {

struct BaseParameterOptions {
  int samples = 100;                ///< states stacked
  unsigned seed = 1;                ///< of the states' random draw
  double tolerance = 1e-9;          ///< a pivot below tolerance x the largest is zero
  double velocity_range = 2.0;      ///< |q'_i| (rad/s, m/s)
  double acceleration_range = 5.0;  ///< |q''_i| (rad/s^2, m/s^2)
};

struct BaseParameterSet {
  int rank = 0;
  std::vector<int> columns;  ///< the base columns (standard column indices), ascending
  Eigen::MatrixXd map;       ///< K, rank x columns of the regressor: pi_b = K pi
  /// The largest pivot over the smallest kept one: how well the stacked states excite the
  /// base set (the condition of the base regressor, up to the QR's pivoting).
  double pivot_ratio = 0.0;
};

/// The base set of a stacked regressor (rows: states x joints, columns: the standard
/// parameters): see the header comment.
[[nodiscard]] BaseParameterSet base_parameters_of(const Eigen::MatrixXd& stacked,
                                                  double tolerance = 1e-9);

/// The base set of the arm's regressor at options.samples random states. Instantiated for
/// N = 1 to 8.
template <int N>
[[nodiscard]] BaseParameterSet base_parameters(const SerialArmModel<N, double>& model,
                                               const BaseParameterOptions& options = {});

/// The standard parameters' names in the regressor's columns: "m_1", "m c_x_1", ...,
/// "I_zz_N", then "armature_i", "viscous_i", "coulomb_i" (joints numbered from 1).
[[nodiscard]] std::vector<std::string> standard_parameter_names(int joints);

}  // namespace rtmanip::solvers
