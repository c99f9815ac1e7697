// `rtmanip tune`, run as a user would. On the linear second-order plant J θ'' + c θ' = u
// (the pendulum with g = 0) under PD, u = Kp (r − θ) − Kd θ', the ISE of a unit step has an
// optimum that this test derives from the sampled loop itself:
//   - the plant is advanced by one RK4 step per sample with the command held; for a linear
//     plant with a constant input RK4 is exactly the degree-4 Taylor polynomial of the
//     augmented transition exp([[A, B], [0, 0]] h), so [Φ Γ] below is the transition the
//     run uses (it differs from the exact zero-order hold by O((ω h)^5 / 120) ≈ 3e-14);
//   - the error ε = [θ − r, θ'] obeys ε_{k+1} = (Φ − Γ K) ε_k, K = [Kp, Kd];
//   - the run's ISE is the trapezoidal sum h Σ_{k=0}^{N} e_k² − h (e_0² + e_N²)/2, and
//     Σ_{k≥0} ε_k' C'C ε_k = ε_0' P ε_0 with P the solution of the Stein (discrete Lyapunov)
//     equation P = A_cl' P A_cl + C'C; the finite sum subtracts ε_{N+1}' P ε_{N+1};
//   - ∂P/∂K_j solves the same equation with the right-hand side ∂A_cl' P A_cl + A_cl' P ∂A_cl,
//     ∂A_cl = −Γ e_j', which gives the gradient in closed form.
// Within the scenario's bounds the ISE falls with Kp (checked: ∂ISE/∂Kp < 0 at the optimum,
// so the upper bound is active), and in Kd it is least where ∂ISE/∂Kd = 0 (bisection on the
// closed-form derivative). The continuous-time optimum (Kd = √(J Kp) − c, ISE = √(J/Kp))
// is O(h) away from it and is not used for the comparison.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "slurp.hpp"
#include "temp_dir.hpp"
#include "rtmanip/io/scenario.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using rtmanip::test::run_cli;
using rtmanip::test::slurp;

/// How closely the closed form and a run's ISE agree (TheSampledLoopFormulaIsTheRunsIse).
constexpr double kAgree = 1e-10;

namespace {

const fs::path kScenario =
    fs::path(RTMANIP_SOURCE_DIR) / "config" / "pendulum" / "tune_pd_ise.yaml";

/// The physical data of the shipped scenario, read from the file so that the derivation
/// follows it.
struct Plant {
  double J = 0.0, c = 0.0, h = 0.0;
  long samples = 0;
  double r = 0.0, theta0 = 0.0;
  double kp_lower = 0.0, kp_upper = 0.0, kd_lower = 0.0, kd_upper = 0.0;
};

Plant read_plant() {
  const rtmanip::io::Scenario sc = rtmanip::io::load_scenario(kScenario.string());
  Plant p;
  const double m = sc.model.number("mass"), l = sc.model.number("length");
  EXPECT_EQ(sc.model.number("g"), 0.0) << "the derivation needs the linear plant";
  EXPECT_EQ(sc.integrator, "rk4");
  EXPECT_EQ(sc.substeps, 1);
  EXPECT_EQ(sc.model.number("omega0"), 0.0);
  p.J = m * l * l;
  p.c = sc.model.number("damping");
  p.h = sc.sample_time_s;
  p.samples = std::lround(sc.duration_s / sc.sample_time_s);
  p.theta0 = sc.model.number("theta0");
  p.r = sc.root.child("reference").numbers("value", 1)[0];
  const rtmanip::io::Params ps = sc.root.child("tune").named_entries("parameters");
  const auto kp = ps.numbers("controller.kp", 2), kd = ps.numbers("controller.kd", 2);
  p.kp_lower = kp[0];
  p.kp_upper = kp[1];
  p.kd_lower = kd[0];
  p.kd_upper = kd[1];
  return p;
}

using M2 = Eigen::Matrix2d;
using V2 = Eigen::Vector2d;

/// P = A' P A + Q for a Schur-stable 2 x 2 A (the 4 x 4 vectorised system).
M2 stein(const M2& A, const M2& Q) {
  Eigen::Matrix4d L = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        for (int l = 0; l < 2; ++l) L(2 * i + j, 2 * k + l) -= A(k, i) * A(l, j);
  Eigen::Vector4d q(Q(0, 0), Q(0, 1), Q(1, 0), Q(1, 1));
  const Eigen::Vector4d x = L.fullPivLu().solve(q);
  M2 P;
  P << x(0), x(1), x(2), x(3);
  return 0.5 * (P + P.transpose());
}

/// The sampled loop of the run at (Kp, Kd): the RK4 transition and its ISE.
class SampledLoop {
 public:
  explicit SampledLoop(const Plant& p) : p_(p) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    M(0, 1) = 1.0;
    M(1, 1) = -p.c / p.J;
    M(1, 2) = 1.0 / p.J;
    const Eigen::Matrix3d Mh = M * p.h;
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity(), term = Eigen::Matrix3d::Identity();
    for (int k = 1; k <= 4; ++k) {
      term = term * Mh / static_cast<double>(k);
      T += term;
    }
    phi_ = T.topLeftCorner<2, 2>();
    gamma_ = T.block<2, 1>(0, 2);
    eps0_ << p.theta0 - p.r, 0.0;
  }

  [[nodiscard]] M2 closed(double kp, double kd) const {
    Eigen::RowVector2d K(kp, kd);
    return phi_ - gamma_ * K;
  }
  [[nodiscard]] static M2 q() {
    M2 Q = M2::Zero();
    Q(0, 0) = 1.0;
    return Q;
  }

  /// The run's ISE exactly (finite horizon, trapezoidal ends).
  [[nodiscard]] double ise(double kp, double kd) const {
    const M2 A = closed(kp, kd);
    const M2 P = stein(A, q());
    V2 e = eps0_;
    for (long k = 0; k < p_.samples; ++k) e = A * e;  // ε_N
    const double eN = e(0);
    const V2 e1 = A * e;  // ε_{N+1}
    const double sum = eps0_.dot(P * eps0_) - e1.dot(P * e1);
    return p_.h * sum - 0.5 * p_.h * (eps0_(0) * eps0_(0) + eN * eN);
  }

  /// ∂ISE/∂Kp and ∂ISE/∂Kd of the infinite-horizon sum (the tail beyond N is checked to be
  /// negligible separately).
  [[nodiscard]] V2 gradient(double kp, double kd) const {
    const M2 A = closed(kp, kd);
    const M2 P = stein(A, q());
    V2 g;
    for (int j = 0; j < 2; ++j) {
      Eigen::RowVector2d ej = Eigen::RowVector2d::Zero();
      ej(j) = 1.0;
      const M2 dA = -gamma_ * ej;
      const M2 dP = stein(A, dA.transpose() * P * A + A.transpose() * P * dA);
      g(j) = p_.h * eps0_.dot(dP * eps0_);
    }
    return g;
  }

  /// The tail Σ_{k>N} e_k² h + h e_N²/2: what the finite horizon drops.
  [[nodiscard]] double tail(double kp, double kd) const {
    const M2 A = closed(kp, kd);
    V2 e = eps0_;
    for (long k = 0; k < p_.samples; ++k) e = A * e;
    const V2 e1 = A * e;
    return p_.h * (e1.dot(stein(A, q()) * e1) + 0.5 * e(0) * e(0));
  }

  /// Kd minimising the ISE at this Kp within [lo, hi]: the root of ∂ISE/∂Kd by bisection.
  [[nodiscard]] double best_kd(double kp, double lo, double hi) const {
    EXPECT_LT(gradient(kp, lo)(1), 0.0);
    EXPECT_GT(gradient(kp, hi)(1), 0.0);
    for (int i = 0; i < 200 && hi - lo > 0.0; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (mid == lo || mid == hi) break;
      (gradient(kp, mid)(1) < 0.0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

 private:
  Plant p_;
  M2 phi_;
  Eigen::Vector2d gamma_;
  V2 eps0_;
};

/// The optimum at Kp = kp (an active upper bound): Kd, the ISE and the curvature in Kd.
struct Optimum {
  double kp = 0.0, kd = 0.0, ise = 0.0, d2_kd = 0.0, d_kp = 0.0;
};

Optimum optimum_at(const SampledLoop& loop, const Plant& p, double kp) {
  Optimum o;
  o.kp = kp;
  o.kd = loop.best_kd(kp, p.kd_lower, p.kd_upper);
  o.ise = loop.ise(kp, o.kd);
  const double d = 1e-4;
  o.d2_kd = (loop.gradient(kp, o.kd + d)(1) - loop.gradient(kp, o.kd - d)(1)) / (2.0 * d);
  o.d_kp = loop.gradient(kp, o.kd)(0);
  return o;
}

class Tune : public rtmanip::test::TempDirTest<> {
 protected:
  /// rtmanip tune <file> --json --out <dir>/<out> [extra]; the parsed report.
  json tune(const fs::path& file, const std::string& out, const std::string& extra = "") const {
    const auto r = run_cli("tune '" + file.string() + "' --json --out '" + (dir_ / out).string() +
                           "' " + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    if (r.code != 0) return json::object();
    return json::parse(r.out);
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  std::size_t files_under(const std::string& out) const {
    const fs::path o = dir_ / out;
    if (!fs::exists(o)) return 0;
    std::size_t n = 0;
    for (const auto& e : fs::recursive_directory_iterator(o)) n += e.is_regular_file() ? 1 : 0;
    return n;
  }
};

/// The shipped scenario without its tune: block, and a tune: block of our own after it.
std::string with_tune_block(const std::string& block) {
  const std::string text = slurp(kScenario);
  const auto at = text.find("\ntune:");
  EXPECT_NE(at, std::string::npos);
  return text.substr(0, at + 1) + block;
}

/// 1-based line of the first line that contains `needle`.
int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + static_cast<int>(
                 std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

double param_after(const json& j, const std::string& key) {
  for (const auto& p : j["tune"]["parameters"])
    if (p["key"] == key) return p["after"].get<double>();
  ADD_FAILURE() << key << " not reported";
  return std::nan("");
}

TEST(TuneDerivation, TheSampledLoopFormulaIsTheRunsIse) {
  // The closed form against `rtmanip run` at other gains. Bit-level agreement is not
  // expected: the run sums 10^4 rounded squares (worst case N eps ≈ 1e-12 relative) and
  // the Stein solve loses 1/(1 − ρ²) ≈ 330 times eps (ρ the loop's spectral radius at these
  // gains); kAgree = 1e-10 relative covers both.
  const Plant p = read_plant();
  const SampledLoop loop(p);
  const auto r = run_cli("run '" + kScenario.string() +
                         "' --json --set controller.kp=9 --set controller.kd=2.5");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  const double ise = j["metrics"]["ise"].get<double>();
  EXPECT_NEAR(ise, loop.ise(9.0, 2.5), kAgree * ise);
}

TEST_F(Tune, RecoversTheDerivedIseOptimumOfPdOnTheLinearPlant) {
  const Plant p = read_plant();
  const SampledLoop loop(p);
  const Optimum o = optimum_at(loop, p, p.kp_upper);
  // The upper bound of Kp is active (the ISE still falls there) and the horizon is long
  // enough that the finite sum is the infinite one.
  ASSERT_LT(o.d_kp, 0.0);
  ASSERT_GT(o.d2_kd, 0.0);
  ASSERT_LT(loop.tail(o.kp, o.kd), 1e-15);

  const json j = tune(kScenario, "out");
  ASSERT_TRUE(j.contains("tune")) << j.dump();
  const double kp = param_after(j, "controller.kp"), kd = param_after(j, "controller.kd");
  const double ise = j["tune"]["objective"]["after"].get<double>();
  // Tolerance: the search stops at xtol_rel = 1e-10 of the unit box, which leaves the
  // objective within |∂ISE/∂Kp| 24e-10 + ½ ∂²ISE/∂Kd² (1e-9)² ≈ 1e-11 of the optimum, and
  // the run's sum carries ≈ 1e-14 relative rounding; we allow a 1e-9 relative gap, and the
  // parameters what that gap allows: Kd within √(2 gap / ∂²ISE/∂Kd²), Kp within
  // gap / |∂ISE/∂Kp| of its bound. No evaluated point may beat the derived optimum beyond
  // the formula's agreement with a run (kAgree).
  const double gap = 1e-9 * o.ise;
  EXPECT_LE(ise, o.ise + gap);
  EXPECT_GE(ise, o.ise * (1.0 - kAgree));
  EXPECT_NEAR(kd, o.kd, std::sqrt(2.0 * gap / o.d2_kd)) << "derived Kd* = " << o.kd;
  EXPECT_NEAR(kp, o.kp, gap / std::abs(o.d_kp)) << "derived Kp* = " << o.kp;
  EXPECT_EQ(j["metrics"]["ise"].get<double>(), ise);  // the report's run is the tuned one
  EXPECT_GT(j["tune"]["objective"]["before"].get<double>(), ise);
  EXPECT_FALSE(j["tune"]["nlopt_result"].get<std::string>().empty());
  EXPECT_GT(j["tune"]["evaluations"].get<int>(), 10);

  // The written scenario runs unchanged and gives the reported objective.
  const fs::path tuned = j["tune"]["tuned_scenario"].get<std::string>();
  ASSERT_TRUE(fs::exists(tuned));
  EXPECT_EQ(slurp(tuned).find("\ntune:"), std::string::npos);
  const auto r =
      run_cli("run '" + tuned.string() + "' --json --out '" + (dir_ / "rerun").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json rerun = json::parse(r.out);
  EXPECT_NEAR(rerun["metrics"]["ise"].get<double>(), ise, 1e-12 * ise);
}

TEST_F(Tune, ConstraintsAreMetAtTheReturnedPointAndMoveTheOptimum) {
  // max |u| is Kp |e_0| = Kp at the first sample (the command falls afterwards: checked
  // below), so "max_abs_command <= 10" makes Kp = 10 the active bound, and the constrained
  // optimum is the derivation's at Kp = 10.
  const Plant p = read_plant();
  const SampledLoop loop(p);
  const double bound = 10.0;
  const Optimum o = optimum_at(loop, p, bound);
  ASSERT_LT(o.d_kp, 0.0);
  const std::string text = with_tune_block(
      "tune:\n"
      "  parameters:\n"
      "    controller.kp: [1.0, 25.0]\n"
      "    controller.kd: [0.0, 10.0]\n"
      "  objective: ise\n"
      "  constraints:\n"
      "    - max_abs_command <= 10\n"
      "  algorithm:\n"
      "    global: GN_DIRECT_L\n"
      "    local: AUGLAG\n"
      "    max_evaluations: 400\n"
      "    global_evaluations: 60\n"
      "    xtol_rel: 1.0e-10\n");
  const json j = tune(write("constrained.yaml", text), "out");
  ASSERT_TRUE(j.contains("tune")) << j.dump();
  const double kp = param_after(j, "controller.kp"), kd = param_after(j, "controller.kd");
  const double umax = j["metrics"]["max_abs_command"].get<double>();
  EXPECT_LE(umax, bound);
  EXPECT_EQ(umax, kp * std::abs(p.r - p.theta0));  // the first sample's command is the largest
  EXPECT_EQ(j["tune"]["constraints"][0]["after"].get<double>(), umax);
  EXPECT_TRUE(j["tune"]["constraints"][0]["met_after"].get<bool>());
  // Tolerance: AUGLAG reaches the active bound through its multiplier updates, not exactly
  // as the box does, so a thousand times the unconstrained test's gap (1e-6 relative).
  const double ise = j["tune"]["objective"]["after"].get<double>();
  const double gap = 1e-6 * o.ise;
  EXPECT_LE(ise, o.ise + gap) << "Kp = " << kp << ", Kd = " << kd << "; derived Kd* = " << o.kd;
  EXPECT_GE(ise, o.ise * (1.0 - kAgree));
  EXPECT_NEAR(kd, o.kd, std::sqrt(2.0 * gap / o.d2_kd));
}

TEST_F(Tune, TheSameSeedGivesTheSameResult) {
  // GN_ISRES is stochastic: the seed decides its samples.
  const std::string base =
      "--set tune.algorithm.global=GN_ISRES --set tune.algorithm.max_evaluations=40 "
      "--set tune.algorithm.global_evaluations=30 ";
  const json a = tune(kScenario, "a", base + "--set tune.algorithm.seed=7");
  const json b = tune(kScenario, "b", base + "--set tune.algorithm.seed=7");
  const json c = tune(kScenario, "c", base + "--set tune.algorithm.seed=8");
  ASSERT_TRUE(a.contains("tune") && b.contains("tune") && c.contains("tune"));
  for (const char* key : {"controller.kp", "controller.kd"}) {
    EXPECT_EQ(param_after(a, key), param_after(b, key)) << key;
  }
  EXPECT_EQ(a["tune"]["objective"]["after"], b["tune"]["objective"]["after"]);
  EXPECT_EQ(a["tune"]["evaluations"], b["tune"]["evaluations"]);
  EXPECT_EQ(a["tune"]["seed"].get<unsigned long>(), 7u);
  EXPECT_TRUE(param_after(a, "controller.kp") != param_after(c, "controller.kp") ||
              param_after(a, "controller.kd") != param_after(c, "controller.kd"))
      << "another seed should sample other points";
}

TEST_F(Tune, AnNloptFailureCodeExitsThreeNamingIt) {
  // BOBYQA needs the bounds at least two first steps apart: a first step of the whole
  // range makes NLopt return NLOPT_INVALID_ARGS from the local stage.
  const auto r = run_cli("tune '" + kScenario.string() + "' --out '" + (dir_ / "out").string() +
                         "' --set tune.algorithm.initial_step=1.0");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("NLOPT_INVALID_ARGS"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("LN_BOBYQA"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("NLopt"), std::string::npos) << r.err;
  EXPECT_EQ(files_under("out"), 0u);
}

TEST(TuneSeed000, TheShippedTunedGainsMeetTheConstraintsAndGiveTheDocumentedFigures) {
  // The tuning itself (300 nonlinear runs) is too slow for a test under AddressSanitizer;
  // its result, config/flexible_link/tune_itae_tuned.yaml, is checked here against the
  // constraints of tune_itae.yaml and the paper's gains, and its figures are pinned to the
  // digits docs/papers/seed-000-flexible-link.md gives.
  const fs::path cfg = fs::path(RTMANIP_SOURCE_DIR) / "config" / "flexible_link";
  const auto paper = run_cli("run '" + (cfg / "position_pid.yaml").string() + "' --json");
  const auto tuned = run_cli("run '" + (cfg / "tune_itae_tuned.yaml").string() + "' --json");
  ASSERT_EQ(paper.code, 0) << paper.err;
  ASSERT_EQ(tuned.code, 0) << tuned.err;
  const json p = json::parse(paper.out)["metrics"], t = json::parse(tuned.out)["metrics"];
  const auto m = [](const json& j, const char* k) { return j[k].get<double>(); };
  EXPECT_LE(m(t, "overshoot_percent"), 2.0);
  EXPECT_LE(m(t, "tip_reverse_peak_rad"), m(p, "tip_reverse_peak_rad"));
  EXPECT_LE(m(t, "max_abs_command"), 1.5);
  EXPECT_LT(m(t, "itae"), m(p, "itae"));
  // Pinned (the documented digits).
  EXPECT_NEAR(m(p, "itae"), 0.4510, 5e-5);
  EXPECT_NEAR(m(t, "itae"), 0.2448, 5e-5);
  EXPECT_NEAR(m(t, "overshoot_percent"), 1.39, 5e-3);
  EXPECT_NEAR(m(t, "settling_time_s"), 1.34, 5e-3);
  EXPECT_NEAR(m(t, "rise_time_s"), 0.89, 5e-3);
  EXPECT_NEAR(m(t, "tip_reverse_peak_rad"), 2.2105e-3, 5e-8);
  EXPECT_NEAR(m(t, "max_abs_command"), 0.892, 5e-4);
}

struct BadBlock {
  const char* name;
  const char* block;
  const char* needle;  ///< the line the message must point at
  const char* key;     ///< the key path the message must name
  const char* what;    ///< a part of the message
};

class TuneBadInput : public Tune, public ::testing::WithParamInterface<BadBlock> {};

TEST_P(TuneBadInput, ExitTwoNamingFileLineAndKeyAndWritesNothing) {
  const BadBlock& b = GetParam();
  const std::string text = with_tune_block(b.block);
  const fs::path file = write("bad.yaml", text);
  const auto r = run_cli("tune '" + file.string() + "' --out '" + (dir_ / "out").string() + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  const std::string where =
      file.string() + ":" + std::to_string(line_of(text, b.needle)) + ": " + b.key;
  EXPECT_NE(r.err.find(where), std::string::npos) << "expected '" << where << "' in: " << r.err;
  EXPECT_NE(r.err.find(b.what), std::string::npos) << r.err;
  EXPECT_EQ(files_under("out"), 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Blocks, TuneBadInput,
    ::testing::Values(
        BadBlock{"reversed_bounds",
                 "tune:\n  parameters:\n    controller.kp: [25.0, 1.0]\n  objective: ise\n",
                 "controller.kp: [25", "tune.parameters[controller.kp]", "lower < upper"},
        BadBlock{"unknown_objective",
                 "tune:\n  parameters:\n    controller.kp: [1.0, 25.0]\n  objective: isee\n",
                 "objective: isee", "tune.objective", "isee"},
        BadBlock{"constraint_syntax",
                 "tune:\n  parameters:\n    controller.kp: [1.0, 25.0]\n  objective: ise\n  "
                 "constraints:\n"
                 "    - overshoot_percent < 2\n",
                 "- overshoot_percent < 2", "tune.constraints", "overshoot_percent < 2"},
        BadBlock{"constraint_unknown_metric",
                 "tune:\n  parameters:\n    controller.kp: [1.0, 25.0]\n  objective: ise\n  "
                 "constraints:\n"
                 "    - no_such_metric <= 2\n",
                 "- no_such_metric", "tune.constraints", "no_such_metric"},
        BadBlock{
            "unknown_key",
            "tune:\n  parameters:\n    controller.kp: [1.0, 25.0]\n  objective: ise\n  algorithm:\n"
            "    globl: GN_ISRES\n",
            "globl", "tune.algorithm.globl", "unknown key"},
        BadBlock{
            "unknown_algorithm",
            "tune:\n  parameters:\n    controller.kp: [1.0, 25.0]\n  objective: ise\n  algorithm:\n"
            "    local: LN_NOPE\n",
            "LN_NOPE", "tune.algorithm.local", "LN_NOPE"},
        BadBlock{
            "bobyqa_with_constraints",
            "tune:\n  parameters:\n    controller.kp: [1.0, 25.0]\n    controller.kd: [0.0, 10.0]\n"
            "  objective: ise\n  constraints:\n    - max_abs_command <= 10\n  algorithm:\n    "
            "local: LN_BOBYQA\n",
            "local: LN_BOBYQA", "tune.algorithm.local", "LN_BOBYQA takes no constraints"},
        BadBlock{"bound_the_scenario_refuses",
                 "tune:\n  parameters:\n    controller.kp: [1.0, 25.0]\n    controller.kd: [-1.0, "
                 "10.0]\n"
                 "  objective: ise\n",
                 "controller.kd: [-1", "tune.parameters[controller.kd]", "refuses -1"},
        BadBlock{"no_parameters", "tune:\n  parameters: {}\n  objective: ise\n", "parameters: {}",
                 "tune.parameters", "names no parameter"}),
    [](const ::testing::TestParamInfo<BadBlock>& i) { return std::string(i.param.name); });

}  // namespace
