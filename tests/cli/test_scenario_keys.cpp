// docs/scenarios.md names every scenario key the code reads: every shipped scenario (and
// config/combos/) is prepared by each command that takes it, with RTMANIP_KEY_LOG set, and
// each key path the loader reports must appear in the page in backticks (a parent block
// counts as documented when a key below it is).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "temp_dir.hpp"

namespace {
namespace fs = std::filesystem;

std::set<std::string> documented_keys() {
  std::ifstream f(fs::path(RTMANIP_SOURCE_DIR) / "docs" / "scenarios.md");
  std::stringstream s;
  s << f.rdbuf();
  const std::string text = s.str();
  std::set<std::string> keys;
  const std::regex code("`([A-Za-z_][A-Za-z0-9_.\\[\\]]*)`");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), code); it != std::sregex_iterator();
       ++it)
    keys.insert((*it)[1]);
  return keys;
}

bool is_documented(const std::string& key, const std::set<std::string>& doc) {
  if (doc.count(key)) return true;
  for (const auto& d : doc)  // a parent block of a documented key
    if (d.size() > key.size() && d.compare(0, key.size(), key) == 0 &&
        (d[key.size()] == '.' || d[key.size()] == '['))
      return true;
  return false;
}

TEST(ScenarioKeys, EveryKeyTheCodeReadsIsDocumented) {
  const fs::path log = rtmanip::test::fresh_test_dir() / "keys.log";
  ASSERT_EQ(::setenv("RTMANIP_KEY_LOG", log.c_str(), 1), 0);
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(RTMANIP_SOURCE_DIR) / "config")) {
    if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
    ++files;
    for (const char* cmd : {"run", "run --table", "analyze", "modes"})
      (void)rtmanip::test::run_cli(std::string(cmd) + " --check '" + e.path().string() + "'");
  }
  ::unsetenv("RTMANIP_KEY_LOG");
  ASSERT_GT(files, 20u);
  std::ifstream in(log);
  std::set<std::string> read;
  for (std::string k; std::getline(in, k);)
    if (!k.empty()) read.insert(k);
  fs::remove(log);
  ASSERT_GT(read.size(), 100u) << "the key log stayed (almost) empty";
  const std::set<std::string> doc = documented_keys();
  for (const auto& k : read)
    EXPECT_TRUE(is_documented(k, doc)) << k << " is read but not in docs/scenarios.md";
}

}  // namespace
