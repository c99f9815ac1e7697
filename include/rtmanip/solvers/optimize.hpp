#pragma once
// Bound-constrained nonlinear optimisation with NLopt, in stages (the NLopt headers stay in
// src/solvers/optimize.cpp).
//
//   minimise f(x)  subject to  lower <= x <= upper,  c_i(x) <= 0,  h_j(x) = 0
//
// The problem is one callback that evaluates f, every c_i and every h_j at a point (a
// closed-loop simulation gives them all at once); NLopt asks for the objective and each
// constraint group separately, so the last evaluation is cached and reused at the same x.
// An evaluation may fail (ok = false, or any value not finite): the point counts as
// infeasible, the optimiser sees a finite penalty (below), and the search goes on.
//
// optimize() runs the stages in order, each from the best point found so far (the best
// feasible one if there is any, else the least infeasible), with its own evaluation budget:
//   - an algorithm that takes the constraints natively (GN_ISRES, LN_COBYLA, AUGLAG,
//     LD_SLSQP, LD_MMA for inequalities, ...) gets them as NLopt constraints;
//   - an algorithm that does not (GN_DIRECT_L, LN_BOBYQA, LN_NELDERMEAD, ...) minimises the
//     exact-penalty merit f + penalty_weight (sum max(0, c_i) + sum |h_j|), and only if
//     OptimizeStage::allow_penalty is set (otherwise SolverError: it cannot honour them);
//   - AUGLAG runs NLopt's augmented Lagrangian around `local_algorithm` (LN_BOBYQA by
//     default);
//   - a gradient-based algorithm (LD_*) gets central-difference gradients of every
//     function when the problem supplies none.
// A failed evaluation is shown to the optimiser as f = (the largest finite f seen) +
// (its spread over the evaluations so far) + 1 and c_i = 1 + 10 max |c| seen, which stays
// finite for every algorithm's model.
//
// Every evaluation is recorded; the result is the best feasible point evaluated (|h_j| <=
// equality_tolerance, c_i <= inequality_tolerance), so the returned point satisfies the
// constraints by construction; `feasible` is false when no evaluated point did.
//
// NLopt's result of each stage is reported by name ("NLOPT_XTOL_REACHED", ...). The codes
// NLOPT_FAILURE, NLOPT_INVALID_ARGS, NLOPT_OUT_OF_MEMORY throw SolverError("NLopt", "<what>:
// <algorithm>", "<code>") unless throw_on_failure is false; NLOPT_ROUNDOFF_LIMITED keeps the
// best point (NLopt's own advice: the result is usually useful) and is reported as such.
// An exception thrown by the callback stops NLopt and propagates unchanged.
//
// Determinism: NLopt's random generator is seeded with OptimizeOptions::seed before each
// stage (NLopt would otherwise seed it from the clock), so the same problem, options and
// seed give the same evaluations and the same result.
#include <functional>
#include <string>
#include <vector>

#include "rtmanip/solvers/solver_error.hpp"

namespace rtmanip::solvers {

/// The values at one point. Gradients (row-major Jacobians, n columns) are filled only
/// when the optimiser asks for them and the problem says it supplies them.
struct Evaluation {
  double objective = 0.0;
  std::vector<double> inequality;           ///< c_i(x), feasible when <= 0
  std::vector<double> equality;             ///< h_j(x), feasible when = 0
  bool ok = true;                           ///< false: the evaluation failed (infeasible point)
  std::vector<double> objective_gradient;   ///< n
  std::vector<double> inequality_jacobian;  ///< m x n
  std::vector<double> equality_jacobian;    ///< p x n
};

struct OptimizeProblem {
  std::vector<double> lower, upper;  ///< the box (finite, lower <= upper)
  std::vector<double> x0;            ///< the start of the first stage (clamped to the box)
  int inequality_count = 0;
  int equality_count = 0;
  /// f, c, h at x (and their gradients when `gradients` is true and supplies_gradients).
  std::function<Evaluation(const std::vector<double>& x, bool gradients)> evaluate;
  bool supplies_gradients = false;    ///< else LD_* stages get central differences
  double fd_step = 1e-6;              ///< central-difference step, relative to the box width
  double inequality_tolerance = 0.0;  ///< c_i <= this counts as feasible
  double equality_tolerance = 1e-8;   ///< |h_j| <= this counts as feasible
};

struct OptimizeStage {
  std::string algorithm;                      ///< NLopt name without "NLOPT_", e.g. "GN_ISRES"
  std::string local_algorithm = "LN_BOBYQA";  ///< AUGLAG's subsidiary algorithm
  int max_evaluations = 200;                  ///< this stage's budget (>= 1)
  double xtol_rel = 1e-8;                     ///< 0 = unset
  double ftol_rel = 0.0;                      ///< 0 = unset
  double ftol_abs = 0.0;                      ///< 0 = unset
  int population = 0;                         ///< GN_ISRES / GN_ESCH population, 0 = NLopt's
  double initial_step =
      0.0;  ///< derivative-free local step, relative to the box width; 0 = NLopt's
  bool allow_penalty = false;  ///< an algorithm without constraints may minimise the merit
};

/// Reported after every evaluation.
struct OptimizeProgress {
  int evaluations = 0;  ///< so far, over every stage
  int budget = 0;       ///< the sum of the stages' budgets
  int stage = 0;        ///< index of the running stage
  const std::string* algorithm = nullptr;
  double best = 0.0;  ///< the best objective so far (of the feasible points, if any)
  bool feasible = false;
};

struct OptimizeOptions {
  std::vector<OptimizeStage> stages;
  unsigned long seed = 1;
  double penalty_weight = 100.0;  ///< exact-penalty weight for stages without constraints
  bool throw_on_failure = true;
  std::function<void(const OptimizeProgress&)> progress;  ///< optional
  std::string what = "optimize";                          ///< names the problem in errors
};

struct StageResult {
  std::string algorithm;
  std::string status;   ///< NLopt's result, e.g. "NLOPT_MAXEVAL_REACHED"
  int code = 0;         ///< its numeric value (negative: a failure)
  int evaluations = 0;  ///< made in this stage (gradients by differences included)
  bool used_penalty = false;
};

struct OptimizeResult {
  std::vector<double> x;  ///< the best feasible point evaluated (else the least infeasible)
  Evaluation at;          ///< the evaluation at x
  bool feasible = false;
  double violation = 0.0;  ///< sum max(0, c_i) + sum |h_j| at x (0 when feasible)
  int evaluations = 0;     ///< over every stage
  int failed_evaluations = 0;
  std::vector<StageResult> stages;
};

/// Runs the stages; see the header comment. Throws SolverError for an unknown algorithm,
/// an invalid problem (box, sizes), constraints given to an algorithm that cannot take
/// them (without allow_penalty), and (throw_on_failure) NLopt's failure codes.
[[nodiscard]] OptimizeResult optimize(const OptimizeProblem& problem,
                                      const OptimizeOptions& options);

/// Whether NLopt knows the name (without "NLOPT_"), and whether that algorithm takes
/// inequality / equality constraints itself.
[[nodiscard]] bool optimizer_known(const std::string& algorithm);
[[nodiscard]] bool optimizer_takes_inequalities(const std::string& algorithm);
[[nodiscard]] bool optimizer_takes_equalities(const std::string& algorithm);
[[nodiscard]] bool optimizer_is_global(const std::string& algorithm);
[[nodiscard]] bool optimizer_needs_gradient(const std::string& algorithm);

/// "NLOPT_<name>" of an NLopt result code.
[[nodiscard]] std::string nlopt_result_name(int code);

}  // namespace rtmanip::solvers
