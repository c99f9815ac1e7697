#include "sweep.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "command.hpp"
#include "divergence.hpp"
#include "rtmanip/solvers/solver_error.hpp"

namespace rtmanip::cli {
namespace {

[[noreturn]] void bad(const std::string& option, const std::string& key, const std::string& msg) {
  throw io::ScenarioError(option, 0, key, msg);
}

/// A finite number filling all of `s`, or a ScenarioError.
double parse_number(const std::string& option, const std::string& key, const std::string& s) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() || !std::isfinite(v))
    bad(option, key, "'" + s + "' is not a finite number");
  return v;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto at = s.find(sep, start);
    out.push_back(trim(s.substr(start, at == std::string::npos ? std::string::npos : at - start)));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

/// "key=rest": the key (checked like a --set path) and the rest.
std::pair<std::string, std::string> key_and_spec(const std::string& option,
                                                 const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    bad(option, text,
        "expected key.path=" + std::string(option == "--grid" ? "lo:hi:n" : "distribution(...)"));
  const std::string key = trim(text.substr(0, eq));
  try {
    (void)io::parse_override(key + "=0");
  } catch (const io::ScenarioError&) {
    bad(option, key, "not a key path (e.g. controller.kp or model.masses.0)");
  }
  return {key, trim(text.substr(eq + 1))};
}

double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

double normal01(std::mt19937_64& g) {
  const double u1 = uniform01(g), u2 = uniform01(g);
  return std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

double grid_value(const SweepAxis& a, long i) {
  if (a.n == 1) return a.a;
  if (i == a.n - 1) return a.b;
  return a.a + (a.b - a.a) * static_cast<double>(i) / static_cast<double>(a.n - 1);
}

/// "file:line: key: message" -> "message" (what a ScenarioError adds in front).
std::string bare_message(const io::ScenarioError& e) {
  std::string prefix =
      e.file() + ":" + (e.line() > 0 ? std::to_string(e.line()) + ":" : std::string());
  if (!e.key().empty()) prefix += " " + e.key() + ":";
  prefix += " ";
  std::string m = e.what();
  if (m.rfind(prefix, 0) == 0) m = m.substr(prefix.size());
  const std::string set_note = " (value given with --set)",
                    set_unknown = "unknown key (given with --set)";
  if (m == set_unknown) return "unknown key";
  if (m.size() > set_note.size() &&
      m.compare(m.size() - set_note.size(), set_note.size(), set_note) == 0)
    m.erase(m.size() - set_note.size());
  return m;
}

}  // namespace

SweepAxis parse_grid(const std::string& text) {
  SweepAxis a;
  a.option = "--grid";
  a.text = text;
  a.kind = SweepAxis::Kind::grid;
  const auto [key, spec] = key_and_spec(a.option, text);
  a.key = key;
  const auto parts = split(spec, ':');
  if (parts.size() != 3) bad(a.option, key, "expected lo:hi:n, got '" + spec + "'");
  a.a = parse_number(a.option, key, parts[0]);
  a.b = parse_number(a.option, key, parts[1]);
  std::size_t used = 0;
  long n = 0;
  try {
    n = std::stol(parts[2], &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != parts[2].size() || n < 1 || n > 100000000)
    bad(a.option, key,
        "the number of points must be an integer in [1, 1e8], got '" + parts[2] + "'");
  a.n = n;
  if (a.a > a.b) bad(a.option, key, "lo must be <= hi, got " + parts[0] + " > " + parts[1]);
  if (a.n == 1 && a.a != a.b) bad(a.option, key, "one point needs lo == hi");
  if (a.n > 1 && a.a == a.b) bad(a.option, key, "lo == hi needs one point");
  return a;
}

SweepAxis parse_random(const std::string& text) {
  SweepAxis a;
  a.option = "--random";
  a.text = text;
  const auto parsed = key_and_spec(a.option, text);
  const std::string& key = parsed.first;
  const std::string& spec = parsed.second;
  a.key = key;
  const auto open = spec.find('(');
  if (open == std::string::npos || spec.back() != ')')
    bad(a.option, key,
        "expected normal(mu,sigma), uniform(lo,hi) or relative(delta), got '" + spec + "'");
  const std::string dist = trim(spec.substr(0, open));
  const auto args = split(spec.substr(open + 1, spec.size() - open - 2), ',');
  const auto want = [&](std::size_t n) {
    if (args.size() != n)
      bad(a.option, key,
          dist + " takes " + std::to_string(n) + " argument" + (n == 1 ? "" : "s") + ", got '" +
              spec + "'");
  };
  if (dist == "normal") {
    want(2);
    a.kind = SweepAxis::Kind::normal;
    a.a = parse_number(a.option, key, args[0]);
    a.b = parse_number(a.option, key, args[1]);
    if (a.b < 0) bad(a.option, key, "sigma must be >= 0");
  } else if (dist == "uniform") {
    want(2);
    a.kind = SweepAxis::Kind::uniform;
    a.a = parse_number(a.option, key, args[0]);
    a.b = parse_number(a.option, key, args[1]);
    if (!(a.a < a.b)) bad(a.option, key, "uniform(lo,hi) needs lo < hi");
  } else if (dist == "relative") {
    want(1);
    a.kind = SweepAxis::Kind::relative;
    a.a = parse_number(a.option, key, args[0]);
    if (!(a.a >= 0 && a.a < 1)) bad(a.option, key, "relative(delta) needs 0 <= delta < 1");
  } else {
    bad(a.option, key, "unknown distribution '" + dist + "' (normal, uniform, relative)");
  }
  return a;
}

std::vector<SweepSample> make_samples(const std::vector<SweepAxis>& axes,
                                      const std::vector<double>& nominal, long samples,
                                      unsigned long long seed) {
  std::vector<std::size_t> grids, randoms;
  for (std::size_t i = 0; i < axes.size(); ++i)
    (axes[i].kind == SweepAxis::Kind::grid ? grids : randoms).push_back(i);
  long points = 1;
  for (std::size_t g : grids) points *= axes[g].n;
  const long per_point = randoms.empty() ? 1 : samples;
  std::mt19937_64 engine(seed);
  std::vector<SweepSample> out;
  out.reserve(static_cast<std::size_t>(points * per_point));
  std::vector<long> index(grids.size(), 0);
  for (long p = 0; p < points; ++p) {
    // index: the grid point's digits, the last grid fastest.
    long rest = p;
    for (std::size_t k = grids.size(); k-- > 0;) {
      index[k] = rest % axes[grids[k]].n;
      rest /= axes[grids[k]].n;
    }
    for (long r = 0; r < per_point; ++r) {
      SweepSample s;
      s.values.assign(axes.size(), 0.0);
      for (std::size_t k = 0; k < grids.size(); ++k)
        s.values[grids[k]] = grid_value(axes[grids[k]], index[k]);
      for (std::size_t i : randoms) {
        const SweepAxis& a = axes[i];
        switch (a.kind) {
          case SweepAxis::Kind::normal: s.values[i] = a.a + a.b * normal01(engine); break;
          case SweepAxis::Kind::uniform: s.values[i] = a.a + (a.b - a.a) * uniform01(engine); break;
          case SweepAxis::Kind::relative:
            s.values[i] = nominal[i] * (1.0 + a.a * (2.0 * uniform01(engine) - 1.0));
            break;
          case SweepAxis::Kind::grid: break;
        }
      }
      for (std::size_t i = 0; i < axes.size(); ++i)
        s.overrides.push_back({axes[i].key, io::override_number(s.values[i])});
      out.push_back(std::move(s));
    }
  }
  return out;
}

std::vector<SweepSample> plan_sweep(const io::Scenario& sc, const std::vector<SweepAxis>& axes,
                                    long samples, unsigned long long seed, const Options& options) {
  bool any_random = false;
  std::set<std::string> keys;
  for (const SweepAxis& a : axes) {
    any_random = any_random || a.kind != SweepAxis::Kind::grid;
    if (!keys.insert(a.key).second) bad(a.option, a.key, "the key is swept twice");
  }
  if (axes.empty()) bad("--grid", "", "give at least one --grid or --random axis");
  if (any_random && samples < 1) bad("--samples", "", "random axes need --samples N (N >= 1)");
  if (!any_random && samples != 0)
    bad("--samples", "", "--samples draws random axes; there is no --random");
  long total = 1;
  for (const SweepAxis& a : axes)
    if (a.kind == SweepAxis::Kind::grid) total *= a.n;
  if (any_random) total *= samples;
  if (total > 100000000)
    bad("--samples", "", "the sweep would have " + std::to_string(total) + " samples (limit 1e8)");

  std::vector<double> nominal(axes.size(), 0.0), centre(axes.size(), 0.0);
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const SweepAxis& a = axes[i];
    if (a.kind == SweepAxis::Kind::relative) {
      const auto v = io::number_at(sc, a.key);
      if (!v) bad(a.option, a.key, "relative(delta) needs a number at " + a.key + " in " + sc.file);
      nominal[i] = *v;
    }
    centre[i] = a.kind == SweepAxis::Kind::relative ? nominal[i] : a.a;
  }
  // Prepare the scenario with each axis at its ends (grid, uniform, relative) or centre
  // (normal), the others at their first values: a bad key or range stops before any run.
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const SweepAxis& a = axes[i];
    std::vector<double> probes{centre[i]};
    if (a.kind == SweepAxis::Kind::grid || a.kind == SweepAxis::Kind::uniform) probes = {a.a, a.b};
    if (a.kind == SweepAxis::Kind::relative)
      probes = {nominal[i] * (1 - a.a), nominal[i] * (1 + a.a)};
    for (double v : probes) {
      std::vector<io::Override> o;
      for (std::size_t j = 0; j < axes.size(); ++j)
        o.push_back({axes[j].key, io::override_number(j == i ? v : centre[j])});
      try {
        Options quiet = options;
        quiet.warnings = false;  // the scenario itself was prepared, and warned about, once
        (void)prepare_command("run", io::reload(sc, o), quiet);
      } catch (const io::ScenarioError& e) {
        // Named after the axis of the key at fault (the one varied if it is none of them).
        std::size_t at = i;
        for (std::size_t j = 0; j < axes.size(); ++j)
          if (axes[j].key == e.key()) at = j;
        throw io::ScenarioError(e.file(), e.line(), e.key(),
                                bare_message(e) + " (" + axes[at].option + " " + axes[at].text +
                                    ", at " + o[at].value + ")");
      }
    }
  }
  return make_samples(axes, nominal, any_random ? samples : 0, seed);
}

void flatten_metrics(const nlohmann::json& v, const std::string& prefix,
                     std::vector<std::pair<std::string, nlohmann::json>>& out) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it)
      flatten_metrics(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i)
      flatten_metrics(v[i], prefix + "." + std::to_string(i), out);
  } else {
    out.emplace_back(prefix, v);
  }
}

SampleOutcome run_sample(const io::Scenario& sc, const std::vector<io::Override>& overrides,
                         const Options& options) {
  SampleOutcome out;
  try {
    Options quiet = options;
    quiet.warnings = false;
    const PreparedCommand p = prepare_command("run", io::reload(sc, overrides), quiet);
    const MemoryRun r = run_in_memory(p, false);
    flatten_metrics(r.report["metrics"], "", out.metrics);
  } catch (const io::ScenarioError& e) {
    out.error = e.what();
  } catch (const solvers::SolverError& e) {
    out.error = std::string("solver failed: ") + e.what();
  } catch (const DivergedError& e) {
    out.error = std::string(e.what()) + "; " + e.cause();
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  if (!out.error.empty()) out.metrics.clear();
  return out;
}

std::vector<SampleOutcome> run_sweep(const io::Scenario& sc,
                                     const std::vector<SweepSample>& samples,
                                     const Options& options, int jobs,
                                     const std::function<void(long, long)>& progress) {
  const long total = static_cast<long>(samples.size());
  std::vector<SampleOutcome> out(samples.size());
  std::atomic<long> next{0}, done{0}, failed{0};
  std::mutex m;
  std::condition_variable cv;
  const auto work = [&] {
    for (long i = next++; i < total; i = next++) {
      SampleOutcome o = run_sample(sc, samples[static_cast<std::size_t>(i)].overrides, options);
      if (!o.error.empty()) ++failed;
      out[static_cast<std::size_t>(i)] = std::move(o);
      {
        std::lock_guard<std::mutex> lock(m);
        ++done;
      }
      cv.notify_one();
    }
  };
  const long n_threads = std::max(1L, std::min<long>(jobs, total));
  std::vector<std::thread> pool;
  for (long t = 0; t < n_threads; ++t) pool.emplace_back(work);
  {
    std::unique_lock<std::mutex> lock(m);
    while (done.load() < total) {
      cv.wait_for(lock, std::chrono::milliseconds(200));
      if (progress && done.load() < total) {
        lock.unlock();
        progress(done.load(), failed.load());
        lock.lock();
      }
    }
  }
  for (auto& t : pool) t.join();
  if (progress) progress(total, failed.load());
  return out;
}

std::vector<std::string> metric_columns(const std::vector<SampleOutcome>& outcomes) {
  std::vector<std::string> cols;
  std::set<std::string> seen;
  for (const auto& o : outcomes)
    for (const auto& [k, v] : o.metrics)
      if (seen.insert(k).second) cols.push_back(k);
  return cols;
}

namespace {

std::string csv_cell(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number_unsigned()) return std::to_string(v.get<unsigned long long>());
  if (v.is_number()) return io::override_number(v.get<double>());
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string sweep_csv(const std::vector<SweepAxis>& axes, const std::vector<SweepSample>& samples,
                      const std::vector<SampleOutcome>& outcomes) {
  const std::vector<std::string> mcols = metric_columns(outcomes);
  std::string s = "sample";
  for (const auto& a : axes) s += "," + csv_cell(a.key);
  for (const auto& c : mcols) s += "," + csv_cell(c);
  s += ",error\n";
  for (std::size_t i = 0; i < samples.size(); ++i) {
    s += std::to_string(i);
    for (double v : samples[i].values) s += "," + io::override_number(v);
    const SampleOutcome& o = outcomes[i];
    for (const auto& c : mcols) {
      s += ",";
      for (const auto& [k, v] : o.metrics)
        if (k == c) {
          s += csv_cell(v);
          break;
        }
    }
    s += "," + csv_cell(o.error) + "\n";
  }
  return s;
}

}  // namespace rtmanip::cli
