// Mode shapes and modal integrals of the flexible one-link arm (seed paper 000, eqs. 1-6).
#include "rtmanip/solvers/assumed_modes.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace rtmanip::solvers {
namespace {

constexpr double kPi = std::numbers::pi;

void check_params(const FlexibleLinkParams<double>& p) {
  const Validation c = p.validate();
  if (!c.ok) throw std::invalid_argument(c.message);
}

/// Non-dimensional end-mass ratios: mu = Me / (rho A l), j = Je / (rho A l^3).
struct Ratios {
  double mu;
  double j;
};
Ratios ratios(const FlexibleLinkParams<double>& p) {
  const double ra = p.mass_per_length(), l = p.length;
  return {p.end_mass / (ra * l), p.end_inertia / (ra * l * l * l)};
}

/// The boundary-condition matrix of eq. (6) in the bounded basis {sin, cos, e^(-alpha x),
/// e^(-alpha (l - x))} at lambda = alpha l. Rows: phi(0), phi'(0)/alpha,
/// [phi''/alpha^2 - lambda^3 j phi'/alpha](l)        (boundary condition 3),
/// [phi'''/alpha^3 + lambda mu phi](l)               (boundary condition 4, errata row 4).
Eigen::Matrix4d boundary_matrix(double lambda, Ratios r) {
  const double s = std::sin(lambda), c = std::cos(lambda), e = std::exp(-lambda);
  const double l3j = lambda * lambda * lambda * r.j, lm = lambda * r.mu;
  Eigen::Matrix4d b;
  b << 0.0, 1.0, 1.0, e,                                       // eq. (1)
      1.0, 0.0, -1.0, e,                                       // eq. (2)
      -s - l3j * c, -c + l3j * s, e * (1.0 + l3j), 1.0 - l3j,  // eq. (3)
      -c + lm * s, s + lm * c, e * (lm - 1.0), 1.0 + lm;       // eq. (4), corrected row
  return b;
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n, Golub-Welsch not needed).
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(static_cast<std::size_t>(n), 0.0);
  w.assign(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1) p0 = 1.0;
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[static_cast<std::size_t>(i)] = z;
    w[static_cast<std::size_t>(i)] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

/// k-th derivative of phi at x from the bounded coefficients [C1, C2, D1, D2].
double shape(const Eigen::Vector4d& b, double alpha, double l, double x, int k) {
  const double ax = alpha * x, ak = std::pow(alpha, k), shift = k * kPi / 2.0;
  return ak * (b(0) * std::sin(ax + shift) + b(1) * std::cos(ax + shift) +
               b(2) * ((k % 2) ? -1.0 : 1.0) * std::exp(-ax) + b(3) * std::exp(-alpha * (l - x)));
}

}  // namespace

std::vector<double> FlexibleModes::omega(const FlexibleLinkParams<double>& p) const {
  std::vector<double> w;
  const double c = std::sqrt(p.flexural_rigidity() / p.mass_per_length());
  for (double a : alpha) w.push_back(a * a * c);
  return w;
}

double characteristic_determinant(const FlexibleLinkParams<double>& p, double alpha) {
  check_params(p);
  if (!(std::isfinite(alpha) && alpha > 0.0)) {
    throw std::invalid_argument("characteristic_determinant: alpha must be finite and > 0");
  }
  return boundary_matrix(alpha * p.length, ratios(p)).determinant();
}

std::vector<double> characteristic_roots(const FlexibleLinkParams<double>& p, int n,
                                         const FlexibleModesOptions& options) {
  return flexible_modes(p, n, options).alpha;
}

FlexibleModes flexible_modes(const FlexibleLinkParams<double>& p, int n,
                             const FlexibleModesOptions& options) {
  check_params(p);
  if (n < 1) throw std::invalid_argument("flexible_modes: the number of modes must be >= 1");
  if (options.scan_intervals_per_pi < 4 || options.gauss_points < 2 || options.panels < 1) {
    throw std::invalid_argument(
        "flexible_modes: need scan_intervals_per_pi >= 4, gauss_points >= 2, panels >= 1");
  }
  const Ratios r = ratios(p);
  const double l = p.length;
  const auto f = [r](double lambda) { return boundary_matrix(lambda, r).determinant(); };

  // Bracket the first n roots by a sign-change scan of lambda over (0, (n + k) pi]. The
  // k-th root lies below k pi (it tends to (k - 1/2) pi), so (n + 1) pi holds n roots; the
  // window grows if it does not.
  const double lo = 1e-3;
  std::vector<std::pair<double, double>> brackets;
  for (int extra = 1; extra <= 8; ++extra) {
    const double hi = (n + extra) * kPi;
    brackets = bracket_sign_changes(f, lo, hi, options.scan_intervals_per_pi * (n + extra));
    if (static_cast<int>(brackets.size()) >= n) break;
  }
  if (static_cast<int>(brackets.size()) < n) {
    std::ostringstream s;
    s << "found " << brackets.size() << " sign changes of the determinant, need " << n;
    throw SolverError("NLopt", "flexible_modes", s.str());
  }

  FlexibleModes m;
  m.length = l;
  m.coefficients.resize(4, n);
  m.bounded_coefficients.resize(4, n);
  for (int i = 0; i < n; ++i) {
    const auto& br = brackets[static_cast<std::size_t>(i)];
    RootResult rr = find_root(f, br.first, br.second, options.root,
                              "root " + std::to_string(i + 1) + " of eq. (6)");
    const double lambda = rr.x;
    m.roots.push_back(rr);
    m.alpha.push_back(lambda / l);

    // Null space of eq. (6): the right singular vector of the smallest singular value.
    const Eigen::JacobiSVD<Eigen::Matrix4d> svd(boundary_matrix(lambda, r), Eigen::ComputeFullV);
    Eigen::Vector4d b = svd.matrixV().col(3);
    if (!(std::abs(b(0)) > 1e-12 * b.cwiseAbs().maxCoeff())) {
      throw SolverError("NLopt", "flexible_modes",
                        "mode " + std::to_string(i + 1) + " has C1 = 0; cannot normalise");
    }
    b /= b(0);  // the paper's normalisation C1 = 1
    m.bounded_coefficients.col(i) = b;
    const double e = std::exp(-lambda);
    // C3 sinh + C4 cosh = D1 e^(-alpha x) + D2 e^(-alpha l) e^(alpha x)
    m.coefficients.col(i) << b(0), b(1), b(3) * e - b(2), b(2) + b(3) * e;
  }

  // Integrals by composite Gauss-Legendre quadrature.
  const double ra = p.mass_per_length(), ei = p.flexural_rigidity();
  m.mass = Eigen::MatrixXd::Zero(n, n);
  m.stiffness = Eigen::MatrixXd::Zero(n, n);
  m.slope_tension = Eigen::MatrixXd::Zero(n, n);
  m.slope_squared = Eigen::MatrixXd::Zero(n, n);
  m.first_moment = Eigen::VectorXd::Zero(n);
  m.mass_integral = Eigen::VectorXd::Zero(n);
  m.chord_shortening = Eigen::VectorXd::Zero(n);
  m.tip_deflection.resize(n);
  m.tip_slope.resize(n);
  std::vector<double> gx, gw;
  gauss_legendre(options.gauss_points, gx, gw);
  Eigen::VectorXd ph(n), d1(n), d2(n);
  const double hp = l / options.panels;
  for (int k = 0; k < options.panels; ++k) {
    for (std::size_t q = 0; q < gx.size(); ++q) {
      const double x = hp * (k + 0.5 * (gx[q] + 1.0));
      const double w = 0.5 * hp * gw[q];
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector4d b = m.bounded_coefficients.col(i);
        ph(i) = shape(b, m.alpha[static_cast<std::size_t>(i)], l, x, 0);
        d1(i) = shape(b, m.alpha[static_cast<std::size_t>(i)], l, x, 1);
        d2(i) = shape(b, m.alpha[static_cast<std::size_t>(i)], l, x, 2);
      }
      m.mass += (w * ra) * ph * ph.transpose();
      m.stiffness += (w * ei) * d2 * d2.transpose();
      m.slope_tension += (w * ra * (l - x)) * d1 * d1.transpose();
      m.slope_squared += w * d1 * d1.transpose();
      m.first_moment += (w * ra * x) * ph;
      m.mass_integral += (w * ra) * ph;
      m.chord_shortening += (w * ra / x) * ph.cwiseProduct(ph);
    }
  }
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector4d b = m.bounded_coefficients.col(i);
    m.tip_deflection(i) = shape(b, m.alpha[static_cast<std::size_t>(i)], l, l, 0);
    m.tip_slope(i) = shape(b, m.alpha[static_cast<std::size_t>(i)], l, l, 1);
  }
  return m;
}

double mode_shape(const FlexibleModes& modes, int i, double x, int k) {
  if (i < 0 || i >= static_cast<int>(modes.alpha.size()) || k < 0 || k > 3) {
    throw std::invalid_argument("mode_shape: mode index or derivative order out of range");
  }
  return shape(modes.bounded_coefficients.col(i), modes.alpha[static_cast<std::size_t>(i)],
               modes.length, x, k);
}

// ---------------------------------------------------------------------------------------
// The paper's data.

FlexibleLinkParams<double> paper_table1(int length_case, int end_mass_case, Shortening shortening) {
  static constexpr double kLength[3] = {1.0, 0.8, 0.6};
  // Printed 3.21640e-8 ... 1.34860e-7 kg, read x 1e5 (Section 7: 3.22e-3 kg for case 1).
  static constexpr double kEndMass[4] = {3.21640e-3, 7.30463e-3, 1.03964e-2, 1.34860e-2};
  // As printed, kg m^2.
  static constexpr double kEndInertia[4] = {2.80346e-9, 1.07275e-9, 2.03970e-9, 3.46092e-9};
  if (length_case < 1 || length_case > 3 || end_mass_case < 1 || end_mass_case > 4) {
    throw std::invalid_argument("paper_table1: length case 1..3, end mass case 1..4");
  }
  FlexibleLinkParams<double> p;
  p.rho = 7.90000e3;
  p.E = 1.93000e11;
  p.I = 6.61330e-12;
  p.A = 0.37230e-4;
  p.length = kLength[length_case - 1];
  p.hub_inertia = 6.50810e-4;  // printed 6.50810e-9, read x 1e5 like the end masses
  p.end_mass = kEndMass[end_mass_case - 1];
  p.end_inertia = kEndInertia[end_mass_case - 1];
  p.g = 9.81;
  p.shortening = shortening;
  return p;
}

const std::array<PaperFrequencyTable, 4>& paper_frequency_tables() {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  static const std::array<PaperFrequencyTable, 4> tables{{
      {2,
       0.6,
       false,
       {{2.88, 2.30, 2.08, 1.91},
        {19.08, 17.25, 16.75, 16.25},
        {56.25, 52.50, 51.75, 50.75},
        {112.50, 103.75, 101.25, 98.25}},
       {{2.78, 2.22, 1.96, 1.78},
        {19.26, 17.93, 17.45, 17.11},
        {56.46, 54.12, 52.99, 51.81},
        {113.56, 109.24, 105.90, 101.42}}},
      {3,
       0.8,
       false,
       {{1.75, 1.48, 1.35, 1.25},
        {10.88, 9.85, 9.55, 9.38},
        {32.10, 30.25, 29.83, 29.48},
        {64.00, 60.75, 60.05, 59.20}},
       {{1.60, 1.32, 1.19, 1.08},
        {10.76, 10.00, 9.72, 9.53},
        {31.20, 29.93, 29.44, 29.04},
        {62.53, 60.67, 59.69, 58.60}}},
      {4,
       1.0,
       false,
       {{1.23, 1.08, 1.00, 0.94},
        {7.00, 6.48, 6.28, 6.16},
        {20.50, 19.44, 19.19, 19.00},
        {40.75, 39.10, 38.75, 38.38}},
       {{1.05, 0.88, 0.80, 0.74},
        {6.89, 6.40, 6.21, 6.08},
        {19.82, 18.99, 18.69, 18.47},
        {39.57, 38.44, 37.96, 37.53}}},
      // Table 5: the extraction lost the 2nd-mode row of end mass 4 (NaN).
      {5,
       1.0,
       true,
       {{1.23, 1.08, 1.00, 0.94},
        {7.00, 6.48, 6.28, nan},
        {20.50, 19.44, 19.19, 19.00},
        {40.75, 39.10, 38.75, 38.38}},
       {{1.19, 1.04, 0.96, 0.90},
        {6.89, 6.40, 6.21, nan},
        {19.82, 18.99, 18.69, 18.47},
        {39.57, 38.44, 37.96, 37.53}}},
  }};
  return tables;
}

const PaperModeTable& paper_mode_table() {
  static const PaperModeTable t{{1.77699, 4.55709, 7.73112},
                                {{1.00000, 1.00000, 1.00000},
                                 {-1.34844, -0.98409, -1.00059},
                                 {-1.00000, -1.00000, -1.00000},
                                 {1.34844, 0.98409, 1.00059}}};
  return t;
}

}  // namespace rtmanip::solvers
