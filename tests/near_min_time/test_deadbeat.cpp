// MIMO deadbeat (controllability indices / Luenberger form) and its shifted version
// (seed 003, eqs. (11)-(13)): nilpotency, characteristic polynomial, the eta polynomial
// against the direct construction, the arm's pair, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "rtmanip/core/deadbeat.hpp"
#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/models/dh_arm.hpp"

namespace {
using namespace rtmanip;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

Mat6 random_phi(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat6 a;
  for (int i = 0; i < 36; ++i) a(i) = n(rng);
  return a;
}
Mat63 random_gamma(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat63 b;
  for (int i = 0; i < 18; ++i) b(i) = n(rng);
  return b;
}

// Scale of the products in (Phi - Gamma K)^k: round-off is measured against it.
double closed_loop_scale(const Mat6& phi, const Mat63& gamma, const Mat36& k, int power) {
  const double s = phi.norm() + gamma.norm() * k.norm();
  return std::pow(s, power);
}

// Characteristic polynomial det(zI - A) = z^n + c1 z^(n-1) + ... + cn by Faddeev-LeVerrier
// in long double (its coefficients are well conditioned for these small matrices).
std::array<long double, 7> char_poly(const Mat6& a) {
  using LD = Eigen::Matrix<long double, 6, 6>;
  const LD A = a.cast<long double>();
  std::array<long double, 7> c{};
  c[0] = 1.0L;
  LD Mk = LD::Zero();
  for (int k = 1; k <= 6; ++k) {
    Mk = A * Mk + c[static_cast<std::size_t>(k - 1)] * LD::Identity();
    c[static_cast<std::size_t>(k)] = -(A * Mk).trace() / static_cast<long double>(k);
  }
  return c;
}

// The magnitude of the terms of each coefficient of det(zI - A): c_k = (-1)^k times the sum
// of the k x k principal minors, each a signed sum of k! products of entries. With B >= |A|
// entrywise, m_k = sum over principal k-subsets S of per(B[S,S]) bounds the sum of the
// absolute values of all those products, so a relative perturbation e of the entries (the
// round-off in forming Phi - Gamma K and in the gain) moves c_k by at most about k e m_k.
std::array<double, 7> coefficient_magnitudes(const Mat6& b) {
  std::array<double, 7> m{};
  m[0] = 1.0;
  for (int mask = 1; mask < 64; ++mask) {
    std::array<int, 6> idx{}, p{};
    int k = 0;
    for (int i = 0; i < 6; ++i)
      if ((mask >> i) & 1) idx[static_cast<std::size_t>(k++)] = i;
    for (int i = 0; i < k; ++i) p[static_cast<std::size_t>(i)] = i;
    double per = 0.0;
    do {
      double t = 1.0;
      for (int i = 0; i < k; ++i)
        t *= b(idx[static_cast<std::size_t>(i)],
               idx[static_cast<std::size_t>(p[static_cast<std::size_t>(i)])]);
      per += t;
    } while (std::next_permutation(p.begin(), p.begin() + k));
    m[static_cast<std::size_t>(k)] += per;
  }
  return m;
}

TEST(Deadbeat, RandomSixStateThreeInputPairsAreNilpotent) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 200; ++trial) {
    const Mat6 phi = random_phi(rng);
    const Mat63 gamma = random_gamma(rng);
    const auto d = deadbeat_design(phi, gamma);
    ASSERT_TRUE(d.ok) << d.error;
    // A generic 6x3 pair has indices (2, 2, 2): the origin is reached in 2 samples.
    EXPECT_EQ(d.indices.mu[0], 2);
    EXPECT_EQ(d.indices.mu[1], 2);
    EXPECT_EQ(d.indices.mu[2], 2);
    EXPECT_EQ(d.degree, 2);
    const Mat36 K = d.gain(0.0);
    const Mat6 acl = phi - gamma * K;
    // (Phi - Gamma K)^2 = 0 to round-off: 1e-12 of the scale of its products (about 1e4
    // ulps; a gain that misses the conditions by any modelling error gives O(1)).
    EXPECT_LT((acl * acl).cwiseAbs().maxCoeff(), 1e-12 * closed_loop_scale(phi, gamma, K, 2));
    Mat6 p6 = Mat6::Identity();
    for (int i = 0; i < 6; ++i) p6 = p6 * acl;
    EXPECT_LT(p6.cwiseAbs().maxCoeff(), 1e-12 * closed_loop_scale(phi, gamma, K, 6));
  }
}

TEST(Deadbeat, UnequalControllabilityIndices) {
  // b2 = Phi b1 makes the chain of input 1 stop after one vector: indices (1, 3, 2).
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat6 phi = random_phi(rng);
    Mat63 gamma = random_gamma(rng);
    gamma.col(1) = phi * gamma.col(0);
    const auto d = deadbeat_design(phi, gamma);
    ASSERT_TRUE(d.ok) << d.error;
    EXPECT_EQ(d.indices.mu[0], 1);
    EXPECT_EQ(d.indices.mu[1], 3);
    EXPECT_EQ(d.indices.mu[2], 2);
    EXPECT_EQ(d.degree, 3);
    const Mat36 K = d.gain(0.0);
    const Mat6 acl = phi - gamma * K;
    const Mat6 a3 = acl * acl * acl;
    EXPECT_LT(a3.cwiseAbs().maxCoeff(), 1e-11 * closed_loop_scale(phi, gamma, K, 3));
    // Not already nilpotent of order 2: the index 3 is needed.
    EXPECT_GT((acl * acl).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(Deadbeat, ShiftedPolesAllAtEtaByCharacteristicPolynomial) {
  std::mt19937 rng(77);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat6 phi = random_phi(rng);
    const Mat63 gamma = random_gamma(rng);
    const auto d = deadbeat_design(phi, gamma);
    ASSERT_TRUE(d.ok);
    for (double eta : {0.0, 0.25, 0.6, 0.9, 0.99}) {
      const Mat36 K = d.gain(eta);
      const Mat6 acl = phi - gamma * K;
      const auto c = char_poly(acl);
      // Expected (z - eta)^6: c_k = binom(6, k) (-eta)^k, to round-off relative to the
      // magnitude m_k of the terms that make up c_k (coefficient_magnitudes): 1e-12 m_k, the
      // 1e4-ulp budget of the nilpotency checks (the largest measured is ~5 ulps of m_k). A
      // gain off by a relative e moves c_k by ~e m_k, so this catches e >> 1e-12; where the
      // gains are large, m_k is too (up to 4e16 for c_6 here) and the polynomial cannot
      // resolve the poles in absolute terms: the nilpotency check below carries those.
      const double s = phi.norm() + gamma.norm() * K.norm();
      const auto m = coefficient_magnitudes(phi.cwiseAbs() + gamma.cwiseAbs() * K.cwiseAbs());
      double binom = 1.0;
      for (int k = 0; k <= 6; ++k) {
        const double expect = binom * std::pow(-eta, k);
        EXPECT_NEAR(static_cast<double>(c[static_cast<std::size_t>(k)]), expect,
                    1e-12 * m[static_cast<std::size_t>(k)])
            << "trial " << trial << " eta " << eta << " k " << k;
        binom = binom * (6 - k) / (k + 1);
      }
      // (Phi - Gamma K - eta I)^2 = 0 (nilpotent shift, eq. (13)), which implies the
      // polynomial above and is well conditioned for every gain: the entries of the square
      // are sums of products of size <= s^2, and a shift error d leaves 2 d (Phi - Gamma K -
      // eta I) of size ~d s, caught for d > 1e-12 s.
      const Mat6 sh = acl - eta * Mat6::Identity();
      EXPECT_LT((sh * sh).cwiseAbs().maxCoeff(), 1e-12 * s * s);
    }
  }
}

TEST(Deadbeat, EtaPolynomialEqualsDirectConstructionOnShiftedPhi) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 30; ++trial) {
    const Mat6 phi = random_phi(rng);
    Mat63 gamma = random_gamma(rng);
    if (trial % 2 == 1) gamma.col(1) = phi * gamma.col(0);  // unequal indices too
    const auto d = deadbeat_design(phi, gamma);
    ASSERT_TRUE(d.ok);
    for (double eta : {0.1, 0.5, 0.95}) {
      const auto direct = deadbeat_gain(phi, gamma, eta);
      ASSERT_TRUE(direct.ok) << direct.error;
      const Mat36 K = d.gain(eta);
      EXPECT_LT((K - direct.K).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + K.cwiseAbs().maxCoeff()));
    }
  }
}

TEST(Deadbeat, UncontrollablePairIsRefused) {
  std::mt19937 rng(3);
  Mat6 phi = random_phi(rng);
  Mat63 gamma = random_gamma(rng);
  // Block-triangular Phi with the last two states unreachable from any input.
  phi.block<2, 4>(4, 0).setZero();
  gamma.bottomRows<2>().setZero();
  const auto d = deadbeat_design(phi, gamma);
  EXPECT_FALSE(d.ok);
  ASSERT_NE(d.error, nullptr);
  EXPECT_NE(std::string(d.error).find("not controllable"), std::string::npos);
  EXPECT_EQ(d.indices.rank, 4);
  EXPECT_FALSE(deadbeat_gain(phi, gamma).ok);
  // Non-finite input.
  Mat6 bad = phi;
  bad(0, 0) = std::nan("");
  EXPECT_FALSE(deadbeat_design(bad, gamma).ok);
  EXPECT_FALSE(deadbeat_gain(phi, gamma, std::nan("")).ok);
}

TEST(Deadbeat, PaperArmPairIsNilpotentAndSettlesInTwoSamples) {
  const DhArm<3> arm(paper_three_link_params<double>());
  for (double T : {0.010, 0.015, 0.020}) {
    for (const Eigen::Vector3d& qf_deg :
         {Eigen::Vector3d(0, 0, 90), Eigen::Vector3d(0, -90, 180), Eigen::Vector3d(0, -90, 90)}) {
      const auto design = design_near_min_time(arm, Eigen::Vector3d(qf_deg * M_PI / 180.0), T);
      ASSERT_TRUE(design.ok) << design.error;
      EXPECT_EQ(design.deadbeat.degree, 2);
      const Mat36 K = design.deadbeat.gain(0.0);
      const Mat6 acl = design.Phi - design.Gamma * K;
      const double s = closed_loop_scale(design.Phi, design.Gamma, K, 2);
      EXPECT_LT((acl * acl).cwiseAbs().maxCoeff(), 1e-12 * s);
      // Two samples of the linear closed loop take any state to the origin.
      Eigen::Matrix<double, 6, 1> x;
      x << 0.3, -0.2, 0.5, 1.0, -2.0, 0.7;
      const Eigen::Matrix<double, 6, 1> x2 = acl * (acl * x);
      EXPECT_LT(x2.norm(), 1e-10 * s * x.norm());
      EXPECT_GT((acl * x).norm(), 1e-3);  // but not in one
    }
  }
}

}  // namespace
