// Mode shapes of the flexible link (seed 000, eqs. 1-6): roots, coefficients, integrals.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>

#include "rtmanip/solvers/assumed_modes.hpp"

namespace {

using rtmanip::FlexibleLinkParams;
using rtmanip::solvers::flexible_modes;
using rtmanip::solvers::FlexibleModes;
constexpr double kPi = std::numbers::pi;

FlexibleLinkParams<double> bare_link(double length) {
  FlexibleLinkParams<double> p;  // Table 1 steel strip, no end mass
  p.length = length;
  p.end_mass = 0.0;
  p.end_inertia = 0.0;
  return p;
}

// Classical frequency equation of a clamped beam with an end mass and rotary inertia,
// derived here independently: with phi = C1 sin + C2 cos + C3 sinh + C4 cosh, the clamped
// end gives C3 = -C1, C4 = -C2. The tip conditions EI phi'' = Je w^2 phi' and
// EI phi''' = -Me w^2 phi with w^2 = alpha^4 EI / (rho A), divided by EI alpha^2 and
// EI alpha^3, leave a 2x2 system whose determinant, with S+- = sin +- sinh and
// C+- = cos +- cosh, is
//   -(S+ S- + C+^2) - lm (S+ C- - C+ S-) - l3j (C- S- - S+ C+) - l4mj (C-^2 + S+ S-)
// and simplifies (sin^2 + cos^2 = cosh^2 - sinh^2 = 1) to -2 times
//   1 + cos cosh + lm (cos sinh - sin cosh) - l3j (cos sinh + sin cosh) + l4mj (1 - cos cosh)
// with lm = lambda mu, l3j = lambda^3 j, l4mj = lambda^4 mu j, mu = Me/(rho A l),
// j = Je/(rho A l^3). Divided by cosh(lambda) to keep it bounded.
double tip_mass_frequency_equation(double lam, double mu, double j) {
  const double s = std::sin(lam), c = std::cos(lam), ch = std::cosh(lam), sh = std::sinh(lam);
  const double v = 1.0 + c * ch + lam * mu * (c * sh - s * ch) -
                   lam * lam * lam * j * (c * sh + s * ch) +
                   lam * lam * lam * lam * mu * j * (1.0 - c * ch);
  return v / ch;
}

// Plain bisection on the closed form (independent of NLopt and of the implementation).
double bisect(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm < 0) == (fa < 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

std::vector<double> closed_form_roots(double mu, double j, int n) {
  std::vector<double> roots;
  const auto f = [&](double x) { return tip_mass_frequency_equation(x, mu, j); };
  const double h = kPi / 400.0;
  for (double a = 1e-3; static_cast<int>(roots.size()) < n; a += h) {
    if ((f(a) < 0) != (f(a + h) < 0)) roots.push_back(bisect(f, a, a + h));
  }
  return roots;
}

TEST(FlexibleModes, CantileverRootsWithoutEndMass) {
  // Tabulated cantilever eigenvalues alpha l (Blevins); the issue asks for 1e-6.
  const double expected[4] = {1.875104, 4.694091, 7.854757, 10.995541};
  for (double len : {0.6, 1.0, 1.7}) {
    const FlexibleModes m = flexible_modes(bare_link(len), 4);
    ASSERT_EQ(m.alpha.size(), 4u);
    for (int k = 0; k < 4; ++k) {
      // The tabulated values are rounded to 6 decimals: tolerance 1e-6 (plus rounding 5e-7).
      EXPECT_NEAR(m.alpha[static_cast<std::size_t>(k)] * len, expected[k], 1.0e-6)
          << "mode " << k + 1 << ", L = " << len;
    }
  }
}

TEST(FlexibleModes, CantileverCoefficientsNormalisedAsThePaper) {
  // Cantilever: C1 = 1, C3 = -1, C4 = -C2 with C2 = -(sin + sinh)/(cos + cosh) at the root.
  const FlexibleModes m = flexible_modes(bare_link(1.0), 4);
  for (int k = 0; k < 4; ++k) {
    const double lam = m.alpha[static_cast<std::size_t>(k)];
    const double c2 = -(std::sin(lam) + std::sinh(lam)) / (std::cos(lam) + std::cosh(lam));
    EXPECT_DOUBLE_EQ(m.coefficients(0, k), 1.0);
    EXPECT_NEAR(m.coefficients(1, k), c2, 1e-9);
    EXPECT_NEAR(m.coefficients(2, k), -1.0, 1e-9);
    EXPECT_NEAR(m.coefficients(3, k), -c2, 1e-9);
  }
}

TEST(FlexibleModes, TipMassRootsSatisfyTheClosedForm) {
  struct Case {
    double length, end_mass, end_inertia;
  };
  // Small, Table-1-like and heavy end masses, with and without a large rotary inertia.
  const Case cases[] = {{1.0, 3.2164e-3, 2.80346e-9},
                        {0.6, 1.3486e-2, 3.46092e-9},
                        {1.0, 0.3, 0.0},
                        {0.8, 0.05, 1e-3},
                        {1.0, 0.0, 5e-3},
                        {1.0, 2.0, 0.02}};
  for (const Case& c : cases) {
    FlexibleLinkParams<double> p = bare_link(c.length);
    p.end_mass = c.end_mass;
    p.end_inertia = c.end_inertia;
    const double ra = p.mass_per_length();
    const double mu = c.end_mass / (ra * c.length);
    const double j = c.end_inertia / (ra * c.length * c.length * c.length);
    const FlexibleModes m = flexible_modes(p, 5);
    const std::vector<double> ref = closed_form_roots(mu, j, 5);
    for (int k = 0; k < 5; ++k) {
      // Both are converged to ~1e-13; 1e-9 in lambda leaves room for the bisection.
      EXPECT_NEAR(m.alpha[static_cast<std::size_t>(k)] * c.length, ref[static_cast<std::size_t>(k)],
                  1e-9)
          << "mode " << k + 1 << " Me = " << c.end_mass << " Je = " << c.end_inertia;
    }
  }
}

TEST(FlexibleModes, EndMassLowersEveryRoot) {
  FlexibleLinkParams<double> p = bare_link(1.0);
  const FlexibleModes bare = flexible_modes(p, 4);
  p.end_mass = 0.01;
  const FlexibleModes loaded = flexible_modes(p, 4);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_LT(loaded.alpha[k], bare.alpha[k]);
}

TEST(FlexibleModes, RootCountMatchesAsymptotics) {
  // 20 roots found in order, none missed or repeated: the roots interlace with k pi
  // (exactly one in ((k-1) pi, k pi)) and follow the known asymptotes:
  //   bare cantilever:       1 + cos cosh = 0  ->  lambda_k - (k - 1/2) pi ~ e^-lambda
  //   heavy end mass (lambda mu >> 1): the mass acts as a pin at high frequency,
  //                          tan = tanh      ->  lambda_k -> (k - 1 + 1/4) pi.
  for (double me : {0.0, 1.3486e-2, 0.5}) {
    FlexibleLinkParams<double> p = bare_link(1.0);
    p.end_mass = me;
    p.end_inertia = me > 0 ? 3.46092e-9 : 0.0;
    const FlexibleModes m = flexible_modes(p, 20);
    ASSERT_EQ(m.alpha.size(), 20u);
    for (int k = 1; k <= 20; ++k) {
      const double lam = m.alpha[static_cast<std::size_t>(k - 1)];
      EXPECT_GT(lam, (k - 1) * kPi) << "k = " << k << " Me = " << me;
      EXPECT_LT(lam, k * kPi) << "k = " << k << " Me = " << me;
      if (me == 0.0 && k >= 3) {
        // cos(lambda) = -1/cosh(lambda) gives |gap| ~ 2 e^-lambda; bound 2.5 e^-lambda.
        const double asym = (k - 0.5) * kPi;
        EXPECT_NEAR(lam, asym, 2.5 * std::exp(-asym) + 1e-12) << "k = " << k;
      }
      if (me == 0.5 && k >= 8) {
        // lambda mu >= 13 here; the remaining gap decays like 1/(lambda mu): 0.02 rad.
        EXPECT_NEAR(lam, (k - 0.75) * kPi, 0.02) << "k = " << k;
      }
    }
  }
}

TEST(FlexibleModes, DeterminantVanishesAtRoots) {
  FlexibleLinkParams<double> p = bare_link(1.0);
  p.end_mass = 3.2164e-3;
  p.end_inertia = 2.80346e-9;
  const FlexibleModes m = flexible_modes(p, 4);
  for (std::size_t k = 0; k < 4; ++k) {
    const double a = m.alpha[k];
    const double d0 = rtmanip::solvers::characteristic_determinant(p, a);
    const double dl = rtmanip::solvers::characteristic_determinant(p, a * (1 - 1e-3));
    const double dr = rtmanip::solvers::characteristic_determinant(p, a * (1 + 1e-3));
    EXPECT_LT(std::abs(d0), 1e-9 * std::max(std::abs(dl), std::abs(dr)));
    EXPECT_LT(dl * dr, 0.0);  // a sign change, not a tangency
  }
}

TEST(FlexibleModes, ShapesSatisfyTheBoundaryConditions) {
  FlexibleLinkParams<double> p = bare_link(0.8);
  p.end_mass = 0.05;
  p.end_inertia = 1e-3;
  const FlexibleModes m = flexible_modes(p, 4);
  const double l = p.length, ei = p.flexural_rigidity(), ra = p.mass_per_length();
  for (int k = 0; k < 4; ++k) {
    using rtmanip::solvers::mode_shape;
    const double a = m.alpha[static_cast<std::size_t>(k)];
    const double w2 = a * a * a * a * ei / ra;
    const double scale = std::abs(mode_shape(m, k, l, 0)) + 1.0;
    EXPECT_NEAR(mode_shape(m, k, 0.0, 0), 0.0, 1e-12 * scale);      // eq. (1)
    EXPECT_NEAR(mode_shape(m, k, 0.0, 1), 0.0, 1e-12 * scale * a);  // eq. (2)
    const double bc3 = ei * mode_shape(m, k, l, 2) - p.end_inertia * w2 * mode_shape(m, k, l, 1);
    const double bc4 = ei * mode_shape(m, k, l, 3) + p.end_mass * w2 * mode_shape(m, k, l, 0);
    EXPECT_NEAR(bc3, 0.0, 1e-8 * ei * a * a * scale);      // eq. (3)
    EXPECT_NEAR(bc4, 0.0, 1e-8 * ei * a * a * a * scale);  // eq. (4)
  }
}

TEST(FlexibleModes, IntegralsShowOrthogonalityAndRayleighQuotient) {
  // The comparison functions are the exact eigenfunctions of the clamped beam with the end
  // mass, so they are orthogonal in the mass inner product that includes Me and Je, and
  // int EI phi_i'' phi_j'' = omega_i^2 m_ii delta_ij. Tolerances 1e-9 relative: the
  // quadrature (32 panels x 16 points) is exact to rounding for these smooth integrands.
  FlexibleLinkParams<double> p = bare_link(1.0);
  p.end_mass = 1.3486e-2;
  p.end_inertia = 1e-4;
  const FlexibleModes m = flexible_modes(p, 6);
  const Eigen::MatrixXd mass = m.mass +
                               p.end_mass * m.tip_deflection * m.tip_deflection.transpose() +
                               p.end_inertia * m.tip_slope * m.tip_slope.transpose();
  const std::vector<double> w = m.omega(p);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const double sm = std::sqrt(mass(i, i) * mass(j, j));
      if (i != j) {
        EXPECT_NEAR(mass(i, j) / sm, 0.0, 1e-9) << i << "," << j;
        EXPECT_NEAR(m.stiffness(i, j) / (sm * w[static_cast<std::size_t>(std::max(i, j))] *
                                         w[static_cast<std::size_t>(std::max(i, j))]),
                    0.0, 1e-9);
      } else {
        const double w2 = w[static_cast<std::size_t>(i)] * w[static_cast<std::size_t>(i)];
        EXPECT_NEAR(m.stiffness(i, i) / (w2 * mass(i, i)), 1.0, 1e-9) << "mode " << i + 1;
      }
    }
  }
}

TEST(FlexibleModes, SimpleIntegralsAgainstClosedFormsOfTheCantilever) {
  // For the bare cantilever, int phi over [0, l] of each term is elementary:
  //   int phi = [-C1 cos + C2 sin + C3 cosh + C4 sinh]_0^l / alpha.
  const FlexibleLinkParams<double> p = bare_link(1.0);
  const FlexibleModes m = flexible_modes(p, 4);
  const double ra = p.mass_per_length(), l = p.length;
  for (int k = 0; k < 4; ++k) {
    const double a = m.alpha[static_cast<std::size_t>(k)];
    const Eigen::Vector4d c = m.coefficients.col(k);
    const auto prim = [&](double x) {
      return (-c(0) * std::cos(a * x) + c(1) * std::sin(a * x) + c(2) * std::cosh(a * x) +
              c(3) * std::sinh(a * x)) /
             a;
    };
    EXPECT_NEAR(m.mass_integral(k), ra * (prim(l) - prim(0.0)), 1e-10 * ra);
  }
}

TEST(FlexibleModes, ComparesWithThePrintedAlphaTable) {
  // The printed alpha / C table (L = 1 m, end mass 1) is not reproduced by the corrected
  // determinant with any end mass (errata): this test documents the gap, it does not hide
  // it. With Table 1 read as documented the computed alpha are pinned (the roots are found
  // to ~1e-13, see TipMassRootsSatisfyTheClosedForm; 1e-6 is the precision the issue asks
  // for); the printed values are given beside them: alpha_1 = 1.855116 against 1.77699.
  const FlexibleModes m = flexible_modes(rtmanip::solvers::paper_table1(1, 1), 3);
  const auto& t = rtmanip::solvers::paper_mode_table();
  const double computed[] = {1.855116000, 4.645822949, 7.776530812};  // 1/m, L = 1 m
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_NEAR(m.alpha[i], computed[k], 1e-6)
        << "mode " << k + 1 << ": the paper prints " << t.alpha[k] << " ("
        << 100.0 * (m.alpha[i] - t.alpha[k]) / t.alpha[k] << " % apart)";
    // The sign pattern of the coefficients agrees: C1 = 1, C2 < 0, C3 = -1, C4 = -C2.
    EXPECT_GT(m.coefficients(1, k) * t.c[1][k], 0.0);
    EXPECT_GT(m.coefficients(3, k) * t.c[3][k], 0.0);
  }
}

TEST(FlexibleModes, BadInputGivesAClearError) {
  FlexibleLinkParams<double> p = bare_link(1.0);
  p.length = -1.0;
  EXPECT_THROW((void)flexible_modes(p, 2), std::invalid_argument);
  p = bare_link(1.0);
  p.E = 0.0;
  try {
    (void)flexible_modes(p, 2);
    ADD_FAILURE() << "zero EI accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("E "), std::string::npos) << e.what();
  }
  p = bare_link(1.0);
  p.end_mass = std::nan("");
  try {
    (void)flexible_modes(p, 2);
    ADD_FAILURE() << "NaN end mass accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("end_mass"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)flexible_modes(bare_link(1.0), 0), std::invalid_argument);
}

}  // namespace
