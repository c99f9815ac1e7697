// DH arm dynamics: RNEA against a hand-derived Lagrangian two-link planar arm, structural
// properties of M and C for the seed-003 arm, gravity and kinetic energy against
// independent kinematic computations, energy conservation under CVODE, zero allocations.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

#include "alloc_counter.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/solvers/cvode.hpp"

namespace {
using namespace rtmanip;

// Two-link planar arm in a vertical plane: joint axes along z0, gravity along -y0, angles
// measured from x0. Link i: length l_i, centre of mass at lc_i from joint i on the link
// axis, inertia about the centre of mass diag(Ixx, Iyy, Izz) (only Izz matters in the plane).
struct Planar2 {
  double l1 = 0.7, l2 = 0.5, lc1 = 0.3, lc2 = 0.2, m1 = 2.3, m2 = 1.7;
  double I1 = 0.11, I2 = 0.07, g = 9.81;

  [[nodiscard]] DhArmParams<2> params() const {
    DhArmParams<2> p;
    p.links[0].a = l1;
    p.links[0].mass = m1;
    p.links[0].com = Vector3<double>(lc1 - l1, 0, 0);  // frame 1 sits at the distal end
    p.links[0].inertia_com = Vector3<double>(0.05, 0.09, I1).asDiagonal();
    p.links[1].a = l2;
    p.links[1].mass = m2;
    p.links[1].com = Vector3<double>(lc2 - l2, 0, 0);
    p.links[1].inertia_com = Vector3<double>(0.03, 0.06, I2).asDiagonal();
    p.gravity = Vector3<double>(0, -g, 0);
    return p;
  }
  // Lagrangian: T = 1/2 qd^T M qd, V = g (m1 lc1 s1 + m2 (l1 s1 + lc2 s12)).
  [[nodiscard]] Eigen::Matrix2d M(const Eigen::Vector2d& q) const {
    const double c2 = std::cos(q(1));
    Eigen::Matrix2d m;
    m(0, 0) = m1 * lc1 * lc1 + I1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I2;
    m(0, 1) = m(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2;
    m(1, 1) = m2 * lc2 * lc2 + I2;
    return m;
  }
  // Christoffel symbols of M.
  [[nodiscard]] Eigen::Matrix2d C(const Eigen::Vector2d& q, const Eigen::Vector2d& qd) const {
    const double h = m2 * l1 * lc2 * std::sin(q(1));
    Eigen::Matrix2d c;
    c << -h * qd(1), -h * (qd(0) + qd(1)), h * qd(0), 0.0;
    return c;
  }
  [[nodiscard]] Eigen::Vector2d G(const Eigen::Vector2d& q) const {
    const double c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
    return Eigen::Vector2d((m1 * lc1 + m2 * l1) * g * c1 + m2 * lc2 * g * c12, m2 * lc2 * g * c12);
  }
};

TEST(DhArmPlanar, RneaMatchesHandDerivedLagrangian) {
  const Planar2 ref;
  const DhArm<2> arm(ref.params());
  ASSERT_TRUE(ref.params().validate());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector2d q(U(rng), U(rng)), qd(U(rng), U(rng)), qdd(U(rng), U(rng));
    const Eigen::Vector2d tau_ref = ref.M(q) * qdd + ref.C(q, qd) * qd + ref.G(q);
    // Both sides are O(10) N m; 1e-12 absolute is a few hundred ulps: round-off only.
    EXPECT_LT((arm.inverse_dynamics(q, qd, qdd) - tau_ref).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((arm.mass_matrix(q) - ref.M(q)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((arm.coriolis_matrix(q, qd) - ref.C(q, qd)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((arm.gravity(q) - ref.G(q)).cwiseAbs().maxCoeff(), 1e-12);
    // Forward dynamics inverts inverse dynamics.
    EXPECT_LT((arm.forward_dynamics(q, qd, tau_ref) - qdd).cwiseAbs().maxCoeff(), 1e-11);
  }
}

TEST(DhArmPlanar, ForwardKinematicsOfTheTip) {
  const Planar2 ref;
  const DhArm<2> arm(ref.params());
  const Eigen::Vector2d q(0.4, -1.1);
  const Vector3<double> tip = arm.end_effector(q);
  EXPECT_NEAR(tip(0), ref.l1 * std::cos(q(0)) + ref.l2 * std::cos(q(0) + q(1)), 1e-15);
  EXPECT_NEAR(tip(1), ref.l1 * std::sin(q(0)) + ref.l2 * std::sin(q(0) + q(1)), 1e-15);
  EXPECT_NEAR(tip(2), 0.0, 1e-15);
}

// ---- The seed-003 arm ----------------------------------------------------------------
using Arm3 = DhArm<3>;
using J3 = Eigen::Vector3d;

Arm3 paper_arm(GyrationAbout about = GyrationAbout::link_origin) {
  return Arm3(paper_three_link_params<double>(about));
}

std::vector<J3> random_joints(int n, unsigned seed, double span) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-span, span);
  std::vector<J3> out;
  for (int i = 0; i < n; ++i) out.emplace_back(U(rng), U(rng), U(rng));
  return out;
}

TEST(DhArmPaper, ParametersArePhysicalInBothReadings) {
  EXPECT_TRUE(paper_three_link_params<double>(GyrationAbout::link_origin).validate());
  EXPECT_TRUE(paper_three_link_params<double>(GyrationAbout::com).validate());
}

TEST(DhArmPaper, MassMatrixIsSymmetricPositiveDefinite) {
  for (auto about : {GyrationAbout::link_origin, GyrationAbout::com}) {
    const Arm3 arm = paper_arm(about);
    for (const J3& q : random_joints(100, 11, M_PI)) {
      const Eigen::Matrix3d M = arm.mass_matrix(q);
      EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
      EXPECT_GT(es.eigenvalues().minCoeff(), 1e-3);  // kg m^2; the smallest link inertia ~1e-2
    }
  }
}

TEST(DhArmPaper, MassMatrixColumnsAreRneaDifferences) {
  // M e_j = RNEA(q, qd, e_j) - RNEA(q, qd, 0) for any qd: a consistency check of the two
  // code paths (the velocity pass and the zero-velocity pass).
  const Arm3 arm = paper_arm();
  const auto qs = random_joints(20, 3, 2.0);
  const auto qds = random_joints(20, 4, 3.0);
  for (std::size_t k = 0; k < qs.size(); ++k) {
    const Eigen::Matrix3d M = arm.mass_matrix(qs[k]);
    const J3 b = arm.bias(qs[k], qds[k]);
    for (int j = 0; j < 3; ++j) {
      const J3 col = arm.inverse_dynamics(qs[k], qds[k], J3::Unit(j)) - b;
      EXPECT_LT((col - M.col(j)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(DhArmPaper, MdotMinusTwoCIsSkewSymmetric) {
  const Arm3 arm = paper_arm();
  const auto qs = random_joints(30, 5, M_PI);
  const auto qds = random_joints(30, 6, 4.0);
  for (std::size_t k = 0; k < qs.size(); ++k) {
    // M_dot along qd by central differences: truncation ~eps^2 |M'''| ~ 1e-12, round-off
    // ~1e-16 |M| / eps ~ 1e-10 with eps = 1e-6; 1e-8 leaves two decades of margin while a
    // wrong C (e.g. its transpose) gives O(1) errors.
    const double eps = 1e-6;
    const Eigen::Matrix3d Md =
        (arm.mass_matrix(qs[k] + eps * qds[k]) - arm.mass_matrix(qs[k] - eps * qds[k])) / (2 * eps);
    const Eigen::Matrix3d S = Md - 2.0 * arm.coriolis_matrix(qs[k], qds[k]);
    EXPECT_LT((S + S.transpose()).cwiseAbs().maxCoeff(), 1e-8);
    // C qd is the velocity term of RNEA.
    const J3 h = arm.bias(qs[k], qds[k]) - arm.gravity(qs[k]);
    EXPECT_LT((arm.coriolis_matrix(qs[k], qds[k]) * qds[k] - h).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(DhArmPaper, GravityIsTheGradientOfThePotential) {
  // g(q) from RNEA against dV/dq from forward kinematics alone (central differences, error
  // ~1e-12 with h = 1e-6 on V ~ 10 J; tolerance 1e-7 N m).
  const Arm3 arm = paper_arm();
  for (const J3& q : random_joints(30, 8, M_PI)) {
    J3 grad;
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      grad(j) =
          (arm.potential_energy(q + h * J3::Unit(j)) - arm.potential_energy(q - h * J3::Unit(j))) /
          (2 * h);
    }
    EXPECT_LT((arm.gravity(q) - grad).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(DhArmPaper, KineticEnergyMatchesRigidBodyVelocities) {
  // 1/2 qd^T M qd against sum 1/2 m |v_c|^2 + 1/2 w^T I_c w with v_c and w from forward
  // kinematics differentiated numerically (central differences, relative error ~1e-9).
  const Arm3 arm = paper_arm();
  const auto& P = arm.params();
  const auto qs = random_joints(20, 9, M_PI);
  const auto qds = random_joints(20, 10, 3.0);
  for (std::size_t k = 0; k < qs.size(); ++k) {
    const double h = 1e-6;
    const auto cp = arm.com_positions(qs[k] + h * qds[k]);
    const auto cm = arm.com_positions(qs[k] - h * qds[k]);
    const auto fp = arm.forward_kinematics(qs[k] + h * qds[k]);
    const auto fm = arm.forward_kinematics(qs[k] - h * qds[k]);
    const auto f0 = arm.forward_kinematics(qs[k]);
    double T = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      const Vector3<double> v = (cp[i] - cm[i]) / (2 * h);
      const Eigen::Matrix3d Rdot = (fp[i].R - fm[i].R) / (2 * h);
      const Eigen::Matrix3d W = f0[i].R.transpose() * Rdot;  // body angular velocity, skew
      const Vector3<double> w(W(2, 1), W(0, 2), W(1, 0));
      T += 0.5 * P.links[i].mass * v.squaredNorm() + 0.5 * w.dot(P.links[i].inertia_com * w);
    }
    EXPECT_NEAR(arm.kinetic_energy(qs[k], qds[k]), T, 1e-8 * (1.0 + T));
  }
}

TEST(DhArmPaper, EnergyIsConservedUnforcedUnderCvode) {
  // U = 0, no friction: E = T + V is a constant of motion. CVODE (BDF) at rtol 1e-12,
  // atol 1e-14 over 2 s of large swings; the drift must stay below 1e-9 of the energy scale
  // (|E| plus the largest kinetic energy reached), i.e. integration error only.
  const Arm3 arm = paper_arm();
  Arm3::State x0;
  x0 << 0.3, -0.4, 1.2, 1.0, -2.0, 3.0;
  std::vector<double> times;
  for (int k = 0; k <= 200; ++k) times.push_back(0.01 * k);
  solvers::CvodeOptions opt;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  opt.max_steps = 1000000;
  const auto xs = solvers::integrate_open_loop(arm, x0, Arm3::Input::Zero(), times, opt);
  ASSERT_EQ(xs.size(), times.size());
  const double e0 = arm.energy(x0);
  double tmax = 0.0, drift = 0.0;
  for (const auto& x : xs) {
    tmax = std::max(tmax, arm.kinetic_energy(x.head<3>(), x.tail<3>()));
    drift = std::max(drift, std::abs(arm.energy(x) - e0));
  }
  EXPECT_GT(tmax, 1.0);  // the motion is not trivial
  EXPECT_LT(drift, 1e-9 * (std::abs(e0) + tmax)) << "drift " << drift;
}

TEST(DhArmPaper, DerivativeDoesNotAllocate) {
  const Arm3 arm = paper_arm();
  Arm3::State x;
  x << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  const Arm3::Input u(1.0, 2.0, 3.0);
  Arm3::State acc = Arm3::State::Zero();
  {
    rtmanip::test::AllocationCounter guard;
    for (int k = 0; k < 100; ++k) acc += arm.derivative(0.0, x, u);
    acc(0) += arm.coriolis_matrix(x.head<3>(), x.tail<3>())(0, 0) + arm.energy(x);
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(acc.allFinite());
}

TEST(DhArmPaper, FloatCompilesAndAgreesWithDouble) {
  EXPECT_TRUE(paper_three_link_params<float>().validate());
  const DhArm<3, float> armf(paper_three_link_params<float>());
  const Arm3 arm = paper_arm();
  Eigen::Matrix<float, 6, 1> xf;
  xf << 0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f;
  const Eigen::Vector3f uf(1.0f, 2.0f, 3.0f);
  const auto df = armf.derivative(0.0f, xf, uf);
  const auto dd = arm.derivative(0.0, xf.cast<double>(), uf.cast<double>());
  // float carries ~7 digits; accelerations are O(10) rad/s^2.
  EXPECT_LT((df.cast<double>() - dd).cwiseAbs().maxCoeff(),
            1e-3 * (1.0 + dd.cwiseAbs().maxCoeff()));
}

}  // namespace
