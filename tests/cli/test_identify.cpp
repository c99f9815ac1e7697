// rtmanip identify as a user runs it, on the shipped Panda (config/serial_arm/panda.urdf):
//   - a record of the arm moving along a sum of sines (harmonics up to 0.5 Hz), written at
//     1 kHz with the run's column names (tau from the library's rnea + friction of the same
//     URDF, no noise), gives back the scenario model's 62 base parameters. The estimator
//     low-passes the record (10 Hz) and differentiates q' itself, so the torques it fits are
//     off by the filter's loss at 0.5 Hz, 1 - G = (tan(pi 0.5 h) / tan(pi 10 h))^4 = 6.2e-6,
//     and the central difference's (w h)^2 / 6 = 1.6e-6 relative; a least-squares solution
//     moves by at most its condition number kappa times the relative change of its data,
//     for the matrix and the right-hand side each (first order): the bound is
//     2 kappa (6.2e-6 + 1.6e-6) on |estimate - model| / |model| (2-norms), with kappa the
//     one the command reports;
//   - --out writes the parameter table, one row per base parameter;
//   - the refusals, each exit 2 with the file, line and column and nothing written: a
//     missing joint column, time that goes back, a cell that is no number, a record at rest
//     (the rank it excites), and a model that is no serial arm.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../serial_arm/arms.hpp"
#include "../solvers/sum_of_sines.hpp"
#include "cli_run.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using rtmanip::test::run_cli;

/// The columns a run of the Panda writes that identification reads.
std::vector<std::string> columns() {
  std::vector<std::string> c{"t_s"};
  for (const char* suffix : {"_rad", "_dot_rad_s", "_tau_Nm"})
    for (int j = 1; j <= 7; ++j) c.push_back("panda_joint" + std::to_string(j) + suffix);
  return c;
}

class IdentifyCli : public rtmanip::test::TempDirTest<> {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    std::ofstream(dir_ / "panda.yaml")
        << "name: panda_identify\nsample_time_s: 0.001\nduration_s: 1.0\nmodel:\n"
           "  type: serial_arm\n  urdf: "
        << RTMANIP_SOURCE_DIR << "/config/serial_arm/panda.urdf\n"
        << "  initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]\n";
    record_ = rtmanip::test::sum_of_sines(rtmanip::test::panda_from_urdf(), 10.0, 1e-3, 0.5);
  }
  /// The record as a CSV (q' included), every column but `drop`.
  fs::path write_csv(const std::string& name, const rtmanip::solvers::JointRecord& r,
                     const std::string& drop = "") const {
    const std::vector<std::string> cols = columns();
    std::ofstream out(dir_ / name);
    out.precision(17);
    std::string sep;
    for (const std::string& c : cols)
      if (c != drop) {
        out << sep << c;
        sep = ",";
      }
    out << "\n";
    for (Eigen::Index k = 0; k < r.t.size(); ++k) {
      std::vector<double> row{r.t(k)};
      for (const Eigen::MatrixXd* m : {&r.q, &r.qd, &r.tau})
        for (int j = 0; j < 7; ++j) row.push_back((*m)(k, j));
      sep.clear();
      for (std::size_t c = 0; c < cols.size(); ++c)
        if (cols[c] != drop) {
          out << sep << row[c];
          sep = ",";
        }
      out << "\n";
    }
    return dir_ / name;
  }
  rtmanip::solvers::JointRecord record_;
};

TEST_F(IdentifyCli, RecoversThePandasBaseParametersFromARecord) {
  write_csv("record.csv", record_);
  const auto r = run_cli("identify panda.yaml --data record.csv --out out --json", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("base_parameters").get<int>(), 62);
  EXPECT_EQ(j.at("standard_parameters").get<int>(), 91);
  EXPECT_EQ(j.at("samples").get<long>(), 10001);
  EXPECT_EQ(j.at("samples_used").get<long>(), 10001 - 2 * 50);  // fs / (2 fc) at each end
  EXPECT_TRUE(j.at("velocity_recorded").get<bool>());
  double err2 = 0, norm2 = 0;
  for (const json& p : j.at("parameters")) {
    const double m = p.at("model").get<double>(), e = p.at("estimate").get<double>();
    err2 += (e - m) * (e - m);
    norm2 += m * m;
  }
  const double kappa = j.at("condition").get<double>();
  const double bound = 2.0 * kappa * (6.2e-6 + 1.6e-6);
  EXPECT_LT(std::sqrt(err2 / norm2), bound) << "condition " << kappa;
  std::printf("relative error %.3g, bound %.3g (condition %.3g)\n", std::sqrt(err2 / norm2), bound,
              kappa);
  // The table: a header and one row per base parameter.
  std::ifstream table(dir_ / "out" / "identified_parameters.csv");
  std::string line;
  int lines = 0;
  std::getline(table, line);
  EXPECT_EQ(line, "name,model,estimate,std_dev");
  while (std::getline(table, line)) ++lines;
  EXPECT_EQ(lines, 62);
}

TEST_F(IdentifyCli, RefusesBadRecordsAtTheirLine) {
  const auto refused = [&](const std::string& csv, const std::string& expected,
                           const std::string& scenario = "panda.yaml") {
    SCOPED_TRACE(csv);
    const auto r = run_cli("identify " + scenario + " --data " + csv + " --out out", dir_);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out" / "identified_parameters.csv"));
  };
  write_csv("no_tau3.csv", record_, "panda_joint3_tau_Nm");
  refused("no_tau3.csv", "no_tau3.csv:1: panda_joint3_tau_Nm: no such column");

  rtmanip::solvers::JointRecord back = record_;
  back.t(300) = back.t(298);  // sample 300 is line 302
  write_csv("back.csv", back);
  refused("back.csv", "back.csv:302: the time is not strictly increasing");

  write_csv("text.csv", record_);
  { std::ofstream(dir_ / "text.csv", std::ios::app) << "1.0,abc" << std::string(20, ',') << "\n"; }
  refused("text.csv", "text.csv:10003: 'abc' is not a number");

  rtmanip::solvers::JointRecord still = record_;
  for (Eigen::Index k = 0; k < still.t.size(); ++k) {
    still.q.row(k) = record_.q.row(0);
    still.qd.row(k).setZero();
    still.tau.row(k) = record_.tau.row(0);
  }
  write_csv("still.csv", still);
  refused("still.csv", "excites rank");
  refused("still.csv", "of the 62 base parameters");

  refused("record.csv",
          "model.type: identification needs a serial arm (serial_arm); pendulum is none",
          std::string(RTMANIP_SOURCE_DIR) + "/config/pendulum/pd_step.yaml");
}

}  // namespace
