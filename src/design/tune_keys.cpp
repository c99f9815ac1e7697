// The tune: block of a scenario, read and checked without a run (read_tune, tune.hpp): the
// parameters and their bounds (each key's value in the scenario, the search's start), the
// objective, the constraints' syntax, robust: perturbations and the algorithm: settings.
// Errors are ScenarioErrors naming the file, the line and the key. The command itself is
// in tune.cpp.
#include "design/tune.hpp"

#include <cmath>
#include <optional>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "design/tune_detail.hpp"

namespace rtmanip::cli {
namespace tune_detail {
namespace {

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
}  // namespace tune_detail

TuneSpec read_tune(const io::Scenario& sc) {
  using tune_detail::global_algorithms;
  using tune_detail::kNaN;
  using tune_detail::local_algorithms;
  using tune_detail::parse_constraint;
  using tune_detail::read_objective;
  using tune_detail::scenario_number;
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

}  // namespace rtmanip::cli
