// `rtmanip tune`: see tune.hpp. The search works on z in [0, 1]^n (each parameter scaled
// by its bounds, linearly or logarithmically), minimises
//     f(z) = s J(z) / |J_0|        (s = +1 minimise, -1 maximise; J_0 the scenario's own value)
// subject to, for each constraint "m <= b" (or ">="),
//     c(z) = (m(z) - b) / max(|b|, 1e-12)   (or (b - m(z)) / ...)  <= 0,
// where J and m are the worst over the plants evaluated (the nominal one, and with robust:
// the perturbed ones): max over plants of s J and of c. A run that throws or reports a
// non-finite or missing metric makes the evaluation fail (infeasible).
// The tune: block is read in tune_keys.cpp, the outputs are written in tune_output.cpp; the
// parts they share are in tune_detail.hpp.
#include "design/tune.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "design/tune_detail.hpp"
#include "rtmanip/solvers/optimize.hpp"
#include "rtmanip/solvers/solver_error.hpp"
#include "runner/divergence.hpp"
#include "runner/splitmix.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {
namespace tune_detail {
namespace {

/// A metric of a run as one number: a number, or the largest |entry| of a list of numbers.
/// Missing, null (a non-finite value) or of another type gives NaN; `kind` says which.
double metric_value(const json& m, const std::string& name, std::string* kind = nullptr) {
  if (!m.contains(name)) {
    if (kind) *kind = "missing";
    return kNaN;
  }
  const json& v = m[name];
  if (v.is_number()) return v.get<double>();
  if (v.is_array() && !v.empty()) {
    double worst = 0.0;
    for (const auto& x : v) {
      if (!x.is_number()) return kNaN;
      worst = std::max(worst, std::abs(x.get<double>()));
    }
    return worst;
  }
  if (kind) *kind = v.is_null() ? "null" : "not a number";
  return kNaN;
}

std::string metric_names(const json& m) {
  std::string s;
  for (auto it = m.begin(); it != m.end(); ++it)
    if (it.value().is_number() ||
        (it.value().is_array() && !it.value().empty() && it.value()[0].is_number()))
      s += (s.empty() ? "" : ", ") + it.key();
  return s;
}

}  // namespace

Tuner::Tuner(io::Scenario sc, Options opt, TuneSpec spec)
    : sc_(std::move(sc)), opt_(std::move(opt)), spec_(std::move(spec)) {
  opt_.progress = false;
  opt_.warnings = false;  // the scenario itself was prepared, and warned about, once
  plants_.push_back({});
  SplitMix rng(spec_.robust_seed);
  for (int s = 0; s < spec_.samples; ++s) {
    PlantCase p;
    for (const auto& q : spec_.perturbations) {
      const double u = rng.uniform_pm1();
      const double v = q.relative ? q.nominal * (1.0 + q.amount * u) : q.nominal + q.amount * u;
      p.overrides.push_back({q.key, io::override_number(v)});
      p.values.push_back(v);
    }
    plants_.push_back(p);
  }
}

double Tuner::value_of(std::size_t i, double z) const {
  const TuneParameter& p = spec_.parameters[i];
  z = std::clamp(z, 0.0, 1.0);
  if (p.log_scale) return std::exp(std::log(p.lower) + z * (std::log(p.upper) - std::log(p.lower)));
  return p.lower + z * (p.upper - p.lower);
}

double Tuner::z_of(std::size_t i, double v) const {
  const TuneParameter& p = spec_.parameters[i];
  if (!std::isfinite(v)) return 0.5;
  v = std::clamp(v, p.lower, p.upper);
  if (p.log_scale)
    return (std::log(v) - std::log(p.lower)) / (std::log(p.upper) - std::log(p.lower));
  return (v - p.lower) / (p.upper - p.lower);
}

std::vector<io::Override> Tuner::overrides(const std::vector<double>& values) const {
  std::vector<io::Override> o;
  for (std::size_t i = 0; i < values.size(); ++i)
    o.push_back({spec_.parameters[i].key, io::override_number(values[i])});
  return o;
}

Result Tuner::run(const std::vector<io::Override>& o) const {
  io::OutputSet discard{std::filesystem::path()};
  return prepare_closed_loop(io::reload(sc_, o), opt_)->execute(discard);
}

PointResult Tuner::evaluate(const std::vector<double>& values, bool keep_report) const {
  PointResult r;
  r.constraints.assign(spec_.constraints.size(), kNaN);
  const double s = spec_.objective.maximize ? -1.0 : 1.0;
  double worst = -std::numeric_limits<double>::infinity();
  std::vector<double> cworst(spec_.constraints.size(), -std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < plants_.size(); ++k) {
    std::vector<io::Override> o = overrides(values);
    o.insert(o.end(), plants_[k].overrides.begin(), plants_[k].overrides.end());
    Result res;
    try {
      res = run(o);
    } catch (const DivergedError& e) {
      r.failure = std::string(k == 0 ? "nominal" : "perturbed") + " run failed: " + e.what() +
                  "; " + e.cause();
      return r;
    } catch (const std::exception& e) {
      r.failure = std::string(k == 0 ? "nominal" : "perturbed") + " run failed: " + e.what();
      return r;
    }
    if (res.metrics.contains("finite") && res.metrics["finite"].is_boolean() &&
        !res.metrics["finite"].get<bool>()) {
      r.failure = "the run diverged";
      return r;
    }
    const double j = metric_value(res.metrics, spec_.objective.metric);
    if (!std::isfinite(j)) {
      r.failure = spec_.objective.metric + " is not finite";
      return r;
    }
    worst = std::max(worst, s * j);
    for (std::size_t c = 0; c < spec_.constraints.size(); ++c) {
      const TuneMetric& tc = spec_.constraints[c];
      const double m = metric_value(res.metrics, tc.metric);
      if (!std::isfinite(m)) {
        r.failure = tc.metric + " is not finite";
        return r;
      }
      cworst[c] = std::max(cworst[c], tc.upper_bound ? m : -m);
    }
    if (k == 0) {
      r.objective_nominal = j;
      r.constraints_nominal.clear();
      for (const auto& tc : spec_.constraints)
        r.constraints_nominal.push_back(metric_value(res.metrics, tc.metric));
      if (keep_report) r.nominal = res;
    }
  }
  r.ok = true;
  r.objective = s * worst;
  for (std::size_t c = 0; c < spec_.constraints.size(); ++c)
    r.constraints[c] = spec_.constraints[c].upper_bound ? cworst[c] : -cworst[c];
  return r;
}

bool Tuner::meets(const std::vector<double>& worst_values) const {
  for (std::size_t c = 0; c < spec_.constraints.size(); ++c) {
    const TuneMetric& tc = spec_.constraints[c];
    if (tc.upper_bound ? !(worst_values[c] <= tc.bound) : !(worst_values[c] >= tc.bound))
      return false;
  }
  return true;
}

TuneOutcome run_tune_search(const Tuner& tuner) {
  const TuneSpec& spec = tuner.spec();
  const io::Scenario& sc = tuner.scenario();
  const std::size_t n = spec.parameters.size(), m = spec.constraints.size();

  // Before: the scenario's own values on every plant.
  PointResult before = tuner.evaluate({});
  const double scale =
      before.ok && std::isfinite(before.objective) && std::abs(before.objective) > 0.0
          ? std::abs(before.objective)
          : 1.0;
  const double sign = spec.objective.maximize ? -1.0 : 1.0;

  solvers::OptimizeProblem prob;
  prob.lower.assign(n, 0.0);
  prob.upper.assign(n, 1.0);
  for (std::size_t i = 0; i < n; ++i)
    prob.x0.push_back(spec.parameters[i].has_value ? tuner.z_of(i, spec.parameters[i].value) : 0.5);
  prob.inequality_count = static_cast<int>(m);
  prob.evaluate = [&](const std::vector<double>& z, bool) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = tuner.value_of(i, z[i]);
    const PointResult r = tuner.evaluate(v);
    solvers::Evaluation e;
    e.inequality.assign(m, 0.0);
    if (!r.ok) {
      e.ok = false;
      return e;
    }
    e.objective = sign * r.objective / scale;
    for (std::size_t c = 0; c < m; ++c) {
      const TuneMetric& tc = spec.constraints[c];
      const double d = std::max(std::abs(tc.bound), 1e-12);
      e.inequality[c] =
          (tc.upper_bound ? r.constraints[c] - tc.bound : tc.bound - r.constraints[c]) / d;
    }
    return e;
  };
  solvers::OptimizeOptions o;
  o.seed = spec.seed;
  o.what = sc.file + ": tune";
  if (!spec.global.empty() && spec.global_evaluations > 0) {
    solvers::OptimizeStage st;
    st.algorithm = spec.global;
    st.max_evaluations = spec.global_evaluations;
    st.xtol_rel = 0.0;
    st.population = spec.population;
    st.allow_penalty = true;  // GN_DIRECT_L: the exact-penalty merit; the local stage enforces
    o.stages.push_back(st);
  }
  if (!spec.local.empty() && spec.max_evaluations - spec.global_evaluations > 0) {
    solvers::OptimizeStage st;
    st.algorithm = spec.local;
    st.local_algorithm = "LN_BOBYQA";
    st.max_evaluations = spec.max_evaluations - spec.global_evaluations;
    st.xtol_rel = spec.xtol_rel;
    st.initial_step = spec.initial_step;
    o.stages.push_back(st);
  }
  const bool show = tuner.progress();
  if (show) {
    o.progress = [](const solvers::OptimizeProgress& p) {
      std::fprintf(stderr, "\r  tune: %d / %d evaluations (%s), best %.6g%s \033[K", p.evaluations,
                   p.budget, p.algorithm ? p.algorithm->c_str() : "", p.best,
                   p.feasible ? "" : " (infeasible)");
      std::fflush(stderr);
    };
  }
  solvers::OptimizeResult r;
  try {
    r = solvers::optimize(prob, o);
  } catch (...) {
    if (show) std::fputs("\r\033[K", stderr);
    throw;
  }
  if (show) std::fputs("\r\033[K", stderr);
  if (!r.feasible) {
    throw solvers::SolverError(
        "NLopt", sc.file + ": tune",
        "no evaluated point meets the constraints (" + std::to_string(r.evaluations) +
            " evaluations, " + std::to_string(r.failed_evaluations) +
            " failed); the least violation was " + report_number(r.violation));
  }
  std::vector<double> tuned(n);
  for (std::size_t i = 0; i < n; ++i) tuned[i] = tuner.value_of(i, r.x[i]);
  PointResult after = tuner.evaluate(tuned, true);
  if (!after.ok || !tuner.meets(after.constraints))
    throw solvers::SolverError("NLopt", sc.file + ": tune",
                               "the tuned point did not evaluate as it did in the search");
  return {std::move(before), std::move(after), std::move(r), std::move(tuned)};
}

}  // namespace tune_detail

std::unique_ptr<Job> prepare_tune(const io::Scenario& sc, const Options& opt) {
  using tune_detail::metric_names;
  using tune_detail::metric_value;
  using tune_detail::report_number;
  using tune_detail::Tuner;
  if (!sc.root.has("tune")) sc.root.fail("", "has no tune: block (see docs/scenarios.md, Tuning)");
  const TuneSpec spec = read_tune(sc);
  (void)prepare_closed_loop(sc, opt);  // checks every key of the scenario itself
  Options inner = opt;
  inner.progress = false;
  inner.warnings = false;
  // Each parameter's bounds must be values the scenario accepts.
  const io::Params ps = sc.root.child("tune").named_entries("parameters");
  for (const auto& p : spec.parameters) {
    for (double v : {p.lower, p.upper}) {
      try {
        (void)prepare_closed_loop(io::reload(sc, {{p.key, io::override_number(v)}}), inner);
      } catch (const io::ScenarioError& e) {
        ps.fail(p.key,
                "the scenario refuses " + report_number(v) + " for " + p.key + ": " + e.what());
      }
    }
  }
  for (const auto& p : spec.perturbations) {
    const io::Params pe = sc.root.child("tune").child("robust").named_entries("perturbations");
    for (double u : {-1.0, 1.0}) {
      const double v = p.relative ? p.nominal * (1.0 + p.amount * u) : p.nominal + p.amount * u;
      try {
        (void)prepare_closed_loop(io::reload(sc, {{p.key, io::override_number(v)}}), inner);
      } catch (const io::ScenarioError& e) {
        pe.fail(p.key,
                "the scenario refuses " + report_number(v) + " for " + p.key + ": " + e.what());
      }
    }
  }
  // The scenario's own run names the metrics the objective and the constraints may use.
  Tuner probe(sc, inner, TuneSpec{});
  Result own;
  bool own_ok = true;
  try {
    own = probe.run({});
  } catch (const std::exception&) {
    own_ok = false;  // a failing start is allowed (it counts as infeasible)
  }
  if (own_ok) {
    const io::Params t = sc.root.child("tune");
    auto check = [&](const std::string& metric, const std::string& key, const std::string& where) {
      std::string kind;
      const double v = metric_value(own.metrics, metric, &kind);
      if (std::isnan(v) && kind != "null") {
        if (kind == "missing")
          t.fail(key, where + ": '" + metric + "' is not a metric of this run (numeric metrics: " +
                          metric_names(own.metrics) + ")");
        t.fail(key, where + ": '" + metric + "' is " + kind);
      }
    };
    check(spec.objective.metric, "objective", "objective");
    for (const auto& c : spec.constraints) check(c.metric, "constraints", c.text);
  }
  Tuner tuner(sc, inner, spec);
  tuner.set_progress(opt.progress);
  return make_job([tuner](io::OutputSet& out) {
    return tune_detail::write_tune_report(tuner, tune_detail::run_tune_search(tuner), out);
  });
}

RTMANIP_REGISTER(command, CommandEntry{"tune", "tune", prepare_tune,
                                       [](const io::Scenario& sc) { (void)read_tune(sc); }});

}  // namespace rtmanip::cli
