// Physically consistent parameters (rtmanip/solvers/physical_consistency.hpp):
//   - the pseudo-inertia of a uniform box, derived here (Sigma about its centre is
//     m diag(a^2, b^2, c^2) / 12, moved to the link's origin by m c c^T), of a point mass
//     (rank one) and of a tensor that breaks the triangle inequality (a negative eigenvalue);
//   - an estimate that consistent parameters meet exactly does not move: the model's own
//     base parameters (step 1 returns the prior), and those of a consistent perturbation of
//     the Panda's links (every pseudo-inertia scaled by 0.7 to 1.3, friction added), to
//     sqrt(mu) = 1e-3 standard deviations: the prior term's pull on the null space moves
//     the base parameters by about sqrt(mu) times its distance (< 1 here) in its units;
//   - a negative viscous friction of the planar two-link arm, a parameter no other one
//     enters, is projected to exactly 0 with the others unmoved: the nearest consistent
//     point is known;
//   - a noisy Panda estimate is projected onto parameters whose pseudo-inertias are all
//     positive semi-definite, with no more distance to the estimate than the prior's base
//     parameters (a consistent point) have.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Eigenvalues>

#include "../serial_arm/arms.hpp"
#include "sum_of_sines.hpp"
#include "rtmanip/models/serial_arm_regressor.hpp"
#include "rtmanip/solvers/identification.hpp"
#include "rtmanip/solvers/physical_consistency.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;
using Vector10 = Eigen::Matrix<double, 10, 1>;

Vector10 link_of(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_c) {
  const Eigen::Matrix3d I =
      I_c + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  Vector10 p;
  p << m, m * c(0), m * c(1), m * c(2), I(0, 0), I(0, 1), I(1, 1), I(0, 2), I(1, 2), I(2, 2);
  return p;
}

Eigen::Vector4d eigenvalues(const Eigen::Matrix4d& J) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(J).eigenvalues();
}

TEST(PseudoInertia, UniformBoxPointMassAndTriangleInequality) {
  const double m = 2.0, a = 0.1, b = 0.2, c = 0.3;
  const Eigen::Vector3d com(0.05, -0.02, 0.1);
  const Eigen::Matrix3d I_c =
      m / 12.0 * Eigen::Vector3d(b * b + c * c, a * a + c * c, a * a + b * b).asDiagonal();
  const Vector10 box = link_of(m, com, I_c);
  Eigen::Matrix4d expected;
  expected.topLeftCorner<3, 3>() =
      m / 12.0 * Eigen::Matrix3d(Eigen::Vector3d(a * a, b * b, c * c).asDiagonal()) +
      m * com * com.transpose();
  expected.topRightCorner<3, 1>() = m * com;
  expected.bottomLeftCorner<1, 3>() = m * com.transpose();
  expected(3, 3) = m;
  const Eigen::Matrix4d J = solvers::pseudo_inertia(box);
  EXPECT_LT((J - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((solvers::link_parameters(J) - box).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT(eigenvalues(J)(0), 0.0);

  // A point mass: J = m [c; 1] [c; 1]^T, rank one.
  const Eigen::Matrix4d P = solvers::pseudo_inertia(link_of(0.5, com, Eigen::Matrix3d::Zero()));
  const Eigen::Vector4d lp = eigenvalues(P);
  EXPECT_NEAR(lp(3), 0.5 * (com.squaredNorm() + 1.0), 1e-15);
  EXPECT_LT(std::abs(lp(0)), 1e-15);

  // I_zz > I_xx + I_yy: Sigma_zz = (1 + 1 + 3) / 2 - 3 = -0.5.
  const Eigen::Matrix4d B = solvers::pseudo_inertia(
      link_of(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 3).asDiagonal()));
  EXPECT_NEAR(eigenvalues(B)(0), -0.5, 1e-15);
}

/// Standard deviations of a thousandth of each parameter's size, and at least of the mean.
Eigen::VectorXd sigma_of(const Eigen::VectorXd& beta) {
  return 1e-3 * (beta.cwiseAbs().array() + beta.cwiseAbs().mean());
}

TEST(PhysicallyConsistent, TheModelsOwnBaseParametersDoNotMove) {
  const SerialArmModel<7> arm = panda_from_urdf();
  const solvers::BaseParameterSet base = solvers::base_parameters(arm);
  const Eigen::VectorXd pi0 = standard_parameters(arm);
  const Eigen::VectorXd beta = base.map * pi0;
  const solvers::ConsistentParameters c =
      solvers::physically_consistent(base, pi0, beta, sigma_of(beta));
  EXPECT_FALSE(c.moved);
  EXPECT_EQ(c.iterations, 0);
  EXPECT_LT((c.standard - pi0).cwiseAbs().maxCoeff(), 1e-12 * pi0.cwiseAbs().maxCoeff());
  EXPECT_LT(c.largest_move_sigma, 1e-6);
}

TEST(PhysicallyConsistent, AConsistentPerturbationIsMetWithoutMoving) {
  const SerialArmModel<7> arm = panda_from_urdf();
  const solvers::BaseParameterSet base = solvers::base_parameters(arm);
  const Eigen::VectorXd pi0 = standard_parameters(arm);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd truth = pi0;
  for (int j = 0; j < 7; ++j) truth.segment<10>(10 * j) *= 0.7 + 0.6 * u(gen);
  for (int i = 0; i < 7; ++i) {
    truth(70 + i) += 0.05 * u(gen);  // armature
    truth(77 + i) += 0.5 * u(gen);   // viscous
    truth(84 + i) += 0.3 * u(gen);   // Coulomb
  }
  const Eigen::VectorXd beta = base.map * truth;
  const solvers::ConsistentParameters c =
      solvers::physically_consistent(base, pi0, beta, sigma_of(beta));
  std::printf("moved %d, largest move %.3g sigma, %d Newton steps (%s)\n", c.moved ? 1 : 0,
              c.largest_move_sigma, c.iterations, c.status.c_str());
  if (c.moved) EXPECT_EQ(c.status, "converged");
  EXPECT_LT(c.largest_move_sigma, 1e-3);
  EXPECT_GE(c.least_eigenvalue.minCoeff(), -1e-12);
  EXPECT_GE(c.standard.tail<21>().minCoeff(), 0.0);
}

TEST(PhysicallyConsistent, ANegativeViscousFrictionIsProjectedToZero) {
  const SerialArmModel<2> arm = planar_two_link(9.81, 0.0, 0.1);
  const solvers::BaseParameterSet base = solvers::base_parameters(arm);
  const Eigen::VectorXd pi0 = standard_parameters(arm);
  Eigen::VectorXd beta = base.map * pi0;
  const Eigen::VectorXd sigma = sigma_of(beta);
  int row = -1;  // the base parameter that is viscous_1 (standard column 11 N)
  for (std::size_t k = 0; k < base.columns.size(); ++k)
    if (base.columns[k] == 22) row = static_cast<int>(k);
  ASSERT_GE(row, 0);
  // viscous_1 enters no other base parameter, and no other standard parameter enters it.
  EXPECT_EQ((base.map.row(row).array() != 0.0).count(), 1);
  EXPECT_EQ((base.map.col(22).array() != 0.0).count(), 1);
  beta(row) = -0.05;
  const solvers::ConsistentParameters c = solvers::physically_consistent(base, pi0, beta, sigma);
  std::printf("%d Newton steps (%s)\n", c.iterations, c.status.c_str());
  EXPECT_TRUE(c.moved);
  EXPECT_EQ(c.status, "converged");
  EXPECT_NEAR(c.base(row), 0.0, 1e-9);
  for (Eigen::Index k = 0; k < beta.size(); ++k)
    if (k != row) EXPECT_LT(std::abs(c.base(k) - beta(k)) / sigma(k), 1e-3) << k;
  EXPECT_NEAR(c.distance_sigma, 0.05 / sigma(row), 1e-3 * 0.05 / sigma(row));
}

TEST(PhysicallyConsistent, ANoisyPandaEstimateIsProjectedOntoConsistentParameters) {
  const SerialArmModel<7> arm = panda_from_urdf();
  solvers::JointRecord r = sum_of_sines(arm, 10.0, 1e-2, 0.5);
  add_torque_noise(r, 0.5, 11);
  solvers::IdentificationOptions o;
  o.cutoff_hz = 0;
  o.margin = 0;
  const solvers::Identification id = solvers::identify(arm, r, o);
  const Eigen::VectorXd pi0 = standard_parameters(arm);
  const solvers::ConsistentParameters c =
      solvers::physically_consistent(id.base, pi0, id.fit.estimate, id.fit.std_dev);
  const double prior_distance =
      (id.model_value - id.fit.estimate).cwiseQuotient(id.fit.std_dev).norm();
  std::printf(
      "moved %d: %.4g sigma from the estimate (the prior: %.4g), largest %.3g sigma, %d "
      "Newton steps (%s)\n",
      c.moved ? 1 : 0, c.distance_sigma, prior_distance, c.largest_move_sigma, c.iterations,
      c.status.c_str());
  EXPECT_TRUE(c.moved);
  EXPECT_EQ(c.status, "converged");
  for (int j = 0; j < 7; ++j) {
    const Eigen::Vector4d l = eigenvalues(solvers::pseudo_inertia(c.standard.segment<10>(10 * j)));
    EXPECT_GE(l(0), -1e-12 * l(3)) << "link " << j + 1;
  }
  EXPECT_GE(c.standard.tail<21>().minCoeff(), 0.0);
  EXPECT_LT((c.base - id.base.map * c.standard).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE(c.distance_sigma, prior_distance);
}

TEST(PhysicallyConsistent, RefusesSizesThatDoNotMatch) {
  const SerialArmModel<2> arm = planar_two_link(9.81, 0.0, 0.1);
  const solvers::BaseParameterSet base = solvers::base_parameters(arm);
  const Eigen::VectorXd pi0 = standard_parameters(arm);
  const Eigen::VectorXd beta = base.map * pi0;
  EXPECT_THROW((void)solvers::physically_consistent(base, pi0.head(20), beta, sigma_of(beta)),
               std::invalid_argument);
  EXPECT_THROW((void)solvers::physically_consistent(base, pi0, beta.head(3), sigma_of(beta)),
               std::invalid_argument);
}

}  // namespace
