// The base parameters (rtmanip/solvers/base_parameters.hpp), against the closed form of a
// planar two-link arm and an independent rank:
//   - the planar arm (two revolute joints about z, link 2's joint l1 along link 1's x):
//     its rigid-body columns have the base set derived by hand, ZZ1 + m2 l1^2,
//     MX1 + m2 l1, MY1, ZZ2, MX2, MY2 with gravity in the plane (6), and without gravity
//     the first moments of link 1 drop out (4): the ranks are 6 and 4;
//   - the changes of parameters that leave every torque alone by that derivation (m2 up by
//     e with ZZ1 down by e l1^2 and MX1 by e l1; MZ, the other inertia entries; the
//     armature of joint 1 against ZZ1) lie in the kernel of the map K, and a change of a
//     base combination (ZZ2) does not;
//   - with the joint columns the rank is 6 + 1 + 4 = 11: joint 1's armature adds to ZZ1
//     (the same column), joint 2's does not, and the four friction columns are their own;
//   - Y pi = Y_b (K pi) at states the set was not computed from;
//   - on the UR5, the Panda and the mixed arm, the rank equals that of an SVD of the
//     regressor stacked at other states.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include <Eigen/SVD>

#include "../serial_arm/arms.hpp"
#include "rtmanip/solvers/base_parameters.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;

template <int N>
Eigen::MatrixXd stacked(const SerialArmModel<N>& model, int samples, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SerialArmData<N> data;
  Eigen::MatrixXd W(samples * N, kRegressorColumns<N>);
  for (int k = 0; k < samples; ++k) {
    Vector<double, N> q, qd, qdd;
    for (int i = 0; i < N; ++i) {
      q(i) = 3.0 * u(gen);
      qd(i) = 2.0 * u(gen);
      qdd(i) = 5.0 * u(gen);
    }
    W.middleRows(k * N, N) = joint_torque_regressor(model, data, q, qd, qdd);
  }
  return W;
}

// Standard columns of the planar arm (link j = 0, 1: 10 j + k).
constexpr int m(int j) { return 10 * j; }
constexpr int mx(int j) { return 10 * j + 1; }
constexpr int mz(int j) { return 10 * j + 3; }
constexpr int ixx(int j) { return 10 * j + 4; }
constexpr int zz(int j) { return 10 * j + 9; }
constexpr int armature(int j) { return 20 + j; }

TEST(BaseParameters, ThePlanarArmsRigidSetIsTheClosedForm) {
  for (const double g : {9.81, 0.0}) {
    const Eigen::MatrixXd W = stacked(planar_two_link(g, 0.0, 0.0), 60, 3).leftCols(20);
    const solvers::BaseParameterSet b = solvers::base_parameters_of(W);
    EXPECT_EQ(b.rank, g > 0 ? 6 : 4) << "g = " << g;
    // Torque-free changes by the derivation: K maps them to zero.
    Eigen::VectorXd d = Eigen::VectorXd::Zero(20);
    d(m(1)) = 1.0;
    d(zz(0)) = -kPlanarL1 * kPlanarL1;
    d(mx(0)) = -kPlanarL1;
    EXPECT_LT((b.map * d).norm(), 1e-9 * b.map.norm()) << g;
    for (const int c : {mz(0), mz(1), ixx(0), ixx(1), ixx(1) + 1, ixx(1) + 2}) {
      EXPECT_LT(b.map.col(c).norm(), 1e-9 * b.map.norm()) << "column " << c << " g = " << g;
      EXPECT_LT(W.col(c).norm(), 1e-12 * W.norm()) << c;
    }
    if (g == 0.0) {
      // Link 1's first moments: no torque without gravity.
      EXPECT_LT(b.map.col(mx(0)).norm(), 1e-9 * b.map.norm());
      EXPECT_LT(b.map.col(mx(0) + 1).norm(), 1e-9 * b.map.norm());
    }
    // A base combination does change the torques.
    EXPECT_GT(b.map.col(zz(1)).norm(), 0.5);
  }
}

TEST(BaseParameters, TheJointColumnsAddArmatureTwoAndTheFriction) {
  const SerialArmModel<2> arm = planar_two_link(9.81, 0.01, 0.2);
  const Eigen::MatrixXd W = stacked(arm, 60, 4);
  const solvers::BaseParameterSet b = solvers::base_parameters_of(W);
  EXPECT_EQ(b.rank, 11);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(26);
  d(zz(0)) = 1.0;
  d(armature(0)) = -1.0;
  EXPECT_LT((b.map * d).norm(), 1e-9 * b.map.norm());
  EXPECT_GT(b.map.col(armature(1)).norm(), 0.5);
  // Y pi = Y_b (K pi) at other states.
  const Eigen::MatrixXd V = stacked(arm, 20, 99);
  const Vector<double, 26> pi = standard_parameters(arm);
  Eigen::MatrixXd Vb(V.rows(), b.rank);
  for (int k = 0; k < b.rank; ++k) Vb.col(k) = V.col(b.columns[static_cast<std::size_t>(k)]);
  const Eigen::VectorXd tau = V * pi;
  EXPECT_LT((Vb * (b.map * pi) - tau).cwiseAbs().maxCoeff(), 1e-10 * tau.cwiseAbs().maxCoeff());
}

template <int N>
void expect_rank_of_an_svd(const SerialArmModel<N>& model, const char* name) {
  const solvers::BaseParameterSet b = solvers::base_parameters(model);
  const Eigen::MatrixXd W = stacked(model, 100, 1234);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(W);
  const Eigen::VectorXd s = svd.singularValues();
  const int rank = static_cast<int>((s.array() > 1e-9 * s(0)).count());
  EXPECT_EQ(b.rank, rank) << name;
  // Printed for docs/serial_arm.md: the count and how well 100 random states excite it.
  std::printf("%s: %d base parameters of %d, pivot ratio %.3g\n", name, b.rank,
              kRegressorColumns<N>, b.pivot_ratio);
  const Vector<double, kRegressorColumns<N>> pi = standard_parameters(model);
  Eigen::MatrixXd Wb(W.rows(), b.rank);
  for (int k = 0; k < b.rank; ++k) Wb.col(k) = W.col(b.columns[static_cast<std::size_t>(k)]);
  const Eigen::VectorXd tau = W * pi;
  EXPECT_LT((Wb * (b.map * pi) - tau).cwiseAbs().maxCoeff(), 1e-9 * tau.cwiseAbs().maxCoeff())
      << name;
}

TEST(BaseParameters, TheShippedArmsRankIsAnSvdsRank) {
  expect_rank_of_an_svd(ur5_from_urdf(), "UR5");
  expect_rank_of_an_svd(panda_from_urdf(), "Panda");
  expect_rank_of_an_svd(mixed_arm(), "mixed arm");
}

TEST(BaseParameters, NamesTheColumns) {
  const std::vector<std::string> n = solvers::standard_parameter_names(2);
  ASSERT_EQ(n.size(), 26u);
  EXPECT_EQ(n[0], "m_1");
  EXPECT_EQ(n[9], "I_zz_1");
  EXPECT_EQ(n[11], "m c_x_2");
  EXPECT_EQ(n[20], "armature_1");
  EXPECT_EQ(n[25], "coulomb_2");
}

}  // namespace
