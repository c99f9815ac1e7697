#pragma once
// 1-D root finding on a bracket with NLopt (the NLopt headers stay in src/).
//
// find_root(f, a, b):
//  1. f(a) and f(b) must be finite and of opposite sign (an exact zero at an end is
//     returned at once); otherwise SolverError("NLopt", "<what> on [a, b]", "no sign
//     change: f(a) = ..., f(b) = ...") -- never a silent answer.
//  2. NLopt's LN_COBYLA (derivative-free, works for n = 1) minimises |f| on [a, b] from a
//     regula-falsi guess, with xtol_abs, xtol_rel and maxeval always set (and stopval 0).
//     Every point it evaluates also tightens a sign-change bracket [lo, hi]. On
//     NLOPT_ROUNDOFF_LIMITED the best point is kept (status says so, roundoff_limited).
//     Other NLopt failures throw SolverError naming the NLopt result.
//  3. The answer is verified: it is accepted only with a sign-change bracket around it of
//     width <= 2 max(xtol_abs, xtol_rel |x|, 4 eps |x|) (or f(x) == 0 exactly). A local
//     minimum of |f| that is not a root fails this test; then the bracket is narrowed by
//     bisection (keeping the half with the sign change) and NLopt is re-run inside it, up
//     to RootOptions::max_restarts times; after that SolverError says the root was missed.
//  A non-finite f anywhere throws SolverError; an exception from f propagates unchanged.
//  A jump of sign (a discontinuity or a pole) satisfies the bracket test and is returned
//  as a "root"; check |f(x)| if that matters.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "rtmanip/solvers/solver_error.hpp"

namespace rtmanip::solvers {

struct RootOptions {
  double xtol_abs = 1e-13;     ///< NLopt xtol_abs (always set)
  double xtol_rel = 1e-14;     ///< NLopt xtol_rel (always set)
  int max_evaluations = 2000;  ///< NLopt maxeval (always set), per NLopt run
  int max_restarts = 4;        ///< narrow-and-re-run attempts after a missed root
  int bisections_per_restart = 8;
};

struct RootResult {
  double x = 0.0;
  double fx = 0.0;
  int evaluations = 0;
  std::string status;  ///< NLopt result name, e.g. "NLOPT_XTOL_REACHED"
  bool roundoff_limited = false;
  double bracket_width = 0.0;  ///< width of the final verified sign-change bracket
  double bracket_lo = 0.0;     ///< the verified bracket [bracket_lo, bracket_hi] holds x
  double bracket_hi = 0.0;
  int restarts = 0;  ///< times the bracket was narrowed and NLopt re-run
};

/// Finds a root of f in [a, b] (a <= b; a == b only if f(a) == 0). Throws
/// SolverError("NLopt", what + " on [a, b]", ...) if f(a), f(b) do not differ in sign, if
/// f is not finite, if the options are invalid, if NLopt fails, or if the root is missed.
/// status is the NLopt result name of the last run ("NLOPT_XTOL_REACHED", ...), or
/// "EXACT_ZERO_AT_BRACKET_END" when f(a) or f(b) is 0 and NLopt was not run, or
/// "EXACT_ZERO_BY_BISECTION" when a narrowing step hit f(x) == 0.
[[nodiscard]] RootResult find_root(const std::function<double(double)>& f, double a, double b,
                                   const RootOptions& options = {},
                                   const std::string& what = "root");

/// Scans [a, b] in n equal intervals and returns every interval whose end values differ
/// strictly in sign, in order. An exact zero at a grid point x is returned once, as the
/// degenerate bracket {x, x} (find_root accepts it). Roots closer together than the grid
/// spacing (an even number in one interval) are not seen: choose n accordingly.
/// Throws SolverError if n < 1, a >= b, or f is not finite at a grid point.
[[nodiscard]] std::vector<std::pair<double, double>> bracket_sign_changes(
    const std::function<double(double)>& f, double a, double b, int n);

}  // namespace rtmanip::solvers
