// The conformance suite of every model, typed over the plant types: derivative() is finite
// and allocates nothing; without damping, input and drive losses the energy is conserved
// (RK4 drift shrinks with the step as h^4; for the linearized link, its quadratic energy
// about the equilibrium); the input Jacobian B = df/du by central
// differences (rtmanip::linearize) equals the model's own (M^-1 for a torque-driven
// mechanical plant, L^-1 on the currents of the armature arm, eq. (27)'s B for the
// linearized link), and where the model has an analytic state Jacobian, so does A.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/models/elastic_joint_arm.hpp"
#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/models/tendon_master_slave.hpp"
#include "rtmanip/solvers/assumed_modes.hpp"

namespace {

using namespace rtmanip;

// Each case: a lossless plant, a state away from rest, an input, its energy and B.
struct PendulumCase {
  using P = Pendulum<double>;
  static P plant() { return P({1.0, 0.5, 0.0, 9.81}); }
  static P::State state() { return P::State(0.7, -1.2); }
  static double energy(const P& p, const P::State& x) { return p.energy(x); }
  static Matrix<double, 2, 1> input_jacobian(const P& p, const P::State&) {
    Matrix<double, 2, 1> b;
    b << 0.0, 1.0 / (p.params().mass * p.params().length * p.params().length);
    return b;
  }
  /// A = [[0, 1], [-g/l cos(theta), -c/(m l^2)]].
  static bool analytic_a(const P& p, const P::State& x, Matrix<double, 2, 2>& a) {
    const auto& q = p.params();
    a << 0.0, 1.0, -q.g / q.length * std::cos(x(0)), -q.damping / (q.mass * q.length * q.length);
    return true;
  }
  static constexpr double kStep = 2e-4;  // RK4 step of the energy test (s)
};

struct FlexibleLinkCase {
  using P = FlexibleLink<2>;
  static P plant() {
    FlexibleLinkParams<double> p = solvers::paper_table1(1, 1);
    return P(p, solvers::flexible_link_modal_data<2>(p));
  }
  static P::State state() {
    P::State x;
    x << 0.6, 2e-3, -4e-4, 0.5, 0.01, -0.02;
    return x;
  }
  static double energy(const P& p, const P::State& x) { return p.energy(x); }
  static Matrix<double, 6, 1> input_jacobian(const P& p, const P::State& x) {
    Matrix<double, 6, 1> b = Matrix<double, 6, 1>::Zero();
    Vector<double, 3> e1 = Vector<double, 3>::Zero();
    e1(0) = 1.0;
    b.tail<3>() = p.mass_matrix(x.head<3>()).ldlt().solve(e1);
    return b;
  }
  static bool analytic_a(const P&, const P::State&, Matrix<double, 6, 6>&) { return false; }
  static constexpr double kStep = 2e-4;  // RK4 step of the energy test (s)
};

struct FlexibleLinkLinearizedCase {
  using P = FlexibleLinkLinearized<2>;
  static FlexibleLinkLinearization<2, double> lin() {
    const FlexibleLink<2> link = FlexibleLinkCase::plant();
    const auto eq = link.equilibrium_at_angle(0.6);
    return link.linearize_at(eq.q, eq.torque);
  }
  static P plant() { return P(lin()); }
  static P::State state() { return FlexibleLinkCase::state(); }
  // The linearization's own energy. Eq. (27) is M dq'' + K dq = e_1 (u - u0) about the
  // equilibrium (M and K symmetric), so with u = 0 the hub feels the constant torque -u0 and
  // E = 1/2 dq'^T M dq' + 1/2 dq^T K dq + u0 dq_1 is conserved: dE/dt = dq'^T (M dq'' + K dq)
  // + u0 dq_1' = 0.
  static double energy(const P&, const P::State& x) {
    static const FlexibleLinkLinearization<2, double> l = lin();
    const P::State d = x - l.x0;
    const Vector<double, 3> dq = d.head<3>(), dv = d.tail<3>();
    return 0.5 * dv.dot(l.M * dv) + 0.5 * dq.dot(l.K * dq) + l.u0 * dq(0);
  }
  static Matrix<double, 6, 1> input_jacobian(const P&, const P::State&) { return lin().B; }
  static bool analytic_a(const P&, const P::State&, Matrix<double, 6, 6>& a) {
    a = lin().A;  // eq. (27)
    return true;
  }
  static constexpr double kStep = 2e-4;  // RK4 step of the energy test (s)
};

struct ArmatureArmCase {
  using P = ArmatureArm<double>;
  static ArmatureArmParams<double> params() {
    ArmatureArmParams<double> p;
    p.resistance.setZero();          // lossless: no copper loss,
    p.torque_constant = p.back_emf;  // K_T = K_e (SI): power conserving motor
    return p;
  }
  static P plant() { return P(params()); }
  static P::State state() {
    P::State x;
    x << 0.1, 0.9, 0.3, 0.5, -0.4, 0.2, 1.0, -2.0, 0.5;
    return x;
  }
  static double energy(const P& p, const P::State& x) { return p.total_energy(x); }
  static Matrix<double, 9, 3> input_jacobian(const P& p, const P::State&) {
    Matrix<double, 9, 3> b = Matrix<double, 9, 3>::Zero();
    for (int j = 0; j < 3; ++j) b(6 + j, j) = 1.0 / p.params().inductance(j);  // L i' = u - ...
    return b;
  }
  static bool analytic_a(const P&, const P::State&, Matrix<double, 9, 9>&) { return false; }
  static constexpr double kStep = 2e-4;  // RK4 step of the energy test (s)
};

struct MasterSlaveCase {
  using P = TendonMasterSlave<double>;
  static P plant() { return P(MasterSlaveParams<double>{}); }
  static P::State state() {
    P::State x;
    x << 0.1, 0.05, -0.02, 0.03, 1.0, -0.5, 0.2, 0.4;
    return x;
  }
  static double energy(const P& p, const P::State& x) { return p.energy(x); }
  static Matrix<double, 8, 2> input_jacobian(const P& p, const P::State&) {
    Matrix<double, 8, 2> b = Matrix<double, 8, 2>::Zero();
    b(4 + P::kThetaM, 0) = 1.0 / p.params().jm;
    b(4 + P::kThetaS, 1) = 1.0 / p.params().js;
    return b;
  }
  static bool analytic_a(const P&, const P::State&, Matrix<double, 8, 8>&) { return false; }
  // The tendon modes reach 85-120 Hz (omega up to ~760 rad/s): omega h = 0.015.
  static constexpr double kStep = 2e-5;
};

struct DhArmCase {
  using P = DhArm<3, double>;
  static P plant() { return P(paper_three_link_params<double>()); }
  static P::State state() {
    P::State x;
    x << -0.13, -0.43, 1.28, 0.04, 2.5, 0.02;
    return x;
  }
  static double energy(const P& p, const P::State& x) { return p.energy(x); }
  static Matrix<double, 6, 3> input_jacobian(const P& p, const P::State& x) {
    Matrix<double, 6, 3> b = Matrix<double, 6, 3>::Zero();
    b.bottomRows<3>() = p.mass_matrix(x.head<3>()).ldlt().solve(Matrix<double, 3, 3>::Identity());
    return b;
  }
  static bool analytic_a(const P&, const P::State&, Matrix<double, 6, 6>&) { return false; }
  static constexpr double kStep = 2e-4;  // RK4 step of the energy test (s)
};

struct ElasticJointArmCase {
  using P = ElasticJointArm<double>;
  static P plant() {
    ElasticJointArmParams<double> q;  // no motor damping: lossless
    q.stiffness << 80.0, 40.0;
    q.rotor_inertia << 0.3, 0.2;
    return P(q);
  }
  static P::State state() {
    P::State x;
    x << 0.4, -0.7, 0.45, -0.6, 0.8, -1.1, 0.3, 0.5;
    return x;
  }
  static double energy(const P& p, const P::State& x) { return p.energy(x); }
  /// u enters the motors only: theta'' = J^-1 (u - ...).
  static Matrix<double, 8, 2> input_jacobian(const P& p, const P::State&) {
    Matrix<double, 8, 2> b = Matrix<double, 8, 2>::Zero();
    b(6, 0) = 1.0 / p.params().rotor_inertia(0);
    b(7, 1) = 1.0 / p.params().rotor_inertia(1);
    return b;
  }
  static bool analytic_a(const P&, const P::State&, Matrix<double, 8, 8>&) { return false; }
  // The stiffest spring-rotor mode: sqrt(k / J) ~ 16 rad/s, omega h = 3e-3.
  static constexpr double kStep = 2e-4;
};

template <class Case>
class ModelConformance : public ::testing::Test {};

using Cases = ::testing::Types<PendulumCase, FlexibleLinkCase, FlexibleLinkLinearizedCase,
                               ArmatureArmCase, MasterSlaveCase, DhArmCase, ElasticJointArmCase>;
TYPED_TEST_SUITE(ModelConformance, Cases);

TYPED_TEST(ModelConformance, DerivativeIsFiniteAndDoesNotAllocate) {
  using P = typename TypeParam::P;
  const P p = TypeParam::plant();
  const typename P::State x = TypeParam::state();
  const typename P::Input u = P::Input::Constant(0.3);
  typename P::State acc = P::State::Zero();
  typename P::Output y = P::Output::Zero();
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 100; ++k) {
      acc += p.derivative(0.01 * k, x, u);
      y += p.output(0.0, x);
    }
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_TRUE(acc.allFinite());
  EXPECT_TRUE(y.allFinite());
}

TYPED_TEST(ModelConformance, EnergyIsConservedWithoutLossesAndInput) {
  using P = typename TypeParam::P;
  const P p = TypeParam::plant();
  const typename P::State x0 = TypeParam::state();
  const double e0 = TypeParam::energy(p, x0);
  ASSERT_TRUE(std::isfinite(e0));
  const typename P::Input u = P::Input::Zero();
  // RK4 over 0.2 s (0.02 s for the stiff tendons) at two steps: the drift is small and
  // falls like h^4.
  const double span = 1000.0 * TypeParam::kStep;
  const auto drift = [&](double h) {
    typename P::State x = x0;
    double worst = 0.0;
    const int n = static_cast<int>(std::lround(span / h));
    for (int k = 0; k < n; ++k) {
      x = Rk4::step(p, k * h, x, u, h);
      worst = std::max(worst, std::abs(TypeParam::energy(p, x) - e0));
    }
    return worst;
  };
  const double coarse = drift(TypeParam::kStep), fine = drift(TypeParam::kStep / 2);
  const double scale = std::max(std::abs(e0), 1e-6);
  EXPECT_LT(coarse / scale, 1e-6) << "E0 = " << e0;
  // Halving h divides an RK4 error by about 16; round-off stops it near 1e-13.
  EXPECT_TRUE(fine < coarse / 8.0 || fine / scale < 1e-12) << coarse << " -> " << fine;
}

TYPED_TEST(ModelConformance, LinearizationMatchesTheModelsOwnJacobians) {
  using P = typename TypeParam::P;
  const P p = TypeParam::plant();
  const typename P::State x = TypeParam::state();
  const typename P::Input u = P::Input::Constant(0.2);
  const auto lin = linearize(p, 0.0, x, u);
  ASSERT_TRUE(lin.ok);
  const auto b = TypeParam::input_jacobian(p, x);
  const double bs = std::max(1.0, b.cwiseAbs().maxCoeff());
  EXPECT_LT((lin.B - b).cwiseAbs().maxCoeff() / bs, 1e-7) << "B numeric\n"
                                                          << lin.B << "\nanalytic\n"
                                                          << b;
  Matrix<double, P::kStates, P::kStates> a;
  if (TypeParam::analytic_a(p, x, a)) {
    const double as = std::max(1.0, a.cwiseAbs().maxCoeff());
    EXPECT_LT((lin.A - a).cwiseAbs().maxCoeff() / as, 1e-7) << "A numeric\n"
                                                            << lin.A << "\nanalytic\n"
                                                            << a;
  }
}

}  // namespace
