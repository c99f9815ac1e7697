// Matrix exponential, ZOH and Tustin discretization, and the discrete LTI system type.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "rtmanip/core/discretization.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/linear_plant.hpp"

namespace {
using namespace rtmanip;
using Cx = std::complex<double>;

// A random stable system: uniform(-1, 1) entries, then shifted so that the rightmost
// eigenvalue has real part -0.5. Fixed seed so that a failure is reproducible.
template <int N, int M>
void random_stable(unsigned seed, Matrix<double, N, N>& a, Matrix<double, N, M>& b) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) a(i, j) = dist(gen);
    for (int j = 0; j < M; ++j) b(i, j) = dist(gen);
  }
  const Eigen::EigenSolver<Matrix<double, N, N>> es(a, false);
  const double max_re = es.eigenvalues().real().maxCoeff();
  a -= (max_re + 0.5) * Matrix<double, N, N>::Identity();
}

// --- expm -------------------------------------------------------------------------------

// e^(A t) for A = [[0, w], [-w, 0]] is the rotation [[cos wt, sin wt], [-sin wt, cos wt]].
// The angles cover every Pade degree (norms 0.01 .. 40, the last needing squarings).
// Tolerance: 1e-14 per unit angle for the squarings' rounding growth (Higham's bound is
// ~ norm * eps).
TEST(Expm, RotationClosedFormDouble) {
  for (double angle : {0.01, 0.2, 0.8, 1.5, 3.0, 10.0, 40.0}) {
    Matrix<double, 2, 2> a;
    a << 0.0, angle, -angle, 0.0;
    Matrix<double, 2, 2> expected;
    expected << std::cos(angle), std::sin(angle), -std::sin(angle), std::cos(angle);
    const Matrix<double, 2, 2> e = expm(a);
    EXPECT_LT((e - expected).cwiseAbs().maxCoeff(), 1e-14 * std::max(1.0, angle))
        << "angle " << angle;
  }
}

// float: the single-precision Pade degrees 3, 5, 7 with squaring. Tolerance 2e-6 per unit
// angle (float eps 1.2e-7 times the squaring growth).
TEST(Expm, RotationClosedFormFloat) {
  for (float angle : {0.2f, 1.0f, 3.0f, 10.0f}) {
    Matrix<float, 2, 2> a;
    a << 0.0f, angle, -angle, 0.0f;
    const Matrix<float, 2, 2> e = expm(a);
    const double c = std::cos(static_cast<double>(angle));
    const double s = std::sin(static_cast<double>(angle));
    const double tol = 2e-6 * std::max(1.0, static_cast<double>(angle));
    EXPECT_NEAR(static_cast<double>(e(0, 0)), c, tol) << angle;
    EXPECT_NEAR(static_cast<double>(e(0, 1)), s, tol) << angle;
    EXPECT_NEAR(static_cast<double>(e(1, 0)), -s, tol) << angle;
    EXPECT_NEAR(static_cast<double>(e(1, 1)), c, tol) << angle;
  }
}

// A nilpotent A (A^3 = 0): e^A = I + A + A^2/2 exactly. Large entries force squarings.
TEST(Expm, NilpotentClosedForm) {
  for (double scale : {0.001, 1.0, 50.0}) {
    Matrix<double, 3, 3> a;
    a << 0.0, 2.0, -1.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0;
    a *= scale;
    const Matrix<double, 3, 3> expected = Matrix<double, 3, 3>::Identity() + a + 0.5 * a * a;
    const Matrix<double, 3, 3> e = expm(a);
    // Relative to the largest entry of the result, eps-level times the squaring growth.
    EXPECT_LT((e - expected).cwiseAbs().maxCoeff(), 1e-13 * expected.cwiseAbs().maxCoeff())
        << "scale " << scale;
  }
}

// A diagonalisable A = V diag(l) V^-1: e^A = V diag(e^l) V^-1.
TEST(Expm, DiagonalisableClosedForm) {
  Matrix<double, 3, 3> v;
  v << 1.0, 0.5, -0.2, 0.3, 1.0, 0.4, -0.1, 0.2, 1.0;
  const Vector<double, 3> l(-4.0, 0.7, 2.5);
  const Matrix<double, 3, 3> vinv = v.partialPivLu().solve(Matrix<double, 3, 3>::Identity());
  const Matrix<double, 3, 3> a = v * l.asDiagonal() * vinv;
  const Matrix<double, 3, 3> expected = v * l.array().exp().matrix().asDiagonal() * vinv;
  EXPECT_LT((expm(a) - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff());
}

TEST(Expm, NonFiniteGivesNan) {
  Matrix<double, 2, 2> a = Matrix<double, 2, 2>::Zero();
  a(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(expm(a).allFinite());
}

// --- ZOH --------------------------------------------------------------------------------

// Double integrator x'' = u: Phi = [[1, h], [0, 1]], Gamma = [h^2/2, h].
TEST(C2dZoh, DoubleIntegratorClosedForm) {
  Matrix<double, 2, 2> a;
  a << 0.0, 1.0, 0.0, 0.0;
  const Matrix<double, 2, 1> b(0.0, 1.0);
  for (double h : {1e-3, 0.01, 0.5, 4.0}) {
    const DiscretePair<double, 2, 1> d = c2d_zoh(a, b, h);
    ASSERT_TRUE(d.ok);
    Matrix<double, 2, 2> phi;
    phi << 1.0, h, 0.0, 1.0;
    const Matrix<double, 2, 1> gamma(0.5 * h * h, h);
    // Exactly representable polynomials; rounding only (1e-15 relative to the entries).
    EXPECT_LT((d.Phi - phi).cwiseAbs().maxCoeff(), 1e-15 * std::max(1.0, h)) << h;
    EXPECT_LT((d.Gamma - gamma).cwiseAbs().maxCoeff(), 1e-15 * std::max(1.0, h * h)) << h;
  }
}

// First-order lag tau x' = -x + K u: Phi = e^(-h/tau), Gamma = K (1 - e^(-h/tau)).
TEST(C2dZoh, FirstOrderLagClosedForm) {
  const double tau = 0.35, gain = 2.5;
  const Matrix<double, 1, 1> a = Matrix<double, 1, 1>::Constant(-1.0 / tau);
  const Matrix<double, 1, 1> b = Matrix<double, 1, 1>::Constant(gain / tau);
  for (double h : {1e-4, 0.01, 0.1, 1.0, 5.0}) {
    const auto d = c2d_zoh(a, b, h);
    ASSERT_TRUE(d.ok);
    const double e = std::exp(-h / tau);
    EXPECT_NEAR(d.Phi(0, 0), e, 1e-15) << h;
    EXPECT_NEAR(d.Gamma(0, 0), gain * (1.0 - e), 1e-14) << h;
  }
}

// ZOH against a fine RK4 integration (10^4 substeps per sample) of a random stable
// 4-state, 2-input system over 20 samples with a piecewise-constant input. The RK4 global
// error at h/10^4 is ~1e-17, so the tolerance 1e-12 is set by rounding over 2e5 steps.
TEST(C2dZoh, MatchesFineRk4OfRandomStableSystem) {
  Matrix<double, 4, 4> a;
  Matrix<double, 4, 2> b;
  random_stable<4, 2>(12345u, a, b);
  const LinearPlant<double, 4, 2> plant(a, b);
  const double h = 0.1;
  const auto d = c2d_zoh(a, b, h);
  ASSERT_TRUE(d.ok);
  Vector<double, 4> x_zoh(0.3, -0.7, 1.1, 0.2);
  Vector<double, 4> x_rk = x_zoh;
  for (int k = 0; k < 20; ++k) {
    const Vector<double, 2> u(std::sin(0.7 * k), 0.5 - 0.1 * k);
    x_zoh = d.Phi * x_zoh + d.Gamma * u;
    advance<Rk4>(plant, k * h, x_rk, u, h, 10000);
    ASSERT_LT((x_zoh - x_rk).cwiseAbs().maxCoeff(), 1e-12) << "sample " << k;
  }
}

// DC gain: a ZOH keeps the steady state, C (I - Phi)^-1 Gamma + D = -C A^-1 B + D.
TEST(C2dZoh, PreservesDcGain) {
  Matrix<double, 4, 4> a;
  Matrix<double, 4, 2> b;
  random_stable<4, 2>(777u, a, b);
  Matrix<double, 3, 4> c;
  c << 1.0, 0.0, 2.0, -1.0, 0.0, 1.0, 0.5, 0.0, 0.3, -0.2, 0.0, 1.0;
  Matrix<double, 3, 2> dd;
  dd << 0.1, 0.0, 0.0, -0.2, 0.05, 0.05;
  const Matrix<double, 3, 2> dc_cont = -c * a.partialPivLu().solve(b) + dd;
  for (double h : {0.01, 0.2, 2.0}) {
    const DiscreteStateSpace<double, 4, 2, 3> s = c2d_zoh(a, b, c, dd, h);
    ASSERT_TRUE(s.ok);
    const Matrix<double, 4, 4> i_phi = Matrix<double, 4, 4>::Identity() - s.Phi;
    const Matrix<double, 3, 2> dc_disc = s.C * i_phi.partialPivLu().solve(s.Gamma) + s.D;
    // Relative 1e-11: (I - Phi) ~ A h loses about log10(1/h) digits for small h.
    EXPECT_LT((dc_disc - dc_cont).cwiseAbs().maxCoeff(), 1e-11 * dc_cont.cwiseAbs().maxCoeff())
        << h;
  }
}

TEST(C2dZoh, FloatAgreesWithDouble) {
  Matrix<double, 4, 4> a;
  Matrix<double, 4, 2> b;
  random_stable<4, 2>(4242u, a, b);
  const auto dd = c2d_zoh(a, b, 0.05);
  const auto df =
      c2d_zoh(Matrix<float, 4, 4>(a.cast<float>()), Matrix<float, 4, 2>(b.cast<float>()), 0.05f);
  ASSERT_TRUE(df.ok);
  // float rounding of the inputs and of the Pade evaluation: 1e-6 absolute.
  EXPECT_LT((df.Phi.cast<double>() - dd.Phi).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((df.Gamma.cast<double>() - dd.Gamma).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(C2dZoh, RejectsInvalidSampleTime) {
  const Matrix<double, 1, 1> a = Matrix<double, 1, 1>::Constant(-1.0);
  const Matrix<double, 1, 1> b = Matrix<double, 1, 1>::Constant(1.0);
  for (double h : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()}) {
    const auto d = c2d_zoh(a, b, h);
    EXPECT_FALSE(d.ok) << h;
    EXPECT_NE(d.error, nullptr);
    EXPECT_FALSE(d.Phi.allFinite());
  }
}

// The design functions are fixed-size too: expm, c2d_zoh and c2d_tustin allocate nothing.
TEST(C2dZoh, DiscretizationDoesNotAllocate) {
  Matrix<double, 6, 6> a;
  Matrix<double, 6, 2> b;
  random_stable<6, 2>(8u, a, b);
  const Matrix<double, 6, 6> c = Matrix<double, 6, 6>::Identity();
  const Matrix<double, 6, 2> d = Matrix<double, 6, 2>::Zero();
  test::AllocationCounter guard;
  const auto z = c2d_zoh(a, b, 0.5);
  const auto t = c2d_tustin(a, b, c, d, 0.5);
  const Matrix<double, 6, 6> e = expm(Matrix<double, 6, 6>(20.0 * a));
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(z.ok && t.ok && e.allFinite());
}

// --- Tustin -----------------------------------------------------------------------------

template <int N, int M, int P>
Eigen::Matrix<Cx, P, M> continuous_response(const Matrix<double, N, N>& a,
                                            const Matrix<double, N, M>& b,
                                            const Matrix<double, P, N>& c,
                                            const Matrix<double, P, M>& d, Cx s) {
  const Eigen::Matrix<Cx, N, N> si_a =
      s * Eigen::Matrix<Cx, N, N>::Identity() - a.template cast<Cx>();
  return c.template cast<Cx>() * si_a.partialPivLu().solve(b.template cast<Cx>()) +
         d.template cast<Cx>();
}

// The discrete frequency response equals H(s) at the warped s = (2/h)(z-1)/(z+1) for
// z = e^(j w h), from low frequency up to 0.9 of Nyquist, and at z = 1 (DC).
TEST(C2dTustin, FrequencyResponseEqualsWarpedContinuous) {
  Matrix<double, 4, 4> a;
  Matrix<double, 4, 2> b;
  random_stable<4, 2>(99u, a, b);
  Matrix<double, 2, 4> c;
  c << 1.0, -0.5, 0.0, 0.3, 0.0, 0.7, 1.0, -1.0;
  Matrix<double, 2, 2> d;
  d << 0.2, 0.0, -0.1, 0.4;
  const double h = 0.05;
  const auto s = c2d_tustin(a, b, c, d, h);
  ASSERT_TRUE(s.ok) << s.error;
  const double nyquist = std::numbers::pi / h;
  for (double w : {0.0, 0.1, 1.0, 7.0, 0.5 * nyquist, 0.9 * nyquist}) {
    const Cx z = std::exp(Cx(0.0, w * h));
    const Cx s_warp = (2.0 / h) * (z - 1.0) / (z + 1.0);
    const Eigen::Matrix<Cx, 2, 2> hc = continuous_response(a, b, c, d, s_warp);
    const Eigen::Matrix<Cx, 4, 4> zi_phi =
        z * Eigen::Matrix<Cx, 4, 4>::Identity() - s.Phi.cast<Cx>();
    const Eigen::Matrix<Cx, 2, 2> hd =
        s.C.cast<Cx>() * zi_phi.partialPivLu().solve(s.Gamma.cast<Cx>()) + s.D.cast<Cx>();
    // An algebraic identity: agreement to rounding (1e-12 relative to |H|).
    EXPECT_LT((hd - hc).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, hc.cwiseAbs().maxCoeff()))
        << "w = " << w;
  }
  // DC gain preserved: z = 1 <-> s = 0.
  const Matrix<double, 2, 2> dc_cont = -c * a.partialPivLu().solve(b) + d;
  const Matrix<double, 4, 4> i_phi = Matrix<double, 4, 4>::Identity() - s.Phi;
  const Matrix<double, 2, 2> dc_disc = s.C * i_phi.partialPivLu().solve(s.Gamma) + s.D;
  EXPECT_LT((dc_disc - dc_cont).cwiseAbs().maxCoeff(), 1e-12 * dc_cont.cwiseAbs().maxCoeff());
}

// First-order lag a = -1/tau: Tustin gives Phi = (1 - h/(2 tau)) / (1 + h/(2 tau)).
TEST(C2dTustin, FirstOrderClosedFormAndSingularRefused) {
  const double tau = 0.2, h = 0.05;
  const Matrix<double, 1, 1> a = Matrix<double, 1, 1>::Constant(-1.0 / tau);
  const Matrix<double, 1, 1> b = Matrix<double, 1, 1>::Constant(1.0 / tau);
  const Matrix<double, 1, 1> c = Matrix<double, 1, 1>::Constant(1.0);
  const Matrix<double, 1, 1> d = Matrix<double, 1, 1>::Zero();
  const auto s = c2d_tustin(a, b, c, d, h);
  ASSERT_TRUE(s.ok);
  const double r = h / (2.0 * tau);
  EXPECT_NEAR(s.Phi(0, 0), (1.0 - r) / (1.0 + r), 1e-15);
  // A with an eigenvalue at 2/h makes I - (h/2) A singular.
  const auto bad =
      c2d_tustin(Matrix<double, 1, 1>(Matrix<double, 1, 1>::Constant(2.0 / h)), b, c, d, h);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error, nullptr);
}

// --- DiscreteLti ------------------------------------------------------------------------

TEST(DiscreteLti, StepMatchesHandRecursion) {
  Matrix<double, 3, 3> phi;
  phi << 0.9, 0.1, 0.0, -0.2, 0.8, 0.05, 0.0, 0.3, 0.7;
  Matrix<double, 3, 2> gamma;
  gamma << 0.1, 0.0, 0.0, 0.2, 0.05, -0.1;
  Matrix<double, 2, 3> c;
  c << 1.0, 0.0, -1.0, 0.5, 2.0, 0.0;
  Matrix<double, 2, 2> d;
  d << 0.3, 0.0, 0.0, -0.4;
  DiscreteLti<double, 3, 2, 2> sys(phi, gamma, c, d);
  const Vector<double, 3> x0(1.0, -2.0, 0.5);
  sys.reset(x0);
  // Hand recursion written out component-wise, without Eigen products.
  double x[3] = {1.0, -2.0, 0.5};
  for (int k = 0; k < 50; ++k) {
    const double u[2] = {std::cos(0.3 * k), 0.01 * k};
    double y[2], xn[3];
    for (int i = 0; i < 2; ++i) {
      y[i] = 0.0;
      for (int j = 0; j < 3; ++j) y[i] += c(i, j) * x[j];
      for (int j = 0; j < 2; ++j) y[i] += d(i, j) * u[j];
    }
    for (int i = 0; i < 3; ++i) {
      xn[i] = 0.0;
      for (int j = 0; j < 3; ++j) xn[i] += phi(i, j) * x[j];
      for (int j = 0; j < 2; ++j) xn[i] += gamma(i, j) * u[j];
    }
    const Vector<double, 2> yk = sys.step(Vector<double, 2>(u[0], u[1]));
    for (int i = 0; i < 2; ++i) ASSERT_NEAR(yk(i), y[i], 1e-13) << "k " << k;
    for (int i = 0; i < 3; ++i) x[i] = xn[i];
    for (int i = 0; i < 3; ++i) ASSERT_NEAR(sys.state()(i), x[i], 1e-13) << "k " << k;
  }
}

TEST(DiscreteLti, StepDoesNotAllocate) {
  Matrix<double, 6, 6> a;
  Matrix<double, 6, 2> b;
  random_stable<6, 2>(5u, a, b);
  DiscreteLti<double, 6, 2, 6> sys(c2d_zoh(a, b, 0.01), Matrix<double, 6, 6>::Identity(),
                                   Matrix<double, 6, 2>::Zero());
  DiscreteLti<float, 6, 2, 6> sys_f(
      c2d_zoh(Matrix<float, 6, 6>(a.cast<float>()), Matrix<float, 6, 2>(b.cast<float>()), 0.01f),
      Matrix<float, 6, 6>::Identity(), Matrix<float, 6, 2>::Zero());
  Vector<double, 6> acc = Vector<double, 6>::Zero();
  Vector<float, 6> acc_f = Vector<float, 6>::Zero();
  {
    test::AllocationCounter guard;
    for (int k = 0; k < 1000; ++k) {
      const Vector<double, 2> u(1.0, -0.5);
      acc += sys.step(u);
      acc_f += sys_f.step(Vector<float, 2>(1.0f, -0.5f));
    }
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(acc.allFinite());
  EXPECT_TRUE(acc_f.allFinite());
}

// A non-finite input holds the last output and leaves the state untouched.
TEST(DiscreteLti, NonFiniteInputHoldsAndRaisesFault) {
  const Matrix<double, 1, 1> phi = Matrix<double, 1, 1>::Constant(0.5);
  const Matrix<double, 1, 1> one = Matrix<double, 1, 1>::Constant(1.0);
  DiscreteLti<double, 1, 1, 1> sys(phi, one, one, Matrix<double, 1, 1>::Zero());
  const Vector<double, 1> u = Vector<double, 1>::Constant(2.0);
  (void)sys.step(u);                         // x = 2
  const Vector<double, 1> y1 = sys.step(u);  // y = 2, x = 3
  const Vector<double, 1> x_before = sys.state();
  const Vector<double, 1> y_nan =
      sys.step(Vector<double, 1>::Constant(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(y_nan, y1);
  EXPECT_EQ(sys.state(), x_before);
  EXPECT_TRUE(has(sys.faults().last, Fault::non_finite_input));
  const Vector<double, 1> y2 = sys.step(u);
  EXPECT_DOUBLE_EQ(y2(0), 3.0);
  EXPECT_FALSE(any(sys.faults().last));
  EXPECT_TRUE(has(sys.faults().latched, Fault::non_finite_input));
}

TEST(C2dZohSecondOrder, MatchesTheExponentialOfTheAugmentedMatrix) {
  // x = [q, q'], A = [0, I; A21, A22], B = [0; B2] with random blocks scaled so that
  // theta = |A h|_1 spans 0.01 .. 8 (the halvings and doublings from 1 up). The series is
  // truncated below the unit roundoff and the doublings are exact identities, so the two
  // agree to the rounding of a few dozen products: 1e-13 of the entries, times 2^s for the
  // s doublings (each squaring doubles the relative rounding of Phi).
  std::mt19937 gen(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const double scale : {0.5, 5.0, 30.0, 100.0, 400.0}) {
    Matrix<double, 3, 3> a21, a22;
    Matrix<double, 3, 2> b2;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        a21(i, j) = scale * u(gen);
        a22(i, j) = 0.1 * scale * u(gen);
      }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j) b2(i, j) = u(gen);
    Matrix<double, 6, 6> a = Matrix<double, 6, 6>::Zero();
    a.topRightCorner<3, 3>().setIdentity();
    a.bottomLeftCorner<3, 3>() = a21;
    a.bottomRightCorner<3, 3>() = a22;
    Matrix<double, 6, 2> b = Matrix<double, 6, 2>::Zero();
    b.bottomRows<3>() = b2;
    const double h = 0.01;
    const double theta = (a * h).cwiseAbs().colwise().sum().maxCoeff();
    const auto ref = c2d_zoh(a, b, h);
    const auto ser = c2d_zoh_second_order<double, 3, 2>(a21, a22, b2, h);
    ASSERT_TRUE(ser.ok);
    const double growth = std::max(1.0, std::exp2(std::ceil(std::log2(theta))));
    SCOPED_TRACE(testing::Message() << "theta = " << theta);
    EXPECT_LT((ser.Phi - ref.Phi).cwiseAbs().maxCoeff(),
              1e-13 * growth * ref.Phi.cwiseAbs().maxCoeff());
    EXPECT_LT((ser.Gamma - ref.Gamma).cwiseAbs().maxCoeff(),
              1e-13 * growth * ref.Gamma.cwiseAbs().maxCoeff());
  }
  const auto bad =
      c2d_zoh_second_order<double, 3, 2>(Matrix<double, 3, 3>::Zero(), Matrix<double, 3, 3>::Zero(),
                                         Matrix<double, 3, 2>::Zero(), -1.0);
  EXPECT_FALSE(bad.ok);
}

}  // namespace
