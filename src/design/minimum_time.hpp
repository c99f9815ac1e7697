#pragma once
// The digital minimum-time limit of a plant (seed 003's "how near is near-minimum-time?"):
// the smallest number of samples N for which a piecewise-constant input sequence
// u_0 .. u_{N-1} within the limits |u_i| <= u_max,i brings X_0 exactly to X_f, the plant
// integrated over each sample as the run integrates it (the scenario's integrator,
// AnyAdvancer).
//
// For one N the question is a feasibility problem in the N * n_u inputs. It is solved as
//     minimise f(u) = |W (X_N(u) - X_f)|^2   subject to  -u_max <= u_k <= u_max
// with NLopt (solvers::optimize; LD_SLSQP by default), W scaling the velocities by the
// sample time so that every entry is an angle (rad, or m). N is feasible when the optimiser
// ends with |W (X_N - X_f)|_inf <= tolerance. The gradient is exact for the discrete map
// up to the one-sample Jacobians: by the adjoint recursion
//     lambda_N = 2 W^T W (X_N - X_f),  df/du_k = B_k^T lambda_{k+1},  lambda_k = A_k^T lambda_{k+1}
// with A_k = dX_{k+1}/dX_k and B_k = dX_{k+1}/du_k from central differences of one sample.
//
// The search over N starts from an upper bound where a sequence is known (the controller's
// own arrival, warm-started from its commands), then bisects: a feasible N lowers the
// upper end, an N where the optimiser finds no sequence from either of two starts (the
// shortest feasible sequence so far and the controller's commands, each resampled to N)
// raises the lower end. Feasibility
// is monotone in N when X_f can be held within the limits (an arm at rest under its
// holding torque), so the result is the smallest N found feasible, with the residual the
// optimiser reached at N - 1 reported beside it. That N - 1 is infeasible is the
// optimiser's finding, not a proof: for a linear plant the problem is convex and the answer
// exact (tested on the double integrator, whose limit is known in closed form).
//
// Design-time code: allocates, and may take seconds.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "rtmanip/solvers/optimize.hpp"
#include "runner/advance.hpp"

namespace rtmanip::cli {

struct MinimumTimeSettings {
  double tolerance = 1e-6;     ///< |W (X_N - X_f)|_inf counted as arrival (rad, or m)
  int max_samples = 1000;      ///< no N above this is tried
  int max_evaluations = 1000;  ///< per solve
  std::string algorithm = "LD_SLSQP";
};

struct MinimumTimeResult {
  bool found = false;
  int samples = 0;                          ///< N
  double seconds = 0.0;                     ///< N T
  std::vector<std::vector<double>> inputs;  ///< u_0 .. u_{N-1}
  double residual = 0.0;                    ///< |W (X_N - X_f)|_inf of that sequence
  double residual_below = 0.0;              ///< the least residual found at N - 1 (0 if N = 1)
  int evaluations = 0;                      ///< over every N tried
  int solves = 0;                           ///< the values of N tried
  std::string status;                       ///< NLopt's result at N
  const char* error = nullptr;
};

template <Plant P>
class MinimumTimeProblem {
 public:
  using State = typename P::State;
  using Input = typename P::Input;
  static constexpr int NX = P::kStates;
  static constexpr int NU = P::kInputs;

  MinimumTimeProblem(const P& plant, const LoopSettings& loop, const State& x0, const State& xf,
                     const Input& u_max, const std::vector<int>& velocity_index)
      : plant_(plant), advancer_(loop), T_(loop.sample_time), x0_(x0), xf_(xf), u_max_(u_max) {
    w_.setOnes();
    for (int i : velocity_index)
      if (i >= 0 && i < NX) w_(i) = T_;
  }

  /// One sample from x under u, as the run integrates it.
  [[nodiscard]] State step(int k, const State& x, const Input& u) {
    State y = x;
    advancer_.advance_base(plant_, static_cast<double>(k) * T_, y, u, T_);
    return y;
  }

  /// X_N of a sequence (n = N * NU values).
  [[nodiscard]] State final_state(const std::vector<double>& u) {
    State x = x0_;
    const int n = static_cast<int>(u.size()) / NU;
    for (int k = 0; k < n; ++k) x = step(k, x, input(u, k));
    return x;
  }

  [[nodiscard]] double residual(const std::vector<double>& u) {
    return (w_.cwiseProduct(final_state(u) - xf_)).cwiseAbs().maxCoeff();
  }

  /// f and (when asked) its gradient by the adjoint recursion.
  solvers::Evaluation evaluate(const std::vector<double>& u, bool gradients) {
    const int n = static_cast<int>(u.size()) / NU;
    std::vector<State> xs(static_cast<std::size_t>(n) + 1);
    xs[0] = x0_;
    for (int k = 0; k < n; ++k)
      xs[static_cast<std::size_t>(k) + 1] = step(k, xs[static_cast<std::size_t>(k)], input(u, k));
    const State r = w_.cwiseProduct(xs.back() - xf_);
    solvers::Evaluation e;
    e.objective = r.squaredNorm();
    e.ok = r.allFinite();
    if (!gradients || !e.ok) return e;
    e.objective_gradient.assign(u.size(), 0.0);
    State lambda = 2.0 * w_.cwiseProduct(r);
    for (int k = n - 1; k >= 0; --k) {
      const State& x = xs[static_cast<std::size_t>(k)];
      const Input uk = input(u, k);
      for (int j = 0; j < NU; ++j) {
        const double h = 1e-6 * u_max_(j);
        Input up = uk, um = uk;
        up(j) += h;
        um(j) -= h;
        const State db = (step(k, x, up) - step(k, x, um)) / (2.0 * h);
        e.objective_gradient[static_cast<std::size_t>(k * NU + j)] = db.dot(lambda);
      }
      if (k == 0) break;
      State next = State::Zero();
      for (int i = 0; i < NX; ++i) {
        const double h = 1e-6 * std::max(1.0, std::abs(x(i)));
        State xp = x, xm = x;
        xp(i) += h;
        xm(i) -= h;
        next(i) =
            ((step(k, xp, uk) - step(k, xm, uk)) / (2.0 * h)).dot(lambda);  // (A_k^T lambda)_i
      }
      lambda = next;
    }
    return e;
  }

  [[nodiscard]] const Input& u_max() const noexcept { return u_max_; }

 private:
  static Input input(const std::vector<double>& u, int k) {
    Input v;
    for (int j = 0; j < NU; ++j) v(j) = u[static_cast<std::size_t>(k * NU + j)];
    return v;
  }

  P plant_;
  AnyAdvancer<P> advancer_;
  double T_;
  State x0_, xf_;
  Input u_max_;
  State w_;
};

/// The sequence `u` (N samples) resampled to n samples (nearest earlier sample in time).
inline std::vector<double> resample_inputs(const std::vector<double>& u, int nu, int n) {
  const int N = static_cast<int>(u.size()) / nu;
  std::vector<double> v(static_cast<std::size_t>(n * nu));
  for (int k = 0; k < n; ++k) {
    const int src = std::min(N - 1, static_cast<int>(std::floor(static_cast<double>(k) * N / n)));
    for (int j = 0; j < nu; ++j)
      v[static_cast<std::size_t>(k * nu + j)] = u[static_cast<std::size_t>(src * nu + j)];
  }
  return v;
}

/// The digital minimum-time limit, searched from `start`: a sequence of `start.size()/n_u`
/// samples (e.g. the controller's commands up to its arrival) that is, or nearly is, feasible.
template <Plant P>
MinimumTimeResult digital_minimum_time(MinimumTimeProblem<P>& problem, std::vector<double> start,
                                       const MinimumTimeSettings& s) {
  constexpr int NU = P::kInputs;
  MinimumTimeResult res;
  const auto solve = [&](int n, const std::vector<double>& x0, std::vector<double>& best,
                         double& resid, std::string& status) {
    solvers::OptimizeProblem op;
    op.lower.resize(static_cast<std::size_t>(n * NU));
    op.upper.resize(op.lower.size());
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < NU; ++j) {
        op.lower[static_cast<std::size_t>(k * NU + j)] = -problem.u_max()(j);
        op.upper[static_cast<std::size_t>(k * NU + j)] = problem.u_max()(j);
      }
    op.x0 = x0;
    op.supplies_gradients = true;
    op.evaluate = [&](const std::vector<double>& u, bool g) { return problem.evaluate(u, g); };
    solvers::OptimizeOptions oo;
    solvers::OptimizeStage st;
    st.algorithm = s.algorithm;
    st.max_evaluations = s.max_evaluations;
    st.xtol_rel = 0.0;
    st.ftol_abs = 1e-4 * s.tolerance * s.tolerance;  // f = |r|^2: stop well inside the tolerance
    oo.stages.push_back(st);
    oo.throw_on_failure = false;
    oo.what = "digital minimum time";
    const solvers::OptimizeResult r = solvers::optimize(op, oo);
    res.evaluations += r.evaluations;
    ++res.solves;
    best = r.x;
    resid = problem.residual(best);
    status = r.stages.empty() ? "" : r.stages.back().status;
    return resid <= s.tolerance;
  };
  const std::vector<double> seed = start;
  int hi = static_cast<int>(start.size()) / NU;
  if (hi < 1) {
    res.error = "digital minimum time: the start sequence is empty";
    return res;
  }
  std::vector<double> best_hi;
  double resid_hi = 0.0;
  std::string status_hi;
  // An upper end: the start's length, doubled (holding its last input) until feasible.
  for (;;) {
    if (solve(hi, start, best_hi, resid_hi, status_hi)) break;
    if (2 * hi > s.max_samples) {
      res.error =
          "digital minimum time: no input sequence within the limits reaches X_f in max_samples";
      res.residual = resid_hi;
      return res;
    }
    start.resize(static_cast<std::size_t>(2 * hi * NU));
    for (int k = hi; k < 2 * hi; ++k)
      for (int j = 0; j < NU; ++j)
        start[static_cast<std::size_t>(k * NU + j)] =
            start[static_cast<std::size_t>((hi - 1) * NU + j)];
    hi *= 2;
  }
  // Bisection on (lo, hi]: lo is infeasible (0 trivially), hi feasible. Each N is tried
  // from two starts, the shortest feasible sequence so far and the controller's own
  // commands, each resampled to N samples; it counts as infeasible when neither ends
  // feasible (the residual kept is the smaller).
  int lo = 0;
  double resid_lo = 0.0;
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    std::vector<double> best;
    double resid = 0.0;
    std::string status;
    bool feasible = solve(mid, resample_inputs(best_hi, NU, mid), best, resid, status);
    if (!feasible) {
      std::vector<double> best2;
      double resid2 = 0.0;
      std::string status2;
      feasible = solve(mid, resample_inputs(seed, NU, mid), best2, resid2, status2);
      if (feasible || resid2 < resid) {
        best = best2;
        resid = resid2;
        status = status2;
      }
    }
    if (feasible) {
      hi = mid;
      best_hi = best;
      resid_hi = resid;
      status_hi = status;
    } else {
      lo = mid;
      resid_lo = resid;
    }
  }
  res.found = true;
  res.samples = hi;
  res.residual = resid_hi;
  res.residual_below = lo > 0 ? resid_lo : 0.0;
  res.status = status_hi;
  res.inputs.resize(static_cast<std::size_t>(hi));
  for (int k = 0; k < hi; ++k)
    res.inputs[static_cast<std::size_t>(k)].assign(best_hi.begin() + k * NU,
                                                   best_hi.begin() + (k + 1) * NU);
  return res;
}

}  // namespace rtmanip::cli
