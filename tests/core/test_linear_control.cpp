// Linearization, controllability, Ackermann pole placement and the Lyapunov solver.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <complex>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/core/linear_plant.hpp"
#include "rtmanip/models/pendulum.hpp"

namespace {
using namespace rtmanip;
using Cx = std::complex<double>;

template <int N, int M>
void random_stable(unsigned seed, Matrix<double, N, N>& a, Matrix<double, N, M>& b) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) a(i, j) = dist(gen);
    for (int j = 0; j < M; ++j) b(i, j) = dist(gen);
  }
  const Eigen::EigenSolver<Matrix<double, N, N>> es(a, false);
  a -= (es.eigenvalues().real().maxCoeff() + 0.5) * Matrix<double, N, N>::Identity();
}

// --- linearize --------------------------------------------------------------------------

// Pendulum m l^2 th'' + c th' + m g l sin th = u about a non-equilibrium point:
//   A = [[0, 1], [-(g/l) cos th0, -c/(m l^2)]],  B = [0, 1/(m l^2)].
// Central differences with h = 1e-6 have truncation error ~h^2 |f'''| ~ 1e-11 and
// rounding ~eps |f| / h ~ 1e-9; the tolerance 1e-7 leaves margin above both.
TEST(Linearize, PendulumMatchesAnalyticJacobianAwayFromEquilibrium) {
  const PendulumParams<double> prm{1.3, 0.8, 0.2, 9.81};
  const Pendulum<double> p(prm);
  const Vector<double, 2> x0(0.7, -0.3);
  const Vector<double, 1> u0 = Vector<double, 1>::Constant(0.4);
  const Linearization<Pendulum<double>> lin = linearize(p, 0.0, x0, u0);
  ASSERT_TRUE(lin.ok);
  const double ml2 = prm.mass * prm.length * prm.length;
  Matrix<double, 2, 2> a;
  a << 0.0, 1.0, -(prm.g / prm.length) * std::cos(x0(0)), -prm.damping / ml2;
  const Matrix<double, 2, 1> b(0.0, 1.0 / ml2);
  EXPECT_LT((lin.A - a).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((lin.B - b).cwiseAbs().maxCoeff(), 1e-7);
  // The affine term is kept and is exactly f(x0, u0) (not zero: not an equilibrium).
  EXPECT_EQ(lin.f0, p.derivative(0.0, x0, u0));
  EXPECT_GT(lin.f0.norm(), 1.0);
  EXPECT_EQ(lin.x0, x0);
  EXPECT_EQ(lin.u0, u0);
  // The affine model is first-order accurate near x0: error O(|dx|^2).
  const Vector<double, 2> dx(1e-3, -2e-3);
  const Vector<double, 1> du = Vector<double, 1>::Constant(5e-3);
  const Vector<double, 2> err =
      lin.derivative(x0 + dx, u0 + du) - p.derivative(0.0, x0 + dx, u0 + du);
  EXPECT_LT(err.norm(), 1e-5);  // (g/l) |sin| dx^2 / 2 ~ 3e-6
}

// A linear plant is recovered to rounding (central differences are exact on linear f).
TEST(Linearize, LinearPlantIsRecoveredAndAllocatesNothing) {
  Matrix<double, 4, 4> a;
  Matrix<double, 4, 2> b;
  random_stable<4, 2>(3u, a, b);
  const LinearPlant<double, 4, 2> p(a, b);
  const Vector<double, 4> x0(1.0, -2.0, 30.0, 0.5);
  const Vector<double, 2> u0(-4.0, 0.2);
  test::AllocationCounter guard;
  const auto lin = linearize(p, 0.0, x0, u0);
  EXPECT_EQ(guard.count(), 0u);
  ASSERT_TRUE(lin.ok);
  EXPECT_LT((lin.A - a).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((lin.B - b).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Linearize, FloatPendulum) {
  const Pendulum<float> p({1.0f, 1.0f, 0.1f, 9.81f});
  const auto lin = linearize(p, 0.0f, Vector<float, 2>(0.5f, 0.0f), Vector<float, 1>::Zero());
  ASSERT_TRUE(lin.ok);
  // float with h = eps^(1/3): error ~ eps^(2/3) |f| ~ 2e-4 relative; tolerance 2e-3.
  EXPECT_NEAR(static_cast<double>(lin.A(1, 0)), -9.81 * std::cos(0.5), 2e-3 * 9.81);
  EXPECT_NEAR(static_cast<double>(lin.A(1, 1)), -0.1, 2e-3);
  EXPECT_NEAR(static_cast<double>(lin.B(1, 0)), 1.0, 2e-3);
}

TEST(Linearize, RejectsNonFinitePoint) {
  const Pendulum<double> p;
  const auto lin =
      linearize(p, 0.0, Vector<double, 2>(std::nan(""), 0.0), Vector<double, 1>::Zero());
  EXPECT_FALSE(lin.ok);
  EXPECT_NE(lin.error, nullptr);
}

// --- controllability --------------------------------------------------------------------

TEST(Controllability, MatrixColumnsAreKrylovBlocks) {
  Matrix<double, 3, 3> a;
  a << 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -2.0, -3.0, -4.0;
  Matrix<double, 3, 2> b;
  b << 0.0, 1.0, 0.0, 0.0, 1.0, 0.5;
  const Matrix<double, 3, 6> wc = controllability_matrix(a, b);
  const Matrix<double, 3, 2> ab = a * b, aab = a * a * b;
  EXPECT_EQ((wc.block<3, 2>(0, 0)), b);
  EXPECT_EQ((wc.block<3, 2>(0, 2)), ab);
  EXPECT_EQ((wc.block<3, 2>(0, 4)), aab);
}

TEST(Controllability, RankOfControllableAndUncontrollablePairs) {
  // Companion form with B = e_n: controllable.
  Matrix<double, 4, 4> a;
  a << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, -1, -4, -6, -4;
  const Matrix<double, 4, 1> b(0.0, 0.0, 0.0, 1.0);
  EXPECT_EQ(controllability_rank(a, b), 4);
  // Diagonal A with a zero row in B: the third mode is not reachable, rank 3.
  const Matrix<double, 4, 4> ad = Vector<double, 4>(-1.0, -2.0, -3.0, -4.0).asDiagonal();
  const Matrix<double, 4, 1> bd(1.0, 1.0, 0.0, 1.0);
  EXPECT_EQ(controllability_rank(ad, bd), 3);
  // Repeated eigenvalue with a single input: two identical modes, rank 1 short.
  const Matrix<double, 4, 4> ar = Vector<double, 4>(-1.0, -1.0, -3.0, -4.0).asDiagonal();
  const Matrix<double, 4, 1> br(1.0, 2.0, 1.0, 1.0);
  EXPECT_EQ(controllability_rank(ar, br), 3);
  // ... which a second input makes controllable.
  Matrix<double, 4, 2> b2;
  b2 << 1.0, 0.0, 2.0, 1.0, 1.0, 0.0, 1.0, 0.0;
  EXPECT_EQ(controllability_rank(ar, b2), 4);
}

// --- Ackermann --------------------------------------------------------------------------

// Match every requested pole with the nearest remaining computed eigenvalue.
template <int N>
double max_pole_mismatch(const Eigen::Matrix<Cx, N, 1>& eig, const std::array<Cx, N>& poles) {
  std::vector<Cx> left(eig.data(), eig.data() + N);
  double worst = 0.0;
  for (const Cx& p : poles) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < left.size(); ++i) {
      if (std::abs(left[i] - p) < std::abs(left[best] - p)) best = i;
    }
    worst = std::max(worst, std::abs(left[best] - p) / std::max(1.0, std::abs(p)));
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return worst;
}

// A 4-state SISO system (two masses coupled by a spring, force on the first; not in
// companion form) placed at two real poles and a complex pair. Tolerance 1e-8 relative:
// Ackermann's formula loses digits with the condition number of Wc (~7 here) and the
// eigenvalues of A - B K are sensitive to rounding in K; measured mismatch ~1e-15.
TEST(Ackermann, PlacesRealAndComplexPoles) {
  Matrix<double, 4, 4> a;
  a << 0.0, 1.0, 0.0, 0.0, -2.0, -0.1, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, -1.0, -0.05;
  const Matrix<double, 4, 1> b(0.0, 1.0, 0.0, 0.0);
  ASSERT_EQ(controllability_rank(a, b), 4);
  const std::array<Cx, 4> poles = {Cx(-1.0, 0.0), Cx(-2.5, 0.0), Cx(-1.5, 2.0), Cx(-1.5, -2.0)};
  const AckermannResult<double, 4> res = ackermann(a, b, poles);
  ASSERT_TRUE(res.ok) << res.error;
  const Matrix<double, 4, 4> acl = a - b * res.K;
  const Eigen::EigenSolver<Matrix<double, 4, 4>> es(acl, false);
  EXPECT_LT(max_pole_mismatch<4>(es.eigenvalues(), poles), 1e-8);
}

TEST(Ackermann, ThreeStateCompanionKnownGain) {
  // x''' = u with poles at -1, -2, -3: phi(s) = s^3 + 6 s^2 + 11 s + 6, so for the chain
  // of integrators K = [6, 11, 6] exactly.
  Matrix<double, 3, 3> a;
  a << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  const Matrix<double, 3, 1> b(0.0, 0.0, 1.0);
  const std::array<Cx, 3> poles = {Cx(-1.0), Cx(-2.0), Cx(-3.0)};
  const auto res = ackermann(a, b, poles);
  ASSERT_TRUE(res.ok);
  EXPECT_NEAR(res.K(0, 0), 6.0, 1e-12);
  EXPECT_NEAR(res.K(0, 1), 11.0, 1e-12);
  EXPECT_NEAR(res.K(0, 2), 6.0, 1e-12);
}

TEST(Ackermann, RefusesMimoWithClearMessage) {
  Matrix<double, 3, 3> a;
  a << 0, 1, 0, 0, 0, 1, -1, -2, -3;
  Matrix<double, 3, 2> b;
  b << 0, 0, 1, 0, 0, 1;
  const std::array<Cx, 3> poles = {Cx(-1.0), Cx(-2.0), Cx(-3.0)};
  const AckermannResult<double, 3, 2> res = ackermann(a, b, poles);
  EXPECT_FALSE(res.ok);
  ASSERT_NE(res.error, nullptr);
  EXPECT_EQ(std::string(res.error).rfind("Ackermann's formula is single-input; ", 0), 0u)
      << res.error;
  EXPECT_EQ(res.K, (Matrix<double, 2, 3>::Zero()));
}

TEST(Ackermann, RefusesUncontrollablePairAndUnpairedComplexPoles) {
  const Matrix<double, 3, 3> a = Vector<double, 3>(-1.0, -2.0, -3.0).asDiagonal();
  const Matrix<double, 3, 1> b(1.0, 0.0, 1.0);
  const std::array<Cx, 3> poles = {Cx(-1.0), Cx(-2.0), Cx(-3.0)};
  const auto res = ackermann(a, b, poles);
  EXPECT_FALSE(res.ok);
  ASSERT_NE(res.error, nullptr);
  EXPECT_NE(std::strstr(res.error, "not controllable"), nullptr) << res.error;

  Matrix<double, 3, 3> ac;
  ac << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  const Matrix<double, 3, 1> bc(0.0, 0.0, 1.0);
  const std::array<Cx, 3> unpaired = {Cx(-1.0), Cx(-2.0, 1.0), Cx(-2.0, 0.5)};
  const auto res2 = ackermann(ac, bc, unpaired);
  EXPECT_FALSE(res2.ok);
  ASSERT_NE(res2.error, nullptr);
  EXPECT_NE(std::strstr(res2.error, "conjugate"), nullptr) << res2.error;
}

TEST(Ackermann, FloatCompiles) {
  Matrix<float, 2, 2> a;
  a << 0.0f, 1.0f, 0.0f, 0.0f;
  const Matrix<float, 2, 1> b(0.0f, 1.0f);
  const std::array<std::complex<float>, 2> poles = {std::complex<float>(-2.0f, 1.0f),
                                                    std::complex<float>(-2.0f, -1.0f)};
  const auto res = ackermann(a, b, poles);
  ASSERT_TRUE(res.ok);
  // (s + 2)^2 + 1 = s^2 + 4 s + 5: K = [5, 4].
  EXPECT_NEAR(static_cast<double>(res.K(0, 0)), 5.0, 1e-5);
  EXPECT_NEAR(static_cast<double>(res.K(0, 1)), 4.0, 1e-5);
}

// --- Lyapunov ---------------------------------------------------------------------------

template <int N>
void expect_valid_lyapunov(const Matrix<double, N, N>& a, const Matrix<double, N, N>& q) {
  const LyapunovResult<double, N> res = lyapunov_continuous(a, q);
  ASSERT_TRUE(res.ok) << res.error;
  // The residual is recomputed here, not taken from the solver.
  const Matrix<double, N, N> r = a.transpose() * res.P + res.P * a + q;
  const double residual = r.cwiseAbs().maxCoeff();
  EXPECT_LT(residual, 1e-10);
  EXPECT_NEAR(res.residual, residual, 1e-15);
  EXPECT_LT((res.P - res.P.transpose()).cwiseAbs().maxCoeff(), 1e-14);
  const Eigen::SelfAdjointEigenSolver<Matrix<double, N, N>> es(res.P);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "P is not positive definite";
  const Eigen::LLT<Matrix<double, N, N>> llt(res.P);
  EXPECT_EQ(llt.info(), Eigen::Success);
}

TEST(Lyapunov, RandomStable4x4) {
  Matrix<double, 4, 4> a;
  Matrix<double, 4, 1> unused;
  random_stable<4, 1>(2024u, a, unused);
  expect_valid_lyapunov<4>(a, Matrix<double, 4, 4>::Identity());
  Matrix<double, 4, 4> l;
  l << 1, 0, 0, 0, 0.5, 2, 0, 0, -0.3, 0.1, 1, 0, 0.2, 0.2, 0.2, 0.5;
  expect_valid_lyapunov<4>(a, l * l.transpose());  // a general SPD weight
}

// The 9x9 block companion [[0, I, 0], [0, 0, I], [-k1 I, -k2 I, -k3 I]] (3x3 blocks) with
// s^3 + k3 s^2 + k2 s + k1 = (s + 1)(s + 2)(s + 3): Hurwitz.
TEST(Lyapunov, BlockCompanion9x9) {
  const double k1 = 6.0, k2 = 11.0, k3 = 6.0;
  using M3 = Matrix<double, 3, 3>;
  Matrix<double, 9, 9> a = Matrix<double, 9, 9>::Zero();
  a.block<3, 3>(0, 3) = M3::Identity();
  a.block<3, 3>(3, 6) = M3::Identity();
  a.block<3, 3>(6, 0) = -k1 * M3::Identity();
  a.block<3, 3>(6, 3) = -k2 * M3::Identity();
  a.block<3, 3>(6, 6) = -k3 * M3::Identity();
  expect_valid_lyapunov<9>(a, Matrix<double, 9, 9>::Identity());
}

TEST(Lyapunov, RandomStable12x12) {
  Matrix<double, 12, 12> a;
  Matrix<double, 12, 1> unused;
  random_stable<12, 1>(12u, a, unused);
  expect_valid_lyapunov<12>(a, Matrix<double, 12, 12>::Identity());
}

// Closed forms. 1x1: 2 a p + q = 0 -> p = -q / (2 a). 2x2: A = [[0, 1], [-k, -c]], Q = I:
//   p12 = 1/(2k), p22 = (1 + k)/(2 k c), p11 = (1 + k)/(2c) + c/(2k).
TEST(Lyapunov, ClosedForms) {
  const auto r1 = lyapunov_continuous(Matrix<double, 1, 1>(Matrix<double, 1, 1>::Constant(-0.4)),
                                      Matrix<double, 1, 1>(Matrix<double, 1, 1>::Constant(3.0)));
  ASSERT_TRUE(r1.ok);
  EXPECT_NEAR(r1.P(0, 0), 3.75, 1e-14);

  const double k = 3.0, c = 0.7;
  Matrix<double, 2, 2> a;
  a << 0.0, 1.0, -k, -c;
  const auto r2 = lyapunov_continuous(a, Matrix<double, 2, 2>(Matrix<double, 2, 2>::Identity()));
  ASSERT_TRUE(r2.ok);
  EXPECT_NEAR(r2.P(0, 1), 1.0 / (2.0 * k), 1e-13);
  EXPECT_NEAR(r2.P(1, 0), 1.0 / (2.0 * k), 1e-13);
  EXPECT_NEAR(r2.P(1, 1), (1.0 + k) / (2.0 * k * c), 1e-13);
  EXPECT_NEAR(r2.P(0, 0), (1.0 + k) / (2.0 * c) + c / (2.0 * k), 1e-13);
}

// Eigenvalues +1 and -1 sum to zero: the Lyapunov operator is singular.
TEST(Lyapunov, SingularOperatorRefused) {
  const Matrix<double, 2, 2> a = Vector<double, 2>(1.0, -1.0).asDiagonal();
  const auto r = lyapunov_continuous(a, Matrix<double, 2, 2>(Matrix<double, 2, 2>::Identity()));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error, nullptr);
}

}  // namespace
