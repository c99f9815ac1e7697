#pragma once
// Excitation trajectories for identification: a finite Fourier series per joint (the
// fourier reference shape, core/reference.hpp; Swevers, Ganseman, Tukel, De Schutter and
// Van Brussel, IEEE T-RA 13(5), 1997) whose coefficients minimise the condition number of
// the base regressor stacked along it, within the joints' position, velocity and
// acceleration limits, starting and ending at rest. Compiled in src/solvers/excitation.cpp
// (NLopt through solvers/optimize.hpp; design time).
//
// The series of joint i, with wf = 2 pi base_frequency_hz and l = 1..L harmonics,
//     q_i(s)  = from_i + sum_l a_il / (wf l) sin(wf l s) - b_il / (wf l) (cos(wf l s) - 1)
//     q_i'(s) = sum_l a_il cos(wf l s) + b_il sin(wf l s)
// is periodic; it is at rest at s = 0 (and so at the end of every period) when
//     sum_l a_il = 0,   sum_l l b_il = 0,
// which fix the first harmonic's a_i1 and b_i1 from the others: the free variables are
// a_il, b_il for l = 2..L, 2 N (L - 1) of them.
//
// The objective is log10 of the condition number of the base regressor (the base set of
// solvers/base_parameters.hpp) stacked at `samples` instants of one period (the singular
// values of its QR's R). The constraints, per joint, at `limit_samples` instants of one
// period: q within [lower + margin, upper - margin] (a joint without limits: from +-
// position_range), |q'| <= velocity_limit and |q''| <= acceleration_limit, each tightened by
// (pi L / limit_samples)^2 / 2 of itself, more than a harmonic of order L can exceed its
// largest sample between two instants, so the limits hold at every instant. LN_COBYLA
// runs from the best conditioned of `starts` random feasible points (coefficients of the
// given seed, each joint's scaled to 70 % of its tightest limit): the local search alone
// ends near where it starts; the result is the best feasible point it evaluated.
#include <string>

#include <Eigen/Core>

#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/solvers/base_parameters.hpp"

namespace rtmanip::solvers {

struct ExcitationOptions {
  double base_frequency_hz = 0.1;  ///< wf / 2 pi: one period lasts 1 / base_frequency_hz
  int harmonics = 5;               ///< L (>= 2)
  int samples = 200;               ///< instants per period of the condition number
  int limit_samples = 4000;        ///< instants per period of the limits
  double position_margin = 0.05;   ///< rad or m inside each joint's limits
  double position_range = 1.0;     ///< rad or m each way from `from`, for a joint without limits
  Eigen::VectorXd velocity_limit;  ///< per joint (> 0; empty: the model's, which must be finite)
  Eigen::VectorXd acceleration_limit;  ///< per joint (> 0)
  int starts = 50;                     ///< random feasible starts compared
  int max_evaluations = 2000;          ///< of COBYLA
  unsigned seed = 1;                   ///< of the start's coefficients
  BaseParameterOptions base;
};

struct ExcitationDesign {
  Eigen::VectorXd from;  ///< the start (and end) pose
  Eigen::MatrixXd a, b;  ///< joints x harmonics, rate units (rad/s, m/s)
  double base_frequency_hz = 0.0;
  double condition = 0.0;          ///< of the design
  double initial_condition = 0.0;  ///< of the best random start
  int evaluations = 0;
  std::string status;  ///< NLopt's result
  /// Per joint: the extremes over the period (limit_samples instants).
  Eigen::VectorXd position_min, position_max, velocity_peak, acceleration_peak;
  /// The limits the design was held to (before the tightening above).
  Eigen::VectorXd lower, upper, velocity_limit, acceleration_limit;
};

/// The excitation from `from` (see the header comment). Throws std::invalid_argument
/// naming the option for bad options (from outside its limits, a non-positive limit, a
/// joint without a velocity limit), SolverError ("NLopt", "excitation", ...) when no
/// evaluated point met the limits. Instantiated for N = 1 to 8.
template <int N>
[[nodiscard]] ExcitationDesign design_excitation(const SerialArmModel<N, double>& model,
                                                 const Eigen::VectorXd& from,
                                                 const ExcitationOptions& options);

/// The condition number of the base regressor stacked along the series (a, b from `from`,
/// joints x harmonics) at `samples` instants of one period: the objective above, for any
/// coefficients (the tests' random trajectories).
template <int N>
[[nodiscard]] double excitation_condition(const SerialArmModel<N, double>& model,
                                          const BaseParameterSet& base, const Eigen::VectorXd& from,
                                          const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                          double base_frequency_hz, int samples);

}  // namespace rtmanip::solvers
