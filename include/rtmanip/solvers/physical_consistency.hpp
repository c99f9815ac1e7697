#pragma once
// Physically consistent parameters behind an identified base set (Wensing, Kim and Slotine,
// "Linear matrix inequalities for physically consistent inertial parameter identification:
// a statistical perspective on the mass distribution", IEEE RA-L 3(1), 2018). Compiled in
// src/solvers/physical_consistency.cpp (it allocates: design time).
//
// A link's ten parameters (m, h = m c, the inertia I about the link's origin; the regressor's
// order, models/serial_arm_regressor.hpp) are those of a real mass distribution rho exactly
// when its pseudo-inertia
//     J = [ Sigma  h ]     Sigma = integral of r r^T rho dV = tr(I) / 2 1 - I,
//         [ h^T    m ]
// is positive semi-definite (definite for a body that fills a volume; semi-definite admits
// point masses, rods, plates and the massless frames the loader accepts). With it the mass
// is >= 0, the principal moments obey the triangle inequalities, and the centre of mass lies
// in the body's extent. The joints' armature, viscous and Coulomb friction must be >= 0.
//
// The base parameters (solvers/base_parameters.hpp) fix only K pi. Standard parameters pi
// behind an estimate beta (standard deviations sigma) are chosen in two steps:
//   1. The least change of the prior pi_0 (the scenario's model) that meets the estimate:
//          pi_1 = pi_0 + S^2 K^T (K S^2 K^T)^-1 (beta - K pi_0),
//      S = diag(s_i), s_i the prior's own size of parameter i, at least 1 % of the largest
//      of its kind and a floor of its kind (below). If every link's J(pi_1) is positive
//      semi-definite (its least eigenvalue >= -1e-12 of its largest) and every joint
//      parameter >= 0, the estimate is consistent as it is: pi_1 is returned and the base
//      parameters do not move (moved = false).
//   2. Otherwise the nearest consistent parameters in the estimate's own metric:
//          minimise  f(pi) = sum_r ((K pi - beta)_r / sigma_r)^2 + mu sum_i ((pi_i - pi_0,i) / s_i)^2
//          subject to  J_j(pi) >= 0 (every link),  armature, viscous, Coulomb >= 0,
//      a convex problem (f is a quadratic, the constraints linear matrix inequalities) solved
//      as Wensing et al. solve it, by an interior point method: Newton's method on
//      f + tau phi with the barrier phi = -sum log det J_j - sum log p_i, from the positive
//      definite part of each J(pi_1) (eigenvalues below 1e-9 of the largest raised to it)
//      and the joint parameters at least 1e-6 of s_i, tau from f / m down by 10 per stage
//      until the duality gap m tau (m = 7 N, the barrier's parameter) is below 1e-10
//      squared standard deviations; each stage is centred to a Newton decrement of 1e-11,
//      with backtracking that stays strictly inside. Newton's system is solved in the
//      coordinates y of a step S U y, U = [Q_1 R^-T, Q_2] from the QR of (W K S)^T = Q R
//      (W = diag(1 / sigma)): there the data's curvature is exactly 2 diag(I, 0), formed so,
//      and the prior's 2 mu U^T U, so that the scales (the weights span twelve orders on a
//      noisy Panda estimate) do not drown the small curvatures in round-off; it is then
//      equilibrated (diagonal scaled to 1) and, where round-off still leaves it indefinite,
//      regularised by delta I (1e-14, up by 10). mu = 1e-6: the prior only decides the
//      directions the data do not see; where the consistent set pulls the null-space part away
//      from the prior, it moves the base parameters by about sqrt(mu) d standard
//      deviations, d the prior's distance in its own units (2e-4 on the perturbed Panda of
//      the tests). The result is strictly inside (positive definite), by a margin of the
//      order of the gap.
//      (NLopt's LD_LBFGS over Cholesky factors of the J_j, the first way tried, stopped at
//      its budget of 3000 evaluations, 2.5 s, on the noisy Panda estimate of the tests
//      (4.072 standard deviations from the estimate; this method: 4.071) and failed with
//      NLOPT_FAILURE after 12 evaluations on the planar arm's negative viscous friction.
//      Newton's system formed in pi, or in y by multiplying out (S U)^T H (S U), was
//      singular to round-off, and its regularised steps crawled: 1000 steps without
//      centring on a run's estimate that the coordinates above centre in 118.)
//      The report says how far the base parameters moved, in standard deviations.
// The floors of the kinds, from the prior's total mass M over N links (m_r = M / N) and its
// radius of gyration l_r = sqrt(sum tr(I_0) / (2 M)): 1e-2 of m_r (mass), m_r l_r (first
// moment), m_r l_r^2 (inertia, armature), m_r l_r^2 / 1 s (viscous), m_r l_r 9.81 m/s^2
// (Coulomb). A standard deviation sigma_r = 0 (noise-free data) is taken as 1e-9 |beta_r|
// (at least 1e-15).
#include <string>

#include <Eigen/Core>

#include "rtmanip/solvers/base_parameters.hpp"

namespace rtmanip::solvers {

/// J of a link's ten parameters (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz).
[[nodiscard]] Eigen::Matrix4d pseudo_inertia(const Eigen::Matrix<double, 10, 1>& link);

/// The ten parameters of a pseudo-inertia (its symmetric part).
[[nodiscard]] Eigen::Matrix<double, 10, 1> link_parameters(const Eigen::Matrix4d& J);

struct ConsistencyOptions {
  double prior_weight = 1e-6;  ///< mu
  int max_iterations = 5000;   ///< Newton steps of step 2, over every stage
};

struct ConsistentParameters {
  Eigen::VectorXd standard;          ///< pi, 13 N, physically consistent
  Eigen::VectorXd base;              ///< K pi
  bool moved = false;                ///< false: step 1 met the estimate (base == estimate)
  double distance_sigma = 0.0;       ///< sqrt(sum ((base - beta)_r / sigma_r)^2)
  double largest_move_sigma = 0.0;   ///< max |base - beta|_r / sigma_r
  Eigen::VectorXd least_eigenvalue;  ///< of each link's J(pi), kg m^2 (>= 0 up to round-off)
  int iterations = 0;                ///< Newton steps of step 2 (0 when not moved)
  /// "consistent as estimated" (step 1), "converged" or "iteration limit" (step 2: the
  /// point is consistent, the gap not closed).
  std::string status;
};

/// The physically consistent standard parameters behind `estimate` (the base parameters of
/// `base`, standard deviations `std_dev`) nearest the prior `prior` (13 N standard
/// parameters of a consistent model): see the header comment. Throws std::invalid_argument
/// on sizes that do not match, SolverError when Newton's system is not positive definite.
[[nodiscard]] ConsistentParameters physically_consistent(const BaseParameterSet& base,
                                                         const Eigen::VectorXd& prior,
                                                         const Eigen::VectorXd& estimate,
                                                         const Eigen::VectorXd& std_dev,
                                                         const ConsistencyOptions& options = {});

}  // namespace rtmanip::solvers
