// The master_slave system through the rtmanip binary: analyze --json keys, the paper's
// numbers, --kp, and bad input (exit 2 and a message naming the key).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "temp_dir.hpp"

namespace {
namespace fs = std::filesystem;

const fs::path kConfig = fs::path(RTMANIP_SOURCE_DIR) / "config" / "master_slave";

struct CliRun {
  int status;
  std::string out;
};
CliRun invoke(const std::string& args) {
  const rtmanip::test::CliRun r = rtmanip::test::run_cli(args);
  return {r.code, r.out + r.err};
}

class MasterSlaveCli : public rtmanip::test::TempDirTest<> {};

TEST_F(MasterSlaveCli, AnalyzeSim1) {
  const CliRun r = invoke("analyze " + (kConfig / "sim1.yaml").string() +
                          " --json --kp 10 --kp 100 --out " + dir_.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k :
       {"open_loop_hz", "uncontrollable_modes_hz", "gains", "closed_loop_hz", "closed_loop_hz_at",
        "closed_loop_hz_rigid_drives_limit", "closed_loop_hz_kp_inf", "frf"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_NEAR(j["open_loop_hz"]["master"].get<double>(), 84.7, 0.05);
  ASSERT_EQ(j["uncontrollable_modes_hz"].size(), 1u);
  EXPECT_NEAR(j["uncontrollable_modes_hz"][0].get<double>(), 84.66, 0.01);
  EXPECT_NEAR(j["gains"]["Kp"].get<double>(), 1.32, 0.005);
  EXPECT_NEAR(j["gains"]["Kd"].get<double>(), 0.168, 0.0005);
  ASSERT_EQ(j["closed_loop_hz_at"].size(), 2u);
  EXPECT_EQ(j["closed_loop_hz_at"][1]["Kp"].get<double>(), 100.0);
  EXPECT_EQ(j["closed_loop_hz_at"][1]["hz"].size(), 4u);
  EXPECT_TRUE(j["frf"].contains("peak_hz"));
  EXPECT_TRUE(j["frf"].contains("bandwidth_hz"));
}

TEST_F(MasterSlaveCli, AnalyzeSim3TendonChoice) {
  const CliRun r = invoke("analyze " + (kConfig / "sim3_case1.yaml").string() + " --json --out " +
                          dir_.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("tendon_choice"));
  EXPECT_EQ(j["tendon_choice"]["Km"].get<double>(), 40.2);
  EXPECT_EQ(j["tendon_choice"]["Ks"].get<double>(), 296.2);
  EXPECT_EQ(j["uncontrollable_modes_hz"].size(), 0u);
  EXPECT_GT(j["sampled_loop"]["max_stable_sample_time_s"].get<double>(), 1e-4);
}

TEST_F(MasterSlaveCli, RunSim1MeasuresTheResidualOscillation) {
  const CliRun r =
      invoke("run " + (kConfig / "sim1.yaml").string() + " --json --out " + dir_.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["metrics"]["residual_oscillation_hz"].get<double>(), 84.7, 0.05);
}

TEST_F(MasterSlaveCli, BadInputIsRejected) {
  const std::pair<const char*, const char*> cases[] = {
      {"model.ks=-1", "model.ks"},
      {"model.j2=0", "model.j2"},
      {"controller.alpha=-0.1", "controller.alpha"},
      {"analysis.tendon_selection.catalog=[]", "analysis.tendon_selection.catalog"},
      {"model.bogus=1", "model.bogus"}};
  for (const auto& [set, key] : cases) {
    const rtmanip::test::CliRun r =
        rtmanip::test::run_cli("analyze " + (kConfig / "sim3_case1.yaml").string() + " --set " +
                               set + " --out " + dir_.string());
    EXPECT_EQ(r.code, 2) << set << ": " << r.err;
    EXPECT_NE(r.err.find("sim3_case1.yaml"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
