// The per-sample pole-selection controller of seed 003 (section 4): the worst joint at its
// limit, limits respected over the paper's cases A-C at T = 10, 15, 20 ms, the arm reaches
// X_f, bounded evaluation count, zero allocation, faults and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "paper_cases.hpp"
#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test::seed003;
using Ctl = NearMinTimeController<double, 3>;

NearMinTimeParams<double, 3> paper_params() {
  NearMinTimeParams<double, 3> p;
  p.u_max = paper_u_max();
  return p;
}

struct RunResult {
  double rise_time = 0, max_ratio = 0, final_error = 0, eta_max = 0;
  long saturated = 0;
  int max_evaluations = 0;
  bool any_fault = false;
};

RunResult run_case(const Case& c, double T, const NearMinTimeParams<double, 3>& params,
                   double duration = 2.0) {
  const Arm& arm = paper_arm();
  const auto design = design_near_min_time(arm, target(c), T);
  EXPECT_TRUE(design.ok) << design.error;
  Ctl ctl(design, params);
  const X xf = design.x_f;
  const X x0 = initial_state(c);
  RunResult r;
  std::vector<double> t;
  std::vector<Eigen::Vector3d> q;
  auto sink = [&](const Sample<Arm, X>& s) {
    t.push_back(s.t);
    q.push_back(s.x.head<3>());
    r.max_ratio = std::max(r.max_ratio, (s.u.cwiseAbs().cwiseQuotient(params.u_max)).maxCoeff());
    r.eta_max = std::max(r.eta_max, ctl.eta());
    r.max_evaluations = std::max(r.max_evaluations, ctl.evaluations());
    // Any fault other than the counted saturation.
    r.any_fault = r.any_fault || has(ctl.faults().last, Fault::bad_sample_time) ||
                  has(ctl.faults().last, Fault::non_finite_input) ||
                  has(ctl.faults().last, Fault::solver);
  };
  // RK4 with 10 sub-steps per sample (1-2 ms): its error over 2 s is far below the 1 % band.
  const X xe = simulate(
      arm, ctl, [&](double) { return xf; }, FixedStep<Rk4>{10}, T, x0, sample_count(duration, T),
      sink);
  r.final_error = (xe - xf).norm();
  r.saturated = ctl.saturated_samples();
  r.rise_time = near_min_time_rise_time<double, 3>(std::span<const double>(t), q,
                                                   Eigen::Vector3d(x0.head<3>()), target(c));
  return r;
}

TEST(NearMinTime, LinearizationMatchesTheArmAtRest) {
  // At rest with U_f = g(q_f): A = [[0, I], [-M^-1 dg/dq, 0]], B = [0; M^-1] (the Coriolis
  // terms are quadratic in q_dot and M^-1 (U_f - g) = 0). M is exact from RNEA; dg/dq is a
  // fourth-order five-point stencil (error ~1e-11). The design's central differences
  // (relative step 1e-6) carry ~1e-9 relative error: tolerance 1e-6 of the largest entry.
  const Arm& arm = paper_arm();
  for (const Case& c : kCases) {
    const Eigen::Vector3d qf = target(c);
    const auto d = design_near_min_time(arm, qf, 0.010);
    ASSERT_TRUE(d.ok);
    const Eigen::Matrix3d Minv = arm.mass_matrix(qf).inverse();
    Eigen::Matrix3d dg;
    const double h = 1e-4;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(j) * h;
      dg.col(j) = (-arm.gravity(qf + 2 * e) + 8 * arm.gravity(qf + e) - 8 * arm.gravity(qf - e) +
                   arm.gravity(qf - 2 * e)) /
                  (12 * h);
    }
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    A.topRightCorner<3, 3>().setIdentity();
    A.bottomLeftCorner<3, 3>() = -Minv * dg;
    Eigen::Matrix<double, 6, 3> B = Eigen::Matrix<double, 6, 3>::Zero();
    B.bottomRows<3>() = Minv;
    EXPECT_LT((d.A - A).cwiseAbs().maxCoeff(), 1e-6 * A.cwiseAbs().maxCoeff()) << c.name;
    EXPECT_LT((d.B - B).cwiseAbs().maxCoeff(), 1e-6 * B.cwiseAbs().maxCoeff()) << c.name;
    EXPECT_LT((d.u_f - arm.gravity(qf)).norm(), 1e-15);
  }
}

TEST(NearMinTime, WorstJointSitsAtItsLimitWhenDeadbeatViolates) {
  const Arm& arm = paper_arm();
  const auto params = paper_params();
  for (const Case& c : kCases) {
    const auto design = design_near_min_time(arm, target(c), 0.010);
    ASSERT_TRUE(design.ok);
    Ctl ctl(design, params);
    const X x0 = initial_state(c);
    // The plain deadbeat command at the initial state is far beyond the limits.
    const Eigen::Vector3d u0 = design.u_f - design.deadbeat.gain(0.0) * (x0 - design.x_f);
    ASSERT_GT((u0.cwiseAbs().cwiseQuotient(params.u_max)).maxCoeff(), 10.0);
    const Eigen::Vector3d u = ctl.step(x0, design.x_f);
    EXPECT_GT(ctl.eta(), 0.0);
    EXPECT_LT(ctl.eta(), 1.0);
    // Eq. (8): the worst joint at its limit. The bisection leaves a bracket of
    // (eta_max / scan_points) 2^-30 ~ 5e-12 in eta; |dU/deta| < 1e5 N m here, so the ratio
    // is within 1e-6 of 1 (and never above, the feasible end is kept).
    const double ratio = (u.cwiseAbs().cwiseQuotient(params.u_max)).maxCoeff();
    EXPECT_LE(ratio, 1.0);
    EXPECT_GT(ratio, 1.0 - 1e-6);
    EXPECT_LT(ctl.bracket(), 1e-10);
    // The command is the shifted deadbeat law at the chosen pole (eq. (6), (13)).
    const Eigen::Vector3d u_eta = design.u_f - design.deadbeat.gain(ctl.eta()) * (x0 - design.x_f);
    EXPECT_LT((u - u_eta).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(ctl.saturated_samples(), 0);
  }
}

TEST(NearMinTime, SmallestSelectionHasNoFeasiblePoleBelowIt) {
  auto params = paper_params();
  params.selection = EtaSelection::smallest;
  const Case& c = kCases[0];
  const auto design = design_near_min_time(paper_arm(), target(c), 0.010);
  Ctl ctl(design, params);
  const X dx = initial_state(c) - design.x_f;
  (void)ctl.step(initial_state(c), design.x_f);
  const double eta = ctl.eta();
  // Every pole on a fine grid below the chosen one (less the scan spacing) violates a limit.
  for (int k = 0; k < 2000; ++k) {
    const double e = (eta - 1e-9) * k / 2000.0;
    const Eigen::Vector3d u = design.u_f - design.deadbeat.gain(e) * dx;
    EXPECT_GT((u.cwiseAbs().cwiseQuotient(params.u_max)).maxCoeff(), 1.0) << "eta " << e;
  }
}

TEST(NearMinTime, DeadbeatIsUsedWhenItFitsTheLimits) {
  const Case& c = kCases[2];
  const auto design = design_near_min_time(paper_arm(), target(c), 0.010);
  Ctl ctl(design, paper_params());
  X x = design.x_f;
  x(0) += 1e-4;  // a tiny error: the deadbeat command is well inside the limits
  (void)ctl.step(x, design.x_f);
  EXPECT_EQ(ctl.eta(), 0.0);
  EXPECT_EQ(ctl.evaluations(), 1);
}

// Cases A, B, C at T = 10, 15, 20 ms. The computed rise times are pinned to +- one sample
// period T: the controller acts once per period, so T is the time resolution of its choices,
// while the other readings of the paper move them by several periods (the inertia about
// the centre of mass: A 327.7/207.8/283.8 ms, docs/papers/seed-003-near-min-time.md). The
// paper's Table 3 values are stated beside them and are not reproduced for A and B: the
// paper's Table 2 and selection rule are underdetermined (see that page).
struct RiseTimePin {
  double computed_ms;
  double paper_ms;
};
// [case][period]: T = 10, 15, 20 ms.
constexpr RiseTimePin kRiseTimes[3][3] = {
    {{181.5236, 120}, {168.2799, 122}, {290.9876, 105}},  // A (Kahn-Roth optimal 156.4)
    {{189.1033, 80}, {184.1874, 100}, {276.3619, 145}},   // B (Kahn-Roth optimal 102.5)
    {{158.3274, 135}, {145.2078, 140}, {139.5922, 130}},  // C (Kahn-Roth optimal 220.9)
};

class PaperCases : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(PaperCases, LimitsRespectedArmReachesTargetRiseTimeOfPaperOrder) {
  const auto [ci, T] = GetParam();
  const RunResult r = run_case(kCases[ci], T, paper_params());
  EXPECT_EQ(r.saturated, 0) << "saturation was needed";
  EXPECT_LE(r.max_ratio, 1.0 + 1e-12);  // eq. (7), never exceeded
  EXPECT_GT(r.max_ratio, 1.0 - 1e-6);   // and used: the limits are ridden (bang-bang-like)
  // At 2 s the arm rests at X_f: 1e-6 in rad and rad/s (1e-4 deg) is far inside any band.
  EXPECT_LT(r.final_error, 1e-6);
  const int ti = T < 0.012 ? 0 : T < 0.017 ? 1 : 2;
  const RiseTimePin& pin = kRiseTimes[ci][ti];
  EXPECT_NEAR(1e3 * r.rise_time, pin.computed_ms, 1e3 * T)
      << "case " << ci << ", T = " << T << ": paper " << pin.paper_ms << " ms";
  EXPECT_GT(r.eta_max, 0.3);  // poles start away from the origin...
  EXPECT_LE(r.max_evaluations, paper_params().max_evaluations());
  EXPECT_FALSE(r.any_fault);
}

INSTANTIATE_TEST_SUITE_P(
    CasesAndPeriods, PaperCases,
    ::testing::Combine(::testing::Values(0, 1, 2), ::testing::Values(0.010, 0.015, 0.020)),
    [](const ::testing::TestParamInfo<PaperCases::ParamType>& pi) {
      return std::string(1, kCases[std::get<0>(pi.param)].name) + "_T" +
             std::to_string(static_cast<int>(std::lround(std::get<1>(pi.param) * 1000))) + "ms";
    });

TEST(NearMinTime, IterationCapBoundsEveryStep) {
  // A small cap: 1 + 5 + 2 * 3 = 12 evaluations at most, whatever the state.
  auto params = paper_params();
  params.scan_points = 5;
  params.bisection_iterations = 3;
  params.max_candidates = 2;
  ASSERT_EQ(params.max_evaluations(), 12);
  for (const Case& c : kCases) {
    const auto design = design_near_min_time(paper_arm(), target(c), 0.010);
    Ctl ctl(design, params);
    X x = initial_state(c);
    int worst = 0;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d u = ctl.step(x, design.x_f);
      worst = std::max(worst, ctl.evaluations());
      EXPECT_LE(ctl.evaluations(), params.max_evaluations());
      x = Rk4::step(paper_arm(), 0.0, x, u, 0.010);
    }
    EXPECT_GT(worst, 1);  // the search did run
  }
  // With no feasible pole (eta_max tiny), the scan is exhausted: exactly 1 + scan_points,
  // then the last resort clips and counts.
  params.eta_max = 1e-3;
  const auto design = design_near_min_time(paper_arm(), target(kCases[0]), 0.010);
  Ctl ctl(design, params);
  const Eigen::Vector3d u = ctl.step(initial_state(kCases[0]), design.x_f);
  EXPECT_EQ(ctl.evaluations(), 1 + params.scan_points);
  EXPECT_EQ(ctl.saturated_samples(), 1);
  EXPECT_TRUE(has(ctl.faults().last, Fault::saturated));
  EXPECT_LE((u.cwiseAbs() - params.u_max).maxCoeff(), 0.0);
}

TEST(NearMinTime, StepDoesNotAllocate) {
  const Case& c = kCases[0];
  const auto design = design_near_min_time(paper_arm(), target(c), 0.010);
  Ctl ctl(design, paper_params());
  X x = initial_state(c);
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  {
    rtmanip::test::AllocationCounter guard;
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector3d u = ctl.step(x, design.x_f);
      acc += u;
      x = Rk4::step(paper_arm(), 0.0, x, u, 0.010);
    }
    acc += ctl.step(x, design.x_f, 0.011);
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(acc.allFinite());
}

TEST(NearMinTime, FaultsHoldTheLastCommandAndLeaveTheStateIntact) {
  const Case& c = kCases[1];
  const auto design = design_near_min_time(paper_arm(), target(c), 0.010);
  Ctl ctl(design, paper_params());
  Ctl fresh(design, paper_params());
  const X x0 = initial_state(c);
  const Eigen::Vector3d u0 = ctl.step(x0, design.x_f);
  X bad = x0;
  bad(4) = std::nan("");
  EXPECT_EQ(ctl.step(bad, design.x_f), u0);
  EXPECT_TRUE(has(ctl.faults().last, Fault::non_finite_input));
  X bad_ref = design.x_f;
  bad_ref(0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ctl.step(x0, bad_ref), u0);
  EXPECT_TRUE(has(ctl.faults().last, Fault::non_finite_input));
  for (double dt : {0.0, -0.01, std::nan("")}) {
    EXPECT_EQ(ctl.step(x0, design.x_f, dt), u0);
    EXPECT_TRUE(has(ctl.faults().last, Fault::bad_sample_time));
  }
  EXPECT_EQ(ctl.faults().count, 5u);
  // A good sample afterwards is what an untouched controller gives.
  X x1 = x0;
  x1(1) += 0.01;
  (void)fresh.step(x0, design.x_f);
  EXPECT_EQ(ctl.step(x1, design.x_f), fresh.step(x1, design.x_f));
  EXPECT_FALSE(any(ctl.faults().last));
}

// A mechanical plant whose third input acts on nothing: its linearisation is uncontrollable.
struct DeadInputArm : PlantTypes<double, 6, 3, 6> {
  [[maybe_unused]] static constexpr int kDof = 3;  // a mechanical plant of 3 joints
  Arm arm{paper_three_link_params<double>()};
  [[nodiscard]] State derivative(double t, const State& x, const Input& u) const noexcept {
    Input v = u;
    v(2) = arm.gravity(x.head<3>())(2);  // joint 3 always gets exactly its holding torque...
    State d = arm.derivative(t, x, v);
    return d;
  }
  [[nodiscard]] Output output(double, const State& x) const noexcept { return x; }
};

TEST(NearMinTime, BadInputGivesClearErrors) {
  const Arm& arm = paper_arm();
  const Eigen::Vector3d qf = target(kCases[0]);
  auto expect_error = [](const auto& d, const char* fragment) {
    EXPECT_FALSE(d.ok);
    ASSERT_NE(d.error, nullptr);
    EXPECT_NE(std::string(d.error).find(fragment), std::string::npos) << d.error;
  };
  expect_error(design_near_min_time(arm, qf, 0.0), "sample time");
  expect_error(design_near_min_time(arm, qf, -0.01), "sample time");
  expect_error(design_near_min_time(arm, qf, std::nan("")), "sample time");
  Eigen::Vector3d qnan = qf;
  qnan(1) = std::nan("");
  expect_error(design_near_min_time(arm, qnan, 0.01), "finite");
  // A final state with a velocity is not an equilibrium.
  X xf;
  xf << qf, 0.0, 0.5, 0.0;
  expect_error(design_near_min_time(arm, xf, arm.gravity(qf), 0.01), "equilibrium");
  // ...nor is a wrong holding torque.
  X xr;
  xr << qf, Eigen::Vector3d::Zero();
  expect_error(design_near_min_time(arm, xr, Eigen::Vector3d::Zero(), 0.01), "equilibrium");
  // Uncontrollable linearisation.
  const DeadInputArm dead;
  expect_error(design_near_min_time(dead, xr, arm.gravity(qf), 0.01), "not controllable");
  // Torque limits must be > 0; an invalid parameter set makes an inert controller.
  auto params = paper_params();
  params.u_max(2) = 0.0;
  EXPECT_FALSE(params.validate());
  EXPECT_EQ(std::string(params.validate().key), "u_max");
  params.u_max(2) = -5.0;
  EXPECT_FALSE(params.validate());
  const auto design = design_near_min_time(arm, qf, 0.01);
  Ctl inert(design, params);
  EXPECT_FALSE(inert.valid());
  EXPECT_EQ(inert.step(initial_state(kCases[0]), design.x_f), design.u_f);
  EXPECT_TRUE(has(inert.faults().last, Fault::invalid_parameters));
  auto p2 = paper_params();
  p2.eta_max = 1.0;
  EXPECT_FALSE(p2.validate());
  p2 = paper_params();
  p2.scan_points = 0;
  EXPECT_FALSE(p2.validate());
  p2 = paper_params();
  p2.max_candidates = 9;
  EXPECT_FALSE(p2.validate());
}

TEST(NearMinTime, RiseTimeDefinition) {
  // Two joints moving at unit speed, 0 -> 1 and 0 -> -2: joint 0 enters its 1 % band
  // (|e| <= 0.01) at t = 0.99, joint 1 (|e| <= 0.02) at t = 1.98; the rise time is the later.
  std::vector<double> t;
  std::vector<Eigen::Vector2d> q;
  for (int k = 0; k <= 300; ++k) {
    const double tk = 0.01 * k;
    t.push_back(tk);
    q.emplace_back(std::min(tk, 1.0), -std::min(tk, 2.0));
  }
  const double tr = near_min_time_rise_time<double, 2>(
      std::span<const double>(t), q, Eigen::Vector2d(0, 0), Eigen::Vector2d(1, -2));
  EXPECT_NEAR(tr, 1.98, 1e-12);
  // A joint that never gets there: +inf.
  const double never = near_min_time_rise_time<double, 2>(
      std::span<const double>(t), q, Eigen::Vector2d(0, 0), Eigen::Vector2d(1, -5));
  EXPECT_TRUE(std::isinf(never));
}

TEST(NearMinTime, FloatCompiles) {
  const DhArm<3, float> arm(paper_three_link_params<float>());
  const Eigen::Vector3f qf(0.0f, 0.0f, 1.5707964f);
  const auto design = design_near_min_time(arm, qf, 0.01f);
  NearMinTimeParams<float, 3> p;
  p.u_max << 225.96f, 225.96f, 112.98f;
  NearMinTimeController<float, 3> ctl(design, p);
  Eigen::Matrix<float, 6, 1> x = design.x_f;
  x(0) += 0.1f;
  ASSERT_TRUE(design.ok) << design.error;
  EXPECT_EQ(design.deadbeat.degree, 2);
  const Eigen::Vector3f u = ctl.step(x, design.x_f);
  EXPECT_TRUE(u.allFinite());
  EXPECT_FALSE(any(ctl.faults().last));
  EXPECT_LE((u.cwiseAbs().cwiseQuotient(p.u_max)).maxCoeff(), 1.0f);
}

}  // namespace
