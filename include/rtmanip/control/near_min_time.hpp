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
//
// EtaSelection::minimum_time_plan (this project's rule, not the paper's): each sample,
//   - predict the plant over the horizon under the nominal inputs (the last plan shifted by
//     one sample, then U_f), and linearise it along that path: x_nom,k and (Phi_k, Gamma_k)
//     from a SamplePredictor (PlantSamplePredictor: RK4 and the exact ZOH of the Jacobians
//     at each predicted point, analytical where the plant offers them, else by central
//     differences), or without one the design's (Phi, Gamma) at X_f;
//   - find the fewest samples n <= horizon for which a torque sequence within the limits
//     brings the linearised prediction exactly to X_f: the linear program
//       sum_k G_k (U_k - U_nom,k) = X_f - x_nom,n,  G_k = Phi_(n-1) ... Phi_(k+1) Gamma_k,
//       |U_k,i| <= U_max,i,  minimise sum_k (k + 1)^p sum_i |U_k,i - U_f,i| / U_max,i
//     (core/bounded_lp.hpp), searched from one sample fewer than the last plan; each
//     program starts with every variable at the bound nearer to a hint (the last plan
//     shifted, then this sample's last program's point), and a program with a row that no
//     torque within the limits reaches is refused without the simplex (the same decision:
//     phase 1 could not bring that row's artificial below its tolerance);
//   - apply the plan's first torque and keep the rest as the next nominal inputs.
// On a linear plant this is the digital minimum-time control (bang-bang). The cost picks,
// among the shortest plans, the one that spends its torque early, so that the last samples
// keep a margin for the prediction's error. If no plan of <= horizon samples exists, the
// sample uses torque_reversal. Worst case per sample: horizon predictions and
// max(4 + c, 2c - 1) linear programs, c = ceil(log2(horizon)) (9 for the default 32), of at
// most max_pivots pivots each (NX rows, 2 N n columns).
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
//
// A measured dt different from the design period is accepted (the gains are those of the
// design period); dt <= 0, NaN or Inf, or a non-finite state or reference, holds the last
// command and raises a fault. The skeleton (faults, holds, sample checks, reset()) is
// DiscreteController's (control/discrete_controller.hpp), with the design's period T as
// its sample time and U_f as the command after reset().
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <type_traits>

#include "rtmanip/control/discrete_controller.hpp"
#include "rtmanip/core/bounded_lp.hpp"
#include "rtmanip/core/concepts.hpp"
#include "rtmanip/core/deadbeat.hpp"
#include "rtmanip/core/discretization.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

/// How each sample's command is chosen: torque_reversal and smallest are the paper's rule
/// (a pole eta of the shifted deadbeat family, eq. (8)), minimum_time_plan this project's
/// receding-horizon rule.
enum class EtaSelection {
  /// eqs. (9)-(10): prefer the smallest eta at which the limiting joint's torque deviation
  /// U_i - U_f,i opposes its velocity (the torque is reversed to brake); if there is none,
  /// the smallest eta at which a joint reaches its limit.
  torque_reversal,
  /// always the smallest eta at which a joint reaches its limit (accelerates longest).
  smallest,
  /// Receding-horizon minimum time: each sample, the fewest samples n <= horizon in which
  /// a torque sequence within the limits brings the predicted state exactly to X_f (a
  /// linear program on the plant linearised along its predicted path), and the first
  /// torque of that sequence. Falls back to torque_reversal when no n <= horizon is
  /// feasible (far from X_f, or a fine sample time).
  minimum_time_plan,
};

/// Most boundary points of the feasible eta set examined per sample.
inline constexpr int kNearMinTimeMaxCandidates = 4;
/// Default capacity (samples) of the minimum_time_plan horizon.
inline constexpr int kNearMinTimeMaxHorizon = 32;

template <class Scalar, int N>
struct NearMinTimeParams {
  Vector<Scalar, N> u_max = Vector<Scalar, N>::Zero();  ///< N m, every entry > 0
  Scalar eta_max = Scalar(0.999);                       ///< upper end of the pole search, < 1
  int scan_points = 200;                                ///< coarse grid on (0, eta_max]
  int bisection_iterations = 30;                        ///< halvings of each bracket
  int max_candidates = kNearMinTimeMaxCandidates;       ///< boundary points refined, 1..4
  EtaSelection selection = EtaSelection::torque_reversal;
  // minimum_time_plan only:
  int horizon = kNearMinTimeMaxHorizon;  ///< longest plan, samples (<= the capacity H)
  /// Plan cost sum_k (k + 1)^p sum_i |U_k,i - U_f,i| / U_max,i: among the shortest plans,
  /// the one that spends its torque early, leaving the last samples the most margin.
  Scalar effort_weight_exponent = Scalar(2);
  int max_pivots = 400;  ///< simplex pivots per linear program (both phases)

  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(
        require(u_max.allFinite() && (u_max.array() > Scalar(0)).all(), "u_max",
                "every torque limit u_max must be finite and > 0"),
        require(std::isfinite(eta_max) && eta_max > Scalar(0) && eta_max < Scalar(1), "eta_max",
                "must lie in (0, 1)"),
        require(scan_points >= 1 && scan_points <= 100000, "scan_points", "must be in [1, 100000]"),
        require(bisection_iterations >= 0 && bisection_iterations <= 200, "bisection_iterations",
                "must be in [0, 200]"),
        require(max_candidates >= 1 && max_candidates <= kNearMinTimeMaxCandidates,
                "max_candidates", "must be in [1, 4]"),
        require(horizon >= 1, "horizon", "must be >= 1"),
        require(std::isfinite(effort_weight_exponent) && effort_weight_exponent >= Scalar(0) &&
                    effort_weight_exponent <= Scalar(8),
                "effort_weight_exponent", "must be in [0, 8]"),
        require(max_pivots >= 1 && max_pivots <= 100000, "max_pivots", "must be in [1, 100000]"));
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
[[nodiscard]] NearMinTimeDesign<typename P::Scalar, P::kInputs, P::kStates>
design_from_linearization(const Linearization<P>& lin, const typename P::State& x_f,
                          const typename P::Input& u_f, typename P::Scalar T) noexcept {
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
requires(P::kInputs <= P::kStates) [[nodiscard]] NearMinTimeDesign<
    typename P::Scalar, P::kInputs,
    P::kStates> design_near_min_time(const P& plant, const typename P::State& x_f,
                                     const typename P::Input& u_f, typename P::Scalar T,
                                     typename P::Scalar rel_step =
                                         default_rel_step<typename P::Scalar>()) noexcept {
  using S = typename P::Scalar;
  if (!valid_sample_time(T) || !x_f.allFinite() || !u_f.allFinite())
    return detail::design_from_linearization<P>(Linearization<P>{}, x_f, u_f, T);
  return detail::design_from_linearization<P>(linearize(plant, S(0), x_f, u_f, rel_step), x_f, u_f,
                                              T);
}

/// A plant that gives the exact linearization at a rest state [q, 0] under its holding input
/// (an arm: rest_linearization(q), core/linear_control.hpp).
template <class P>
concept RestLinearizablePlant = EquilibriumPlant<P> &&
    requires(const P& p, const JointVectorOf<P>& q) {
  { p.rest_linearization(q) } -> std::same_as<Linearization<P>>;
};

/// For a plant that offers an equilibrium at a joint target (an arm: X_f = [q_f, 0] with
/// U_f = g(q_f)): the design at that equilibrium, with the joint velocities read through
/// the plant's joint_state().
template <EquilibriumPlant P>
requires(P::kInputs <= P::kStates) [[nodiscard]] NearMinTimeDesign<
    typename P::Scalar, P::kInputs,
    P::kStates> design_near_min_time(const P& plant, const JointVectorOf<P>& q_f,
                                     typename P::Scalar T,
                                     typename P::Scalar rel_step =
                                         default_rel_step<typename P::Scalar>()) noexcept {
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

/// One sample of the plant ahead, for the minimum_time_plan rule: the state a sample T
/// after x with u held, and the zero-order-hold linearisation (Phi, Gamma) about (x, u).
/// Returns false when the prediction is not finite. Must not allocate or throw.
template <class Scalar, int N, int NX>
class SamplePredictor {
 public:
  virtual ~SamplePredictor() = default;
  virtual bool predict(const Vector<Scalar, NX>& x, const Vector<Scalar, N>& u,
                       Vector<Scalar, NX>& x_next, Matrix<Scalar, NX, NX>& phi,
                       Matrix<Scalar, NX, N>& gamma) const noexcept = 0;
};

/// A plant that gives the exact linearization of its derivative about any state and input
/// (SerialArmPlant::linearization, from the analytical ABA derivatives).
template <class P>
concept StateLinearizablePlant = Plant<P> &&
    requires(const P& p, const typename P::State& x, const typename P::Input& u) {
  { p.linearization(x, u) } -> std::same_as<Linearization<P>>;
};

/// The plant a predictor should use for P: the plant itself. A model with an equivalent
/// plant that offers exact linearizations overloads it (DhArm<N>: the serial arm of
/// serial_arm_spec_from_dh_arm, models/serial_arm_dh.hpp).
template <Plant P>
[[nodiscard]] const P& prediction_plant(const P& plant) noexcept {
  return plant;
}

namespace detail {
/// The exact ZOH of (A, B) at period T: by the series of c2d_zoh_second_order when the pair
/// has the mechanical form A = [0, I; A21, A22], B = [0; B2] exactly (every exact or
/// central-difference linearization of a [q, q'] plant), else by c2d_zoh.
template <class S, int NX, int N>
[[nodiscard]] DiscretePair<S, NX, N> sample_zoh(const Matrix<S, NX, NX>& A,
                                                const Matrix<S, NX, N>& B, S T) noexcept {
  if constexpr (NX % 2 == 0) {
    constexpr int NQ = NX / 2;
    const bool mechanical = (A.template topLeftCorner<NQ, NQ>().array() == S(0)).all() &&
                            A.template topRightCorner<NQ, NQ>().isIdentity(S(0)) &&
                            (B.template topRows<NQ>().array() == S(0)).all();
    if (mechanical)
      return c2d_zoh_second_order<S, NQ, N>(A.template bottomLeftCorner<NQ, NQ>(),
                                            A.template bottomRightCorner<NQ, NQ>(),
                                            B.template bottomRows<NQ>(), T);
  }
  return c2d_zoh(A, B, T);
}
}  // namespace detail

/// The predictor of a plant: `substeps` steps of Method (RK4) per sample, and at each
/// predicted point the Jacobians, exact where the plant offers them (StateLinearizablePlant:
/// the serial arm, with the analytical ABA derivatives) and by central differences
/// (linearize) otherwise, discretised by the exact ZOH (detail::sample_zoh: the truncated
/// series of c2d_zoh_second_order for a [q, q'] plant, to rounding the exponential of
/// c2d_zoh). Holds a copy of the plant (for DhArm<N> pass prediction_plant(arm)).
template <Plant P, class Method = Rk4>
class PlantSamplePredictor final
    : public SamplePredictor<typename P::Scalar, P::kInputs, P::kStates> {
 public:
  using Scalar = typename P::Scalar;
  static constexpr int N = P::kInputs;
  static constexpr int NX = P::kStates;
  PlantSamplePredictor(const P& plant, Scalar sample_time, int substeps = 2,
                       Scalar rel_step = default_rel_step<Scalar>())
      : plant_(plant),
        sample_time_(sample_time),
        substeps_(substeps < 1 ? 1 : substeps),
        rel_step_(rel_step) {}
  bool predict(const Vector<Scalar, NX>& x, const Vector<Scalar, N>& u, Vector<Scalar, NX>& x_next,
               Matrix<Scalar, NX, NX>& phi, Matrix<Scalar, NX, N>& gamma) const noexcept override {
    Linearization<P> lin;
    if constexpr (StateLinearizablePlant<P>) {
      lin = plant_.linearization(x, u);
    } else {
      lin = linearize(plant_, Scalar(0), x, u, rel_step_);
    }
    const Scalar h = sample_time_ / static_cast<Scalar>(substeps_);
    if constexpr (std::is_same_v<Method, Rk4>) {
      // The linearization's f0 is RK4's first stage at x.
      x_next = Rk4::step_from(plant_, Scalar(0), x, lin.f0, u, h);
      for (int k = 1; k < substeps_; ++k)
        x_next = Rk4::step(plant_, h * static_cast<Scalar>(k), x_next, u, h);
    } else {
      x_next = x;
      advance<Method>(plant_, Scalar(0), x_next, u, sample_time_, substeps_);
    }
    const auto zoh = detail::sample_zoh(lin.A, lin.B, sample_time_);
    phi = zoh.Phi;  // NaN when not ok
    gamma = zoh.Gamma;
    return lin.ok && x_next.allFinite() && zoh.ok;
  }
  [[nodiscard]] int substeps() const noexcept { return substeps_; }

 private:
  P plant_;
  Scalar sample_time_;
  int substeps_;
  Scalar rel_step_;
};

/// The first predictor of the minimum_time_plan rule, kept for comparison (bench/): RK4 as
/// PlantSamplePredictor, the central-difference Jacobians (linearize) at every predicted
/// point, whatever the plant offers, and the exponential of c2d_zoh.
template <Plant P, class Method = Rk4>
class FiniteDifferenceSamplePredictor final
    : public SamplePredictor<typename P::Scalar, P::kInputs, P::kStates> {
 public:
  using Scalar = typename P::Scalar;
  static constexpr int N = P::kInputs;
  static constexpr int NX = P::kStates;
  FiniteDifferenceSamplePredictor(const P& plant, Scalar sample_time, int substeps = 2,
                                  Scalar rel_step = default_rel_step<Scalar>())
      : plant_(plant),
        sample_time_(sample_time),
        substeps_(substeps < 1 ? 1 : substeps),
        rel_step_(rel_step) {}
  bool predict(const Vector<Scalar, NX>& x, const Vector<Scalar, N>& u, Vector<Scalar, NX>& x_next,
               Matrix<Scalar, NX, NX>& phi, Matrix<Scalar, NX, N>& gamma) const noexcept override {
    x_next = x;
    advance<Method>(plant_, Scalar(0), x_next, u, sample_time_, substeps_);
    const Linearization<P> lin = linearize(plant_, Scalar(0), x, u, rel_step_);
    const auto zoh = c2d_zoh(lin.A, lin.B, sample_time_);
    phi = zoh.Phi;  // NaN when not ok
    gamma = zoh.Gamma;
    return lin.ok && x_next.allFinite() && zoh.ok;
  }

 private:
  P plant_;
  Scalar sample_time_;
  int substeps_;
  Scalar rel_step_;
};

template <class ScalarT, int N, int NX = 2 * N, int H = kNearMinTimeMaxHorizon>
class NearMinTimeController
    : public DiscreteController<NearMinTimeController<ScalarT, N, NX, H>, ScalarT, NX, NX, N> {
  using Base = DiscreteController<NearMinTimeController, ScalarT, NX, NX, N>;
  friend Base;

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
      : Base(design.sample_time, design.ok && params.validate().ok && params.horizon <= H),
        design_(design),
        params_(params) {
    for (auto& w : w_) w.setZero();
    // The plan cost's weights (k + 1)^p, fixed by the parameters.
    for (int k = 0; k < H; ++k)
      weight_[uz(k)] = std::pow(static_cast<Scalar>(k + 1), params_.effort_weight_exponent);
    if (valid()) {
      inv_u_max_ = params_.u_max.cwiseInverse();
    } else {
      inv_u_max_.setZero();
    }
    this->reset();
  }

  [[nodiscard]] bool valid() const noexcept { return this->configured(); }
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
  /// minimum_time_plan: the samples of the plan used at the last step (1 = the plan
  /// reaches X_f at the next sample); 0 when the paper's rule was used.
  [[nodiscard]] int plan_samples() const noexcept { return plan_samples_; }
  /// Linear programs solved and simplex pivots made by the last step.
  [[nodiscard]] int lp_solves() const noexcept { return lp_solves_; }
  [[nodiscard]] int pivots() const noexcept { return pivots_; }
  /// The predictor of minimum_time_plan (not owned; it must outlive the controller's use).
  /// Without one, the plan predicts with the design's linearisation at X_f (Phi, Gamma).
  void set_predictor(const SamplePredictor<Scalar, N, NX>* predictor) noexcept {
    predictor_ = predictor;
  }
  [[nodiscard]] const Design& design() const noexcept { return design_; }
  [[nodiscard]] const Params& params() const noexcept { return params_; }
  /// K(eta) (for analysis; not used by step(), which works with K_p dX).
  [[nodiscard]] Matrix<Scalar, N, kStates> gain(Scalar eta) const noexcept {
    return design_.deadbeat.gain(eta);
  }

 private:
  /// reset(): the command U_f (zero when the design has none), the statistics cleared.
  [[nodiscard]] Command do_reset() noexcept {
    eta_ = Scalar(0);
    ratio_ = Scalar(0);
    bracket_ = Scalar(0);
    braking_ = false;
    evaluations_ = 0;
    saturated_samples_ = 0;
    plan_len_ = 0;
    plan_samples_ = 0;
    last_plan_ = params_.horizon;
    lp_solves_ = 0;
    pivots_ = 0;
    return design_.u_f.allFinite() ? design_.u_f : Command::Zero();
  }

  /// A held step made no evaluations.
  void on_hold(Scalar /*dt*/) noexcept { clear_step_counts(); }
  void clear_step_counts() noexcept {
    evaluations_ = 0;
    lp_solves_ = 0;
    pivots_ = 0;
  }

  /// One accepted sample (the guard has passed; see DiscreteController::step). A measured
  /// dt different from the design period is accepted (the gains are those of the design
  /// period).
  [[nodiscard]] Command do_step(const Measurement& x, const Reference& r, Scalar /*dt*/) noexcept {
    clear_step_counts();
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
    plan_samples_ = 0;
    // The paper's rule, also the fallback of minimum_time_plan.
    const EtaSelection sel = params_.selection == EtaSelection::smallest
                                 ? EtaSelection::smallest
                                 : EtaSelection::torque_reversal;
    if (params_.selection == EtaSelection::minimum_time_plan && plan_command(x, r, u)) {
      // u is the first torque of the shortest plan.
    } else if (ratio0 > Scalar(1)) {
      // Coarse scan of (0, eta_max]: remember where the feasible set {ratio <= 1} begins or
      // ends (each such boundary point satisfies eq. (8)), and the least-violating pole.
      struct Transition {
        Scalar lo, hi;
        bool entering;   // infeasible at lo, feasible at hi (else the reverse)
        Command u_feas;  // the command at the feasible end
      };
      std::array<Transition, kNearMinTimeMaxCandidates> tr{};
      int n_tr = 0;
      Scalar prev_e = Scalar(0);
      bool prev_feasible = false;
      Command u_prev = u;
      Scalar best_eta = Scalar(0), best_ratio = ratio0;
      Command u_best = u;
      const int want = sel == EtaSelection::smallest ? 1 : params_.max_candidates;
      const Scalar step_eta = params_.eta_max / static_cast<Scalar>(params_.scan_points);
      for (int j = 1; j <= params_.scan_points && n_tr < want; ++j) {
        const Scalar e =
            (j == params_.scan_points) ? params_.eta_max : step_eta * static_cast<Scalar>(j);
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
          if (c == 0 || (brakes && sel == EtaSelection::torque_reversal)) {
            eta = feas_e;
            u = u_feas;
            bracket_ = t.hi - t.lo;
            braking_ = brakes;
          }
          chosen = sel == EtaSelection::smallest || brakes;
        }
      } else {
        // Last resort: no feasible pole on the grid; the least-violating one, clipped.
        eta = best_eta;
        u = u_best;
        for (int i = 0; i < N; ++i) u(i) = std::clamp(u(i), -params_.u_max(i), params_.u_max(i));
        this->fault_status().raise(Fault::saturated);
        ++saturated_samples_;
      }
    }
    if (!u.allFinite()) {
      this->fault_status().hold(Fault::solver);
      return this->last_command();
    }
    eta_ = eta;
    ratio_ = (u.cwiseAbs().cwiseProduct(inv_u_max_)).maxCoeff();
    return u;
  }

  using StateMatrix = Matrix<Scalar, kStates, kStates>;
  using InputMatrix = Matrix<Scalar, kStates, N>;
  static constexpr std::size_t uz(int i) noexcept { return static_cast<std::size_t>(i); }

  /// The nominal input of horizon sample k: the last plan, shifted by one sample, then U_f.
  [[nodiscard]] const Command& nominal_input(int k) const noexcept {
    return k < plan_len_ ? plan_[uz(k)] : design_.u_f;
  }

  /// Predicts the nominal path up to sample n (x_nom_[0..n], phi_, gamma_ of 0..n-1).
  bool predict_to(int n, const Reference& r) noexcept {
    for (; predicted_ < n; ++predicted_) {
      const int k = predicted_;
      const Command& ub = nominal_input(k);
      if (predictor_ != nullptr) {
        if (!predictor_->predict(x_nom_[uz(k)], ub, x_nom_[uz(k + 1)], phi_[uz(k)], gamma_[uz(k)]))
          return false;
      } else {
        x_nom_[uz(k + 1)] =
            r + design_.Phi * (x_nom_[uz(k)] - r) + design_.Gamma * (ub - design_.u_f);
        phi_[uz(k)] = design_.Phi;
        gamma_[uz(k)] = design_.Gamma;
      }
    }
    return true;
  }

  /// Is there a torque sequence of n samples within the limits that brings the predicted
  /// state exactly to r? The linearised path: x_{k+1} = x_nom,k+1 + Phi_k (x_k - x_nom,k)
  /// + Gamma_k (U_k - U_nom,k), so X_n - r = x_nom,n - r + sum_k G_k (U_k - U_nom,k) with
  /// G_k = Phi_{n-1} ... Phi_{k+1} Gamma_k. Unknowns v_k = (U_k - U_f) / U_max, split into
  /// positive and negative parts p - q (bounds from |U| <= U_max), cost sum_k (k+1)^p (p + q).
  /// On success the sequence is in sol_[0..n-1].
  bool try_plan(int n, const Reference& r) noexcept {
    if (!predict_to(n, r)) return false;
    ++lp_solves_;
    lp_.resize(kStates, 2 * N * n);
    Vector<Scalar, kStates> rhs = r - x_nom_[uz(n)];
    StateMatrix acc = StateMatrix::Identity();
    for (int k = n - 1; k >= 0; --k) {
      const InputMatrix g = acc * gamma_[uz(k)];
      rhs += g * (nominal_input(k) - design_.u_f);
      const Scalar w = weight_[uz(k)];
      for (int i = 0; i < N; ++i) {
        const int jp = 2 * (k * N + i);
        for (int row = 0; row < kStates; ++row) {
          const Scalar a = g(row, i) * params_.u_max(i);
          lp_.a(row, jp) = a;
          lp_.a(row, jp + 1) = -a;
        }
        lp_.upper(jp) = (params_.u_max(i) - design_.u_f(i)) * inv_u_max_(i);
        lp_.upper(jp + 1) = (params_.u_max(i) + design_.u_f(i)) * inv_u_max_(i);
        lp_.cost(jp) = w;
        lp_.cost(jp + 1) = w;
        // Warm start at the hint (the last plan shifted, or this sample's last program):
        // each part at the bound nearer to it.
        const Scalar v = (hint_[uz(k)](i) - design_.u_f(i)) * inv_u_max_(i);
        if (v > Scalar(0.5) * lp_.upper(jp)) lp_.start_at_upper(jp);
        if (-v > Scalar(0.5) * lp_.upper(jp + 1)) lp_.start_at_upper(jp + 1);
      }
      acc = acc * phi_[uz(k)];
    }
    // Rows equilibrated by their largest coefficient (angles and rates mix).
    for (int row = 0; row < kStates; ++row) {
      Scalar m = Scalar(0);
      for (int j = 0; j < 2 * N * n; ++j) m = std::max(m, std::abs(lp_.a(row, j)));
      if (!(m > Scalar(0)) || !std::isfinite(m)) {
        if (rhs(row) != Scalar(0)) return false;  // this state cannot be moved
        m = Scalar(1);
      }
      for (int j = 0; j < 2 * N * n; ++j) lp_.a(row, j) /= m;
      lp_.b(row) = rhs(row) / m;
    }
    const Scalar tol = std::sqrt(std::numeric_limits<Scalar>::epsilon()) * Scalar(1e-2);
    // A row that no point of the box reaches: |a_row x - b_row| >= gap for every x within
    // the bounds, so phase 1's least artificial sum is >= gap; beyond the simplex's
    // feasibility tolerance the program is infeasible without solving it.
    {
      Scalar bnorm = Scalar(0);
      for (int row = 0; row < kStates; ++row) bnorm += std::abs(lp_.b(row));
      const Scalar feas_tol = tol * (Scalar(1) + bnorm);
      for (int row = 0; row < kStates; ++row) {
        Scalar lo = Scalar(0), up = Scalar(0);
        for (int j = 0; j < 2 * N * n; ++j) {
          const Scalar t = lp_.a(row, j) * lp_.upper(j);
          (t > Scalar(0) ? up : lo) += t;
        }
        if (lp_.b(row) - up > feas_tol || lo - lp_.b(row) > feas_tol) return false;
      }
    }
    lp_.solve(params_.max_pivots, tol);
    pivots_ += lp_.pivots();
    if (lp_.status() == LpStatus::bad_input) return false;
    // The point reached (the plan, or phase 1's least infeasible point) starts the next
    // program of this sample.
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < N; ++i) {
        const int jp = 2 * (k * N + i);
        const Scalar v = design_.u_f(i) + params_.u_max(i) * (lp_.x(jp) - lp_.x(jp + 1));
        hint_[uz(k)](i) = std::clamp(v, -params_.u_max(i), params_.u_max(i));
      }
    if (!lp_.feasible()) return false;
    for (int k = 0; k < n; ++k) sol_[uz(k)] = hint_[uz(k)];
    return true;
  }

  /// minimum_time_plan: the fewest samples n <= horizon with a feasible plan (feasibility
  /// grows with n: a plan of n samples followed by U_f is one of n + 1). With a previous
  /// plan the guess is one sample fewer than it: the guess and its neighbour below (or
  /// above) usually settle it in two linear programs; when both are infeasible, twice the
  /// guess above, then the whole horizon, and a bisection between the last infeasible and
  /// the first feasible. Without one (the first sample, after a fallback, or after a plan of the
  /// whole horizon) n doubles from 2 until a plan is feasible, then a bisection below it, so
  /// that the prediction goes no further than twice the plan. At most
  /// max(4 + c, 2c - 1) linear programs, c = ceil(log2(horizon)), and horizon predictions
  /// per sample.
  bool plan_command(const Measurement& x, const Reference& r, Command& u) noexcept {
    if (!((design_.u_f.cwiseAbs().array() < params_.u_max.array()).all())) return false;
    const int hz = params_.horizon;
    x_nom_[0] = x;
    predicted_ = 0;
    for (int k = 0; k < hz; ++k) hint_[uz(k)] = nominal_input(k);
    // sol_ is written only by a successful try, so it keeps the plan of the last success.
    int lo = 0, hi = 0;  // lo infeasible (0: none known), hi feasible (0: none known)
    const int g = std::clamp(last_plan_ - 1, 1, hz);
    if (last_plan_ >= hz) {
      for (int n = std::min(2, hz);; n = std::min(2 * n, hz)) {
        if (try_plan(n, r)) {
          hi = n;
          break;
        }
        lo = n;
        if (n == hz) break;
      }
    } else if (try_plan(g, r)) {
      hi = g;
      if (g > 1) {
        if (try_plan(g - 1, r))
          hi = g - 1;
        else
          lo = g - 1;
      }
    } else {
      lo = g;
      if (g < hz && try_plan(g + 1, r)) {
        hi = g + 1;
      } else if (g + 1 < hz) {
        // Twice as far first when that is at most half the horizon (the prediction then
        // goes no further than twice the plan when one exists there), else the whole
        // horizon.
        lo = g + 1;
        const int far = 4 * (g + 1) <= hz ? 2 * (g + 1) : hz;
        if (try_plan(far, r))
          hi = far;
        else if (far < hz && try_plan(hz, r)) {
          lo = far;
          hi = hz;
        }
      }
    }
    if (hi > 0) {
      while (hi - lo > 1) {
        const int mid = lo + (hi - lo) / 2;
        if (try_plan(mid, r))
          hi = mid;
        else
          lo = mid;
      }
    }
    const int found = hi;
    if (found == 0) {
      plan_len_ = 0;
      last_plan_ = hz;
      return false;
    }
    u = sol_[0];
    for (int k = 0; k + 1 < found; ++k) plan_[uz(k)] = sol_[uz(k + 1)];
    plan_len_ = found - 1;
    last_plan_ = found;
    plan_samples_ = found;
    return true;
  }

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
  Command inv_u_max_;
  std::array<Command, kStates + 1> w_{};
  Scalar eta_ = Scalar(0);
  Scalar ratio_ = Scalar(0);
  Scalar bracket_ = Scalar(0);
  bool braking_ = false;
  int evaluations_ = 0;
  long saturated_samples_ = 0;
  // minimum_time_plan
  const SamplePredictor<Scalar, N, NX>* predictor_ = nullptr;
  std::array<Command, static_cast<std::size_t>(H)> plan_{};  ///< last plan, shifted
  std::array<Command, static_cast<std::size_t>(H)> sol_{};
  std::array<Command, static_cast<std::size_t>(H)> hint_{};  ///< warm start of the programs
  std::array<Scalar, static_cast<std::size_t>(H)> weight_{};
  std::array<Measurement, static_cast<std::size_t>(H + 1)> x_nom_{};
  std::array<StateMatrix, static_cast<std::size_t>(H)> phi_{};
  std::array<InputMatrix, static_cast<std::size_t>(H)> gamma_{};
  BoundedLp<Scalar, kStates, 2 * N * H> lp_;
  int plan_len_ = 0, predicted_ = 0, last_plan_ = H, plan_samples_ = 0;
  int lp_solves_ = 0, pivots_ = 0;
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
