// The shipped scenarios of seed 003: they carry the paper's Table 1 and Table 2 (in the
// documented reading, identical to paper_three_link_params()), and the CLI runs them:
// limits respected, X_f reached, bad input rejected with exit code 2.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"

#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/io/scenario.hpp"

namespace {
using namespace rtmanip;
namespace fs = std::filesystem;

const std::string kDir = std::string(RTMANIP_SOURCE_DIR) + "/config/near_min_time/";

TEST(NearMinTimeConfig, CaseFilesCarryTable2AsTheModelFactory) {
  const auto ref = paper_three_link_params<double>(GyrationAbout::link_origin);
  for (const char* f : {"case_a.yaml", "case_b.yaml", "case_c.yaml", "table3.yaml"}) {
    const io::Scenario sc = io::load_scenario(kDir + f);
    EXPECT_EQ(sc.model_type, "dh_arm");
    EXPECT_EQ(sc.controller_type, "near_min_time");
    EXPECT_DOUBLE_EQ(sc.sample_time_s, 0.010);
    EXPECT_EQ(sc.model.text("gyration_about"), "link_origin");
    const auto links = sc.model.list("links");
    ASSERT_EQ(links.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      const auto& l = ref.links[i];
      EXPECT_DOUBLE_EQ(links[i].number("a_m"), l.a) << f;
      EXPECT_NEAR(links[i].number("alpha_deg") * M_PI / 180.0, l.alpha, 1e-15);
      EXPECT_DOUBLE_EQ(links[i].number("mass_kg"), l.mass);
      const auto com = links[i].numbers("com_m", 3);
      for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(com[static_cast<std::size_t>(k)], l.com(k));
      // Inertia about the COM from the file's k^2 (about the frame origin) equals the factory's.
      const auto k2 = links[i].numbers("gyration_radius_sq_m2", 3);
      const Matrix3<double> Io = (l.mass * Vector3<double>(k2[0], k2[1], k2[2])).asDiagonal();
      const Matrix3<double> Ic = DhLink<double>::inertia_origin_to_com(Io, l.mass, l.com);
      EXPECT_LT((Ic - l.inertia_com).cwiseAbs().maxCoeff(), 1e-15);
    }
    const auto umax = sc.controller.numbers("u_max", 3);
    EXPECT_EQ(umax, (std::vector<double>{225.96, 225.96, 112.98}));
  }
}

TEST(NearMinTimeConfig, CaseFilesCarryTable1AndTable3) {
  struct Row {
    const char* file;
    std::vector<double> q0, qd0, qf, paper;
    double kr;
  };
  const Row rows[3] = {
      {"case_a.yaml",
       {-7.7, -24.8, 73.55},
       {2.03, 314.55, 1.41},
       {0, 0, 90},
       {120, 122, 105},
       156.4},
      {"case_b.yaml",
       {-10.62, -41.63, 81.16},
       {0.88, -98.41, 0.35},
       {0, -90, 180},
       {80, 100, 145},
       102.5},
      {"case_c.yaml",
       {-52.17, -71.55, 12.40},
       {0.56, 4.48, -35.8},
       {0, -90, 90},
       {135, 140, 130},
       220.9},
  };
  for (const Row& r : rows) {
    const io::Scenario sc = io::load_scenario(kDir + r.file);
    EXPECT_EQ(sc.model.numbers("initial_q_deg", 3), r.q0) << r.file;
    EXPECT_EQ(sc.model.numbers("initial_qdot_deg_s", 3), r.qd0) << r.file;
    const auto qf = sc.root.child("reference").numbers("value", 3);
    for (int k = 0; k < 3; ++k)
      EXPECT_DOUBLE_EQ(qf[static_cast<std::size_t>(k)],
                       r.qf[static_cast<std::size_t>(k)] * M_PI / 180.0)
          << r.file;
    const auto paper = sc.root.child("paper");
    EXPECT_EQ(paper.numbers("rise_time_ms", 3), r.paper) << r.file;
    EXPECT_DOUBLE_EQ(paper.number("kahn_roth_rise_time_ms"), r.kr);
  }
}

// End to end through the CLI binary of this build tree.
int run(const std::string& args, std::string& out) {
  const rtmanip::test::CliRun r = rtmanip::test::run_cli(args);
  out = r.out + r.err;
  return r.code;
}

// The computed Table 3 (ms) at T = 10, 15, 20 ms, and the paper's; see test_near_min_time.cpp.
constexpr double kComputed[3][3] = {
    {181.5236, 168.2799, 290.9876}, {189.1033, 184.1874, 276.3619}, {158.3274, 145.2078, 139.5922}};
constexpr double kPaper[3][3] = {{120, 122, 105}, {80, 100, 145}, {135, 140, 130}};

TEST(NearMinTimeConfig, CliRunsEveryCaseAtEveryPeriod) {
  const fs::path out_dir = fs::path(RTMANIP_BINARY_DIR) / "near_min_time_cli_test";
  const char* files[3] = {"case_a.yaml", "case_b.yaml", "case_c.yaml"};
  const char* periods[3] = {"0.010", "0.015", "0.020"};
  for (int ci = 0; ci < 3; ++ci) {
    const char* f = files[ci];
    for (int ti = 0; ti < 3; ++ti) {
      const char* T = periods[ti];
      std::string out;
      const int rc =
          run("run " + kDir + f + " --json --out " + out_dir.string() + " --set sample_time_s=" + T,
              out);
      ASSERT_EQ(rc, 0) << out;
      const auto j = nlohmann::json::parse(out);
      const auto& m = j.at("metrics");
      EXPECT_EQ(m.at("saturated_samples").get<long>(), 0) << f << " T " << T;
      EXPECT_LE(m.at("max_torque_ratio").get<double>(), 1.0);
      EXPECT_LT(m.at("final_state_error").get<double>(), 1e-6);
      // Pinned to +- one sample period, as in the controller tests.
      EXPECT_NEAR(m.at("rise_time_ms").get<double>(), kComputed[ci][ti], 1e3 * std::stod(T))
          << f << " T " << T << ": paper " << kPaper[ci][ti] << " ms";
      EXPECT_GT(m.at("eta_max").get<double>(), 0.0);
      ASSERT_EQ(j.at("outputs").size(), 1u);
      EXPECT_TRUE(fs::exists(j.at("outputs")[0].get<std::string>()));
    }
  }
  // The whole table: the computed rise times it reports, cell by cell, and its CSV.
  std::string out;
  ASSERT_EQ(run("run " + kDir + "table3.yaml --json --out " + out_dir.string(), out), 0) << out;
  const auto j = nlohmann::json::parse(out);
  const char* names[3] = {"A", "B", "C"};
  for (int ci = 0; ci < 3; ++ci)
    for (int ti = 0; ti < 3; ++ti) {
      const std::string key =
          std::string("rise_time_ms_") + names[ci] + "_T" + std::to_string(10 + 5 * ti) + "ms";
      EXPECT_NEAR(j.at("metrics").at(key).get<double>(), kComputed[ci][ti], 10.0 + 5.0 * ti)
          << key << ": paper " << kPaper[ci][ti] << " ms";
    }
  EXPECT_EQ(j.at("metrics").at("saturated_samples").get<long>(), 0);
  ASSERT_EQ(run("run " + kDir + "case_b.yaml --table --json --out " + out_dir.string(), out), 0)
      << out;
  const auto jb = nlohmann::json::parse(out);
  for (int ti = 0; ti < 3; ++ti) {
    const std::string key = "rise_time_ms_B_T" + std::to_string(10 + 5 * ti) + "ms";
    EXPECT_NEAR(jb.at("metrics").at(key).get<double>(), kComputed[1][ti], 10.0 + 5.0 * ti) << key;
  }
}

TEST(NearMinTimeConfig, CliRejectsBadInputWithExitCode2) {
  const fs::path out_dir = fs::path(RTMANIP_BINARY_DIR) / "near_min_time_cli_bad";
  fs::remove_all(out_dir);
  const std::string base = "run " + kDir + "case_a.yaml --out " + out_dir.string() + " ";
  const std::pair<const char*, const char*> cases[] = {
      {"--set sample_time_s=0", "sample_time_s"},
      {"--set sample_time_s=-0.01", "sample_time_s"},
      {"--set controller.u_max=[225.96,0,112.98]", "controller.u_max"},
      {"--set controller.u_max=[225.96,-1,112.98]", "controller.u_max"},
      {"--set reference.value=[0,.nan,1.57]", "reference.value"},
      {"--set controller.eta_max=1.5", "controller"},
      {"--set controller.selection=fastest", "selection"},
      {"--set model.gyration_about=centre", "gyration_about"},
      {"--set model.unknown_key=1", "unknown_key"},
      {"--set model.links.0.mass_kg=0", "mass_kg"},
  };
  for (const auto& [args, key] : cases) {
    std::string out;
    EXPECT_EQ(run(base + args, out), 2) << args << "\n" << out;
    EXPECT_NE(out.find(key), std::string::npos) << args << "\n" << out;
    EXPECT_FALSE(fs::exists(out_dir)) << args;
  }
}

}  // namespace
