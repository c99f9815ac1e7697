// 1-D root finding with NLopt (see rtmanip/solvers/root_finding.hpp for the contract).
//
// NLopt minimises |f| on the bracket. A minimiser alone can stop at a local minimum of
// |f| that is not a root, so every evaluation also maintains a sign-change bracket, and
// the answer is accepted only when that bracket is tight around it.
#include "rtmanip/solvers/root_finding.hpp"
#include "rtmanip/io/format.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

namespace rtmanip::solvers {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string nlopt_name(nlopt_result r) {
  const char* s = nlopt_result_to_string(r);
  return std::string("NLOPT_") + (s != nullptr ? s : std::to_string(static_cast<int>(r)));
}

bool opposite_signs(double u, double v) { return (u < 0.0 && v > 0.0) || (u > 0.0 && v < 0.0); }

/// The state of one find_root call: the sign-change bracket [lo, hi] (f(lo), f(hi) of
/// opposite signs, or an exact zero found), the best point and the evaluation count.
class Search {
 public:
  Search(const std::function<double(double)>& f, std::string where)
      : f_(f), where_(std::move(where)) {}

  double evaluate(double x) {
    const double fx = f_(x);
    ++evaluations;
    if (!std::isfinite(fx)) {
      throw SolverError(
          "NLopt", where_,
          "f(" + io::format_number(x, 15) + ") = " + io::format_number(fx, 15) + " is not finite");
    }
    if (x > lo && x < hi) {
      if (fx == 0.0) {
        exact_zero = true;
        lo = hi = x;
        flo = fhi = 0.0;
      } else if (opposite_signs(fx, fhi)) {
        lo = x;
        flo = fx;
      } else {
        hi = x;
        fhi = fx;
      }
    }
    return fx;
  }

  /// Bisection steps that keep the half with the sign change.
  void bisect(int steps) {
    for (int i = 0; i < steps && !exact_zero; ++i) {
      const double mid = lo + 0.5 * (hi - lo);
      if (mid <= lo || mid >= hi) return;  // bracket at machine resolution
      evaluate(mid);
    }
  }

  /// The bracket end with the smaller |f| (both are evaluated points).
  [[nodiscard]] double best_x() const { return std::abs(flo) <= std::abs(fhi) ? lo : hi; }
  [[nodiscard]] double best_f() const { return std::abs(flo) <= std::abs(fhi) ? flo : fhi; }

  [[nodiscard]] const std::string& where() const { return where_; }

  double lo = 0.0, flo = 0.0, hi = 0.0, fhi = 0.0;
  bool exact_zero = false;
  int evaluations = 0;
  std::exception_ptr pending;  // an error raised inside the NLopt objective

 private:
  const std::function<double(double)>& f_;
  std::string where_;
};

double objective(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
  auto* s = static_cast<Search*>(data);
  try {
    const double fx = s->evaluate(x[0]);
    if (s->exact_zero) return 0.0;  // stopval 0 ends the run
    return std::abs(fx);
  } catch (...) {
    s->pending = std::current_exception();
    throw nlopt::forced_stop();  // NLopt stops; find_root rethrows `pending`
  }
}

double tolerance(const RootOptions& o, double x, double lo, double hi) {
  return std::max(
      {o.xtol_abs, o.xtol_rel * std::abs(x), 4.0 * kEps * std::max(std::abs(lo), std::abs(hi))});
}

struct RunOutcome {
  double x;
  std::string status;
  bool roundoff_limited = false;
};

/// One NLopt run on the current bracket, from a regula-falsi guess.
RunOutcome run_nlopt(Search& s, const RootOptions& o) {
  const double lo = s.lo, hi = s.hi, w = hi - lo;
  double x0 = lo - s.flo * w / (s.fhi - s.flo);  // regula falsi
  x0 = std::clamp(x0, lo + 0.01 * w, hi - 0.01 * w);

  nlopt::opt opt(nlopt::LN_COBYLA, 1);
  opt.set_lower_bounds(std::vector<double>{lo});
  opt.set_upper_bounds(std::vector<double>{hi});
  opt.set_xtol_abs(o.xtol_abs);
  opt.set_xtol_rel(o.xtol_rel);
  opt.set_maxeval(o.max_evaluations);
  opt.set_stopval(0.0);
  opt.set_initial_step(std::vector<double>{0.25 * w});
  opt.set_min_objective(&objective, &s);

  std::vector<double> x{x0};
  double fmin = 0.0;
  RunOutcome out{x0, "", false};
  try {
    const nlopt::result r = opt.optimize(x, fmin);
    out.x = x[0];
    out.status = nlopt_name(static_cast<nlopt_result>(r));
  } catch (const nlopt::roundoff_limited&) {
    out.x = s.best_x();  // keep the best point found
    out.status = nlopt_name(NLOPT_ROUNDOFF_LIMITED);
    out.roundoff_limited = true;
  } catch (const nlopt::forced_stop&) {
    if (s.pending) std::rethrow_exception(s.pending);
    throw SolverError("NLopt", s.where(), nlopt_name(NLOPT_FORCED_STOP));
  } catch (const std::bad_alloc&) {
    throw SolverError("NLopt", s.where(), nlopt_name(NLOPT_OUT_OF_MEMORY));
  } catch (const std::invalid_argument& e) {
    throw SolverError("NLopt", s.where(), nlopt_name(NLOPT_INVALID_ARGS) + ": " + e.what());
  } catch (const SolverError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw SolverError("NLopt", s.where(), nlopt_name(NLOPT_FAILURE) + ": " + e.what());
  }
  return out;
}

/// True when the sign-change bracket has become no wider than the tolerance. NLopt's
/// point x is probed at x +- tol first (when it lies in the bracket), so that a point
/// within tol of the root is confirmed. A local minimum of |f| away from the root leaves
/// the bracket wide (x is then outside it, or the probes see no sign change).
bool verify(Search& s, double x, const RootOptions& o) {
  if (s.exact_zero) return true;
  if (x >= s.lo && x <= s.hi) {
    const double d = tolerance(o, x, s.lo, s.hi);
    if (x - d > s.lo) s.evaluate(x - d);
    if (!s.exact_zero && x + d < s.hi && x >= s.lo) s.evaluate(x + d);
    if (s.exact_zero) return true;
  }
  return s.hi - s.lo <= 2.0 * tolerance(o, s.best_x(), s.lo, s.hi);
}

}  // namespace

RootResult find_root(const std::function<double(double)>& f, double a, double b,
                     const RootOptions& options, const std::string& what) {
  const std::string where =
      what + " on [" + io::format_number(a, 15) + ", " + io::format_number(b, 15) + "]";
  if (!f) throw SolverError("NLopt", where, "no function given");
  if (!std::isfinite(a) || !std::isfinite(b) || a > b) {
    throw SolverError("NLopt", where, "invalid bracket: need finite a <= b");
  }
  const RootOptions& o = options;
  if (!std::isfinite(o.xtol_abs) || o.xtol_abs < 0.0 || !std::isfinite(o.xtol_rel) ||
      o.xtol_rel < 0.0 || (o.xtol_abs == 0.0 && o.xtol_rel == 0.0) || o.max_evaluations < 1 ||
      o.max_restarts < 0 || o.bisections_per_restart < 1) {
    throw SolverError("NLopt", where,
                      "invalid options: need xtol_abs, xtol_rel >= 0 (not both 0), "
                      "max_evaluations >= 1, max_restarts >= 0, bisections_per_restart >= 1");
  }

  Search s(f, where);
  const double fa = s.evaluate(a);  // (a, b) bounds not set yet: no bracket update
  const double fb = a == b ? fa : s.evaluate(b);

  RootResult res;
  res.evaluations = s.evaluations;
  if (fa == 0.0 || fb == 0.0) {
    res.x = fa == 0.0 ? a : b;
    res.fx = 0.0;
    res.status = "EXACT_ZERO_AT_BRACKET_END";
    res.bracket_lo = res.bracket_hi = res.x;
    return res;
  }
  if (!opposite_signs(fa, fb)) {
    throw SolverError("NLopt", where,
                      "no sign change: f(a) = " + io::format_number(fa, 15) +
                          ", f(b) = " + io::format_number(fb, 15));
  }
  s.lo = a;
  s.flo = fa;
  s.hi = b;
  s.fhi = fb;

  RunOutcome run{};
  for (int attempt = 0; attempt <= o.max_restarts; ++attempt) {
    if (attempt > 0) {
      s.bisect(o.bisections_per_restart);
      ++res.restarts;
      if (s.exact_zero) run = RunOutcome{s.lo, "EXACT_ZERO_BY_BISECTION", false};
    }
    if (!s.exact_zero) run = run_nlopt(s, o);
    res.roundoff_limited = res.roundoff_limited || run.roundoff_limited;
    if (verify(s, s.exact_zero ? s.lo : run.x, o)) {
      res.x = s.exact_zero ? s.lo : s.best_x();
      res.fx = s.exact_zero ? 0.0 : s.best_f();
      res.status = run.status;
      res.bracket_lo = s.lo;
      res.bracket_hi = s.hi;
      res.bracket_width = s.hi - s.lo;
      res.evaluations = s.evaluations;
      return res;
    }
  }
  throw SolverError("NLopt", where,
                    "root missed: NLopt (" + run.status +
                        ") ended at x = " + io::format_number(run.x, 15) +
                        " where no sign change is within tolerance; the sign change is in [" +
                        io::format_number(s.lo, 15) + ", " + io::format_number(s.hi, 15) +
                        "] (width " + io::format_number(s.hi - s.lo, 15) + ") after " +
                        std::to_string(res.restarts) + " restart(s)");
}

std::vector<std::pair<double, double>> bracket_sign_changes(const std::function<double(double)>& f,
                                                            double a, double b, int n) {
  const std::string where = "sign-change scan of [" + io::format_number(a, 15) + ", " +
                            io::format_number(b, 15) + "] in " + std::to_string(n) + " intervals";
  if (!f) throw SolverError("root scan", where, "no function given");
  if (n < 1 || !std::isfinite(a) || !std::isfinite(b) || !(a < b)) {
    throw SolverError("root scan", where, "need n >= 1 and finite a < b");
  }
  std::vector<std::pair<double, double>> out;
  const double w = b - a;
  auto grid = [&](int i) {
    return i == n ? b : a + w * static_cast<double>(i) / static_cast<double>(n);
  };
  auto value = [&](double x) {
    const double fx = f(x);
    if (!std::isfinite(fx)) {
      throw SolverError(
          "root scan", where,
          "f(" + io::format_number(x, 15) + ") = " + io::format_number(fx, 15) + " is not finite");
    }
    return fx;
  };
  double x_prev = a;
  double f_prev = value(a);
  if (f_prev == 0.0) out.emplace_back(a, a);
  for (int i = 1; i <= n; ++i) {
    const double x = grid(i);
    const double fx = value(x);
    if (fx == 0.0) {
      out.emplace_back(x, x);
    } else if (opposite_signs(f_prev, fx)) {
      out.emplace_back(x_prev, x);
    }
    x_prev = x;
    f_prev = fx;
  }
  return out;
}

}  // namespace rtmanip::solvers
