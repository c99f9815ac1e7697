// Tendon-driven joint (eq. 1) and its reduction (eq. 2), and the master-slave plant (eq. 3):
// structure, contact law, events, operator motion, energy, allocations, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

#include "alloc_counter.hpp"
#include "rtmanip/analysis/master_slave_modes.hpp"
#include "rtmanip/control/bilateral_pd.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/tendon_master_slave.hpp"

namespace {
using namespace rtmanip;
using Ms = TendonMasterSlave<double>;

constexpr double kPi = 3.14159265358979323846;

// Natural frequencies (rad/s, ascending) of M q'' + K q = 0.
template <int N>
Vector<double, N> frequencies(const SquareMatrix<double, N>& m, const SquareMatrix<double, N>& k) {
  Eigen::GeneralizedSelfAdjointEigenSolver<SquareMatrix<double, N>> es(k, m);
  Vector<double, N> w;
  for (int i = 0; i < N; ++i) w(i) = std::sqrt(std::max(es.eigenvalues()(i), 0.0));
  return w;
}

TEST(TendonJoint, EqualRadiiCondenseToEquation2) {
  TendonJointParams<double> p;
  p.k_a = 3.0e5;
  p.k_b = 1.2e5;
  const double r = 0.015;
  p.r_motor = p.r_a = p.r_b = p.r_link = r;
  const double k = equivalent_tendon_stiffness(p.k_a, p.k_b, r);
  EXPECT_NEAR(k, 2 * r * r * 3.0e5 * 1.2e5 / (4.2e5), 1e-12 * k);
  const auto kc = p.condensed_stiffness();
  // Static condensation is exact algebra: equal to eq. (2) to rounding.
  EXPECT_NEAR(kc(0, 0), k, 1e-12 * k);
  EXPECT_NEAR(kc(0, 1), -k, 1e-12 * k);
  EXPECT_NEAR(kc(1, 0), -k, 1e-12 * k);
  EXPECT_NEAR(kc(1, 1), k, 1e-12 * k);
}

TEST(TendonJoint, UnequalRadiiDoNotReduceToEquation2) {
  TendonJointParams<double> p;
  p.r_a = 0.04;  // a 2:1 reduction stage
  const auto kc = p.condensed_stiffness();
  // With a reduction the condensed matrix is no longer [[K, -K], [-K, K]].
  EXPECT_GT(std::abs(kc(0, 0) + kc(0, 1)), 1e-3 * kc(0, 0));
  EXPECT_NEAR(kc(0, 1), kc(1, 0), 1e-12 * kc(0, 0));  // still symmetric
}

TEST(TendonJoint, ReducerInertiaToZeroConvergesToEquation2) {
  TendonJointParams<double> p;  // equal radii
  const double k = equivalent_tendon_stiffness(p.k_a, p.k_b, p.r_motor);
  const double w2 = std::sqrt(k * (1.0 / p.motor_inertia + 1.0 / p.link_inertia));  // eq. (2)
  double prev_err = 1.0;
  for (double jr : {1e-5, 1e-6, 1e-7, 1e-8}) {
    p.reducer_inertia = jr;
    const auto w = frequencies<3>(p.mass_matrix(), p.stiffness_matrix());
    EXPECT_LT(w(0), 1e-6 * w2);  // rigid-body mode
    const double err = std::abs(w(1) - w2) / w2;
    // The error is O(J_r): it must shrink by about 10x per decade (at least 5x).
    EXPECT_LT(err, prev_err / 5.0) << "J_r = " << jr;
    prev_err = err;
  }
  EXPECT_LT(prev_err, 1e-5);
}

TEST(TendonJoint, FreeVibrationConservesEnergyRk4) {
  TendonJointParams<double> p;
  p.reducer_inertia = 1e-4;
  const TendonJoint<double> j(p);
  TendonJoint<double>::State x;
  x << 0.01, -0.004, 0.002, 0, 0.5, 0;
  const double e0 = j.energy(x);
  const TendonJoint<double>::Input u = TendonJoint<double>::Input::Zero();
  // The fastest mode is ~2.7e3 rad/s; h = 1e-6 s gives RK4 energy drift ~ (w h)^5 per step.
  for (int k = 0; k < 20000; ++k) x = Rk4::step(j, 1e-6 * k, x, u, 1e-6);
  EXPECT_NEAR(j.energy(x), e0, 1e-9 * e0);
}

TEST(MasterSlave, DerivativeMatchesClosedLoopMatrixOfEquation5) {
  // The plant driven by the bilateral PD (measured rates) must equal x' = A x with A built
  // from eq. (5) with the errata's sign: this checks the plant, the controller and the sign.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  MasterSlaveParams<double> p;
  p.ks = 158.4;
  p.cm = 0.003;
  p.cs = 0.002;
  const Ms plant(p);
  for (double alpha : {0.0, 0.1, 1.0}) {
    BilateralPdParams<double> bp;
    bp.kp = 2.5;
    bp.kd = 0.3;
    bp.alpha = alpha;
    BilateralPd<double> pd(bp, 1e-3);
    const auto a = master_slave::closed_loop_matrix(p, bp.kp, bp.kd, alpha);
    for (int trial = 0; trial < 5; ++trial) {
      Ms::State x;
      for (int i = 0; i < 8; ++i) x(i) = d(rng);
      const Ms::Input u = pd.step(plant.output(0.0, x), {});
      const Ms::State f = plant.derivative(0.0, x, u);
      const Ms::State f_lin = a * x;
      EXPECT_LT((f - f_lin).norm(), 1e-9 * f_lin.norm()) << "alpha " << alpha;
    }
  }
}

TEST(MasterSlave, RigidMotionHasNoAcceleration) {
  const Ms plant{MasterSlaveParams<double>{}};
  Ms::State x;
  x << 0.3, 0.3, 0.3, 0.3, 1.0, 1.0, 1.0, 1.0;
  const Ms::State f = plant.derivative(0.0, x, Ms::Input::Zero());
  EXPECT_EQ(f.tail<4>().norm(), 0.0);
  EXPECT_EQ(f.head<4>(), x.tail<4>());
}

TEST(MasterSlave, OutputIsOnlyTheDrives) {
  const Ms plant{MasterSlaveParams<double>{}};
  Ms::State x;
  x << 1, 2, 3, 4, 5, 6, 7, 8;
  EXPECT_EQ(plant.output(0.0, x), Ms::Output(2, 3, 6, 7));
}

TEST(MasterSlave, WallPushesOnlyAndJumpsToDampingAtImpact) {
  WallParams<double> w{true, 0.1, 20.0, 10.0};
  const Ms plant(MasterSlaveParams<double>{}, {}, w);
  Ms::State x = Ms::State::Zero();
  x(3) = 0.05;  // before the wall
  x(7) = 1.0;
  EXPECT_EQ(plant.contact_torque(x), 0.0);
  x(3) = 0.1 + 1e-12;  // at the contact instant: Cc v
  EXPECT_NEAR(plant.contact_torque(x), 10.0, 1e-9);
  x(3) = 0.12;
  x(7) = 0.0;  // static: Kc d
  EXPECT_NEAR(plant.contact_torque(x), 20.0 * 0.02, 1e-12);
  x(7) = -1.0;  // fast rebound: Kc d + Cc v < 0 -> clipped, never pulls
  EXPECT_EQ(plant.contact_torque(x), 0.0);
  // and tau_e enters the slave link with the opposite sign
  x(7) = 0.0;
  const Ms::State f = plant.derivative(0.0, x, Ms::Input::Zero());
  const MasterSlaveParams<double> p;
  EXPECT_NEAR(f(7), (-20.0 * 0.02 + p.ks * (0.0 - 0.12)) / p.j2, 1e-9);
}

TEST(MasterSlave, EventsChangeSignAtContactAndClip) {
  WallParams<double> w{true, 0.1, 20.0, 10.0};
  const Ms plant(MasterSlaveParams<double>{}, {}, w);
  Ms::State x = Ms::State::Zero();
  x(3) = 0.09;
  x(7) = 0.0;
  EXPECT_LT(plant.events(0.0, x)(0), 0.0);
  x(3) = 0.11;
  EXPECT_GT(plant.events(0.0, x)(0), 0.0);
  EXPECT_GT(plant.events(0.0, x)(1), 0.0);
  x(7) = -1.0;
  EXPECT_LT(plant.events(0.0, x)(1), 0.0);
  const Ms no_wall{MasterSlaveParams<double>{}};
  EXPECT_EQ(no_wall.events(0.0, x), (Vector<double, 2>(1.0, 1.0)));
}

TEST(MasterSlave, PrescribedMotionFollowsTheFilteredStep) {
  for (int order : {1, 2}) {
    OperatorParams<double> op;
    op.mode = OperatorMode::prescribed_motion;
    op.step_amplitude = 10 * kPi / 180;
    op.filter_bandwidth_hz = 1.0;
    op.filter_order = order;
    // Rate and acceleration are the derivatives of the position (central differences).
    for (double t : {0.05, 0.2, 0.7}) {
      const double dt = 1e-6;
      const auto a = filtered_step(op, t - dt), b = filtered_step(op, t),
                 c = filtered_step(op, t + dt);
      EXPECT_NEAR(b.rate, (c.position - a.position) / (2 * dt), 1e-7) << order;
      EXPECT_NEAR(b.acceleration, (c.rate - a.rate) / (2 * dt), 1e-5) << order;
    }
    EXPECT_NEAR(filtered_step(op, 20.0).position, op.step_amplitude, 1e-12);
    EXPECT_EQ(filtered_step(op, -0.1).position, 0.0);
    // The -3 dB bandwidth: |H(j w_c)| = 1/sqrt(2) for both filters at w_c = 2 pi f_c.
    const std::complex<double> s(0.0, 2 * kPi * op.filter_bandwidth_hz);
    const double w = 2 * kPi;
    const std::complex<double> h =
        order == 1 ? w / (s + w) : w * w / (s * s + std::sqrt(2.0) * w * s + w * w);
    EXPECT_NEAR(std::abs(h), 1 / std::sqrt(2.0), 1e-12);
    const Ms plant(MasterSlaveParams<double>{}, op);
    const Ms::State x0 = plant.consistent_state(0.0, Ms::State::Zero());
    EXPECT_EQ(x0(4), order == 1 ? op.step_amplitude * w : 0.0);
  }
}

TEST(MasterSlave, EnergyIsConservedWithoutControlRk4) {
  const Ms plant{MasterSlaveParams<double>{}};
  Ms::State x;
  x << 0.1, 0.0, 0.02, -0.03, 0, 0.4, 0, 0;
  const double e0 = plant.energy(x);
  const Ms::Input u = Ms::Input::Zero();
  // w_max = 532 rad/s, h = 1e-5: RK4's energy error per period ~ (w h)^4 / 120.
  for (int k = 0; k < 100000; ++k) x = Rk4::step(plant, 1e-5 * k, x, u, 1e-5);
  EXPECT_NEAR(plant.energy(x), e0, 1e-9 * e0);
}

TEST(MasterSlave, DerivativeDoesNotAllocate) {
  const Ms plant(MasterSlaveParams<double>{}, {}, WallParams<double>{true, 0.0, 20.0, 10.0});
  const TendonJoint<double> joint{TendonJointParams<double>{}};
  Ms::State x = Ms::State::Constant(0.01);
  TendonJoint<double>::State xj = TendonJoint<double>::State::Constant(0.01);
  double sink = 0;
  {
    test::AllocationCounter guard;
    for (int i = 0; i < 10; ++i) {
      sink += plant.derivative(0.001 * i, x, Ms::Input(0.1, -0.1)).sum();
      sink += plant.output(0.0, x).sum() + plant.energy(x) + plant.events(0.0, x).sum();
      sink += joint.derivative(0.0, xj, TendonJoint<double>::Input::Constant(0.1)).sum();
    }
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(MasterSlave, FloatCompilesAndAgrees) {
  const TendonMasterSlave<float> pf{MasterSlaveParams<float>{}};
  const Ms pd{MasterSlaveParams<double>{}};
  TendonMasterSlave<float>::State xf = TendonMasterSlave<float>::State::Constant(0.01f);
  xf(0) = 0.1f;
  const Ms::State xd = xf.cast<double>();
  const auto ff = pf.derivative(0.0f, xf, TendonMasterSlave<float>::Input(0.1f, 0.0f));
  const auto fd = pd.derivative(0.0, xd, Ms::Input(0.1, 0.0));
  EXPECT_LT((ff.cast<double>() - fd).norm(), 1e-4 * fd.norm());
  const TendonJoint<float> jf{TendonJointParams<float>{}};
  EXPECT_TRUE(
      jf.derivative(0.0f, TendonJoint<float>::State::Zero(), TendonJoint<float>::Input::Zero())
          .allFinite());
}

TEST(MasterSlave, BadParametersGiveClearErrors) {
  MasterSlaveParams<double> p;
  p.ks = -1.0;
  Validation c = p.validate();
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(std::string(c.key), "ks");
  p = {};
  p.j2 = 0.0;
  c = p.validate();
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(std::string(c.key), "j2");
  p = {};
  p.cm = std::nan("");
  EXPECT_FALSE(p.validate().ok);
  EXPECT_TRUE(MasterSlaveParams<double>{}.validate().ok);
  WallParams<double> w{true, 0.0, -5.0, 1.0};
  EXPECT_FALSE(Ms(MasterSlaveParams<double>{}, {}, w).validate().ok);
  OperatorParams<double> op;
  op.mode = OperatorMode::prescribed_motion;
  op.filter_order = 3;
  EXPECT_FALSE(Ms(MasterSlaveParams<double>{}, op).validate().ok);
  TendonJointParams<double> jp;
  jp.reducer_inertia = 0.0;
  EXPECT_FALSE(jp.validate().ok);
  jp = {};
  jp.k_a = -1;
  EXPECT_FALSE(jp.validate().ok);
}

}  // namespace
