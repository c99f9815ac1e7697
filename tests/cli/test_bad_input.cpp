// Bad input, table-driven: every case must exit 2 with ONE line on stderr that names the
// file, the line and the key (or the command-line option), and leave no output behind.
// Scenario cases edit a shipped scenario in the file itself (not through --set), so that
// the line number is checked against the file the user would have.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "slurp.hpp"
#include "temp_dir.hpp"

namespace {
namespace fs = std::filesystem;
using rtmanip::test::run_cli;
using rtmanip::test::slurp;

struct Edited {
  std::string text;
  int line = 0;  ///< 1-based line of the edit
};

/// A shipped scenario with the first occurrence of `from` replaced by `to`.
Edited edit(const std::string& config, const std::string& from, const std::string& to) {
  Edited e;
  e.text = slurp(fs::path(RTMANIP_SOURCE_DIR) / "config" / config);
  const auto at = e.text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << config << " has no '" << from << "'";
    return e;
  }
  e.line = 1 + static_cast<int>(
                   std::count(e.text.begin(), e.text.begin() + static_cast<long>(at), '\n'));
  e.text.replace(at, from.size(), to);
  return e;
}

struct Case {
  std::string name;
  std::string config;  ///< shipped scenario to edit ("" = none)
  std::string from, to;
  std::string key;   ///< must appear in the message (key path or option)
  std::string what;  ///< must appear in the message (never empty: "" is in every message)
  std::string args;  ///< extra arguments
  bool check_line = true;
};

// Test names in ctest's list: the case's name, not its bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class BadInput : public rtmanip::test::TempDirTest<::testing::TestWithParam<Case>> {};

std::size_t files_under(const fs::path& d) {
  if (!fs::exists(d) || !fs::is_directory(d)) return 0;
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(d)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

TEST_P(BadInput, ExitsTwoWithOneLineNamingFileLineAndKeyAndWritesNothing) {
  const Case& c = GetParam();
  ASSERT_FALSE(c.key.empty()) << "a case must name the key its message holds";
  ASSERT_FALSE(c.what.empty()) << "a case must give the message it must contain";
  std::string scenario = "pendulum/pd_step.yaml";
  int line = 0;
  if (!c.config.empty()) {
    const Edited e = edit(c.config, c.from, c.to);
    line = e.line;
    scenario = (dir_ / (c.name + ".yaml")).string();
    std::ofstream(scenario) << e.text;
  } else if (c.name == "empty_file") {
    scenario = (dir_ / "empty.yaml").string();
    std::ofstream{scenario};
  } else if (c.name == "directory_as_scenario") {
    scenario = (dir_ / "a_directory").string();
    fs::create_directories(scenario);
  }
  if (c.name == "out_is_a_file") std::ofstream(dir_ / "out") << "keep me\n";
  const std::string out = c.args.find("--out") == std::string::npos ? " --out out" : "";
  const auto r = run_cli("run '" + scenario + "'" + out + " " + c.args, dir_);

  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_EQ(r.err.rfind("rtmanip: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(c.key), std::string::npos) << "key '" << c.key << "' in: " << r.err;
  EXPECT_NE(r.err.find(c.what), std::string::npos) << "'" << c.what << "' in: " << r.err;
  if (!c.config.empty() || c.name == "empty_file" || c.name == "directory_as_scenario") {
    EXPECT_NE(r.err.find(fs::path(scenario).filename().string()), std::string::npos) << r.err;
  }
  if (line > 0 && c.check_line) {
    EXPECT_NE(r.err.find(":" + std::to_string(line) + ":"), std::string::npos)
        << "line " << line << " in: " << r.err;
  }
  if (c.name == "out_is_a_file") {
    EXPECT_EQ(slurp(dir_ / "out"), "keep me\n");
  } else {
    EXPECT_EQ(files_under(dir_ / "out"), 0u);
  }
  EXPECT_TRUE(r.out.empty()) << r.out;
}

const std::vector<Case> kCases = {
    {"out_is_a_file", "", "", "", "--out", "not a directory", "--out out"},
    {"out_cannot_be_created", "", "", "", "--out", "cannot create", "--out /proc/rtmanip_no/out"},
    {"empty_file", "", "", "", "(document)", "mapping", ""},
    {"directory_as_scenario", "", "", "", "a_directory", "is a directory", ""},
    {"infinite_number", "pendulum/pd_step.yaml", "duration_s: 5.0", "duration_s: .inf",
     "duration_s", "finite", ""},
    {"overflowing_number", "pendulum/pd_step.yaml", "duration_s: 5.0", "duration_s: 1e999",
     "duration_s", "expected a number", ""},
    {"wrong_type_at_top_level", "pendulum/pd_step.yaml", "sample_time_s: 0.001",
     "sample_time_s: [0.001]", "sample_time_s", "expected a number", ""},
    {"zero_duration", "pendulum/pd_step.yaml", "duration_s: 5.0", "duration_s: 0", "duration_s",
     "must be > 0", ""},
    {"duration_below_one_sample", "pendulum/pd_step.yaml", "duration_s: 5.0", "duration_s: 0.0004",
     "duration_s", "one sample", ""},
    {"output_over_the_row_limit", "pendulum/pd_step.yaml", "duration_s: 5.0", "duration_s: 1.0e6",
     "duration_s", "record_every", ""},
    {"zero_substeps_in_the_file", "pendulum/pd_step.yaml", "substeps: 1", "substeps: 0", "substeps",
     "must be an integer in [1, 100000]", ""},
    {"yaml_syntax_error", "pendulum/pd_step.yaml", "  length: 0.5", "\tlength: 0.5", "(syntax)",
     "end of map not found", ""},
    {"unknown_model_type", "pendulum/pd_step.yaml", "type: pendulum", "type: helicopter",
     "model.type", "unknown model type", ""},
    // A negative mass (or inertia, where the model has no mass) for every model.
    {"negative_mass_pendulum", "pendulum/pd_step.yaml", "mass: 1.0", "mass: -1.0", "model.mass",
     "must be > 0, got -1", ""},
    {"negative_mass_flexible_link", "flexible_link/position_pid.yaml", "end_mass: 3.21640e-3",
     "end_mass: -3.21640e-3", "model.end_mass", "must be >= 0, got -0.0032164", ""},
    {"negative_mass_armature_arm", "armature_arm/sampled_1ms_exact.yaml", "mass2_kg: 10.0",
     "mass2_kg: -10.0", "model.mass2_kg", "must be > 0, got -10", ""},
    {"negative_inertia_master_slave", "master_slave/sim1.yaml", "j1: 318.5e-6", "j1: -318.5e-6",
     "model.j1", "j1 (master link inertia) must be finite and > 0", ""},
    {"negative_mass_dh_arm", "near_min_time/case_a.yaml", "mass_kg: 13.1339", "mass_kg: -13.1339",
     "model.links[0].mass_kg", "must be > 0, got -13.1339", ""},
};

INSTANTIATE_TEST_SUITE_P(Cli, BadInput, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace

namespace {

// Exit 3: a solver that fails names itself, its flag and the time, and nothing is written.
TEST(SolverFailure, CvodeOutOfStepsExitsThreeNamingFlagAndTime) {
  const fs::path dir = rtmanip::test::fresh_test_dir();
  const Edited e =
      edit("pendulum/pd_step.yaml", "substeps: 1", "substeps: 1\ncvode: {max_steps: 1}");
  std::ofstream(dir / "cvode.yaml") << e.text;
  const auto r = run_cli("run cvode.yaml --integrator cvode --out out", dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(r.err.rfind("rtmanip: solver failed: CVODE: CV_TOO_MUCH_WORK at t = ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(files_under(dir / "out"), 0u);
  fs::remove_all(dir);
}

}  // namespace
