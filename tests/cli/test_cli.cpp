// The rtmanip command line, run as a user would: exit codes, messages naming the file, the
// line and the key, no output file on bad input, --set overrides, valid --json.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "slurp.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

using rtmanip::test::CliRun;
using rtmanip::test::slurp;

class Cli : public rtmanip::test::TempDirTest<> {
 protected:
  CliRun rtmanip(const std::string& args) const { return ::rtmanip::test::run_cli(args, dir_); }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  // Files under the output directory (none may exist after bad input).
  std::size_t output_files() const {
    const fs::path out = dir_ / "out";
    if (!fs::exists(out)) return 0;
    std::size_t n = 0;
    for (const auto& e : fs::recursive_directory_iterator(out)) n += e.is_regular_file() ? 1 : 0;
    return n;
  }
};

// A valid pendulum scenario; line numbers below refer to this text.
const std::string kGood =
    "name: cli_pendulum\n"                         // 1
    "description: test\n"                          // 2
    "sample_time_s: 0.001\n"                       // 3
    "duration_s: 0.5\n"                            // 4
    "integrator: rk4\n"                            // 5
    "model:\n"                                     // 6
    "  type: pendulum\n"                           // 7
    "  mass: 1.0\n"                                // 8
    "  length: 0.5\n"                              // 9
    "  damping: 0.05\n"                            // 10
    "reference: {type: constant, value: [0.8]}\n"  // 11
    "controller:\n"                                // 12
    "  type: pd\n"                                 // 13
    "  kp: 40.0\n"                                 // 14
    "  kd: 3.0\n";                                 // 15

std::string replace_line(const std::string& text, int line, const std::string& with) {
  std::istringstream in(text);
  std::string l, out;
  for (int i = 1; std::getline(in, l); ++i) out += (i == line ? with : l) + "\n";
  return out;
}

void expect_bad_input(const CliRun& r, const std::string& file, const std::string& line,
                      const std::string& key, const std::string& what) {
  ASSERT_FALSE(key.empty() || what.empty()) << "give the key and the message to look for";
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  if (!line.empty()) {
    EXPECT_NE(r.err.find(":" + line + ":"), std::string::npos) << r.err;
  }
  EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  // One message: a single line on stderr.
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(Cli, GoodScenarioRunsAndWritesCsvWithUnits) {
  const auto f = write("good.yaml", kGood);
  const CliRun r = rtmanip("run '" + f.string() + "' --out out");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path csv = dir_ / "out" / "cli_pendulum_timeseries.csv";
  ASSERT_TRUE(fs::exists(csv));
  const std::string text = slurp(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "t_s,theta_rad,omega_rad_per_s,theta_ref_rad,torque_Nm,faults");
  // 0.5 s at 1 ms: samples 0..500 inclusive, plus the header.
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 502);
  EXPECT_EQ(output_files(), 1u);  // no temporary left behind
}

TEST_F(Cli, JsonIsValidAndComplete) {
  const auto f = write("good.yaml", kGood);
  const CliRun r = rtmanip("run '" + f.string() + "' --json --out out");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws (fails the test) if invalid
  for (const char* k :
       {"scenario", "model", "controller", "sample_time_s", "integrator", "metrics", "outputs"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["scenario"], "cli_pendulum");
  EXPECT_EQ(j["model"], "pendulum");
  EXPECT_EQ(j["controller"], "pd");
  EXPECT_DOUBLE_EQ(j["sample_time_s"].get<double>(), 0.001);
  EXPECT_TRUE(j["metrics"].is_object());
  EXPECT_TRUE(j["metrics"]["final_theta_rad"].is_number());
  ASSERT_EQ(j["outputs"].size(), 1u);
  EXPECT_TRUE(fs::exists(dir_ / j["outputs"][0].get<std::string>()));
}

TEST_F(Cli, SetOverridesChangeTheRun) {
  const auto f = write("good.yaml", kGood);
  const CliRun a = rtmanip("run '" + f.string() + "' --json --out out");
  const CliRun b = rtmanip("run '" + f.string() +
                           "' --json --out out --set reference.value=[0.4] --set duration_s=1.0");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_DOUBLE_EQ(jb["duration_s"].get<double>(), 1.0);
  // The PD loop settles near (not at) the set point: a halved set point halves the angle
  // roughly; the two runs must differ clearly.
  EXPECT_LT(jb["metrics"]["final_theta_rad"].get<double>(), 0.45);
  EXPECT_GT(ja["metrics"]["final_theta_rad"].get<double>(), 0.6);
}

TEST_F(Cli, IntegratorOptionSelectsCvode) {
  const auto f = write("good.yaml", kGood);
  const CliRun rk = rtmanip("run '" + f.string() + "' --json --out out");
  // RK4 at 1 ms is converged here (10 substeps change the result by < 1e-12), so CVODE at
  // rtol 1e-12 must agree to 1e-8; at its default rtol it is ~1e-6 away after 500 restarts.
  const CliRun cv = rtmanip(
      "run '" + f.string() +
      "' --json --out out --integrator cvode --set cvode.rtol=1e-12 --set cvode.atol=1e-14");
  ASSERT_EQ(cv.code, 0) << cv.err;
  const auto jr = nlohmann::json::parse(rk.out), jc = nlohmann::json::parse(cv.out);
  EXPECT_EQ(jc["integrator"], "cvode");
  EXPECT_NEAR(jr["metrics"]["final_theta_rad"].get<double>(),
              jc["metrics"]["final_theta_rad"].get<double>(), 1e-8);
}

TEST_F(Cli, UnknownKeyNamesFileLineAndKey) {
  const auto f = write("bad.yaml", replace_line(kGood, 9, "  lenght: 0.5"));
  const CliRun r = rtmanip("run '" + f.string() + "' --out out");
  // 'length' is now missing, and that is reported first (it is read before the finish).
  expect_bad_input(r, "bad.yaml", "6", "model.length", "missing required key");
  const auto g = write("bad2.yaml", kGood + "  extra_gain: 2.0\n");
  const CliRun r2 = rtmanip("run '" + g.string() + "' --out out");
  expect_bad_input(r2, "bad2.yaml", "16", "controller.extra_gain", "unknown key");
  EXPECT_EQ(output_files(), 0u);
}

TEST_F(Cli, UnknownTopLevelKeyIsRejected) {
  const auto f = write("bad.yaml", kGood + "sample_time: 0.01\n");
  const CliRun r = rtmanip("run '" + f.string() + "' --out out");
  expect_bad_input(r, "bad.yaml", "16", "sample_time", "unknown key");
  EXPECT_EQ(output_files(), 0u);
}

TEST_F(Cli, WrongTypeNamesFileLineAndKey) {
  const auto f = write("bad.yaml", replace_line(kGood, 8, "  mass: heavy"));
  const CliRun r = rtmanip("run '" + f.string() + "' --out out");
  expect_bad_input(r, "bad.yaml", "8", "model.mass", "expected a number");
  EXPECT_EQ(output_files(), 0u);
}

TEST_F(Cli, MissingFileIsBadInput) {
  const CliRun r = rtmanip("run no_such_scenario.yaml --out out");
  expect_bad_input(r, "no_such_scenario.yaml", "", "(file)", "no such scenario file");
  EXPECT_EQ(output_files(), 0u);
}

TEST_F(Cli, NonPositiveSampleTimeIsBadInput) {
  for (const char* v : {"-0.001", "0", "0.0"}) {
    const auto f = write("bad.yaml", replace_line(kGood, 3, std::string("sample_time_s: ") + v));
    const CliRun r = rtmanip("run '" + f.string() + "' --out out");
    expect_bad_input(r, "bad.yaml", "3", "sample_time_s", "must be > 0");
  }
  EXPECT_EQ(output_files(), 0u);
}

TEST_F(Cli, NanParameterIsBadInput) {
  const auto f = write("bad.yaml", replace_line(kGood, 10, "  damping: .nan"));
  const CliRun r = rtmanip("run '" + f.string() + "' --out out");
  expect_bad_input(r, "bad.yaml", "10", "model.damping", "finite");
  EXPECT_EQ(output_files(), 0u);
}

TEST_F(Cli, BadSetValueNamesTheKeyAndTheOption) {
  const auto f = write("good.yaml", kGood);
  const CliRun r = rtmanip("run '" + f.string() + "' --out out --set model.mass=-2");
  expect_bad_input(r, "good.yaml", "", "model.mass", "--set");
  const CliRun r2 = rtmanip("run '" + f.string() + "' --out out --set noequals");
  EXPECT_EQ(r2.code, 2);
  EXPECT_NE(r2.err.find("key.path=value"), std::string::npos) << r2.err;
  const CliRun r3 = rtmanip("run '" + f.string() + "' --out out --set model.colour=red");
  expect_bad_input(r3, "good.yaml", "", "model.colour", "unknown key");
  EXPECT_EQ(output_files(), 0u);
}

TEST_F(Cli, OversizedSetIndexIsBadInput) {
  // Found by fuzz_scenario: the index used to escape the loader as std::out_of_range.
  const auto f = write("good.yaml", kGood);
  const CliRun r =
      rtmanip("run '" + f.string() +
              "' --out out --set model.extra=[1,2] --set model.extra.99999999999999999999=1");
  expect_bad_input(r, "good.yaml", "", "model.extra.99999999999999999999", "not an index");
  EXPECT_EQ(output_files(), 0u);
}

TEST_F(Cli, YamlSyntaxErrorNamesTheLine) {
  // A tab where YAML allows none, on line 9: the parser stops there.
  const auto f = write("bad.yaml", replace_line(kGood, 9, "\tlength: 0.5"));
  const CliRun r = rtmanip("run '" + f.string() + "' --out out");
  expect_bad_input(r, "bad.yaml", "9", "(syntax)", "illegal tab when looking for indentation");
  EXPECT_EQ(output_files(), 0u);
}

TEST_F(Cli, UnknownModelTypeIsBadInput) {
  const auto f = write("bad.yaml", replace_line(kGood, 7, "  type: helicopter"));
  const CliRun r = rtmanip("run '" + f.string() + "' --out out");
  expect_bad_input(r, "bad.yaml", "7", "model.type", "unknown model type");
  EXPECT_EQ(output_files(), 0u);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// feedback_linearization's parameter_errors: (one error per parameter and joint) against
// the group errors it can spell: seed 001's 5 % pattern (every group -5 %) given joint by
// joint is the same estimate, to the last bit (both are 1 + (-0.05) of the same doubles).
TEST_F(Cli, ParameterErrorsByJointReproduceTheGroupPattern) {
  const std::string base =
      slurp(fs::path(RTMANIP_SOURCE_DIR) / "config/armature_arm/table1_err5_payload0.yaml");
  const auto groups_at = base.find("  parameter_error: 0.05\n");
  const auto groups_end = base.find("reference:", groups_at);
  ASSERT_NE(groups_at, std::string::npos);
  ASSERT_NE(groups_end, std::string::npos);
  const auto with = [&](const std::string& block) {
    return base.substr(0, groups_at) + block + base.substr(groups_end);
  };
  const std::string all =
      "  parameter_errors: {masses: -0.05, lengths: [-0.05, -0.05, -0.05], resistance: -0.05,\n"
      "                     inductance: -0.05, back_emf: -0.05, torque_constant: -0.05, "
      "rotor_inertia: -0.05}\n";
  const auto run = [&](const std::string& name, const std::string& text) {
    const CliRun r =
        rtmanip("run '" + write(name, text).string() + "' --json --out out --set duration_s=0.5");
    EXPECT_EQ(r.code, 0) << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out).at("metrics") : nlohmann::json::object();
  };
  const auto groups = run("groups.yaml", base);
  const auto joints = run("joints.yaml", with(all));
  ASSERT_FALSE(groups.empty());
  EXPECT_EQ(groups.at("max_error_deg"), joints.at("max_error_deg"));
  EXPECT_EQ(groups.at("final_error_deg"), joints.at("final_error_deg"));
  // One parameter of one joint off alone moves that run.
  std::string one = all;
  one.replace(one.find("masses: -0.05"), 13, "masses: [0, 0, 0.05]");
  const auto moved = run("one.yaml", with(one));
  EXPECT_NE(groups.at("final_error_deg"), moved.at("final_error_deg"));
  // An error outside (-1, 1), and both forms at once, are bad input at the key.
  const auto bad_text =
      with(std::string(all).replace(all.find("back_emf: -0.05"), 15, "back_emf: -1.00"));
  expect_bad_input(rtmanip("run '" + write("bad.yaml", bad_text).string() + "' --out out"),
                   "bad.yaml", "", "controller.parameter_errors.back_emf", "(-1, 1)");
  const auto both = with(all + "  parameter_error: 0.05\n");
  expect_bad_input(rtmanip("run '" + write("both.yaml", both).string() + "' --out out"),
                   "both.yaml", "", "controller.parameter_errors", "either");
}

TEST_F(Cli, IntegralActionRemovesTheStaticErrorOfTheTable1Run) {
  // config/armature_arm/table1_integral_err5_payload0.yaml: Table 1's 5 %, 0 kg run with
  // controller.integral, to 10 s. Cross-checked against the library's run of the same law on
  // the closed-form arm (tests/armature_arm/test_integral.cpp, Table1WithIntegralAction):
  // over the 2 s move the max error and the error at T = 2 s agree to its pins' 1e-3 deg.
  // The plain law on the same run settles at its static error k1 e1 = D_c^-1 (P - P_c)
  // (18.2 and 10.8 deg on joints 2 and 3, documented to 0.1 deg; none on joint 1). With
  // integral action the rest point has no static error: what is left at 10 s is the move's
  // transient decayed for 8 s at the loop's slowest rate, 0.89 1/s here (test_integral.cpp),
  // e^(-8 x 0.89) = 8e-4 of the error at T (9.7 and 15.6 deg, at most 1.5 times the static
  // error): about 1e-3 of the static error, so at most a hundredth of it on joints 2 and 3,
  // analog and sampled. On joint 1 the scale is the joint's own largest error over the move.
  const fs::path file =
      fs::path(RTMANIP_SOURCE_DIR) / "config/armature_arm/table1_integral_err5_payload0.yaml";
  const auto run = [&](const std::string& extra) {
    const CliRun r = rtmanip("run '" + file.string() + "' --json --out out" + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  };
  const auto move = run(" --set duration_s=2.0");
  ASSERT_FALSE(move.empty());
  // The placed gains: (s^3 + 10 s^2 + 300 s + 1000)(s + p), p the real root's magnitude.
  const auto& ig = move.at("integral_gains");
  const double p = ig.at("k0")[0].get<double>() / 1000.0;
  EXPECT_NEAR(((-p + 10.0) * -p + 300.0) * -p + 1000.0, 0.0, 1e-9);
  EXPECT_NEAR(ig.at("k3")[0].get<double>(), 10.0 + p, 1e-12);
  EXPECT_NEAR(ig.at("k2")[0].get<double>(), 300.0 + 10.0 * p, 1e-9);
  EXPECT_NEAR(ig.at("k1")[0].get<double>(), 1000.0 + 300.0 * p, 1e-9);
  const double pin_max[3] = {8.555, 14.758, 36.067}, pin_at_t[3] = {-7.1575, 9.6972, -15.5994};
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(move.at("metrics").at("max_error_deg")[j].get<double>(), pin_max[j], 1e-3)
        << "joint " << j + 1;
    EXPECT_NEAR(move.at("metrics").at("error_at_T_deg")[j].get<double>(), pin_at_t[j], 1e-3)
        << "joint " << j + 1;
  }
  const double plain_static[3] = {0.0, 18.2, 10.8};
  for (const std::string implementation : {"analog", "sampled"}) {
    const std::string impl = " --set controller.implementation=" + implementation;
    const auto integral = run(impl);
    const auto plain = run(impl + " --set controller.integral=false");
    ASSERT_FALSE(integral.empty());
    ASSERT_FALSE(plain.empty());
    EXPECT_FALSE(plain.contains("integral_gains"));
    for (int j = 0; j < 3; ++j) {
      const double e_plain = plain.at("metrics").at("final_error_deg")[j].get<double>();
      const double e_integral = integral.at("metrics").at("final_error_deg")[j].get<double>();
      EXPECT_NEAR(e_plain, plain_static[j], 0.05) << implementation << ", joint " << j + 1;
      const double scale = plain_static[j] != 0.0 ? std::abs(e_plain) : pin_max[j];
      EXPECT_LT(std::abs(e_integral), 1e-2 * scale) << implementation << ", joint " << j + 1;
    }
  }
  // Bad input at the key: integral_pole without integral, three eigenvalues for four.
  expect_bad_input(rtmanip("run '" + file.string() +
                           "' --out out --set controller.integral=false "
                           "--set controller.integral_pole=5"),
                   "table1_integral_err5_payload0.yaml", "", "controller.integral_pole",
                   "integral: true");
  expect_bad_input(
      rtmanip("run '" + file.string() + "' --out out --set controller.integral_pole=-1"),
      "table1_integral_err5_payload0.yaml", "", "controller.integral_pole", "> 0");
}

TEST_F(Cli, AnalyzeCertifiesTheLawWithIntegralAction) {
  // rtmanip analyze on the integral scenario: condition 1 for the fourth-order A_c beside
  // the plain law's. The added eigenvalue (-3.61) lies left of the paper's complex pair
  // (-3.19 +- 16.3j), so both A_c have the same stability margin; the certificate is
  // positive and, like the plain law's, far below the 5 % of the run.
  const fs::path file =
      fs::path(RTMANIP_SOURCE_DIR) / "config/armature_arm/table1_integral_err5_payload0.yaml";
  const CliRun r = rtmanip("analyze '" + file.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto m = nlohmann::json::parse(r.out).at("metrics");
  EXPECT_NEAR(m.at("integral_max_real_eigenvalue_ac").get<double>(),
              m.at("max_real_eigenvalue_ac").get<double>(), 1e-9);
  EXPECT_LT(m.at("integral_lyapunov_residual").get<double>(), 1e-8);
  const double certified = m.at("integral_max_certified_uncertainty").get<double>();
  EXPECT_GT(certified, 0.0);
  EXPECT_LT(certified, 0.05);
  EXPECT_FALSE(m.at("integral_robust_condition_holds").get<bool>());
  std::printf("certified delta: plain %.4g, integral %.4g\n",
              m.at("max_certified_uncertainty").get<double>(), certified);
}

TEST_F(Cli, BadCommandLineIsBadInput) {
  EXPECT_EQ(rtmanip("run --no-such-option").code, 2);
  EXPECT_EQ(rtmanip("frobnicate").code, 2);
  EXPECT_EQ(rtmanip("run --integrator leapfrog").code, 2);
}

TEST_F(Cli, DefaultScenarioRunsWithNoFile) {
  const CliRun r = rtmanip("run --json --out out");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["outputs"].empty());
  EXPECT_NE(j["file"].get<std::string>().find("embedded default"), std::string::npos);
  // The default is the flexible link's 0 -> 45 deg position control (seed 000, section 7).
  EXPECT_EQ(j["scenario"], "flexible_link_position_pid");
  EXPECT_EQ(j["controller"], "modified_pid");
  EXPECT_TRUE(j["metrics"]["tip_reverse_motion"].get<bool>());
}

TEST_F(Cli, ListShowsShippedScenarios) {
  const CliRun r = rtmanip("list --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  bool found = false;
  for (const auto& s : j["scenarios"]) {
    EXPECT_FALSE(s.contains("error")) << s.dump();  // every shipped scenario loads
    found = found || s["file"] == "pendulum/pd_step.yaml";
  }
  EXPECT_TRUE(found);
}

}  // namespace

namespace {
// Every scenario shipped in config/ parses and validates (all keys known, all values in
// range) for at least one of the commands.
TEST_F(Cli, EveryShippedScenarioValidates) {
  const fs::path config = fs::path(RTMANIP_SOURCE_DIR) / "config";
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(config)) {
    if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
    ++n;
    std::string errors;
    bool ok = false;
    for (const char* cmd : {"run", "analyze", "modes"}) {
      const CliRun r = rtmanip(std::string(cmd) + " --check '" + e.path().string() + "'");
      if (r.code == 0) {
        ok = true;
        break;
      }
      errors += r.err;
    }
    EXPECT_TRUE(ok) << e.path() << ":\n" << errors;
  }
  EXPECT_GE(n, 2u);
  EXPECT_EQ(output_files(), 0u);
}
}  // namespace
