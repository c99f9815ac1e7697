#pragma once
// Near-minimum-time digital state feedback with torque limits (seed 003, sections 3-4).
//
// Design (once, at construction, not on the real-time path):
//   - operating point: the final state X_f (at rest) with the holding torque U_f, so that
//     F(X_f, U_f) = 0 (for an arm U_f = g(q_f));
//   - A = dF/dX, B = dF/dU at (X_f, U_f) by central differences (eq. (4));
//   - Phi = e^(AT), Gamma = int_0^T e^(At) dt B by the exact zero-order hold (eq. (5));
//   - the shifted deadbeat family K(eta) (eqs. (11)-(13)) as a matrix polynomial in eta
//     (rtmanip/core/deadbeat.hpp), so that Phi - Gamma K(eta) has every pole at eta.
// Each sample (step()):
//   dX = X - X_f;  U(eta) = U_f - K(eta) dX   (eq. (6) with dU = U - U_f)
//   - if the deadbeat command U(0) respects every limit |U_i| <= U_max,i (eq. (7)), use it;
//   - otherwise pick a pole eta in (0, eta_max] at which the worst joint sits exactly at its
//     limit, max_i |U_i(eta)|/U_max,i = 1 (eq. (8)). A scan of scan_points grid values
//     finds where the feasible set {eta : ratio(eta) <= 1} begins and ends (up to
//     max_candidates such boundary points, smallest eta first); each is refined by
//     bisection_iterations halvings, keeping the feasible end, so the worst joint is at its
//     limit to within the final bracket. Section 4 notes that eq. (8) has two kinds of
//     solution, U_i = +U_max,i (eq. (9)) and U_i = -U_max,i (eq. (10)), and that without a
//     torque reversal the joint velocity grows and the arm arrives very late. The default
//     selection (EtaSelection::torque_reversal) therefore takes the first boundary point
//     whose limiting joint's torque deviation U_i - U_f,i opposes that joint's velocity
//     (braking), and the smallest boundary point when none brakes; EtaSelection::smallest
//     always takes the smallest. At most 1 + scan_points + max_candidates *
//     bisection_iterations evaluations of U(eta) are made, whatever the state.
//   - if no grid pole is feasible, the pole with the smallest ratio is used and the command
//     is clipped to the limits (last resort): Fault::saturated is raised and the sample is
//     counted in saturated_samples().
// The paper gives no rule for choosing between the solutions of eq. (8) beyond the remark on
// torque reversal; the braking test above is this project's reading of it.
// The paper writes eq. (6) as U = -K dX; its U is the deviation dU from U_f.
//
// Any plant: the design needs only an equilibrium (X_f, U_f) and a linearisation there, so
// it runs on an arm, a pendulum or the linearised flexible link (kInputs <= kStates). The
// torque-reversal test of section 4 reads each input's joint velocity from the state
// (velocity_index; an arm's [q, q_dot] layout by default, EquilibriumPlant's joint_state()
// otherwise).
//
// Measurement: the full state X (for an arm [q, q_dot], rad, rad/s). Reference: the
// commanded final state X_f; the gains belong to the design point, so the reference should
// be the design's X_f. Command: U (N m).
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/deadbeat.hpp"
#include "rtmanip/core/discretization.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/step_guard.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

/// Which solution of eq. (8) is used when several poles put a joint at its limit.
enum class EtaSelection {
  /// eqs. (9)-(10): prefer the smallest eta at which the limiting joint's torque deviation
  /// U_i - U_f,i opposes its velocity (the torque is reversed to brake); if there is none,
  /// the smallest eta at which a joint reaches its limit.
  torque_reversal,
  /// always the smallest eta at which a joint reaches its limit (accelerates longest).
  smallest,
};

/// Most boundary points of the feasible eta set examined per sample.
inline constexpr int kNearMinTimeMaxCandidates = 4;

template <class Scalar, int N>
struct NearMinTimeParams {
  Vector<Scalar, N> u_max = Vector<Scalar, N>::Zero();  ///< N m, every entry > 0
  Scalar eta_max = Scalar(0.999);                        ///< upper end of the pole search, < 1
  int scan_points = 200;                                 ///< coarse grid on (0, eta_max]
  int bisection_iterations = 30;                         ///< halvings of each bracket
  int max_candidates = kNearMinTimeMaxCandidates;        ///< boundary points refined, 1..4
  EtaSelection selection = EtaSelection::torque_reversal;

  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(
        require(u_max.allFinite() && (u_max.array() > Scalar(0)).all(), "u_max",
                "every torque limit u_max must be finite and > 0"),
        require(std::isfinite(eta_max) && eta_max > Scalar(0) && eta_max < Scalar(1), "eta_max",
                "must lie in (0, 1)"),
        require(scan_points >= 1 && scan_points <= 100000, "scan_points",
                "must be in [1, 100000]"),
        require(bisection_iterations >= 0 && bisection_iterations <= 200, "bisection_iterations",
                "must be in [0, 200]"),
        require(max_candidates >= 1 && max_candidates <= kNearMinTimeMaxCandidates,
                "max_candidates", "must be in [1, 4]"));
  }
  /// The bound on ratio evaluations per step.
  [[nodiscard]] int max_evaluations() const noexcept {
    return 1 + scan_points + max_candidates * bisection_iterations;
  }
};

/// Everything the controller needs from the linearised, discretised plant: N inputs,
/// NX states (an arm: NX = 2N).
template <class Scalar, int N, int NX = 2 * N>
struct NearMinTimeDesign {
  static constexpr int kStates = NX;
  Matrix<Scalar, kStates, kStates> A = Matrix<Scalar, kStates, kStates>::Zero();
  Matrix<Scalar, kStates, N> B = Matrix<Scalar, kStates, N>::Zero();
  Matrix<Scalar, kStates, kStates> Phi = Matrix<Scalar, kStates, kStates>::Zero();
  Matrix<Scalar, kStates, N> Gamma = Matrix<Scalar, kStates, N>::Zero();
  Vector<Scalar, kStates> x_f = Vector<Scalar, kStates>::Zero();
  Vector<Scalar, N> u_f = Vector<Scalar, N>::Zero();
  Scalar sample_time = Scalar(0);
  DeadbeatDesign<Scalar, kStates, N> deadbeat;
  /// State index of each input's joint velocity (the torque-reversal test); -1 = none.
  std::array<int, N> velocity_index = default_velocity_index();
  bool ok = false;
  const char* error = nullptr;

  [[nodiscard]] static constexpr std::array<int, N> default_velocity_index() noexcept {
    std::array<int, N> v{};
    for (int i = 0; i < N; ++i) v[static_cast<std::size_t>(i)] = NX == 2 * N ? N + i : -1;
    return v;
  }
};

namespace detail {
/// The design from a linearization about (X_f, U_f) (eqs. (4), (5), (11)-(13)).
template <Plant P>
[[nodiscard]] NearMinTimeDesign<typename P::Scalar, P::kInputs, P::kStates> design_from_linearization(
    const Linearization<P>& lin, const typename P::State& x_f, const typename P::Input& u_f,
    typename P::Scalar T) noexcept {
  using S = typename P::Scalar;
  constexpr int N = P::kInputs;
  NearMinTimeDesign<S, N, P::kStates> d;
  d.x_f = x_f;
  d.u_f = u_f;
  d.sample_time = T;
  if (!valid_sample_time(T)) {
    d.error = "near_min_time: the sample time T must be finite and > 0";
    return d;
  }
  if (!x_f.allFinite() || !u_f.allFinite()) {
    d.error = "near_min_time: the final state X_f and torque U_f must be finite";
    return d;
  }
  if (!lin.ok) {
    d.error = lin.error;
    return d;
  }
  // The linearisation is about an equilibrium: the affine term must vanish.
  const S scale = S(1) + lin.A.cwiseAbs().maxCoeff() * x_f.cwiseAbs().maxCoeff() +
                  lin.B.cwiseAbs().maxCoeff() * u_f.cwiseAbs().maxCoeff();
  if (lin.f0.cwiseAbs().maxCoeff() > std::sqrt(std::numeric_limits<S>::epsilon()) * scale) {
    d.error = "near_min_time: X_f is not an equilibrium under U_f (final velocity must be 0)";
    return d;
  }
  d.A = lin.A;
  d.B = lin.B;
  const auto zoh = c2d_zoh(d.A, d.B, T);  // eq. (5)
  if (!zoh.ok) {
    d.error = zoh.error;
    return d;
  }
  d.Phi = zoh.Phi;
  d.Gamma = zoh.Gamma;
  d.deadbeat = deadbeat_design(d.Phi, d.Gamma);  // eqs. (11)-(13)
  if (!d.deadbeat.ok) {
    d.error = d.deadbeat.error;
    return d;
  }
  d.ok = true;
  return d;
}
}  // namespace detail

/// Linearises any plant about (X_f, U_f) by central differences (eq. (4)), discretises with
/// a ZOH at period T and builds the shifted deadbeat family. X_f must be an equilibrium
/// under U_f.
template <Plant P>
  requires(P::kInputs <= P::kStates)
[[nodiscard]] NearMinTimeDesign<typename P::Scalar, P::kInputs, P::kStates> design_near_min_time(
    const P& plant, const typename P::State& x_f, const typename P::Input& u_f,
    typename P::Scalar T,
    typename P::Scalar rel_step = default_rel_step<typename P::Scalar>()) noexcept {
  using S = typename P::Scalar;
  if (!valid_sample_time(T) || !x_f.allFinite() || !u_f.allFinite())
    return detail::design_from_linearization<P>(Linearization<P>{}, x_f, u_f, T);
  return detail::design_from_linearization<P>(linearize(plant, S(0), x_f, u_f, rel_step), x_f, u_f, T);
}

/// A plant that gives the exact linearization at a rest state [q, 0] under its holding input
/// (an arm: rest_linearization(q), core/linear_control.hpp).
template <class P>
concept RestLinearizablePlant = EquilibriumPlant<P> && requires(const P& p, const JointVectorOf<P>& q) {
  { p.rest_linearization(q) } -> std::same_as<Linearization<P>>;
};

/// For a plant that offers an equilibrium at a joint target (an arm: X_f = [q_f, 0] with
/// U_f = g(q_f)): the design at that equilibrium, with the joint velocities read through
/// the plant's joint_state().
template <EquilibriumPlant P>
  requires(P::kInputs <= P::kStates)
[[nodiscard]] NearMinTimeDesign<typename P::Scalar, P::kInputs, P::kStates> design_near_min_time(
    const P& plant, const JointVectorOf<P>& q_f, typename P::Scalar T,
    typename P::Scalar rel_step = default_rel_step<typename P::Scalar>()) noexcept {
  using S = typename P::Scalar;
  constexpr int N = P::kInputs;
  if (!q_f.allFinite()) {
    NearMinTimeDesign<S, N, P::kStates> d;
    d.error = "near_min_time: the final state X_f and torque U_f must be finite";
    return d;
  }
  const Equilibrium<P> eq = plant.equilibrium(q_f);
  if (!eq.ok) {
    NearMinTimeDesign<S, N, P::kStates> d;
    d.error = eq.error;
    return d;
  }
  // An exact linearization where the plant offers one (rel_step is then unused), else
  // central differences.
  NearMinTimeDesign<S, N, P::kStates> d;
  if constexpr (RestLinearizablePlant<P>) {
    d = detail::design_from_linearization<P>(plant.rest_linearization(q_f), eq.x, eq.u, T);
  } else {
    d = design_near_min_time(plant, eq.x, eq.u, T, rel_step);
  }
  // joint_state() selects [q, q_dot] of the actuated joints: find each velocity's index.
  for (int i = 0; i < N; ++i) {
    d.velocity_index[static_cast<std::size_t>(i)] = -1;
    for (int k = 0; k < P::kStates; ++k) {
      typename P::State e = P::State::Zero();
      e(k) = S(1);
      if (plant.joint_state(e)(N + i) == S(1)) d.velocity_index[static_cast<std::size_t>(i)] = k;
    }
  }
  return d;
}

template <class ScalarT, int N, int NX = 2 * N>
class NearMinTimeController {
 public:
  using Scalar = ScalarT;
  static constexpr int kStates = NX;
  using Measurement = Vector<Scalar, kStates>;
  using Reference = Vector<Scalar, kStates>;
  using Command = Vector<Scalar, N>;
  using Design = NearMinTimeDesign<Scalar, N, NX>;
  using Params = NearMinTimeParams<Scalar, N>;

  /// A design that is not ok or invalid parameters make an inert controller: valid() is
  /// false and every step() holds U_f with Fault::invalid_parameters raised.
  NearMinTimeController(const Design& design, const Params& params) noexcept
      : design_(design), params_(params) {
    valid_ = design_.ok && params_.validate().ok;
    for (auto& w : w_) w.setZero();
    if (valid_) {
      inv_u_max_ = params_.u_max.cwiseInverse();
    } else {
      inv_u_max_.setZero();
    }
    reset();
  }

  void reset() noexcept {
    u_ = design_.u_f.allFinite() ? design_.u_f : Command::Zero();
    eta_ = Scalar(0);
    ratio_ = Scalar(0);
    bracket_ = Scalar(0);
    braking_ = false;
    evaluations_ = 0;
    saturated_samples_ = 0;
    faults_.clear();
    guard_.reset();
  }

  /// Dropout and jitter checks (rtmanip/core/sample_monitor.hpp); both off by default.
  void set_sample_checks(const SampleChecks<Scalar>& checks) noexcept { guard_.configure(checks); }
  [[nodiscard]] const SampleChecks<Scalar>& sample_checks() const noexcept {
    return guard_.checks();
  }

  [[nodiscard]] Command step(const Measurement& x, const Reference& r) noexcept {
    return step(x, r, design_.sample_time);
  }

  /// One sample. A measured dt different from the design period is accepted (the gains
  /// are those of the design period); dt <= 0, NaN or Inf, or a non-finite state or
  /// reference, holds the last command and raises a fault.
  [[nodiscard]] Command step(const Measurement& x, const Reference& r, Scalar dt) noexcept {
    evaluations_ = 0;
    if (guard_.holds(faults_, valid_, dt, design_.sample_time, x.allFinite() && r.allFinite(), x))
      return u_;
    const Measurement dx = x - r;
    // w_p = K_p dX, so that U(eta) = U_f - sum_p eta^p w_p (eq. (6) with K(eta), eq. (13)).
    const int deg = design_.deadbeat.degree;
    for (int p = 0; p <= deg; ++p)
      w_[static_cast<std::size_t>(p)] = design_.deadbeat.coeff[static_cast<std::size_t>(p)] * dx;

    Scalar ratio0 = Scalar(0);
    Command u = command_at(Scalar(0), ratio0);
    Scalar eta = Scalar(0);
    bracket_ = Scalar(0);
    braking_ = false;
    if (ratio0 > Scalar(1)) {
      // Coarse scan of (0, eta_max]: remember where the feasible set {ratio <= 1} begins or
      // ends (each such boundary point satisfies eq. (8)), and the least-violating pole.
      struct Transition {
        Scalar lo, hi;
        bool entering;  // infeasible at lo, feasible at hi (else the reverse)
        Command u_feas;  // the command at the feasible end
      };
      std::array<Transition, kNearMinTimeMaxCandidates> tr{};
      int n_tr = 0;
      Scalar prev_e = Scalar(0);
      bool prev_feasible = false;
      Command u_prev = u;
      Scalar best_eta = Scalar(0), best_ratio = ratio0;
      Command u_best = u;
      const int want = params_.selection == EtaSelection::smallest ? 1 : params_.max_candidates;
      const Scalar step_eta = params_.eta_max / static_cast<Scalar>(params_.scan_points);
      for (int j = 1; j <= params_.scan_points && n_tr < want; ++j) {
        const Scalar e = (j == params_.scan_points) ? params_.eta_max
                                                    : step_eta * static_cast<Scalar>(j);
        Scalar rj;
        const Command uj = command_at(e, rj);
        if (rj < best_ratio) {
          best_ratio = rj;
          best_eta = e;
          u_best = uj;
        }
        const bool feasible = rj <= Scalar(1);
        if (feasible != prev_feasible)
          tr[static_cast<std::size_t>(n_tr++)] = {prev_e, e, feasible, feasible ? uj : u_prev};
        prev_feasible = feasible;
        prev_e = e;
        u_prev = uj;
      }
      if (n_tr > 0) {
        bool chosen = false;
        for (int c = 0; c < n_tr && !chosen; ++c) {
          // Bisection of the bracket, keeping its feasible end.
          Transition t = tr[static_cast<std::size_t>(c)];
          Scalar feas_e = t.entering ? t.hi : t.lo;
          Command u_feas = t.u_feas;
          for (int it = 0; it < params_.bisection_iterations; ++it) {
            const Scalar mid = Scalar(0.5) * (t.lo + t.hi);
            if (!(mid > t.lo && mid < t.hi)) break;  // bracket at round-off
            Scalar rm;
            const Command um = command_at(mid, rm);
            if ((rm <= Scalar(1)) == t.entering) {
              t.hi = mid;
            } else {
              t.lo = mid;
            }
            if (rm <= Scalar(1)) {
              feas_e = mid;
              u_feas = um;
            }
          }
          // The limiting joint and whether its torque deviation brakes it (eqs. (9)-(10)).
          int lim = 0;
          (u_feas.cwiseAbs().cwiseProduct(inv_u_max_)).maxCoeff(&lim);
          const int vi = design_.velocity_index[static_cast<std::size_t>(lim)];
          const bool brakes = vi >= 0 && (u_feas(lim) - design_.u_f(lim)) * dx(vi) < Scalar(0);
          if (c == 0 || (brakes && params_.selection == EtaSelection::torque_reversal)) {
            eta = feas_e;
            u = u_feas;
            bracket_ = t.hi - t.lo;
            braking_ = brakes;
          }
          chosen = params_.selection == EtaSelection::smallest || brakes;
        }
      } else {
        // Last resort: no feasible pole on the grid; the least-violating one, clipped.
        eta = best_eta;
        u = u_best;
        for (int i = 0; i < N; ++i) u(i) = std::clamp(u(i), -params_.u_max(i), params_.u_max(i));
        faults_.raise(Fault::saturated);
        ++saturated_samples_;
      }
    }
    if (!u.allFinite()) {
      faults_.hold(Fault::solver);
      return u_;
    }
    u_ = u;
    eta_ = eta;
    ratio_ = (u_.cwiseAbs().cwiseProduct(inv_u_max_)).maxCoeff();
    return u_;
  }

  [[nodiscard]] bool valid() const noexcept { return valid_; }
  [[nodiscard]] const Command& last_command() const noexcept { return u_; }
  /// The pole used at the last sample (0 = deadbeat).
  [[nodiscard]] Scalar eta() const noexcept { return eta_; }
  /// max_i |U_i| / U_max,i of the last command (after any clipping).
  [[nodiscard]] Scalar torque_ratio() const noexcept { return ratio_; }
  /// True when the last sample used a braking (torque-reversing) solution, eqs. (9)-(10).
  [[nodiscard]] bool braking() const noexcept { return braking_; }
  /// Width of the final bisection bracket of the last step (0 if no search was made).
  [[nodiscard]] Scalar bracket() const noexcept { return bracket_; }
  /// Ratio evaluations made by the last step (<= params().max_evaluations()).
  [[nodiscard]] int evaluations() const noexcept { return evaluations_; }
  [[nodiscard]] long saturated_samples() const noexcept { return saturated_samples_; }
  [[nodiscard]] const FaultStatus& faults() const noexcept { return faults_; }
  [[nodiscard]] Scalar sample_time() const noexcept { return design_.sample_time; }
  [[nodiscard]] const Design& design() const noexcept { return design_; }
  [[nodiscard]] const Params& params() const noexcept { return params_; }
  /// K(eta) (for analysis; not used by step(), which works with K_p dX).
  [[nodiscard]] Matrix<Scalar, N, kStates> gain(Scalar eta) const noexcept {
    return design_.deadbeat.gain(eta);
  }

 private:
  /// U(eta) by Horner on the precomputed w_p, and its worst ratio.
  Command command_at(Scalar eta, Scalar& ratio) noexcept {
    ++evaluations_;
    const int deg = design_.deadbeat.degree;
    Command v = w_[static_cast<std::size_t>(deg)];
    for (int p = deg - 1; p >= 0; --p) v = v * eta + w_[static_cast<std::size_t>(p)];
    const Command u = design_.u_f - v;
    ratio = (u.cwiseAbs().cwiseProduct(inv_u_max_)).maxCoeff();
    return u;
  }

  Design design_;
  Params params_;
  bool valid_ = false;
  Command inv_u_max_;
  std::array<Command, kStates + 1> w_{};
  Command u_;
  Scalar eta_ = Scalar(0);
  Scalar ratio_ = Scalar(0);
  Scalar bracket_ = Scalar(0);
  bool braking_ = false;
  int evaluations_ = 0;
  long saturated_samples_ = 0;
  FaultStatus faults_;
  StepGuard<Scalar, kStates> guard_;
};

/// Rise time of seed 003, Table 3 (errata): the time at which every joint angle has first
/// come within `band` (1 %) of its commanded displacement, |q_i(t) - q_f,i| <= band
/// |q_f,i - q_0,i|, each crossing linearly interpolated between samples. Joints with a zero
/// commanded displacement are ignored. +inf if some joint never gets there; NaN on bad input.
/// Off the real-time path. q[k] is the joint vector at t[k].
template <class Scalar, int N, class QSeq>
[[nodiscard]] double near_min_time_rise_time(std::span<const Scalar> t, const QSeq& q,
                                             const Vector<Scalar, N>& q0,
                                             const Vector<Scalar, N>& qf,
                                             double band = 0.01) noexcept {
  if (t.empty() || static_cast<std::size_t>(q.size()) != t.size() || !(band > 0.0))
    return std::numeric_limits<double>::quiet_NaN();
  double worst = 0.0;
  for (int i = 0; i < N; ++i) {
    const double d = static_cast<double>(qf(i)) - static_cast<double>(q0(i));
    if (d == 0.0) continue;
    const double tol = band * std::abs(d);
    double ti = std::numeric_limits<double>::infinity();
    double e_prev = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double e = std::abs(static_cast<double>(q[k](i)) - static_cast<double>(qf(i)));
      if (e <= tol) {
        if (k == 0) {
          ti = static_cast<double>(t[0]);
        } else {
          const double t0 = static_cast<double>(t[k - 1]), t1 = static_cast<double>(t[k]);
          const double frac = (e_prev - tol) / (e_prev - e);  // e_prev > tol >= e
          ti = t0 + frac * (t1 - t0);
        }
        break;
      }
      e_prev = e;
    }
    worst = std::max(worst, ti);
  }
  return worst;
}

}  // namespace rtmanip
