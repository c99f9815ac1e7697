// Controller entry `near_min_time`: near-minimum-time digital state feedback riding the
// input limits (seed 003, include/rtmanip/control/near_min_time.hpp) on any plant that can
// be linearized at the target (an equilibrium there) and has input limits (u_max, or the
// model's effort limits). The target is the reference's value, which must be constant.
#include "controllers/near_min_time.hpp"

#include "controllers/common.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {

NearMinTimeKeys read_near_min_time(const io::Params& c, std::size_t inputs) {
  NearMinTimeKeys k;
  if (c.has("u_max")) {
    k.u_max = read_per_joint(c, "u_max", inputs);
    for (double v : k.u_max)
      if (!(v > 0.0)) c.fail("u_max", "every input limit must be > 0");
  } else {
    (void)c.has("u_max");
  }
  k.eta_max = c.positive("eta_max", k.eta_max);
  k.scan_points = static_cast<int>(c.integer("scan_points", k.scan_points));
  k.bisection_iterations = static_cast<int>(c.integer("bisection_iterations", k.bisection_iterations));
  k.max_candidates = static_cast<int>(c.integer("max_candidates", k.max_candidates));
  k.selection = c.choice("selection", {"torque_reversal", "smallest"}, "torque_reversal") == "smallest"
                    ? EtaSelection::smallest
                    : EtaSelection::torque_reversal;
  k.rel_step = c.positive("linearization_rel_step", 1e-6);
  NearMinTimeParams<double, 1> probe = near_min_time_params<1>(k, Vector<double, 1>::Ones());
  if (const Validation v = probe.validate(); !v.ok) c.fail(v.key, v.message);
  return k;
}

PaperRow read_paper_row(const io::Scenario& sc, double sample_time) {
  PaperRow row;
  const auto p = sc.root.optional_child("paper");
  if (!p) return row;
  row.present = true;
  row.case_name = p->text("case", sc.name);
  row.periods = p->numbers("sample_times_s", {sample_time}, 0);
  row.rise_ms = p->numbers("rise_time_ms", {}, row.periods.size());
  row.kahn_roth_ms = p->number("kahn_roth_rise_time_ms", std::nan(""));
  return row;
}

namespace {

using N = Needs<Capability::linearization>;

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

/// Columns eta, torque_ratio, braking; metrics rise_time_ms (errata), max_torque_ratio,
/// saturated_samples (last resort), final_state_error |X(end) - X_f| and eta_max.
template <int NJ, int NX>
struct NearMinTimeReport {
  Vector<double, NX> xf = Vector<double, NX>::Zero();
  RiseTime<NJ> rise;
  double max_ratio = 0.0, eta_max = 0.0;
  Vector<double, NX> x_last = Vector<double, NX>::Zero();

  [[nodiscard]] std::vector<std::string> columns() const { return {"eta", "torque_ratio", "braking"}; }
  template <class Q>
  void sample(const NearMinTimeController<double, NJ, NX>& c, double t, const Vector<double, NX>& x,
              const Q& q, double* cols) {
    cols[0] = c.eta();
    cols[1] = c.torque_ratio();
    cols[2] = c.braking() ? 1.0 : 0.0;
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
    text << "  near-minimum-time: rise time " << fmt(rise_ms, 1) << " ms, max |U_i|/U_max,i "
         << fmt(max_ratio, 6) << ", saturated samples " << c.saturated_samples() << ", |X - X_f| "
         << (x_last - xf).norm() << ", eta_max " << fmt(eta_max, 4) << "\n";
  }
};

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(plant)>;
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
    const PaperRow paper = read_paper_row(spec.scenario, spec.loop.sample_time);
    NearMinTimeReport<NJ, NX> report;
    const Vector<double, NX> xf = design.x_f;
    report.xf = xf;
    report.rise = RiseTime<NJ>(plant.joint_state(typename P::State(spec.model().x0)).template head<NJ>(), q_f);
    auto to_reference = [xf](const ReferenceValue<double, NJ>&) { return xf; };
    return make_job([spec, plant, ctl, report, design, to_reference, paper](io::OutputSet& out) mutable {
      Result res = run_closed_loop(spec, plant, ctl, FullState{}, to_reference, out, report,
                                   "near_min_time");
      res.extra["holding_torque_Nm"] = to_json(design.u_f);
      res.extra["deadbeat_samples"] = design.deadbeat.degree;
      for (std::size_t k = 0; k < paper.rise_ms.size() && k < paper.periods.size(); ++k)
        if (std::abs(paper.periods[k] - spec.loop.sample_time) < 1e-9)
          res.extra["paper_rise_time_ms"] = paper.rise_ms[k];
      if (std::isfinite(paper.kahn_roth_ms)) res.extra["kahn_roth_rise_time_ms"] = paper.kahn_roth_ms;
      return res;
    });
  });
}

}  // namespace

RTMANIP_REGISTER(controller,
                 ControllerEntry{"near_min_time",
                                 "near-minimum-time shifted-deadbeat control riding the input limits (seed 003)",
                                 N::list(), prepare_job});

}  // namespace rtmanip::cli
