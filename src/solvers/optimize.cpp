// Staged NLopt optimisation (see rtmanip/solvers/optimize.hpp for the contract).
//
// The C API is used so that NLopt's result code is always at hand (the C++ wrapper turns
// the failure codes into exceptions of different types). One Search object per call keeps
// the evaluation cache, the records (best feasible, least infeasible) and the budget.
#include "rtmanip/solvers/optimize.hpp"
#include "rtmanip/io/format.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <vector>

namespace rtmanip::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

/// The algorithm of that name, or NLOPT_NUM_ALGORITHMS for none. (Not
/// nlopt_algorithm_from_string: it returns -1 for an unknown name, which is no value of
/// the enumeration, and merely loading it is undefined behaviour.)
nlopt_algorithm algorithm_of(const std::string& name) {
  for (int i = 0; i < static_cast<int>(NLOPT_NUM_ALGORITHMS); ++i) {
    const auto a = static_cast<nlopt_algorithm>(i);
    const char* s = nlopt_algorithm_to_string(a);
    if (s != nullptr && name == s) return a;
  }
  return NLOPT_NUM_ALGORITHMS;
}

struct Record {
  bool have = false;
  std::vector<double> x;
  Evaluation e;
  double key = kInf;  // objective (feasible record) or violation (infeasible record)
};

class Search {
 public:
  Search(const OptimizeProblem& p, const OptimizeOptions& o) : p_(p), o_(o), n_(p.lower.size()) {}

  // --- what NLopt calls -------------------------------------------------------------
  static double objective(unsigned n, const double* x, double* grad, void* data) {
    auto* s = static_cast<Search*>(data);
    try {
      return s->objective_value(n, x, grad);
    } catch (...) {
      s->pending_ = std::current_exception();
      nlopt_force_stop(s->opt_);
      return 0.0;
    }
  }
  static void inequality(unsigned m, double* result, unsigned n, const double* x, double* grad,
                         void* data) {
    auto* s = static_cast<Search*>(data);
    try {
      s->constraint_values(false, m, result, n, x, grad);
    } catch (...) {
      s->pending_ = std::current_exception();
      nlopt_force_stop(s->opt_);
      for (unsigned i = 0; i < m; ++i) result[i] = 0.0;
    }
  }
  static void equality(unsigned m, double* result, unsigned n, const double* x, double* grad,
                       void* data) {
    auto* s = static_cast<Search*>(data);
    try {
      s->constraint_values(true, m, result, n, x, grad);
    } catch (...) {
      s->pending_ = std::current_exception();
      nlopt_force_stop(s->opt_);
      for (unsigned i = 0; i < m; ++i) result[i] = 0.0;
    }
  }

  // --- one stage --------------------------------------------------------------------
  StageResult run_stage(std::size_t index, const OptimizeStage& st, std::vector<double> x) {
    StageResult out;
    out.algorithm = st.algorithm;
    const nlopt_algorithm alg = algorithm_of(st.algorithm);
    const bool constrained = p_.inequality_count > 0 || p_.equality_count > 0;
    const bool takes_in = optimizer_takes_inequalities(st.algorithm);
    const bool takes_eq = optimizer_takes_equalities(st.algorithm);
    penalty_ = constrained &&
               !((p_.inequality_count == 0 || takes_in) && (p_.equality_count == 0 || takes_eq));
    out.used_penalty = penalty_;
    stage_ = static_cast<int>(index);
    stage_name_ = &st.algorithm;
    stage_evals_ = 0;
    budget_ = st.max_evaluations;
    budget_stop_ = false;
    cache_valid_ = false;

    opt_ = nlopt_create(alg, static_cast<unsigned>(n_));
    if (opt_ == nullptr)
      throw SolverError("NLopt", o_.what + ": " + st.algorithm, "nlopt_create failed");
    nlopt_opt local = nullptr;
    struct Cleanup {
      nlopt_opt& a;
      nlopt_opt& b;
      ~Cleanup() {
        if (a != nullptr) nlopt_destroy(a);
        if (b != nullptr) nlopt_destroy(b);
        a = b = nullptr;
      }
    } cleanup{opt_, local};

    auto check = [&](nlopt_result r, const char* what) {
      if (r < 0)
        throw SolverError("NLopt", o_.what + ": " + st.algorithm,
                          std::string(what) + ": " + nlopt_result_name(r));
    };
    check(nlopt_set_lower_bounds(opt_, p_.lower.data()), "set_lower_bounds");
    check(nlopt_set_upper_bounds(opt_, p_.upper.data()), "set_upper_bounds");
    check(nlopt_set_min_objective(opt_, &Search::objective, this), "set_min_objective");
    if (!penalty_) {
      if (p_.inequality_count > 0) {
        const std::vector<double> tol(static_cast<std::size_t>(p_.inequality_count),
                                      std::max(p_.inequality_tolerance, 0.0));
        check(nlopt_add_inequality_mconstraint(opt_, static_cast<unsigned>(p_.inequality_count),
                                               &Search::inequality, this, tol.data()),
              "add_inequality_mconstraint");
      }
      if (p_.equality_count > 0) {
        const std::vector<double> tol(static_cast<std::size_t>(p_.equality_count),
                                      p_.equality_tolerance);
        check(nlopt_add_equality_mconstraint(opt_, static_cast<unsigned>(p_.equality_count),
                                             &Search::equality, this, tol.data()),
              "add_equality_mconstraint");
      }
    }
    check(nlopt_set_maxeval(opt_, st.max_evaluations), "set_maxeval");
    if (st.xtol_rel > 0.0) check(nlopt_set_xtol_rel(opt_, st.xtol_rel), "set_xtol_rel");
    if (st.ftol_rel > 0.0) check(nlopt_set_ftol_rel(opt_, st.ftol_rel), "set_ftol_rel");
    if (st.ftol_abs > 0.0) check(nlopt_set_ftol_abs(opt_, st.ftol_abs), "set_ftol_abs");
    if (st.population > 0)
      check(nlopt_set_population(opt_, static_cast<unsigned>(st.population)), "set_population");
    if (st.initial_step > 0.0) {
      std::vector<double> dx(n_);
      for (std::size_t i = 0; i < n_; ++i)
        dx[i] = std::max(st.initial_step * (p_.upper[i] - p_.lower[i]), 1e-300);
      check(nlopt_set_initial_step(opt_, dx.data()), "set_initial_step");
    }
    if (alg == NLOPT_AUGLAG || alg == NLOPT_AUGLAG_EQ || alg == NLOPT_G_MLSL ||
        alg == NLOPT_G_MLSL_LDS) {
      local = nlopt_create(algorithm_of(st.local_algorithm), static_cast<unsigned>(n_));
      if (local == nullptr)
        throw SolverError("NLopt", o_.what + ": " + st.algorithm,
                          "nlopt_create failed for " + st.local_algorithm);
      if (st.xtol_rel > 0.0) check(nlopt_set_xtol_rel(local, st.xtol_rel), "set_xtol_rel (local)");
      if (st.ftol_rel > 0.0) check(nlopt_set_ftol_rel(local, st.ftol_rel), "set_ftol_rel (local)");
      if (st.ftol_abs > 0.0) check(nlopt_set_ftol_abs(local, st.ftol_abs), "set_ftol_abs (local)");
      check(nlopt_set_maxeval(local, st.max_evaluations), "set_maxeval (local)");
      check(nlopt_set_local_optimizer(opt_, local), "set_local_optimizer");
    }

    for (std::size_t i = 0; i < n_; ++i) x[i] = std::clamp(x[i], p_.lower[i], p_.upper[i]);
    nlopt_srand(o_.seed);
    double f = 0.0;
    const nlopt_result r = nlopt_optimize(opt_, x.data(), &f);
    if (pending_) std::rethrow_exception(pending_);
    out.evaluations = stage_evals_;
    if (r == NLOPT_FORCED_STOP && budget_stop_) {
      out.code = NLOPT_MAXEVAL_REACHED;  // our budget counts every evaluation (differences too)
    } else {
      out.code = r;
    }
    out.status = nlopt_result_name(out.code);
    if (o_.throw_on_failure && out.code < 0 && out.code != NLOPT_ROUNDOFF_LIMITED) {
      throw SolverError("NLopt", o_.what + ": " + st.algorithm,
                        out.status + " after " + std::to_string(stage_evals_) + " evaluations");
    }
    return out;
  }

  [[nodiscard]] std::vector<double> start() const {
    if (feasible_.have) return feasible_.x;
    if (infeasible_.have) return infeasible_.x;
    return p_.x0;
  }

  void finish(OptimizeResult& res) const {
    const Record& r = feasible_.have ? feasible_ : infeasible_;
    res.feasible = feasible_.have;
    res.evaluations = evals_;
    res.failed_evaluations = failed_;
    if (r.have) {
      res.x = r.x;
      res.at = r.e;
      res.violation = feasible_.have ? 0.0 : r.key;
    } else {
      res.x = p_.x0;
      res.at.ok = false;
      res.violation = kInf;
    }
  }

 private:
  // One evaluation, counted and recorded (no cache).
  Evaluation evaluate_point(const std::vector<double>& x, bool with_gradient) {
    if (stage_evals_ >= budget_) {  // the stage's budget is spent: stop without evaluating
      budget_stop_ = true;
      nlopt_force_stop(opt_);
      Evaluation none;
      none.ok = false;
      none.inequality.assign(static_cast<std::size_t>(p_.inequality_count), 0.0);
      none.equality.assign(static_cast<std::size_t>(p_.equality_count), 0.0);
      return none;
    }
    Evaluation e = p_.evaluate(x, with_gradient && p_.supplies_gradients);
    ++evals_;
    ++stage_evals_;
    bool good = e.ok && std::isfinite(e.objective) &&
                e.inequality.size() == static_cast<std::size_t>(p_.inequality_count) &&
                e.equality.size() == static_cast<std::size_t>(p_.equality_count);
    for (double v : e.inequality) good = good && std::isfinite(v);
    for (double v : e.equality) good = good && std::isfinite(v);
    e.ok = good;
    if (!good) {
      ++failed_;
    } else {
      f_max_ = std::max(f_max_, e.objective);
      f_min_ = std::min(f_min_, e.objective);
      for (double v : e.inequality) c_max_ = std::max(c_max_, std::abs(v));
      for (double v : e.equality) c_max_ = std::max(c_max_, std::abs(v));
      record(x, e);
    }
    if (o_.progress) {
      OptimizeProgress pr;
      pr.evaluations = evals_;
      pr.budget = total_budget_;
      pr.stage = stage_;
      pr.algorithm = stage_name_;
      pr.feasible = feasible_.have;
      pr.best =
          feasible_.have ? feasible_.key : (infeasible_.have ? infeasible_.e.objective : kInf);
      o_.progress(pr);
    }
    return e;
  }

  [[nodiscard]] double violation(const Evaluation& e) const {
    double v = 0.0;
    for (double c : e.inequality) v += std::max(0.0, c);
    for (double h : e.equality) v += std::abs(h);
    return v;
  }
  [[nodiscard]] bool is_feasible(const Evaluation& e) const {
    for (double c : e.inequality)
      if (c > p_.inequality_tolerance) return false;
    for (double h : e.equality)
      if (std::abs(h) > p_.equality_tolerance) return false;
    return true;
  }

  void record(const std::vector<double>& x, const Evaluation& e) {
    if (is_feasible(e)) {
      if (!feasible_.have || e.objective < feasible_.key) feasible_ = {true, x, e, e.objective};
    } else {
      const double v = violation(e);
      if (!infeasible_.have || v < infeasible_.key) infeasible_ = {true, x, e, v};
    }
  }

  // The cached evaluation at x, with gradients when asked.
  const Evaluation& at(unsigned n, const double* x, bool want_gradient) {
    const bool same = cache_valid_ && std::equal(x, x + n, cache_x_.begin());
    if (same && (!want_gradient || cache_gradient_)) return cache_e_;
    cache_x_.assign(x, x + n);
    cache_e_ = evaluate_point(cache_x_, want_gradient);
    cache_valid_ = !budget_stop_;
    cache_gradient_ = want_gradient;
    if (want_gradient && cache_e_.ok && !p_.supplies_gradients) differences(cache_x_, cache_e_);
    if (want_gradient && cache_e_.ok && p_.supplies_gradients) {
      const std::size_t m = static_cast<std::size_t>(p_.inequality_count),
                        q = static_cast<std::size_t>(p_.equality_count);
      if (cache_e_.objective_gradient.size() != n_ ||
          cache_e_.inequality_jacobian.size() != m * n_ ||
          cache_e_.equality_jacobian.size() != q * n_)
        throw SolverError("NLopt", o_.what, "the problem's gradients have the wrong size");
    }
    return cache_e_;
  }

  // Central differences of f, c, h (one-sided at a bound).
  void differences(const std::vector<double>& x, Evaluation& e) {
    const std::size_t m = static_cast<std::size_t>(p_.inequality_count),
                      q = static_cast<std::size_t>(p_.equality_count);
    e.objective_gradient.assign(n_, 0.0);
    e.inequality_jacobian.assign(m * n_, 0.0);
    e.equality_jacobian.assign(q * n_, 0.0);
    std::vector<double> xp = x, xm = x;
    for (std::size_t i = 0; i < n_; ++i) {
      const double width = p_.upper[i] - p_.lower[i];
      const double h = p_.fd_step * (width > 0.0 ? width : std::max(1.0, std::abs(x[i])));
      double hi = std::min(x[i] + h, std::max(p_.upper[i], x[i]));
      double lo = std::max(x[i] - h, std::min(p_.lower[i], x[i]));
      if (hi - lo <= 0.0) continue;
      xp[i] = hi;
      xm[i] = lo;
      const Evaluation ep = evaluate_point(xp, false);
      const Evaluation em = evaluate_point(xm, false);
      xp[i] = xm[i] = x[i];
      if (!ep.ok || !em.ok) {
        e.ok = false;
        return;
      }
      const double d = hi - lo;
      e.objective_gradient[i] = (ep.objective - em.objective) / d;
      for (std::size_t k = 0; k < m; ++k)
        e.inequality_jacobian[k * n_ + i] = (ep.inequality[k] - em.inequality[k]) / d;
      for (std::size_t k = 0; k < q; ++k)
        e.equality_jacobian[k * n_ + i] = (ep.equality[k] - em.equality[k]) / d;
    }
  }

  [[nodiscard]] double failed_objective() const {
    if (!(f_max_ > -kInf)) return 1e10;
    return f_max_ + (f_max_ - f_min_) + 1.0;
  }
  [[nodiscard]] double failed_constraint() const { return 1.0 + 10.0 * c_max_; }

  double objective_value(unsigned n, const double* x, double* grad) {
    const Evaluation& e = at(n, x, grad != nullptr);
    if (!e.ok) {
      if (grad != nullptr) std::fill(grad, grad + n, 0.0);
      const double f = failed_objective();
      return penalty_ ? f + o_.penalty_weight * failed_constraint() *
                                static_cast<double>(p_.inequality_count + p_.equality_count)
                      : f;
    }
    if (!penalty_) {
      if (grad != nullptr)
        std::copy(e.objective_gradient.begin(), e.objective_gradient.end(), grad);
      return e.objective;
    }
    // The exact-penalty merit f + w (sum max(0, c) + sum |h|).
    const double w = o_.penalty_weight;
    if (grad != nullptr) {
      for (std::size_t i = 0; i < n; ++i) {
        double g = e.objective_gradient[i];
        for (std::size_t k = 0; k < e.inequality.size(); ++k)
          if (e.inequality[k] > 0.0) g += w * e.inequality_jacobian[k * n + i];
        for (std::size_t k = 0; k < e.equality.size(); ++k)
          g += w * (e.equality[k] >= 0.0 ? 1.0 : -1.0) * e.equality_jacobian[k * n + i];
        grad[i] = g;
      }
    }
    return e.objective + w * violation(e);
  }

  void constraint_values(bool eq, unsigned m, double* result, unsigned n, const double* x,
                         double* grad) {
    const Evaluation& e = at(n, x, grad != nullptr);
    if (!e.ok) {
      for (unsigned k = 0; k < m; ++k) result[k] = failed_constraint();
      if (grad != nullptr) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
      return;
    }
    const std::vector<double>& v = eq ? e.equality : e.inequality;
    std::copy(v.begin(), v.end(), result);
    if (grad != nullptr) {
      const std::vector<double>& j = eq ? e.equality_jacobian : e.inequality_jacobian;
      std::copy(j.begin(), j.end(), grad);
    }
  }

  const OptimizeProblem& p_;
  const OptimizeOptions& o_;
  std::size_t n_;
  nlopt_opt opt_ = nullptr;
  std::exception_ptr pending_;
  bool penalty_ = false;
  int stage_ = 0;
  const std::string* stage_name_ = nullptr;
  int stage_evals_ = 0, budget_ = 0, evals_ = 0, failed_ = 0;
  bool budget_stop_ = false;
  double f_max_ = -kInf, f_min_ = kInf, c_max_ = 0.0;
  Record feasible_, infeasible_;
  std::vector<double> cache_x_;
  Evaluation cache_e_;
  bool cache_valid_ = false, cache_gradient_ = false;

 public:
  int total_budget_ = 0;
};

void validate(const OptimizeProblem& p, const OptimizeOptions& o) {
  const std::string where = o.what;
  const std::size_t n = p.lower.size();
  if (n == 0) throw SolverError("NLopt", where, "no variables");
  if (p.upper.size() != n || p.x0.size() != n)
    throw SolverError("NLopt", where, "lower, upper and x0 must have the same size");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p.lower[i]) || !std::isfinite(p.upper[i]) || !(p.lower[i] <= p.upper[i]))
      throw SolverError("NLopt", where,
                        "variable " + std::to_string(i) + ": the bounds [" +
                            io::format_number(p.lower[i]) + ", " + io::format_number(p.upper[i]) +
                            "] must be finite with lower <= upper");
    if (!std::isfinite(p.x0[i])) throw SolverError("NLopt", where, "x0 must be finite");
  }
  if (p.inequality_count < 0 || p.equality_count < 0)
    throw SolverError("NLopt", where, "negative constraint count");
  if (!p.evaluate) throw SolverError("NLopt", where, "no evaluate callback");
  if (!(p.fd_step > 0.0) || !(p.equality_tolerance >= 0.0) || !(p.inequality_tolerance >= 0.0))
    throw SolverError("NLopt", where, "fd_step must be > 0 and the tolerances >= 0");
  if (o.stages.empty()) throw SolverError("NLopt", where, "no stages");
  for (const auto& st : o.stages) {
    if (!optimizer_known(st.algorithm))
      throw SolverError("NLopt", where, "unknown algorithm '" + st.algorithm + "'");
    const nlopt_algorithm a = algorithm_of(st.algorithm);
    if ((a == NLOPT_AUGLAG || a == NLOPT_AUGLAG_EQ || a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS) &&
        !optimizer_known(st.local_algorithm))
      throw SolverError("NLopt", where, "unknown local algorithm '" + st.local_algorithm + "'");
    if (st.max_evaluations < 1)
      throw SolverError("NLopt", where, st.algorithm + ": max_evaluations must be >= 1");
    const bool ok_in = p.inequality_count == 0 || optimizer_takes_inequalities(st.algorithm);
    const bool ok_eq = p.equality_count == 0 || optimizer_takes_equalities(st.algorithm);
    if ((!ok_in || !ok_eq) && !st.allow_penalty)
      throw SolverError(
          "NLopt", where,
          st.algorithm + " takes no " + (ok_in ? "equality" : "inequality") +
              " constraints (use GN_ISRES, LN_COBYLA or AUGLAG, or allow the penalty)");
  }
}

}  // namespace

std::string nlopt_result_name(int code) {
  const char* s = nlopt_result_to_string(static_cast<nlopt_result>(code));
  return std::string("NLOPT_") + (s != nullptr ? s : std::to_string(code));
}

bool optimizer_known(const std::string& algorithm) {
  if (algorithm.empty()) return false;
  const nlopt_algorithm a = algorithm_of(algorithm);
  if (a == NLOPT_NUM_ALGORITHMS) return false;
  const char* back = nlopt_algorithm_to_string(a);
  return back != nullptr && algorithm == back;
}

bool optimizer_takes_inequalities(const std::string& algorithm) {
  if (!optimizer_known(algorithm)) return false;
  switch (algorithm_of(algorithm)) {
    case NLOPT_GN_ISRES:
    case NLOPT_GN_ORIG_DIRECT:
    case NLOPT_GN_ORIG_DIRECT_L:
    case NLOPT_GN_AGS:
    case NLOPT_LN_COBYLA:
    case NLOPT_LD_MMA:
    case NLOPT_LD_CCSAQ:
    case NLOPT_LD_SLSQP:
    case NLOPT_AUGLAG:
    case NLOPT_LN_AUGLAG:
    case NLOPT_LD_AUGLAG: return true;
    default: return false;
  }
}

bool optimizer_takes_equalities(const std::string& algorithm) {
  if (!optimizer_known(algorithm)) return false;
  switch (algorithm_of(algorithm)) {
    case NLOPT_GN_ISRES:
    case NLOPT_LN_COBYLA:
    case NLOPT_LD_SLSQP:
    case NLOPT_AUGLAG:
    case NLOPT_AUGLAG_EQ:
    case NLOPT_LN_AUGLAG:
    case NLOPT_LN_AUGLAG_EQ:
    case NLOPT_LD_AUGLAG:
    case NLOPT_LD_AUGLAG_EQ: return true;
    default: return false;
  }
}

bool optimizer_is_global(const std::string& algorithm) {
  return optimizer_known(algorithm) &&
         (starts_with(algorithm, "GN_") || starts_with(algorithm, "GD_") ||
          starts_with(algorithm, "G_MLSL"));
}

bool optimizer_needs_gradient(const std::string& algorithm) {
  return optimizer_known(algorithm) &&
         (starts_with(algorithm, "LD_") || starts_with(algorithm, "GD_"));
}

OptimizeResult optimize(const OptimizeProblem& problem, const OptimizeOptions& options) {
  validate(problem, options);
  Search s(problem, options);
  for (const auto& st : options.stages) s.total_budget_ += st.max_evaluations;
  OptimizeResult res;
  for (std::size_t i = 0; i < options.stages.size(); ++i) {
    res.stages.push_back(s.run_stage(i, options.stages[i], s.start()));
  }
  s.finish(res);
  return res;
}

}  // namespace rtmanip::solvers
