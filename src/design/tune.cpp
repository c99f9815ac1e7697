// `rtmanip tune`: see tune.hpp. The search works on z in [0, 1]^n (each parameter scaled
// by its bounds, linearly or logarithmically), minimises
//     f(z) = s J(z) / |J_0|        (s = +1 minimise, -1 maximise; J_0 the scenario's own value)
// subject to, for each constraint "m <= b" (or ">="),
//     c(z) = (m(z) - b) / max(|b|, 1e-12)   (or (b - m(z)) / ...)  <= 0,
// where J and m are the worst over the plants evaluated (the nominal one, and with robust:
// the perturbed ones): max over plants of s J and of c. A run that throws or reports a
// non-finite or missing metric makes the evaluation fail (infeasible).
#include "design/tune.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <regex>
#include <sstream>

#include "rtmanip/solvers/optimize.hpp"
#include "rtmanip/solvers/solver_error.hpp"
#include "runner/divergence.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split_path(const std::string& p) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto dot = p.find('.', start);
    out.push_back(p.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return out;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.size() <= 9 && s.find_first_not_of("0123456789") == std::string::npos;
}

/// The number the scenario gives at a dotted path (list items by index), or nothing when
/// the key is absent. `where` locates errors (a path that runs into a scalar).
std::optional<double> scenario_number(const io::Params& root, const std::string& path,
                                      const io::Params& where, const std::string& where_key) {
  const std::vector<std::string> segs = split_path(path);
  io::Params cur = root;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string& seg = segs[i];
    if (seg.empty()) where.fail(where_key, "'" + path + "' has an empty key");
    const bool last = i + 1 == segs.size();
    if (last) {
      if (!cur.has(seg)) return std::nullopt;
      if (cur.is_list(seg) || cur.is_mapping(seg))
        where.fail(where_key,
                   "'" + path +
                       "' is a list or a mapping: name one number (a list item by index, e.g. " +
                       path + ".0)");
      return cur.number(seg);
    }
    const std::string& next = segs[i + 1];
    if (cur.is_list(seg) && is_index(next)) {
      const std::size_t idx = std::stoul(next);
      if (i + 2 == segs.size()) {
        const std::vector<double> v = cur.numbers(seg);
        if (idx >= v.size())
          where.fail(where_key, "'" + path + "': index " + next + " is past the end of the list");
        return v[idx];
      }
      const std::vector<io::Params> items = cur.list(seg);
      if (idx >= items.size())
        where.fail(where_key, "'" + path + "': index " + next + " is past the end of the list");
      cur = items[idx];
      ++i;
      continue;
    }
    if (cur.is_mapping(seg)) {
      cur = cur.child(seg);
      continue;
    }
    if (!cur.has(seg)) return std::nullopt;
    where.fail(where_key, "'" + path + "': '" + seg + "' holds a value, not a mapping or a list");
  }
  return std::nullopt;
}

const std::vector<std::string>& global_algorithms() {
  static const std::vector<std::string> v{"GN_ISRES", "GN_DIRECT_L", "none"};
  return v;
}
const std::vector<std::string>& local_algorithms() {
  static const std::vector<std::string> v{"LN_BOBYQA", "LN_COBYLA", "AUGLAG", "none"};
  return v;
}

TuneMetric read_objective(const io::Params& t) {
  TuneMetric m;
  m.where = t.path("objective");
  if (t.is_mapping("objective")) {
    const io::Params o = t.child("objective");
    m.metric = o.text("metric");
    m.maximize = o.choice("direction", {"minimize", "maximize"}, "minimize") == "maximize";
    m.where = o.path("metric");
  } else {
    const std::string name = t.text("objective");
    if (name == "settling_time") {
      m.metric = "settling_time_s";
    } else if (name == "ise" || name == "iae" || name == "itae") {
      m.metric = name;
    } else {
      t.fail("objective",
             "must be ise, iae, itae, settling_time or {metric: <name>, direction: "
             "minimize|maximize}, got '" +
                 name + "'");
    }
  }
  if (m.metric.empty()) t.fail("objective", "names no metric");
  return m;
}

TuneMetric parse_constraint(const io::Params& t, const std::string& text, std::size_t index) {
  static const std::regex re(R"(^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=)\s*([-+0-9.eE]+)\s*$)");
  std::smatch m;
  const std::string where = "constraints";
  if (!std::regex_match(text, m, re))
    t.fail(where, "item " + std::to_string(index) +
                      ": expected '<metric> <= <number>' or '<metric> >= <number>', got '" + text +
                      "'");
  TuneMetric c;
  c.metric = m[1];
  c.upper_bound = m[2] == "<=";
  c.text = text;
  c.where = t.path(where) + "[" + std::to_string(index) + "]";
  try {
    const std::string bound_text = m[3];
    std::size_t used = 0;
    c.bound = std::stod(bound_text, &used);
    if (used != bound_text.size() || !std::isfinite(c.bound)) throw std::invalid_argument("bound");
  } catch (const std::exception&) {
    t.fail(where, "item " + std::to_string(index) + ": the bound '" + std::string(m[3]) +
                      "' is not a finite number");
  }
  return c;
}

}  // namespace

TuneSpec read_tune(const io::Scenario& sc) {
  TuneSpec s;
  const io::Params t = sc.root.child("tune");
  // parameters: {<dotted key>: [lower, upper]}
  //          or {<dotted key>: {bounds: [l, u], scale: linear|log}}
  const io::Params ps = t.named_entries("parameters");
  for (const std::string& key : ps.keys()) {
    TuneParameter p;
    p.key = key;
    std::vector<double> b;
    if (ps.is_mapping(key)) {
      const io::Params e = ps.child(key);
      b = e.numbers("bounds", 2);
      p.log_scale = e.choice("scale", {"linear", "log"}, "linear") == "log";
      if (!(b[0] < b[1])) e.fail("bounds", "needs lower < upper");
      if (p.log_scale && !(b[0] > 0.0)) e.fail("scale", "a log scale needs bounds > 0");
    } else {
      b = ps.numbers(key, 2);
      if (!(b[0] < b[1])) ps.fail(key, "needs [lower, upper] with lower < upper");
    }
    p.lower = b[0];
    p.upper = b[1];
    for (const auto& q : s.parameters)
      if (q.key == key) ps.fail(key, "is named twice");
    const auto v = scenario_number(sc.root, key, ps, key);
    p.has_value = v.has_value();
    p.value = v.value_or(kNaN);
    s.parameters.push_back(p);
  }
  if (s.parameters.empty()) t.fail("parameters", "names no parameter");
  if (s.parameters.size() > 32) t.fail("parameters", "at most 32 parameters");
  s.objective = read_objective(t);
  if (t.has("constraints")) {
    if (!t.is_list("constraints"))
      t.fail("constraints", "expected a list of '<metric> <= <number>' strings");
    const auto items = t.texts("constraints");
    for (std::size_t i = 0; i < items.size(); ++i)
      s.constraints.push_back(parse_constraint(t, items[i], i));
  }
  if (auto r = t.optional_child("robust")) {
    const io::Params pe = r->named_entries("perturbations");
    for (const std::string& key : pe.keys()) {
      TunePerturbation p;
      p.key = key;
      const io::Params e = pe.child(key);
      const bool rel = e.has("relative"), abs = e.has("absolute");
      if (rel == abs) e.fail("", "give exactly one of relative: or absolute:");
      p.relative = rel;
      p.amount = rel ? e.non_negative("relative") : e.non_negative("absolute");
      if (rel && !(p.amount < 1.0)) e.fail("relative", "must be < 1 (the value keeps its sign)");
      const auto v = scenario_number(sc.root, key, pe, key);
      if (!v)
        pe.fail(key, "the scenario gives no value to perturb (write the key's nominal value)");
      p.nominal = *v;
      for (const auto& q : s.parameters)
        if (q.key == key) pe.fail(key, "is also a tuned parameter");
      s.perturbations.push_back(p);
    }
    if (s.perturbations.empty()) r->fail("perturbations", "names no perturbation");
    const long n = r->integer("samples", 8);
    if (n < 1 || n > 1000) r->fail("samples", "must be an integer in [1, 1000]");
    s.samples = static_cast<int>(n);
    const long seed = r->integer("seed", 1);
    if (seed < 0) r->fail("seed", "must be >= 0");
    s.robust_seed = static_cast<unsigned long>(seed);
  }
  const bool constrained = !s.constraints.empty();
  s.local = constrained ? "AUGLAG" : "LN_BOBYQA";
  if (auto a = t.optional_child("algorithm")) {
    s.global = a->choice("global", global_algorithms(), "GN_ISRES");
    s.local = a->choice("local", local_algorithms(), s.local);
    const long me = a->integer("max_evaluations", 400);
    if (me < 2 || me > 1000000) a->fail("max_evaluations", "must be an integer in [2, 1000000]");
    s.max_evaluations = static_cast<int>(me);
    const long ge = a->integer("global_evaluations", s.global == "none" ? 0 : me / 2);
    if (ge < 0 || ge > me) a->fail("global_evaluations", "must be in [0, max_evaluations]");
    s.global_evaluations = static_cast<int>(ge);
    const long seed = a->integer("seed", 1);
    if (seed < 0) a->fail("seed", "must be >= 0");
    s.seed = static_cast<unsigned long>(seed);
    s.xtol_rel = a->positive("xtol_rel", 1e-6);
    s.initial_step = a->positive("initial_step", 0.1);
    if (!(s.initial_step <= 1.0))
      a->fail("initial_step", "must be in (0, 1] (a fraction of each parameter's range)");
    const long pop = a->integer("population", 0);
    if (pop < 0 || pop > 100000)
      a->fail("population", "must be in [0, 100000] (0 = NLopt's default)");
    s.population = static_cast<int>(pop);
    if (s.global == "none") s.global.clear();
    if (s.local == "none") s.local.clear();
    if (s.global.empty() && s.local.empty())
      a->fail("global", "at least one of global: and local: must name an algorithm");
    if (s.global.empty()) s.global_evaluations = 0;
    if (s.local.empty()) s.global_evaluations = s.max_evaluations;
    if (s.local == "LN_BOBYQA" && constrained)
      a->fail("local", "LN_BOBYQA takes no constraints: use LN_COBYLA or AUGLAG");
  } else {
    s.global_evaluations = s.max_evaluations / 2;
  }
  return s;
}

namespace {

/// splitmix64: a small, fully specified generator, so that the perturbed plants are the
/// same on every platform for a given seed.
class SplitMix {
 public:
  explicit SplitMix(unsigned long seed) : s_(seed) {}
  double uniform_pm1() {  // in [-1, 1)
    s_ += 0x9e3779b97f4a7c15ULL;
    unsigned long long z = s_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return 2.0 * static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0) - 1.0;
  }

 private:
  unsigned long long s_;
};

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

struct PlantCase {
  std::vector<io::Override> overrides;  ///< the perturbation (empty: nominal)
  std::vector<double> values;           ///< the perturbed values, for the report
};

/// One point evaluated on every plant.
struct PointResult {
  bool ok = false;
  std::string failure;      ///< why not ok
  double objective = kNaN;  ///< worst J over the plants (max if minimised, min if maximised)
  std::vector<double> constraints;  ///< worst metric value of each constraint
  double objective_nominal = kNaN;
  std::vector<double> constraints_nominal;
  Result nominal;  ///< the nominal run's report
};

class Tuner {
 public:
  Tuner(io::Scenario sc, Options opt, TuneSpec spec)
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

  [[nodiscard]] double value_of(std::size_t i, double z) const {
    const TuneParameter& p = spec_.parameters[i];
    z = std::clamp(z, 0.0, 1.0);
    if (p.log_scale)
      return std::exp(std::log(p.lower) + z * (std::log(p.upper) - std::log(p.lower)));
    return p.lower + z * (p.upper - p.lower);
  }
  [[nodiscard]] double z_of(std::size_t i, double v) const {
    const TuneParameter& p = spec_.parameters[i];
    if (!std::isfinite(v)) return 0.5;
    v = std::clamp(v, p.lower, p.upper);
    if (p.log_scale)
      return (std::log(v) - std::log(p.lower)) / (std::log(p.upper) - std::log(p.lower));
    return (v - p.lower) / (p.upper - p.lower);
  }

  [[nodiscard]] std::vector<io::Override> overrides(const std::vector<double>& values) const {
    std::vector<io::Override> o;
    for (std::size_t i = 0; i < values.size(); ++i)
      o.push_back({spec_.parameters[i].key, io::override_number(values[i])});
    return o;
  }

  /// One closed-loop run (nominal or perturbed) with these overrides.
  Result run(const std::vector<io::Override>& o) const {
    io::OutputSet discard{std::filesystem::path()};
    return prepare_closed_loop(io::reload(sc_, o), opt_)->execute(discard);
  }

  /// The point `values` (parameter values; empty = the scenario's own) on every plant.
  PointResult evaluate(const std::vector<double>& values, bool keep_report = false) const {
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

  [[nodiscard]] bool meets(const std::vector<double>& worst_values) const {
    for (std::size_t c = 0; c < spec_.constraints.size(); ++c) {
      const TuneMetric& tc = spec_.constraints[c];
      if (tc.upper_bound ? !(worst_values[c] <= tc.bound) : !(worst_values[c] >= tc.bound))
        return false;
    }
    return true;
  }

  [[nodiscard]] const TuneSpec& spec() const noexcept { return spec_; }
  [[nodiscard]] const io::Scenario& scenario() const noexcept { return sc_; }
  [[nodiscard]] const std::vector<PlantCase>& plants() const noexcept { return plants_; }
  [[nodiscard]] bool progress() const noexcept { return show_progress_; }
  void set_progress(bool on) noexcept { show_progress_ = on; }

 private:
  io::Scenario sc_;
  Options opt_;
  TuneSpec spec_;
  std::vector<PlantCase> plants_;
  bool show_progress_ = false;
};

/// A number of the tuning report: 6 significant digits; "-" for NaN, "inf", "-inf".
std::string g(double v) { return std::isfinite(v) ? io::format_number(v, 6) : io::format_fixed(v); }

Result execute_tune(const Tuner& tuner, io::OutputSet& out) {
  const TuneSpec& spec = tuner.spec();
  const io::Scenario& sc = tuner.scenario();
  const std::size_t n = spec.parameters.size(), m = spec.constraints.size();

  // Before: the scenario's own values on every plant.
  const PointResult before = tuner.evaluate({});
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
    throw solvers::SolverError("NLopt", sc.file + ": tune",
                                 "no evaluated point meets the constraints (" +
                                     std::to_string(r.evaluations) + " evaluations, " +
                                     std::to_string(r.failed_evaluations) +
                                     " failed); the least violation was " + g(r.violation));
  }
  std::vector<double> tuned(n);
  for (std::size_t i = 0; i < n; ++i) tuned[i] = tuner.value_of(i, r.x[i]);
  const PointResult after = tuner.evaluate(tuned, true);
  if (!after.ok || !tuner.meets(after.constraints))
    throw solvers::SolverError("NLopt", sc.file + ": tune",
                                 "the tuned point did not evaluate as it did in the search");

  // The tuned scenario: the tuned values, its name + "_tuned", no tune: block.
  std::vector<io::Override> write = tuner.overrides(tuned);
  write.push_back({"name", sc.name + "_tuned"});
  if (sc.root.has("reference") && sc.root.is_mapping("reference")) {
    const io::Params ref = sc.root.child("reference");
    if (ref.has("file")) {
      std::filesystem::path p = ref.text("file");
      if (p.is_relative())
        write.push_back(
            {"reference.file",
             std::filesystem::absolute(std::filesystem::path(sc.file).parent_path() / p).string()});
    }
  }
  std::ostringstream head;
  head << "# Tuned by rtmanip tune from " << sc.file << ": " << spec.objective.metric << " "
       << g(before.objective_nominal) << " -> " << g(after.objective_nominal) << " (nominal plant)";
  head << "; " << r.evaluations << " evaluations";
  for (const auto& st : r.stages) head << "; " << st.algorithm << " " << st.status;
  head << ".\n# Tuned values:";
  for (std::size_t i = 0; i < n; ++i)
    head << " " << spec.parameters[i].key << " = " << io::override_number(tuned[i]);
  head << "\n";
  const std::string file_name = sc.name + "_tuned.yaml";
  out.stage(file_name, head.str() + io::scenario_yaml(sc, write, {"tune"}));

  Result res = after.nominal;
  json tj;
  json params = json::array();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = spec.parameters[i];
    params.push_back({{"key", p.key},
                      {"before", p.has_value ? number(p.value) : json(nullptr)},
                      {"after", tuned[i]},
                      {"lower", p.lower},
                      {"upper", p.upper},
                      {"scale", p.log_scale ? "log" : "linear"}});
  }
  tj["parameters"] = params;
  tj["objective"] = {{"metric", spec.objective.metric},
                     {"direction", spec.objective.maximize ? "maximize" : "minimize"},
                     {"before", number(before.objective)},
                     {"after", number(after.objective)},
                     {"before_nominal", number(before.objective_nominal)},
                     {"after_nominal", number(after.objective_nominal)}};
  json cons = json::array();
  for (std::size_t c = 0; c < m; ++c) {
    const auto& tc = spec.constraints[c];
    const double b = before.ok ? before.constraints[c] : kNaN;
    const bool met_before = before.ok && (tc.upper_bound ? b <= tc.bound : b >= tc.bound);
    cons.push_back({{"constraint", tc.text},
                    {"metric", tc.metric},
                    {"bound", tc.bound},
                    {"sense", tc.upper_bound ? "<=" : ">="},
                    {"before", number(b)},
                    {"after", number(after.constraints[c])},
                    {"met_before", met_before},
                    {"met_after", true}});
  }
  tj["constraints"] = cons;
  tj["evaluations"] = r.evaluations;
  tj["failed_evaluations"] = r.failed_evaluations;
  tj["runs_per_evaluation"] = tuner.plants().size();
  json stages = json::array();
  for (const auto& st : r.stages)
    stages.push_back({{"algorithm", st.algorithm},
                      {"nlopt_result", st.status},
                      {"evaluations", st.evaluations},
                      {"penalty", st.used_penalty}});
  tj["stages"] = stages;
  tj["nlopt_result"] = r.stages.empty() ? "" : r.stages.back().status;
  tj["seed"] = spec.seed;
  if (!spec.perturbations.empty()) {
    json plants = json::array();
    for (std::size_t k = 1; k < tuner.plants().size(); ++k) {
      json pj;
      for (std::size_t q = 0; q < spec.perturbations.size(); ++q)
        pj[spec.perturbations[q].key] = tuner.plants()[k].values[q];
      plants.push_back(pj);
    }
    tj["robust"] = {{"samples", spec.samples}, {"seed", spec.robust_seed}, {"plants", plants}};
  }
  tj["tuned_scenario"] = (out.directory() / file_name).string();
  tj["before_failed"] = before.ok ? json(nullptr) : json(before.failure);
  res.extra["tune"] = tj;

  std::ostringstream s;
  s << "tune: " << spec.objective.metric << " ("
    << (spec.objective.maximize ? "maximize" : "minimize")
    << (spec.perturbations.empty()
            ? ""
            : ", worst of " + std::to_string(tuner.plants().size()) + " plants")
    << ")\n";
  s << "  parameter                       before          after           bounds\n";
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = spec.parameters[i];
    char line[256];
    std::snprintf(line, sizeof line, "  %-30s  %-14s  %-14s  [%s, %s]%s\n", p.key.c_str(),
                  p.has_value ? g(p.value).c_str() : "(default)", g(tuned[i]).c_str(),
                  g(p.lower).c_str(), g(p.upper).c_str(), p.log_scale ? " log" : "");
    s << line;
  }
  s << "  objective " << spec.objective.metric << ": " << g(before.objective) << " -> "
    << g(after.objective);
  if (!spec.perturbations.empty())
    s << " (nominal plant " << g(before.objective_nominal) << " -> " << g(after.objective_nominal)
      << ")";
  s << "\n";
  for (std::size_t c = 0; c < m; ++c) {
    const auto& tc = spec.constraints[c];
    s << "  constraint " << tc.text << ": " << (before.ok ? g(before.constraints[c]) : "-")
      << " -> " << g(after.constraints[c]) << " (met)\n";
  }
  if (!before.ok) s << "  the scenario's own values fail: " << before.failure << "\n";
  s << "  " << r.evaluations << " evaluations (" << r.failed_evaluations << " failed), "
    << tuner.plants().size() << " run(s) each;";
  for (const auto& st : r.stages)
    s << " " << st.algorithm << (st.used_penalty ? " (penalty)" : "") << ": " << st.status
      << " after " << st.evaluations << ";";
  s << "\n  the tuned run:\n" << after.nominal.text;
  res.text = s.str();
  return res;
}

}  // namespace

std::unique_ptr<Job> prepare_tune(const io::Scenario& sc, const Options& opt) {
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
        ps.fail(p.key, "the scenario refuses " + g(v) + " for " + p.key + ": " + e.what());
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
        pe.fail(p.key, "the scenario refuses " + g(v) + " for " + p.key + ": " + e.what());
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
  return make_job([tuner](io::OutputSet& out) { return execute_tune(tuner, out); });
}

RTMANIP_REGISTER(command, CommandEntry{"tune", "tune", prepare_tune,
                                       [](const io::Scenario& sc) { (void)read_tune(sc); }});

}  // namespace rtmanip::cli
