// CVODE (SUNDIALS 6.4) behind the pimpl of rtmanip/solvers/cvode.hpp.
//
// Ownership: the SUNContext is created first and freed last; the integrator memory, the
// dense linear solver, the dense matrix and the state vector are freed before it. CVODE's
// own diagnostics go to an error handler that stores them (nothing is printed), and every
// failing flag is turned into a SolverError naming the flag, the time and that message.
#include "rtmanip/solvers/cvode.hpp"
#include "rtmanip/io/format.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace rtmanip::solvers {
namespace {

std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
  std::string out = name != nullptr ? name : ("CVODE flag " + std::to_string(flag));
  std::free(name);
  return out;
}

[[noreturn]] void throw_option_error(const std::string& detail) {
  throw SolverError("CVODE", "invalid options", detail);
}

void check_options(int n_states, CvodeSolver::Rhs rhs, const CvodeOptions& o) {
  if (n_states < 1) throw_option_error("n_states = " + std::to_string(n_states) + " must be >= 1");
  if (rhs == nullptr) throw_option_error("the right-hand side function is null");
  if (!std::isfinite(o.rtol) || o.rtol < 0.0)
    throw_option_error("rtol = " + io::format_number(o.rtol) + " must be finite and >= 0");
  if (!std::isfinite(o.atol) || o.atol < 0.0)
    throw_option_error("atol = " + io::format_number(o.atol) + " must be finite and >= 0");
  if (o.rtol == 0.0 && o.atol == 0.0) throw_option_error("rtol and atol are both 0");
  if (o.max_steps < 1)
    throw_option_error("max_steps = " + std::to_string(o.max_steps) + " must be >= 1");
  if (!std::isfinite(o.max_step) || o.max_step < 0.0)
    throw_option_error("max_step = " + io::format_number(o.max_step) +
                       " must be finite and >= 0 (0: no limit)");
}

}  // namespace

struct CvodeSolver::Impl {
  /// Non-finite right-hand sides tolerated (as recoverable) in one advance_to call.
  static constexpr int kNonFiniteRhsBudget = 20;

  // SUNDIALS objects, created in this order and freed in reverse (context last).
  SUNContext sunctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix jac = nullptr;
  SUNLinearSolver linsol = nullptr;
  void* mem = nullptr;

  int n = 0;
  Rhs rhs = nullptr;
  void* user = nullptr;
  CvodeOptions options;
  int n_roots = 0;
  RootFn root_fn = nullptr;

  bool ready = false;  // reset() succeeded and no failure since
  double t_current = std::numeric_limits<double>::quiet_NaN();
  std::vector<CvodeEvent> events;
  std::vector<int> roots_found;

  // Diagnostics of the current call.
  std::vector<std::string> cvode_messages;
  std::string callback_failure;
  std::exception_ptr pending_exception;
  int non_finite_rhs = 0;  // non-finite right-hand sides in this call

  // Totals (CVODE's own counters restart at each CVodeReInit).
  long steps_before_reinit = 0;
  long rhs_evals = 0;
  long reinits = 0;
  long root_events = 0;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (mem != nullptr) CVodeFree(&mem);
    if (linsol != nullptr) SUNLinSolFree(linsol);
    if (jac != nullptr) SUNMatDestroy(jac);
    if (y != nullptr) N_VDestroy(y);
    if (sunctx != nullptr) SUNContext_Free(&sunctx);
  }

  void begin_call() {
    cvode_messages.clear();
    callback_failure.clear();
    pending_exception = nullptr;
    non_finite_rhs = 0;
  }

  /// CVODE's messages of this call; a long run of repeated warnings is shortened to the
  /// first two and the last one.
  [[nodiscard]] std::string messages() const {
    std::string out;
    const std::size_t n_msg = cvode_messages.size();
    for (std::size_t i = 0; i < n_msg; ++i) {
      if (n_msg > 4 && i == 2) {
        out += " | ... (" + std::to_string(n_msg - 3) + " more) ...";
        i = n_msg - 2;
        continue;
      }
      if (!out.empty()) out += " | ";
      out += cvode_messages[i];
    }
    return out;
  }

  /// Throws for a failing flag (< 0) of a CVODE call made at time t.
  void check(int flag, const char* call, double t) {
    if (flag >= 0) return;
    ready = false;
    if (pending_exception) {
      std::exception_ptr e = pending_exception;
      pending_exception = nullptr;
      std::rethrow_exception(e);
    }
    std::string detail = cvode_messages.empty() ? std::string(call) + " failed" : messages();
    if (!callback_failure.empty()) detail = callback_failure + "; " + detail;
    throw SolverError("CVODE", flag_name(flag) + " at t = " + io::format_number(t), detail);
  }

  static void error_handler(int /*error_code*/, const char* module, const char* function, char* msg,
                            void* data) {
    auto* self = static_cast<Impl*>(data);
    if (self->cvode_messages.size() > 100) self->cvode_messages.pop_back();  // keep the last
    self->cvode_messages.push_back(std::string(module != nullptr ? module : "CVODE") +
                                   "::" + (function != nullptr ? function : "?") + ": " +
                                   (msg != nullptr ? msg : ""));
  }

  static int rhs_trampoline(sunrealtype t, N_Vector y_in, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    ++self->rhs_evals;
    const double* x = N_VGetArrayPointer(y_in);
    double* xdot = N_VGetArrayPointer(ydot);
    try {
      self->rhs(self->user, t, x, xdot);
    } catch (...) {
      self->pending_exception = std::current_exception();
      self->callback_failure = "the right-hand side threw at t = " + io::format_number(t);
      return -1;  // unrecoverable: CVODE stops and advance_to() rethrows
    }
    for (int i = 0; i < self->n; ++i) {
      if (!std::isfinite(xdot[i])) {
        if (self->callback_failure.empty()) {
          self->callback_failure =
              "right-hand side returned NaN/Inf at t = " + io::format_number(t) + " (component " +
              std::to_string(i) + " = " + io::format_number(xdot[i]) + ")";
        }
        // Recoverable at first: a trial step too large may have left the model's domain,
        // and CVODE retries with a smaller one. If it keeps happening the model itself is
        // broken there; stop instead of letting CVODE creep towards that time.
        if (++self->non_finite_rhs < kNonFiniteRhsBudget) return 1;
        self->callback_failure += ", " + std::to_string(self->non_finite_rhs) +
                                  " times in this call, last at t = " + io::format_number(t);
        return -1;
      }
    }
    return 0;
  }

  static int root_trampoline(sunrealtype t, N_Vector y_in, sunrealtype* g, void* data) {
    auto* self = static_cast<Impl*>(data);
    try {
      self->root_fn(self->user, t, N_VGetArrayPointer(y_in), g);
    } catch (...) {
      self->pending_exception = std::current_exception();
      self->callback_failure = "the root function threw at t = " + io::format_number(t);
      return -1;
    }
    for (int i = 0; i < self->n_roots; ++i) {
      if (!std::isfinite(g[i])) {
        self->callback_failure = "root function returned NaN/Inf at t = " + io::format_number(t) +
                                 " (g[" + std::to_string(i) + "] = " + io::format_number(g[i]) +
                                 ")";
        return -1;
      }
    }
    return 0;
  }
};

CvodeSolver::CvodeSolver(int n_states, Rhs rhs, void* user, const CvodeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  check_options(n_states, rhs, options);
  Impl& m = *impl_;
  m.n = n_states;
  m.rhs = rhs;
  m.user = user;
  m.options = options;
  m.begin_call();

  if (SUNContext_Create(nullptr, &m.sunctx) != 0 || m.sunctx == nullptr)
    throw SolverError("CVODE", "SUNContext_Create", "could not create the SUNDIALS context");
  m.y = N_VNew_Serial(n_states, m.sunctx);
  if (m.y == nullptr) throw SolverError("CVODE", "N_VNew_Serial", "out of memory");
  N_VConst(0.0, m.y);
  m.jac = SUNDenseMatrix(n_states, n_states, m.sunctx);
  if (m.jac == nullptr) throw SolverError("CVODE", "SUNDenseMatrix", "out of memory");
  m.linsol = SUNLinSol_Dense(m.y, m.jac, m.sunctx);
  if (m.linsol == nullptr) throw SolverError("CVODE", "SUNLinSol_Dense", "out of memory");
  m.mem = CVodeCreate(options.method == CvodeOptions::Method::bdf ? CV_BDF : CV_ADAMS, m.sunctx);
  if (m.mem == nullptr) throw SolverError("CVODE", "CVodeCreate", "out of memory");

  // The handler first, so that every later diagnostic is captured rather than printed.
  m.check(CVodeSetErrHandlerFn(m.mem, &Impl::error_handler, &m), "CVodeSetErrHandlerFn", 0.0);
  m.check(CVodeInit(m.mem, &Impl::rhs_trampoline, 0.0, m.y), "CVodeInit", 0.0);
  m.check(CVodeSetUserData(m.mem, &m), "CVodeSetUserData", 0.0);
  m.check(CVodeSStolerances(m.mem, options.rtol, options.atol), "CVodeSStolerances", 0.0);
  m.check(CVodeSetLinearSolver(m.mem, m.linsol, m.jac), "CVodeSetLinearSolver", 0.0);
  m.check(CVodeSetMaxNumSteps(m.mem, options.max_steps), "CVodeSetMaxNumSteps", 0.0);
  if (options.max_step > 0.0)
    m.check(CVodeSetMaxStep(m.mem, options.max_step), "CVodeSetMaxStep", 0.0);
}

CvodeSolver::~CvodeSolver() = default;
CvodeSolver::CvodeSolver(CvodeSolver&&) noexcept = default;
CvodeSolver& CvodeSolver::operator=(CvodeSolver&&) noexcept = default;

void CvodeSolver::set_root_function(int n_roots, RootFn g) {
  Impl& m = *impl_;
  if (n_roots < 0 || (n_roots > 0 && g == nullptr))
    throw SolverError(
        "CVODE", "CVodeRootInit",
        "need n_roots >= 0 and a root function (n_roots = " + std::to_string(n_roots) + ")");
  m.begin_call();
  m.n_roots = n_roots;
  m.root_fn = g;
  m.roots_found.assign(static_cast<std::size_t>(n_roots), 0);
  m.check(CVodeRootInit(m.mem, n_roots, n_roots > 0 ? &Impl::root_trampoline : nullptr),
          "CVodeRootInit", m.t_current);
}

void CvodeSolver::reset(double t0, const double* x0) {
  Impl& m = *impl_;
  if (!std::isfinite(t0)) {
    throw SolverError("CVODE", "reset at t = " + io::format_number(t0),
                      "the start time is not finite");
  }
  for (int i = 0; i < m.n; ++i) {
    if (!std::isfinite(x0[i])) {
      throw SolverError("CVODE", "reset at t = " + io::format_number(t0),
                        "initial state component " + std::to_string(i) + " = " +
                            io::format_number(x0[i]) + " is not finite");
    }
  }
  m.begin_call();
  m.ready = false;
  long nst = 0;
  CVodeGetNumSteps(m.mem, &nst);
  m.steps_before_reinit += nst;
  double* y = N_VGetArrayPointer(m.y);
  for (int i = 0; i < m.n; ++i) y[i] = x0[i];
  m.check(CVodeReInit(m.mem, t0, m.y), "CVodeReInit", t0);
  ++m.reinits;
  m.t_current = t0;
  m.events.clear();
  m.ready = true;
}

double CvodeSolver::advance_to(double t_out, double* x) {
  Impl& m = *impl_;
  m.events.clear();
  if (!m.ready) {
    throw SolverError("CVODE", "advance_to " + io::format_number(t_out),
                      "the solver needs reset() first (never started, or a previous call failed)");
  }
  if (!std::isfinite(t_out) || t_out < m.t_current) {
    throw SolverError(
        "CVODE", "advance_to " + io::format_number(t_out),
        "the output time must be finite and >= the current time " + io::format_number(m.t_current));
  }
  const double* y = N_VGetArrayPointer(m.y);
  if (t_out == m.t_current) {
    for (int i = 0; i < m.n; ++i) x[i] = y[i];
    return t_out;
  }
  m.begin_call();
  m.check(CVodeSetStopTime(m.mem, t_out), "CVodeSetStopTime", m.t_current);
  double t_ret = m.t_current;
  const int flag = CVode(m.mem, t_out, m.y, &t_ret, CV_NORMAL);
  m.check(flag, "CVode", t_ret);
  if (flag == CV_ROOT_RETURN) {
    m.check(CVodeGetRootInfo(m.mem, m.roots_found.data()), "CVodeGetRootInfo", t_ret);
    for (int i = 0; i < m.n_roots; ++i) {
      const int dir = m.roots_found[static_cast<std::size_t>(i)];
      if (dir != 0) m.events.push_back(CvodeEvent{t_ret, i, dir > 0 ? 1 : -1});
    }
    m.root_events += static_cast<long>(m.events.size());
  }
  m.t_current = t_ret;
  for (int i = 0; i < m.n; ++i) x[i] = y[i];
  return t_ret;
}

const std::vector<CvodeEvent>& CvodeSolver::events() const noexcept { return impl_->events; }

CvodeStats CvodeSolver::stats() const {
  const Impl& m = *impl_;
  long nst = 0;
  CVodeGetNumSteps(m.mem, &nst);
  CvodeStats s;
  s.steps = m.steps_before_reinit + nst;
  s.rhs_evals = m.rhs_evals;
  s.reinits = m.reinits;
  s.root_events = m.root_events;
  return s;
}

double CvodeSolver::current_time() const noexcept { return impl_->t_current; }

int CvodeSolver::size() const noexcept { return impl_->n; }

}  // namespace rtmanip::solvers
