#pragma once
// The near_min_time controller entry's job for one plant: the design at the target, the
// controller, its report (rise time, torque ratio, ...) and the closed loop. Compiled in
// parts (near_min_time_job_part_*.cpp, one part of the plants each), because the design and the
// controller are the heaviest code of the command line and one unit of every plant was the
// longest step of its build; near_min_time.cpp visits the plant and calls it.
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "entries/controllers/common.hpp"
#include "entries/controllers/near_min_time.hpp"
#include "design/minimum_time.hpp"
#include "runner/units.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"

namespace rtmanip::cli {

using NearMinTimeNeeds = Needs<Capability::linearization>;

namespace near_min_time_detail {

/// Rise time (errata): the time at which every joint has first come within 1 % of its
/// commanded move, each crossing interpolated between samples.
template <int NJ>
struct RiseTime {
  std::vector<BandEntryAccumulator> joints;
  RiseTime() = default;
  RiseTime(const Vector<double, NJ>& q0, const Vector<double, NJ>& qf) {
    for (int j = 0; j < NJ; ++j) joints.emplace_back(q0(j), qf(j));
  }
  void add(double t, const Vector<double, NJ>& q) {
    for (int j = 0; j < NJ; ++j) joints[static_cast<std::size_t>(j)].add(t, q(j));
  }
  [[nodiscard]] double seconds() const {
    double worst = 0.0;
    for (const auto& a : joints)
      if (!a.zero_displacement()) worst = std::max(worst, a.entry_time());
    return worst;
  }
};

/// Columns eta, torque_ratio, braking, plan_samples; metrics rise_time_ms (errata),
/// max_torque_ratio, saturated_samples (last resort), final_state_error |X(end) - X_f|,
/// eta_max, and for minimum_time_plan the most linear programs and pivots of a sample.
template <int NJ, int NX>
struct NearMinTimeReport {
  Vector<double, NX> xf = Vector<double, NX>::Zero();
  RiseTime<NJ> rise;
  double max_ratio = 0.0, eta_max = 0.0;
  long max_lp_solves = 0, max_pivots = 0, plan_steps = 0;
  Vector<double, NX> x_last = Vector<double, NX>::Zero();
  /// minimum_time_plan: the controller's predictor (it holds a pointer to it). The report
  /// travels with every copy of the controller the runner makes, also the one handed out
  /// to Python (runner/external_control.hpp), so it keeps the predictor alive.
  std::shared_ptr<const void> predictor;

  [[nodiscard]] std::vector<std::string> columns() const {
    return {"eta", "torque_ratio", "braking", "plan_samples"};
  }
  template <class Q>
  void sample(const NearMinTimeController<double, NJ, NX>& c, double t, const Vector<double, NX>& x,
              const Q& q, double* cols) {
    cols[0] = c.eta();
    cols[1] = c.torque_ratio();
    cols[2] = c.braking() ? 1.0 : 0.0;
    cols[3] = c.plan_samples();
    max_lp_solves = std::max<long>(max_lp_solves, c.lp_solves());
    max_pivots = std::max<long>(max_pivots, c.pivots());
    if (c.plan_samples() > 0) ++plan_steps;
    max_ratio = std::max(max_ratio, c.torque_ratio());
    eta_max = std::max(eta_max, c.eta());
    rise.add(t, q);
    x_last = x;
  }
  void finish(const NearMinTimeController<double, NJ, NX>& c, nlohmann::json& m,
              std::ostream& text) const {
    const double rise_ms = 1e3 * rise.seconds();
    m["rise_time_ms"] = number(rise_ms);
    m["max_torque_ratio"] = max_ratio;
    m["saturated_samples"] = c.saturated_samples();
    m["final_state_error"] = (x_last - xf).norm();
    m["eta_max"] = eta_max;
    if (c.params().selection == EtaSelection::minimum_time_plan) {
      m["plan_steps"] = plan_steps;
      m["max_lp_solves_per_sample"] = max_lp_solves;
      m["max_pivots_per_sample"] = max_pivots;
      text << "  minimum-time plan: " << plan_steps << " samples planned, at most " << max_lp_solves
           << " linear programs and " << max_pivots << " pivots in a sample\n";
    }
    text << "  near-minimum-time: rise time " << io::format_fixed(rise_ms, 1)
         << " ms, max |U_i|/U_max,i " << io::format_fixed(max_ratio, 6) << ", saturated samples "
         << c.saturated_samples() << ", |X - X_f| " << (x_last - xf).norm() << ", eta_max "
         << io::format_fixed(eta_max, 4) << "\n";
  }
};

/// rtmanip analyze: the digital minimum-time limit for the scenario's plant, X_0, X_f and
/// sample time (design/minimum_time.hpp), beside the controller's rise time. The search
/// starts from the controller's own commands up to its arrival within 1e-3 (rad, or rad
/// per sample) of X_f.
template <class P, class Ctl>
Result minimum_time_limit(const RunSpec& spec, const P& plant, Ctl ctl, const typename P::State& xf,
                          const typename P::Input& u_max, const std::vector<int>& velocity_index,
                          const PaperRow& paper) {
  using State = typename P::State;
  using Input = typename P::Input;
  constexpr int NJ = P::kInputs;
  const LoopSettings& ls = spec.loop;
  const State x0(spec.model().x0);
  MinimumTimeProblem<P> problem(plant, ls, x0, xf, u_max, velocity_index);
  // The controller's run, as `rtmanip run` samples it (full-state measurement).
  RiseTime<NJ> rise(plant.joint_state(x0).template head<NJ>(),
                    plant.joint_state(xf).template head<NJ>());
  State w = State::Ones();
  for (int i : velocity_index)
    if (i >= 0) w(i) = ls.sample_time;
  std::vector<double> commands;
  long arrival = -1;
  State x = x0;
  for (long k = 0; k <= ls.samples; ++k) {
    const double t = static_cast<double>(k) * ls.sample_time;
    rise.add(t, plant.joint_state(x).template head<NJ>());
    if (arrival < 0 && (w.cwiseProduct(x - xf)).cwiseAbs().maxCoeff() <= 1e-3) arrival = k;
    if (k == ls.samples) break;
    const Input u = ctl.step(x, xf);
    if (arrival < 0)
      for (int j = 0; j < NJ; ++j) commands.push_back(std::clamp(u(j), -u_max(j), u_max(j)));
    x = problem.step(static_cast<int>(k), x, u);
  }
  if (commands.empty()) commands.assign(static_cast<std::size_t>(NJ), 0.0);
  MinimumTimeSettings settings;
  const MinimumTimeResult lim = digital_minimum_time(problem, commands, settings);
  if (!lim.found)
    spec.scenario.root.fail("reference", lim.error ? lim.error : "digital minimum time: not found");
  const double rise_ms = 1e3 * rise.seconds();
  const double limit_ms = 1e3 * static_cast<double>(lim.samples) * ls.sample_time;
  Result res;
  res.model = spec.model().type;
  res.controller = "near_min_time";
  res.metrics["minimum_time_s"] = static_cast<double>(lim.samples) * ls.sample_time;
  res.metrics["minimum_time_samples"] = lim.samples;
  res.metrics["minimum_time_residual"] = lim.residual;
  res.metrics["residual_one_sample_sooner"] = lim.residual_below;
  res.metrics["rise_time_ms"] = number(rise_ms);
  res.metrics["arrival_samples"] = arrival;
  res.metrics["rise_time_to_limit"] = number(rise_ms / limit_ms);
  res.metrics["optimizer_evaluations"] = lim.evaluations;
  res.metrics["optimizer_solves"] = lim.solves;
  res.extra["optimizer_status"] = lim.status;
  res.extra["minimum_time_inputs"] = lim.inputs;
  for (std::size_t k = 0; k < paper.rise_ms.size() && k < paper.periods.size(); ++k)
    if (std::abs(paper.periods[k] - ls.sample_time) < 1e-9)
      res.extra["paper_rise_time_ms"] = paper.rise_ms[k];
  if (std::isfinite(paper.kahn_roth_ms)) res.extra["kahn_roth_rise_time_ms"] = paper.kahn_roth_ms;
  std::ostringstream s;
  s << "digital minimum-time limit (T = " << 1e3 * ls.sample_time
    << " ms, inputs within u_max, X_f reached to " << settings.tolerance << "): " << lim.samples
    << " samples = " << io::format_fixed(limit_ms, 1) << " ms (residual " << lim.residual
    << "; one sample sooner the optimizer reached " << lim.residual_below << ")\n"
    << "near_min_time: rise time " << io::format_fixed(rise_ms, 1)
    << " ms = " << io::format_fixed(rise_ms / limit_ms, 3)
    << " x the limit; within 1e-3 of X_f after " << arrival << " samples\n";
  res.text = s.str();
  return res;
}

}  // namespace near_min_time_detail

/// The job for a plant that offers what near_min_time needs (NearMinTimeNeeds).
template <class P>
std::unique_ptr<Job> near_min_time_job(const RunSpec& spec, const P& plant) {
  if constexpr (!NearMinTimeNeeds::template satisfied_by<P>) {
    (void)spec;
    (void)plant;
    throw std::logic_error("near_min_time_job: the plant lacks what near_min_time needs");
  } else {
    using namespace near_min_time_detail;
    const io::Params& c = spec.scenario.controller;
    constexpr int NJ = P::kInputs;
    constexpr int NX = P::kStates;
    const NearMinTimeKeys keys = read_near_min_time(c, NJ);
    Vector<double, NJ> u_max;
    if (!keys.u_max.empty()) {
      for (int j = 0; j < NJ; ++j) u_max(j) = keys.u_max[static_cast<std::size_t>(j)];
    } else if constexpr (EffortLimitedPlant<P>) {
      u_max = plant.effort_limit();
      if (!(u_max.array() > 0.0).all() || !u_max.allFinite())
        c.fail("u_max", "the model declares no (finite) effort limit on every joint: give u_max");
    } else {
      c.fail("u_max", "near_min_time needs input limits: give u_max (" + spec.model().type +
                          " declares none)");
    }
    if (spec.reference.shape != ReferenceShape::constant)
      spec.scenario.root.fail("reference", "near_min_time needs a constant reference (the target)");
    Vector<double, NJ> q_f;
    for (int j = 0; j < NJ; ++j) q_f(j) = spec.reference.to[static_cast<std::size_t>(j)];
    const auto design = design_near_min_time(plant, q_f, spec.loop.sample_time, keys.rel_step);
    if (!design.ok) spec.scenario.root.fail("reference", design.error);
    const NearMinTimeParams<double, NJ> params = near_min_time_params<NJ>(keys, u_max);
    NearMinTimeController<double, NJ, NX> ctl(design, params);
    ctl.set_sample_checks(read_sample_checks(c));
    // minimum_time_plan predicts with the scenario's plant, or the equivalent plant with
    // exact linearizations (prediction_plant: the serial arm of a DhArm), shared by the
    // job's copies.
    using PredictionPlant = std::decay_t<decltype(prediction_plant(plant))>;
    std::shared_ptr<const PlantSamplePredictor<PredictionPlant>> predictor;
    if (params.selection == EtaSelection::minimum_time_plan) {
      predictor = std::make_shared<const PlantSamplePredictor<PredictionPlant>>(
          prediction_plant(plant), spec.loop.sample_time, keys.prediction_substeps, keys.rel_step);
      ctl.set_predictor(predictor.get());
    }
    const PaperRow paper = read_paper_row(spec.scenario, spec.loop.sample_time);
    NearMinTimeReport<NJ, NX> report;
    report.predictor = predictor;
    const Vector<double, NX> xf = design.x_f;
    report.xf = xf;
    report.rise = RiseTime<NJ>(
        plant.joint_state(typename P::State(spec.model().x0)).template head<NJ>(), q_f);
    auto to_reference = [xf](const ReferenceValue<double, NJ>&) { return xf; };
    if (spec.options.flag("minimum_time")) {
      const std::vector<int> vel(design.velocity_index.begin(), design.velocity_index.end());
      return make_job([spec, plant, ctl, xf, u_max, vel, paper, predictor](io::OutputSet&) {
        (void)predictor;  // kept alive for ctl
        return minimum_time_limit(spec, plant, ctl, xf, typename P::Input(u_max), vel, paper);
      });
    }
    return make_job(
        [spec, plant, ctl, report, design, to_reference, paper](io::OutputSet& out) mutable {
          Result res = run_closed_loop(spec, plant, ctl, FullState{}, to_reference, out, report,
                                       "near_min_time");
          res.extra["holding_torque_Nm"] = to_json(design.u_f);
          res.extra["deadbeat_samples"] = design.deadbeat.degree;
          for (std::size_t k = 0; k < paper.rise_ms.size() && k < paper.periods.size(); ++k)
            if (std::abs(paper.periods[k] - spec.loop.sample_time) < 1e-9)
              res.extra["paper_rise_time_ms"] = paper.rise_ms[k];
          if (std::isfinite(paper.kahn_roth_ms))
            res.extra["kahn_roth_rise_time_ms"] = paper.kahn_roth_ms;
          return res;
        });
  }
}

}  // namespace rtmanip::cli

#define RTMANIP_NEAR_MIN_TIME_JOB(...)                                                      \
  template std::unique_ptr<rtmanip::cli::Job> rtmanip::cli::near_min_time_job<__VA_ARGS__>( \
      const rtmanip::cli::RunSpec&, const __VA_ARGS__&);
#define RTMANIP_EXTERN_NEAR_MIN_TIME_JOB(...) extern RTMANIP_NEAR_MIN_TIME_JOB(__VA_ARGS__)
