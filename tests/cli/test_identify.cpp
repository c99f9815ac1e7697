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
//   - --consistent on a record with 1 N m of torque noise: the parameters it reports have
//     every link's pseudo-inertia positive semi-definite and friction >= 0, and lie no
//     farther from the estimate (in its standard deviations) than the model's own; the
//     identified.urdf it writes reads back to them and loads as a scenario's model; a
//     noise-free --validation record is predicted by the model to the filter's error and
//     worse by the noisy estimate; --validation without --data and a validation CSV
//     without a column are refused;
//   - controller.model: computed torque on another URDF's model than the plant's; the same
//     file gives the same run, a heavier link 7 with armature the steady error
//     K_p M' e = g - g';
//   - the refusals, each exit 2 with the file, line and column and nothing written: a
//     missing joint column, time that goes back, a cell that is no number, a record at rest
//     (the rank it excites), and a model that is no serial arm;
//   - without --data, the shipped Panda identification scenario: its run simulated and
//     measured with noise, the errors against the truth, their coverage by the standard
//     deviations and the validation run (below), and its identify: block's refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../serial_arm/arms.hpp"
#include "../solvers/sum_of_sines.hpp"
#include "cli_run.hpp"
#include "temp_dir.hpp"
#include "rtmanip/models/serial_arm_regressor.hpp"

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

std::string config_file(const std::string& name) {
  return std::string(RTMANIP_SOURCE_DIR) + "/config/" + name;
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
  // fs / (2 fc) dropped at each end, then every round(0.6 fs / fc)-th kept
  EXPECT_EQ(j.at("samples_used").get<long>(), (10001 - 2 * 50 - 1) / 60 + 1);
  EXPECT_EQ(j.at("decimation").get<long>(), 60);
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

TEST_F(IdentifyCli, ConsistentParametersBehindANoisyEstimate) {
  // Torque noise of 1 N m on every joint leaves the weakly excited base parameters far enough
  // from the truth that no physical arm has them; --consistent gives the nearest one that does.
  rtmanip::solvers::JointRecord noisy = record_;
  rtmanip::test::add_torque_noise(noisy, 1.0, 5);
  write_csv("noisy.csv", noisy);
  // A second record, noise-free and of a smaller amplitude, to validate on (not fitted).
  write_csv("valid.csv",
            rtmanip::test::sum_of_sines(rtmanip::test::panda_from_urdf(), 6.0, 1e-3, 0.3));
  const auto r = run_cli(
      "identify panda.yaml --data noisy.csv --validation valid.csv --consistent --out out --json",
      dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  // The validation record: the scenario's model is its truth, so it predicts the torques
  // but for the filter's and the differences' errors (below 1e-3 N m at these torques); the
  // noisy estimate and its consistent projection do worse.
  const json& v = j.at("validation");
  ASSERT_TRUE(v.is_object());
  EXPECT_EQ(v.at("data").get<std::string>(), "valid.csv");
  EXPECT_EQ(v.at("samples_used").get<long>(), (6001 - 2 * 50 - 1) / 60 + 1);
  EXPECT_NEAR(v.at("duration_s").get<double>(), 6.0, 1e-9);
  for (std::size_t k = 0; k < 7; ++k) {
    const double model = v.at("torque_rms_model")[k].get<double>();
    EXPECT_LT(model, 1e-3) << k;
    EXPECT_GT(v.at("torque_rms")[k].get<double>(), model) << k;
    EXPECT_GT(v.at("torque_rms_consistent")[k].get<double>(), model) << k;
  }
  // --validation scores a recorded fit only; a validation CSV without a joint's column is
  // refused at its header.
  const auto alone = run_cli("identify panda.yaml --validation valid.csv", dir_);
  EXPECT_EQ(alone.code, 2);
  EXPECT_NE(alone.err.find("--validation"), std::string::npos) << alone.err;
  write_csv("valid_bad.csv", record_, "panda_joint4_tau_Nm");
  const auto bad = run_cli("identify panda.yaml --data noisy.csv --validation valid_bad.csv", dir_);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("valid_bad.csv:1"), std::string::npos) << bad.err;
  const json& c = j.at("consistent");
  ASSERT_TRUE(c.is_object());
  EXPECT_TRUE(c.at("moved").get<bool>());
  EXPECT_EQ(c.at("status").get<std::string>(), "converged");
  for (const json& l : c.at("least_eigenvalue")) EXPECT_GE(l.get<double>(), -1e-12);
  ASSERT_EQ(c.at("standard_parameters").size(), 91u);
  for (std::size_t i = 70; i < 91; ++i)  // armature, viscous and Coulomb friction
    EXPECT_GE(c.at("standard_parameters")[i].at("consistent").get<double>(), 0.0) << i;
  // Nearest: no farther from the estimate than the scenario model's own base parameters.
  double prior2 = 0, moved2 = 0;
  for (const json& p : j.at("parameters")) {
    const double s = p.at("std_dev").get<double>(), e = p.at("estimate").get<double>();
    prior2 += std::pow((p.at("model").get<double>() - e) / s, 2);
    moved2 += std::pow((p.at("consistent").get<double>() - e) / s, 2);
  }
  EXPECT_NEAR(std::sqrt(moved2), c.at("distance_sigma").get<double>(), 1e-9 * std::sqrt(moved2));
  EXPECT_LE(std::sqrt(moved2), std::sqrt(prior2));
  std::printf("moved %.4g standard deviations (the model: %.4g), %d Newton steps, %.3g s\n",
              std::sqrt(moved2), std::sqrt(prior2), c.at("iterations").get<int>(),
              c.at("seconds").get<double>());
  std::ifstream table(dir_ / "out" / "identified_parameters.csv");
  std::string line;
  std::getline(table, line);
  EXPECT_EQ(line, "name,model,estimate,std_dev,consistent");
  std::ifstream standard(dir_ / "out" / "consistent_standard_parameters.csv");
  std::getline(standard, line);
  EXPECT_EQ(line, "name,model,consistent");
  int lines = 0;
  while (std::getline(standard, line)) ++lines;
  EXPECT_EQ(lines, 91);

  // identified.urdf: the scenario's arm with these parameters. Read back by the loader, its
  // links' and friction's standard parameters are the reported ones (17 digits: rounding of
  // the centre-of-mass form only), and the armature, which URDF cannot hold, is in its
  // opening comment; it is a model a scenario can name.
  const fs::path urdf = dir_ / "out" / "identified.urdf";
  ASSERT_TRUE(fs::exists(urdf));
  EXPECT_TRUE(c.at("urdf").is_string());
  EXPECT_EQ(c.at("urdf_note").get<std::string>(), "");
  const rtmanip::SerialArmModel<7> back =
      rtmanip::test::checked(rtmanip::make_serial_arm_model<7>(rtmanip::io::load_urdf(urdf)));
  const auto pi = rtmanip::standard_parameters(back);
  double largest = 0.0;
  for (const json& p : c.at("standard_parameters"))
    largest = std::max(largest, std::abs(p.at("consistent").get<double>()));
  for (int i = 0; i < 91; ++i) {
    const double want =
        c.at("standard_parameters")[static_cast<std::size_t>(i)].at("consistent").get<double>();
    if (i >= 70 && i < 77)
      EXPECT_EQ(pi(i), 0.0) << i;  // the armature: not a URDF quantity
    else
      EXPECT_NEAR(pi(i), want, 1e-13 * largest) << i;
  }
  std::ifstream urdf_in(urdf);
  const std::string text((std::istreambuf_iterator<char>(urdf_in)), {});
  // The comment's armature list, read back: the reported values (17 digits: exactly).
  const std::string list = "controller.model.armature): [";
  const auto at = text.find(list);
  ASSERT_NE(at, std::string::npos);
  std::istringstream armature(text.substr(at + list.size(), text.find(']', at) - at - list.size()));
  for (std::size_t i = 70; i < 77; ++i) {
    double a = 0.0;
    armature >> a;
    if (i < 76) armature.ignore(1, ',');
    EXPECT_EQ(a, c.at("standard_parameters")[i].at("consistent").get<double>()) << i;
  }
  std::ofstream(dir_ / "identified.yaml")
      << "name: identified\nsample_time_s: 0.001\nduration_s: 0.1\nmodel:\n"
         "  type: serial_arm\n  urdf: out/identified.urdf\n";
  const auto dyn = run_cli("dynamics identified.yaml --json", dir_);
  EXPECT_EQ(dyn.code, 0) << dyn.err;
}

TEST_F(IdentifyCli, TheControllersModelIsAnotherUrdf) {
  // Computed torque holding the Panda at its ready pose (K_p = 400, K_d = 40, 3 s), with
  // controller.model naming the model it computes with. The same file gives the same run,
  // to the last bit. A model whose link 7 is 1 kg heavier than the plant's, with 0.1 kg m^2
  // of armature on every joint, leaves a steady error: at rest the plant needs g(q), the
  // law gives M'(q) K_p e + g'(q), so K_p M'(q) e = g(q) - g'(q) at the final q = q_d - e,
  // with M' (armature included) and g' the heavier model's.
  const std::string panda = rtmanip::test::arm_file("panda.urdf");
  std::ifstream in(panda);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string mass = "<mass value=\"0.735522\"/>";
  ASSERT_NE(text.find(mass), std::string::npos);
  text.replace(text.find(mass), mass.size(), "<mass value=\"1.735522\"/>");
  std::ofstream(dir_ / "heavy.urdf") << text;
  std::ofstream(dir_ / "hold.yaml")
      << "name: hold\nsample_time_s: 0.001\nduration_s: 3.0\nmodel:\n  type: serial_arm\n"
         "  urdf: "
      << panda << "\n  initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]\n"
      << "controller: {type: computed_torque, kp: 400.0, kd: 40.0}\n";
  const auto final_error = [&](const std::string& set) {
    const auto r = run_cli("run hold.yaml --json --out out" + set, dir_);
    EXPECT_EQ(r.code, 0) << r.err;
    return json::parse(r.out).at("metrics").at("final_error").get<std::vector<double>>();
  };
  const std::vector<double> exact = final_error("");
  for (double e : exact) EXPECT_LT(std::abs(e), 1e-12);
  EXPECT_EQ(final_error(" --set controller.model.urdf=" + panda), exact);
  const std::vector<double> e =
      final_error(" --set controller.model.urdf=heavy.urdf --set controller.model.armature=0.1");
  using Vec7 = rtmanip::Vector<double, 7>;
  const Vec7 ev = Eigen::Map<const Vec7>(e.data());
  const Vec7 q = Vec7(0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785) - ev;
  const rtmanip::SerialArmModel<7> plant = rtmanip::test::panda_from_urdf();
  const rtmanip::SerialArmModel<7> heavy =
      rtmanip::test::checked(
          rtmanip::make_serial_arm_model<7>(rtmanip::io::load_urdf(dir_ / "heavy.urdf")))
          .with_armature(Vec7::Constant(0.1));
  rtmanip::SerialArmData<7> d;
  const Vec7 g = rtmanip::gravity(plant, d, q);
  const Vec7 g_heavy = rtmanip::gravity(heavy, d, q);
  const Vec7 lhs = 400.0 * (rtmanip::crba(heavy, d, q) * ev);
  EXPECT_GT(ev.cwiseAbs().maxCoeff(), 1e-3);  // the wrong model shows
  EXPECT_LT((lhs - (g - g_heavy)).cwiseAbs().maxCoeff(), 1e-6 * (g - g_heavy).norm())
      << "e = " << ev.transpose();
  // Another arm, and a file that is not there: refused at the key.
  const auto ur5 = run_cli(
      "run hold.yaml --out out --set controller.model.urdf=" + rtmanip::test::arm_file("ur5.urdf"),
      dir_);
  EXPECT_EQ(ur5.code, 2);
  EXPECT_NE(ur5.err.find("controller.model.urdf"), std::string::npos) << ur5.err;
  const auto missing = run_cli("run hold.yaml --out out --set controller.model.urdf=no.urdf", dir_);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("controller.model.urdf"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("no.urdf"), std::string::npos) << missing.err;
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

/// |estimate - model| / |model| (2-norms) of an identify --json report.
double relative_error(const json& j) {
  double err2 = 0, norm2 = 0;
  for (const json& p : j.at("parameters")) {
    const double m = p.at("model").get<double>(), e = p.at("estimate").get<double>();
    err2 += (e - m) * (e - m);
    norm2 += m * m;
  }
  return std::sqrt(err2 / norm2);
}

// The whole path: rtmanip excite designs the shipped Panda excitation (a small budget here),
// rtmanip run tracks it under computed torque, rtmanip identify reads the run's CSV. The
// run's torque is a command held over each sample: compared as it is with the central
// differences it is half a sample late, a bias first order in h; --held compares the mean of
// the two commands around each sample, which leaves second-order errors (ratio about
// 1 / (w h) = 300 at 0.5 Hz and 1 ms): held must be at least 30 times closer, and within the
// first-order bound of the first test.
TEST_F(IdentifyCli, ExciteRunIdentifyOnThePanda) {
  const std::string scenario = config_file("serial_arm/panda_excitation.yaml");
  const auto ex = run_cli("excite " + scenario +
                              " --out ex --json --set excitation.max_evaluations=150"
                              " --set excitation.starts=10",
                          dir_);
  ASSERT_EQ(ex.code, 0) << ex.err;
  const json e = json::parse(ex.out).at("excitation");
  EXPECT_LE(e.at("condition").get<double>(), e.at("initial_condition").get<double>());
  for (int i = 0; i < 7; ++i) {
    EXPECT_LE(e.at("velocity_peak")[i].get<double>(), e.at("velocity_limit")[i].get<double>());
    EXPECT_LE(e.at("acceleration_peak")[i].get<double>(),
              e.at("acceleration_limit")[i].get<double>());
    EXPECT_GE(e.at("position_min")[i].get<double>(), e.at("lower")[i].get<double>());
    EXPECT_LE(e.at("position_max")[i].get<double>(), e.at("upper")[i].get<double>());
  }
  ASSERT_TRUE(fs::exists(dir_ / "ex" / "panda_excitation_excitation.yaml"));
  const auto run = run_cli("run ex/panda_excitation_excitation.yaml --out run", dir_);
  ASSERT_EQ(run.code, 0) << run.err;
  const std::string csv = "run/panda_excitation_excitation_timeseries.csv";
  const auto held = run_cli("identify " + scenario + " --data " + csv + " --held --json", dir_);
  const auto plain = run_cli("identify " + scenario + " --data " + csv + " --json", dir_);
  ASSERT_EQ(held.code, 0) << held.err;
  ASSERT_EQ(plain.code, 0) << plain.err;
  const json jh = json::parse(held.out), jp = json::parse(plain.out);
  EXPECT_EQ(jh.at("samples").get<long>(), 20001);
  const double eh = relative_error(jh), ep = relative_error(jp);
  const double bound = 2.0 * jh.at("condition").get<double>() * (6.2e-6 + 1.6e-6);
  std::printf(
      "excitation condition %.4g; relative error held %.3g (bound %.3g), as recorded %.3g\n",
      e.at("condition").get<double>(), eh, bound, ep);
  EXPECT_LT(eh, bound);
  EXPECT_LT(30.0 * eh, ep);
}

// rtmanip identify without --data, on the shipped config/serial_arm/panda_identification.yaml:
// its excitation run on the URDF's arm (the truth), measured as the identify: block says.
//   - Without noise the errors are the filter's and the differences' alone: within the
//     bound of the first test (the excitation's harmonics reach 0.5 Hz, as there), and each
//     error is estimate - model.
//   - With 1 N m of torque noise the standard deviations cover the errors: of the 62 base
//     parameters at least 95 % lie within 3 (99.7 % expected; with independent errors the
//     chance of 4 or more outside is 3e-5) and 45 % to 90 % within 1 (68.3 %; binomial
//     mean 42.3 of 62, sd 3.7: the bounds are 3.8 sd away). Filtered at 10 Hz the noise
//     reaching the residual has rms 1 N m sqrt(0.01666) = 0.129 N m (the integral of |H|^2
//     over the band), and that is what the truth leaves on the validation run: within 20 %
//     (the rms of its 166 nearly independent rows scatters by 5.5 %). The estimate
//     predicts the validation run's torques within 30 % of that floor on every joint.
//   - The shipped noise (0.1 N m, a 19-bit encoder's step on q) is covered as well.
TEST_F(IdentifyCli, SimulatedExcitationIsIdentifiedAndValidated) {
  const std::string scenario = config_file("serial_arm/panda_identification.yaml");
  const std::string quiet_q =
      " --set identify.noise.position_rad=0 --set identify.noise.position_step_rad=0";
  const auto clean =
      run_cli("identify " + scenario + " --json --set identify.noise.torque_n_m=0" + quiet_q, dir_);
  ASSERT_EQ(clean.code, 0) << clean.err;
  const json jc = json::parse(clean.out);
  EXPECT_EQ(jc.at("data").get<std::string>(), "simulated");
  EXPECT_EQ(jc.at("samples").get<long>(), 20001);
  EXPECT_TRUE(jc.at("torque_held").get<bool>());
  EXPECT_FALSE(jc.at("velocity_recorded").get<bool>());
  EXPECT_EQ(jc.at("parameters").size(), 62u);
  const double bound = 2.0 * jc.at("condition").get<double>() * (6.2e-6 + 1.6e-6);
  EXPECT_LT(relative_error(jc), bound);
  for (const json& p : jc.at("parameters"))
    EXPECT_DOUBLE_EQ(p.at("error").get<double>(),
                     p.at("estimate").get<double>() - p.at("model").get<double>());

  const auto coverage = [](const json& j, double& in1, double& in3) {
    int n1 = 0, n3 = 0, n = 0;
    for (const json& p : j.at("parameters")) {
      const double z = std::abs(p.at("error").get<double>()) / p.at("std_dev").get<double>();
      n1 += z <= 1.0;
      n3 += z <= 3.0;
      ++n;
    }
    in1 = static_cast<double>(n1) / n;
    in3 = static_cast<double>(n3) / n;
  };
  const auto noisy = run_cli(
      "identify " + scenario + " --json --out sim --set identify.noise.torque_n_m=1" + quiet_q,
      dir_);
  ASSERT_EQ(noisy.code, 0) << noisy.err;
  const json jn = json::parse(noisy.out);
  double in1 = 0, in3 = 0;
  coverage(jn, in1, in3);
  std::printf("1 N m: %.3f within 1 sigma, %.3f within 3\n", in1, in3);
  EXPECT_GE(in3, 0.95);
  EXPECT_GT(in1, 0.45);
  EXPECT_LT(in1, 0.90);
  const json& v = jn.at("validation");
  ASSERT_TRUE(v.is_object());
  EXPECT_EQ(v.at("data").get<std::string>(), "simulated");
  EXPECT_EQ(v.at("samples_used").get<long>(), (10001 - 2 * 50 - 1) / 60 + 1);
  const double floor = std::sqrt(0.01666);
  for (int j = 0; j < 7; ++j) {
    const double truth = v.at("torque_rms_model")[j].get<double>();
    const double estimate = v.at("torque_rms")[j].get<double>();
    std::printf("joint %d validation rms: truth %.4f (floor %.4f), estimate %.4f\n", j + 1, truth,
                floor, estimate);
    EXPECT_NEAR(truth, floor, 0.2 * floor);
    EXPECT_LT(estimate, 1.3 * truth);
  }
  std::ifstream table(dir_ / "sim" / "identified_parameters.csv");
  std::string header;
  std::getline(table, header);
  EXPECT_EQ(header, "name,model,estimate,std_dev,error");

  const auto shipped = run_cli("identify " + scenario + " --json", dir_);
  ASSERT_EQ(shipped.code, 0) << shipped.err;
  const json js = json::parse(shipped.out);
  EXPECT_DOUBLE_EQ(js.at("simulation").at("position_step_rad").get<double>(), 1.2e-5);
  coverage(js, in1, in3);
  std::printf("shipped noise: %.3f within 1 sigma, %.3f within 3\n", in1, in3);
  EXPECT_GE(in3, 0.95);
  EXPECT_GT(in1, 0.45);
  EXPECT_LT(in1, 0.90);
}

TEST_F(IdentifyCli, SimulatedIdentificationRefusesBadBlocks) {
  const std::string scenario = config_file("serial_arm/panda_identification.yaml");
  const auto none = run_cli("identify panda.yaml --out out", dir_);
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("has no identify: block and no record was given (--data)"),
            std::string::npos)
      << none.err;
  const auto negative =
      run_cli("identify " + scenario + " --out out --set identify.noise.torque_n_m=-1", dir_);
  EXPECT_EQ(negative.code, 2);
  EXPECT_NE(negative.err.find("identify.noise.torque_n_m"), std::string::npos) << negative.err;
  const auto shape = run_cli(
      "identify " + scenario + " --out out --set identify.validation.reference.type=spiral", dir_);
  EXPECT_EQ(shape.code, 2);
  EXPECT_NE(shape.err.find("identify.validation.reference.type"), std::string::npos) << shape.err;
  const auto typo = run_cli("identify " + scenario + " --out out --set identify.sede=2", dir_);
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.err.find("identify.sede: unknown key"), std::string::npos) << typo.err;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "identified_parameters.csv"));
  // Other commands check the block and leave it alone.
  const auto check = run_cli("run " + scenario + " --check", dir_);
  EXPECT_EQ(check.code, 0) << check.err;
  const auto check_bad =
      run_cli("run " + scenario + " --check --set identify.validation.reference.type=spiral", dir_);
  EXPECT_EQ(check_bad.code, 2) << check_bad.err;
}

TEST_F(IdentifyCli, ExciteRefusesWhatItCannotMeet) {
  const std::string scenario = config_file("serial_arm/panda_excitation.yaml");
  const auto negative =
      run_cli("excite " + scenario + " --out ex --set excitation.acceleration_limit=-1", dir_);
  EXPECT_EQ(negative.code, 2);
  EXPECT_NE(negative.err.find("excitation.acceleration_limit"), std::string::npos) << negative.err;
  // The ready pose moved to 0 for joint 4, outside its limits [-3.0718, -0.0698].
  const auto outside = run_cli(
      "excite " + scenario + " --out ex --set model.initial_q=[0,-0.785,0,0,0,1.571,0.785]", dir_);
  EXPECT_EQ(outside.code, 2);
  EXPECT_NE(outside.err.find("initial_q: the excitation starts here: joint 4 at 0 is not inside"),
            std::string::npos)
      << outside.err;
  EXPECT_FALSE(fs::exists(dir_ / "ex" / "panda_excitation_excitation.yaml"));
}

}  // namespace
