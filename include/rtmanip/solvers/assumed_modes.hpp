#pragma once
// Assumed mode shapes of the flexible one-link arm (seed paper 000, eqs. 1-6) and the
// modal integrals the header-only model needs, computed off the real-time path.
//
// The mode shape is phi(x) = C1 sin(alpha x) + C2 cos(alpha x) + C3 sinh(alpha x)
// + C4 cosh(alpha x) (eq. 5) with the boundary conditions of a cantilever with an end mass
// Me and rotary inertia Je (eqs. 1-4, linearised, rigid-body terms dropped):
//   phi(0) = 0,  phi'(0) = 0,  EI phi''(l) - Je omega^2 phi'(l) = 0,
//   EI phi'''(l) + Me omega^2 phi(l) = 0,   omega^2 = alpha^4 EI / (rho A).
// Row 4 of eq. (6) is derived from the last condition, phi''' = alpha^3 (-C1 cos + C2 sin
// + C3 cosh + C4 sinh); the printed beta_41..beta_44 have sin and cos swapped (errata).
//
// Numerics: the determinant is evaluated in the bounded basis {sin, cos, e^(-alpha x),
// e^(-alpha (l - x))}, which equals the determinant of eq. (6) (rows 3-4 divided by EI
// alpha^2 and EI alpha^3) times -2 e^(-alpha l) < 0: the same roots, without the
// cancellation of sinh against cosh. Roots are bracketed by a sign-change scan in
// lambda = alpha l and refined with NLopt (rtmanip::solvers::find_root); the integrals
// use composite Gauss-Legendre quadrature.
#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/solvers/root_finding.hpp"

namespace rtmanip::solvers {

struct FlexibleModesOptions {
  int scan_intervals_per_pi = 64;  ///< sign-change scan resolution in lambda = alpha l
  int gauss_points = 16;           ///< Gauss-Legendre points per panel
  int panels = 32;                 ///< quadrature panels on [0, l]
  RootOptions root{};              ///< NLopt stopping criteria (always set)
};

/// The first n modes and their integrals (dynamic sizes; see FlexibleLinkModalData for the
/// meaning and units of each integral).
struct FlexibleModes {
  double length = 0.0;                   ///< l, m
  std::vector<double> alpha;             ///< 1/m, ascending
  Eigen::MatrixXd coefficients;          ///< 4 x n, column i: C1..C4 with C1 = 1
  Eigen::MatrixXd bounded_coefficients;  ///< 4 x n: [C1, C2, D1, D2] of phi = C1 sin + C2 cos
                                         ///< + D1 e^(-alpha x) + D2 e^(-alpha (l - x))
  std::vector<RootResult> roots;         ///< NLopt reports, in lambda = alpha l
  Eigen::MatrixXd mass, stiffness, slope_tension, slope_squared;
  Eigen::VectorXd first_moment, mass_integral, tip_deflection, tip_slope, chord_shortening;
  /// Exact cantilever-with-end-mass natural frequencies alpha_i^2 sqrt(EI / rho A), rad/s.
  [[nodiscard]] std::vector<double> omega(const FlexibleLinkParams<double>& p) const;
};

/// The characteristic function of eq. (6) at alpha (1/m) in the bounded basis (see above).
/// Throws std::invalid_argument for invalid parameters or alpha <= 0.
[[nodiscard]] double characteristic_determinant(const FlexibleLinkParams<double>& p, double alpha);

/// The first n roots alpha_1 < ... < alpha_n (1/m). Throws std::invalid_argument for bad
/// parameters or n < 1, SolverError if NLopt fails or a root is missed.
[[nodiscard]] std::vector<double> characteristic_roots(const FlexibleLinkParams<double>& p, int n,
                                                       const FlexibleModesOptions& options = {});

/// Roots, coefficients (from the null space of eq. 6) and integrals of the first n modes.
[[nodiscard]] FlexibleModes flexible_modes(const FlexibleLinkParams<double>& p, int n,
                                           const FlexibleModesOptions& options = {});

/// d^k phi_i / dx^k at x (k = 0..3), from the bounded form.
[[nodiscard]] double mode_shape(const FlexibleModes& modes, int i, double x, int k = 0);

/// The modal data of the first N modes for the header-only model.
template <int N>
[[nodiscard]] FlexibleLinkModalData<N, double> flexible_link_modal_data(
    const FlexibleLinkParams<double>& p, const FlexibleModesOptions& options = {}) {
  const FlexibleModes m = flexible_modes(p, N, options);
  FlexibleLinkModalData<N, double> d;
  for (int i = 0; i < N; ++i) {
    d.alpha(i) = m.alpha[static_cast<std::size_t>(i)];
    d.coefficients.col(i) = m.coefficients.col(i);
    d.first_moment(i) = m.first_moment(i);
    d.mass_integral(i) = m.mass_integral(i);
    d.tip_deflection(i) = m.tip_deflection(i);
    d.tip_slope(i) = m.tip_slope(i);
    d.chord_shortening(i) = m.chord_shortening(i);
    for (int j = 0; j < N; ++j) {
      d.mass(i, j) = m.mass(i, j);
      d.stiffness(i, j) = m.stiffness(i, j);
      d.slope_tension(i, j) = m.slope_tension(i, j);
      d.slope_squared(i, j) = m.slope_squared(i, j);
    }
  }
  return d;
}

// ---------------------------------------------------------------------------------------
// The paper's data (Table 1 reading and Tables 2-5), for `rtmanip modes --compare-paper`.
//
// Reading of Table 1 (the extraction corrupted several powers of ten): rho, E, I, A and
// the lengths as printed; the end masses are the printed values times 1e5
// (3.21640e-3, 7.30463e-3, 1.03964e-2, 1.34860e-2 kg), anchored on Section 7, which names
// the 3.22e-3 kg end mass of case 1; the hub inertia is read with the same shift of five
// decades (6.50810e-4 kg m^2); the end-mass rotary inertias Je are taken as printed
// (1e-9 kg m^2 range), where they change every frequency by less than 1e-6 relative.
// No value was adjusted to the measured frequencies.

/// Table 1, length case 1..3 (1.0, 0.8, 0.6 m) and end mass case 1..4; shortening as given.
[[nodiscard]] FlexibleLinkParams<double> paper_table1(int length_case, int end_mass_case,
                                                      Shortening shortening = Shortening::paper);

/// One of Tables 2-5: [mode][end mass] frequencies in Hz (NaN where the extraction lost one).
struct PaperFrequencyTable {
  int table;        ///< 2..5
  double length;    ///< m
  bool shortening;  ///< Table 5 includes the shortening effect on mode 1
  double measured[4][4];
  double computed[4][4];
};
[[nodiscard]] const std::array<PaperFrequencyTable, 4>& paper_frequency_tables();

/// The printed alpha / C table (L = 1 m, end mass 1): alpha_1..3 and C1..C4 per mode.
struct PaperModeTable {
  double alpha[3];
  double c[4][3];
};
[[nodiscard]] const PaperModeTable& paper_mode_table();

}  // namespace rtmanip::solvers
