#pragma once
// Closed-loop runs of the armature-driven arm shared by the armature_arm tests. The arm is
// the general serial-arm model built from the seed 001 parameters (seed001_plant,
// seed001_arm in rtmanip/models/serial_arm_seeds.hpp); the closed-form ArmatureArm is only
// the oracle it is checked against (tests/serial_arm/test_drive.cpp, test_model.cpp).
#include <algorithm>
#include <cmath>
#include <vector>

#include "rtmanip/analysis/lyapunov_robustness.hpp"
#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/serial_arm_seeds.hpp"
#include "rtmanip/solvers/cvode.hpp"
#include "rtmanip/solvers/solver_error.hpp"

namespace rtmanip::test {

using ArmD = DrivenSerialArm<3, double>;
using ModelD = DrivenSerialArmDynamics<3, double>;
using ControllerD = FeedbackLinearizationController<ModelD>;
using TrajD = BlendedRampTrajectory<double, 3>;
using Vec3d = Vector<double, 3>;

/// The paper's run: from q_i = (0, 1, 0.1) rad to q_f = (1.2, -0.5, 1.6) rad in T = 2 s.
inline TrajD paper_trajectory() { return TrajD{Vec3d(0.0, 1.0, 0.1), Vec3d(1.2, -0.5, 1.6), 2.0}; }

struct RunSummary {
  std::vector<double> t;
  std::vector<Vec3d> error;  ///< q_d - q (rad)
  std::vector<Vec3d> q;
  std::vector<Vec3d> u;
  Vec3d max_abs_error = Vec3d::Zero();  ///< over the whole run
  bool finite = true;
  [[nodiscard]] Vec3d error_at(double time) const {
    std::size_t k = 0;
    while (k + 1 < t.size() && t[k] < time - 1e-12) ++k;
    return error[k];
  }
  [[nodiscard]] double max_error_after(double time) const {
    double m = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] >= time) m = std::max(m, error[k].cwiseAbs().maxCoeff());
    return m;
  }
};

/// CVODE's CV_TOO_MUCH_WORK: max_steps internal steps taken without reaching the next output
/// time, which is how a run of a diverging loop ends (src/solvers/cvode.cpp names the flag first in
/// where(): "CV_TOO_MUCH_WORK at t = ..."). The tests that count it as divergence rethrow
/// every other SolverError, and let every other exception through, so those fail the test.
inline bool is_cvode_too_much_work(const solvers::SolverError& e) {
  return e.solver() == "CVODE" && e.where().rfind("CV_TOO_MUCH_WORK", 0) == 0;
}

inline solvers::CvodeOptions closed_loop_cvode(double rtol = 1e-10, double atol = 1e-12) {
  solvers::CvodeOptions o;
  o.rtol = rtol;
  o.atol = atol;
  o.max_steps = 1000000;
  return o;
}

/// A law applied continuously: `Loop` is AnalogFeedbackLoop, or the integral law's
/// AnalogIntegralFeedbackLoop, whose state carries the integral of e1 after the plant's
/// (started at 0). Integrated by CVODE from the plant state x0 and recorded every
/// `record_dt`; the run is split at t = T, where the reference jerk jumps, so that CVODE
/// restarts there. `final_state`, if given, receives the loop's state at the end.
template <class Loop, class Controller>
RunSummary run_analog_loop(const ArmD& plant, const Controller& controller, const TrajD& traj,
                           const ArmD::State& x0, double duration, double record_dt,
                           const solvers::CvodeOptions& opts = closed_loop_cvode(),
                           typename Loop::State* final_state = nullptr) {
  using Ref = TimeShiftedReference<TrajD>;
  RunSummary s;
  typename Loop::State x = Loop::State::Zero();
  x.template head<ArmD::kStates>() = x0;
  const double split = std::min(duration, traj.duration);
  const double bounds[3] = {0.0, split, duration};
  for (int seg = 0; seg < 2; ++seg) {
    const double t0 = bounds[seg], len = bounds[seg + 1] - bounds[seg];
    if (len <= 0.0) continue;
    const Ref ref{traj, t0};
    const Loop loop(plant, controller, ref);
    ZeroCommand<double, 3, TrajD::Reference> none;
    RecordingSink<Loop, TrajD::Reference> sink(static_cast<std::size_t>(len / record_dt) + 2);
    x = simulate(loop, none, ref, solvers::CvodeAdvancer<Loop>(opts), record_dt, x,
                 sample_count(len, record_dt), sink);
    for (std::size_t k = (seg == 0 ? 0 : 1); k < sink.size(); ++k) {
      s.t.push_back(t0 + sink.t()[k]);
      const Vec3d e = sink.r()[k].template head<3>() - sink.x()[k].template head<3>();
      s.error.push_back(e);
      s.q.push_back(sink.x()[k].template head<3>());
      s.u.push_back(loop.command(sink.t()[k], sink.x()[k]));
      s.finite = s.finite && e.allFinite();
      s.max_abs_error = s.max_abs_error.cwiseMax(e.cwiseAbs());
    }
  }
  if (final_state) *final_state = x;
  return s;
}

/// The paper's law applied continuously (AnalogFeedbackLoop).
inline RunSummary run_analog(const ArmD& plant, const ControllerD& controller, const TrajD& traj,
                             const ArmD::State& x0, double duration, double record_dt,
                             const solvers::CvodeOptions& opts = closed_loop_cvode()) {
  return run_analog_loop<AnalogFeedbackLoop<ArmD, ControllerD, TimeShiftedReference<TrajD>>>(
      plant, controller, traj, x0, duration, record_dt, opts);
}

/// The worst perturbation matrix H over the paper's move, and the 0/1 structure of Delta
/// seen along it, for condition 1 (eq. (4-14)). H = make_h(Delta(q)) at 201 points of the
/// move (eq. (4-10), or its integral form); the worst is the first largest
/// max|H - (a - b) I|. With no error (delta = 0) the caller sets the structure to I.
template <int M>
struct WorstPerturbation {
  SquareMatrix<double, M> h = SquareMatrix<double, M>::Zero();
  SquareMatrix<double, 3> pattern = SquareMatrix<double, 3>::Zero();
};
template <int M, class MakeH>
WorstPerturbation<M> worst_perturbation_over_paper_move(const ModelD& truth, const ModelD& estimate,
                                                        MakeH make_h, double a, double b) {
  const TrajD traj = paper_trajectory();
  WorstPerturbation<M> w;
  double eps = -1.0;
  for (int k = 0; k <= 200; ++k) {
    const auto dm = inertia_mismatch_at(truth, estimate, Vec3d(traj(0.01 * k).template head<3>()));
    const SquareMatrix<double, M> h = make_h(dm);
    const double e = detail::condition_1_epsilon_of<double, M>(h, a, b);
    if (e > eps) {
      eps = e;
      w.h = h;
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (std::abs(dm(i, j)) > 1e-14) w.pattern(i, j) = 1.0;
  }
  return w;
}

/// The sampled controller at period h (ZOH), plant by CVODE.
inline RunSummary run_sampled(const ArmD& plant, ControllerD& controller, const TrajD& traj,
                              const ArmD::State& x0, double duration, double h,
                              const solvers::CvodeOptions& opts = closed_loop_cvode()) {
  RecordingSink<ArmD, TrajD::Reference> sink(static_cast<std::size_t>(duration / h) + 2);
  controller.reset();
  simulate(plant, controller, traj, solvers::CvodeAdvancer<ArmD>(opts), h, x0,
           sample_count(duration, h), sink);
  RunSummary s;
  for (std::size_t k = 0; k < sink.size(); ++k) {
    s.t.push_back(sink.t()[k]);
    const Vec3d e = sink.r()[k].head<3>() - sink.x()[k].head<3>();
    s.error.push_back(e);
    s.q.push_back(sink.x()[k].head<3>());
    s.u.push_back(sink.u()[k]);
    s.finite = s.finite && e.allFinite();
    s.max_abs_error = s.max_abs_error.cwiseMax(e.cwiseAbs());
  }
  return s;
}

/// Steady-state error at rest near q_f with an estimated model: u = D_c (k1 e1) + P_c(q)
/// must equal the true holding voltage P(q), so k1 e1 = D_c^-1 (P(q) - P_c(q)) with
/// q = q_f - e1, solved by Newton's method (finite-difference Jacobian) to 1e-14 rad.
inline Vec3d predicted_static_error(const ModelD& truth, const ModelD& estimate,
                                    const FeedbackLinearizationGains<double, 3>& g,
                                    const Vec3d& q_final) {
  const Vec3d z = Vec3d::Zero();
  const auto residual = [&](const Vec3d& e) -> Vec3d {
    const Vec3d q = q_final - e;
    const auto t_true = truth.third_order_terms(q, z, z);
    const auto t_est = estimate.third_order_terms(q, z, z);
    return g.k1.cwiseProduct(e) - t_est.d.lu().solve(t_true.p - t_est.p);
  };
  Vec3d e = Vec3d::Zero();
  for (int it = 0; it < 50; ++it) {
    const Vec3d f = residual(e);
    SquareMatrix<double, 3> j;
    for (int c = 0; c < 3; ++c) {
      const Vec3d de = 1e-7 * Vec3d::Unit(c);
      j.col(c) = (residual(e + de) - residual(e - de)) / 2e-7;
    }
    const Vec3d step = j.lu().solve(f);
    e -= step;
    if (step.cwiseAbs().maxCoeff() < 1e-14) break;
  }
  return e;
}

}  // namespace rtmanip::test
