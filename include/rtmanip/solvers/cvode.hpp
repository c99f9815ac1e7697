#pragma once
// CVODE (SUNDIALS 6) reference integration. The SUNDIALS headers stay in src/: this header
// exposes a small non-template solver (pimpl) and a template advancer that plugs any core
// Plant into the one simulation loop (rtmanip/core/simulate.hpp).
//
// The advancer holds the controller's command constant over each sample: it stops at every
// sample instant (CVodeSetStopTime) and re-initialises CVODE whenever the command or the
// state changed since the last call (or the call does not start where the last one ended),
// so no multistep history spans a ZOH discontinuity. Under feedback the command changes at
// every sample, so CVODE restarts (at order 1) at every sample.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "rtmanip/core/plant.hpp"
#include "rtmanip/solvers/solver_error.hpp"

namespace rtmanip::solvers {

/// Solver settings. The solver constructor checks them and throws SolverError naming the
/// bad field: rtol, atol finite and >= 0 and not both 0, max_steps >= 1, max_step finite
/// and >= 0.
struct CvodeOptions {
  enum class Method { bdf, adams };
  Method method = Method::bdf;
  double rtol = 1e-8;
  double atol = 1e-10;
  long max_steps = 100000;  ///< per call to advance_to (CVodeSetMaxNumSteps)
  double max_step = 0.0;    ///< 0: no limit (CVodeSetMaxStep)
};

/// Totals since construction (they survive re-initialisation).
struct CvodeStats {
  long steps = 0;
  long rhs_evals = 0;  ///< every call of the right-hand side, incl. difference-quotient Jacobians
  long reinits = 0;
  long root_events = 0;
};

/// An event found by CVODE's root finding: g_index crossed zero at time t, with the sign
/// of its direction (+1 rising, -1 falling).
struct CvodeEvent {
  double t;
  int g_index;
  int direction;
};

/// A CVODE integrator for x' = f(t, x) of fixed size, with a dense Newton linear solver
/// (BDF or Adams). Errors: every failing CVODE flag becomes
///   SolverError("CVODE", "<FLAG_NAME> at t = <time>", "<CVODE's own message>")
/// and CVODE prints nothing. A right-hand side that returns NaN/Inf is reported to CVODE
/// as a recoverable failure (CVODE retries with a smaller step); the 20th one in a single
/// advance_to() call is made unrecoverable, and the error names CVODE's flag and adds
/// "right-hand side returned NaN/Inf at t = ...".
/// An exception thrown by the right-hand side or root function stops CVODE and is
/// rethrown unchanged from advance_to(). After any failure, call reset() before going on.
/// A moved-from solver may only be destroyed or assigned to.
class CvodeSolver {
 public:
  /// x' = f(t, x). `user` is passed back unchanged.
  using Rhs = void (*)(void* user, double t, const double* x, double* xdot);
  /// Root functions g_i(t, x), i < n_roots.
  using RootFn = void (*)(void* user, double t, const double* x, double* g);

  CvodeSolver(int n_states, Rhs rhs, void* user, const CvodeOptions& options = {});
  ~CvodeSolver();
  CvodeSolver(CvodeSolver&&) noexcept;
  CvodeSolver& operator=(CvodeSolver&&) noexcept;
  CvodeSolver(const CvodeSolver&) = delete;
  CvodeSolver& operator=(const CvodeSolver&) = delete;

  /// Enables root finding with n_roots functions (call before reset()).
  void set_root_function(int n_roots, RootFn g);
  /// (Re)starts the integration at (t0, x0).
  void reset(double t0, const double* x0);
  /// Integrates towards t_out and never past it. Returns the time reached: t_out, or the
  /// time of a root if one was found first (then events() says which). Throws SolverError
  /// naming the CVODE flag and the time on any failure.
  double advance_to(double t_out, double* x);
  /// Roots found by the last advance_to (empty if none).
  [[nodiscard]] const std::vector<CvodeEvent>& events() const noexcept;
  [[nodiscard]] CvodeStats stats() const;
  /// Time reached by the last reset()/advance_to() (NaN before the first reset()).
  [[nodiscard]] double current_time() const noexcept;
  [[nodiscard]] int size() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A plant that declares event functions g(t, x) (e.g. a contact) for CVODE's root finding.
template <class P>
concept PlantWithEvents = Plant<P> && requires(const P& p, double t, const typename P::State& x) {
  { P::kEvents } -> std::convertible_to<int>;
  { p.events(t, x) } -> std::same_as<Vector<double, P::kEvents>>;
};

/// Advancer for ClosedLoop/simulate: integrates the plant with CVODE over each sample,
/// holding u. For a PlantWithEvents it stops at each event, records it, restarts there
/// (the right-hand side may switch), and goes on to the end of the sample.
template <Plant P>
class CvodeAdvancer {
  static_assert(std::is_same_v<typename P::Scalar, double>, "CVODE integrates double plants");

 public:
  using State = typename P::State;
  using Input = typename P::Input;

  explicit CvodeAdvancer(const CvodeOptions& options = {})
      : ctx_(std::make_unique<Context>()),
        solver_(P::kStates, &CvodeAdvancer::rhs, ctx_.get(), options) {
    if constexpr (PlantWithEvents<P>) {
      solver_.set_root_function(P::kEvents, &CvodeAdvancer::roots);
    }
  }

  /// Advances x from t to t + h holding u. Throws SolverError on any CVODE failure; the
  /// next call then restarts CVODE from the state it is given.
  void advance(const P& plant, double t, State& x, const Input& u, double h) {
    ctx_->plant = &plant;
    // The loop computes t = t0 + k h while the last sample ended at t_{k-1} + h: the two
    // may differ in the last bits, which is no reason to restart.
    const double dt = solver_.current_time() - t;
    const bool same_time =
        std::abs(dt) <= 8.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t));
    const bool restart = !started_ || u != ctx_->u || x != x_last_ || !same_time;
    ctx_->u = u;
    started_ = false;  // stays false if the solver throws, so that the next call restarts
    if (restart) solver_.reset(t, x.data());
    const double t_end = t + h;
    double reached = solver_.advance_to(t_end, x.data());
    record_events();
    int restarts = 0;
    while (reached < t_end) {
      if (++restarts > kMaxEventsPerSample) {
        throw SolverError("CVODE",
                          "events in [" + std::to_string(t) + ", " + std::to_string(t_end) + "]",
                          "more than " + std::to_string(kMaxEventsPerSample) +
                              " root events in one sample (chattering event function?)");
      }
      solver_.reset(reached, x.data());  // the right-hand side may switch at an event
      reached = solver_.advance_to(t_end, x.data());
      record_events();
    }
    x_last_ = x;
    started_ = true;
  }

  /// Every root event found so far, in time order.
  [[nodiscard]] const std::vector<CvodeEvent>& events() const noexcept { return events_; }
  [[nodiscard]] CvodeStats stats() const { return solver_.stats(); }

 private:
  struct Context {
    const P* plant = nullptr;
    Input u = Input::Zero();
  };
  static void rhs(void* user, double t, const double* x, double* xdot) {
    const auto* c = static_cast<const Context*>(user);
    const Eigen::Map<const State> xm(x);
    Eigen::Map<State> out(xdot);
    out = c->plant->derivative(t, State(xm), c->u);
  }
  static void roots(void* user, double t, const double* x, double* g) {
    if constexpr (PlantWithEvents<P>) {
      const auto* c = static_cast<const Context*>(user);
      const Eigen::Map<const State> xm(x);
      Eigen::Map<Vector<double, P::kEvents>> out(g);
      out = c->plant->events(t, State(xm));
    }
  }

  void record_events() {
    for (const auto& e : solver_.events()) events_.push_back(e);
  }

  static constexpr int kMaxEventsPerSample = 1000;
  std::unique_ptr<Context> ctx_;
  CvodeSolver solver_;
  State x_last_ = State::Zero();
  bool started_ = false;
  std::vector<CvodeEvent> events_;
};

/// Integrates an unforced/open-loop plant with CVODE from (t0, x0), holding u, and returns
/// the state at each time in `times` (which must be increasing and >= t0).
template <Plant P>
std::vector<typename P::State> integrate_open_loop(const P& plant, const typename P::State& x0,
                                                   const typename P::Input& u,
                                                   const std::vector<double>& times,
                                                   const CvodeOptions& options = {}) {
  CvodeAdvancer<P> adv(options);
  std::vector<typename P::State> out;
  out.reserve(times.size());
  typename P::State x = x0;
  double t = times.empty() ? 0.0 : times.front();
  for (double tk : times) {
    if (tk > t) adv.advance(plant, t, x, u, tk - t);
    t = tk;
    out.push_back(x);
  }
  return out;
}

}  // namespace rtmanip::solvers
