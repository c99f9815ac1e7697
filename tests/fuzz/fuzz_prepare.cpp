// libFuzzer target for the prepare step of the command line: a fuzzed scenario is loaded,
// then each command's prepare (rtmanip run, analyze, modes: building the model, the
// controller, the reference and the loop, refusing impossible pairs) and
// Scenario::finish() run on it, as `rtmanip <command> --check` does.
//
// What must hold for every input:
//   - only io::ScenarioError (bad input, exit 2) or solvers::SolverError (a solver that
//     failed while preparing, exit 3) escapes; anything else reaches libFuzzer as a crash,
//     as do sanitizer reports and hangs;
//   - every error names its file first;
//   - a number that passes is finite: if prepare and finish accept the scenario, no key
//     they read holds .inf, .nan or a number that overflows (e.g. 1e999), in the file or
//     in a "#set key=value" line (applied as an override, as with --set).
// Built in the asan tree (clang) with -fsanitize=fuzzer; tests/fuzz/CMakeLists.txt runs it.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "rtmanip/io/scenario.hpp"
#include "rtmanip/solvers/solver_error.hpp"
#include "runner/registry.hpp"

namespace {

using rtmanip::io::ScenarioError;

/// A scalar that a number accessor would read as a non-finite double.
bool non_finite_number(const std::string& s) {
  if (s.empty()) return false;
  try {
    const double v = YAML::Node(s).as<double>();
    return !std::isfinite(v);
  } catch (const YAML::Exception&) {
  }
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && !std::isfinite(v);
}

/// Paths ("a.b[].c", as the key log writes them) of the non-finite scalars.
void collect(const YAML::Node& n, const std::string& path, std::set<std::string>& out, int depth) {
  if (depth > 32) return;
  if (n.IsScalar()) {
    if (non_finite_number(n.Scalar())) out.insert(path);
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) collect(n[i], path + "[]", out, depth + 1);
  } else if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      collect(it->second, path.empty() ? it->first.Scalar() : path + "." + it->first.Scalar(), out,
              depth + 1);
    }
  }
}

/// An override path "a.b.2.c" as the key log writes it: "a.b[].c".
std::string logged_path(const std::string& p) {
  std::string out, seg;
  auto flush = [&] {
    const bool index = !seg.empty() && seg.find_first_not_of("0123456789") == std::string::npos;
    if (index) {
      out += "[]";
    } else {
      out += (out.empty() ? "" : ".") + seg;
    }
    seg.clear();
  };
  for (char c : p) {
    if (c == '.') {
      flush();
    } else {
      seg += c;
    }
  }
  flush();
  return out;
}

void check_names_file(const ScenarioError& e) {
  if (e.file().empty() || std::string_view(e.what()).rfind(e.file(), 0) != 0) __builtin_trap();
}

std::vector<std::string>* g_read = nullptr;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static std::vector<std::string> read;
  g_read = &read;
  rtmanip::io::set_key_log([](const std::string& k) { g_read->push_back(k); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<rtmanip::io::Override> overrides;
  std::set<std::string> non_finite;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + start, end - start);
    if (line.rfind("#set ", 0) == 0) {
      try {
        overrides.push_back(rtmanip::io::parse_override(line.substr(5)));
        if (non_finite_number(overrides.back().value))
          non_finite.insert(logged_path(overrides.back().path));
      } catch (const ScenarioError& e) {
        check_names_file(e);
      }
    }
    start = end + 1;
  }
  try {
    collect(YAML::Load(text), "", non_finite, 0);
  } catch (const YAML::Exception&) {
  }
  for (const char* command : {"run", "analyze", "modes"}) {
    g_read->clear();
    try {
      const auto sc = rtmanip::io::load_scenario_text(text, "fuzz.yaml", overrides);
      rtmanip::cli::Options opt;
      opt.max_rows = 1000000;
      const auto job = rtmanip::cli::prepare(command, sc, opt);
      sc.finish();
      for (const auto& k : *g_read)
        if (non_finite.count(k) != 0) __builtin_trap();  // a non-finite number passed
    } catch (const ScenarioError& e) {
      check_names_file(e);
    } catch (const rtmanip::solvers::SolverError&) {
    }
  }
  return 0;
}
