// libFuzzer target for the scenario loader and the --set override parser.
//
// The input is a scenario text. Every line that starts with "#set " (a YAML comment, so the
// document stays the same) is also given to parse_override() and, when it parses, applied
// as an override. The loaded document is then walked with every typed accessor of Params.
// The only exception the loader may throw is rtmanip::io::ScenarioError; anything else
// escapes and libFuzzer reports it as a crash, as it does for sanitizer reports and hangs.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "rtmanip/io/scenario.hpp"

namespace {

using rtmanip::io::Params;
using rtmanip::io::ScenarioError;

template <class F>
void tolerate(F&& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    // Every error names where it is: the message must start with the file name.
    if (e.file().empty() || std::string_view(e.what()).rfind(e.file(), 0) != 0) __builtin_trap();
  }
}

void walk(const Params& p, int depth) {
  if (depth > 8) return;
  std::vector<std::string> keys;
  tolerate([&] { keys = p.keys(); });
  for (const auto& k : keys) {
    tolerate([&] { (void)p.number(k); });
    tolerate([&] { (void)p.positive(k, 1.0); });
    tolerate([&] { (void)p.non_negative(k); });
    tolerate([&] { (void)p.integer(k, 3); });
    tolerate([&] { (void)p.text(k); });
    tolerate([&] { (void)p.boolean(k, false); });
    tolerate([&] { (void)p.numbers(k); });
    tolerate([&] { (void)p.numbers(k, 3); });
    tolerate([&] { (void)p.choice(k, {"a", "rk4"}, "a"); });
    tolerate([&] { walk(p.child(k), depth + 1); });
    tolerate([&] {
      for (const auto& item : p.list(k)) walk(item, depth + 1);
    });
    tolerate([&] { p.fail(k, "fuzz"); });
  }
  tolerate([&] { p.finish(); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<rtmanip::io::Override> overrides;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + start, end - start);
    if (line.rfind("#set ", 0) == 0) {
      tolerate([&] { overrides.push_back(rtmanip::io::parse_override(line.substr(5))); });
    }
    start = end + 1;
  }
  tolerate([&] {
    const auto s = rtmanip::io::load_scenario_text(text, "fuzz.yaml", overrides);
    walk(s.root, 0);
    s.finish();
  });
  return 0;
}
