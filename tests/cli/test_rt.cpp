// rtmanip rt: the scenario's closed loop live on a periodic thread. With the catch_up
// overrun policy no sample instant is skipped, so whatever the machine's timing, the live
// run must give the controller the samples rtmanip run gives it: the same time series,
// byte for byte, and the same metrics. Also: what rt refuses (exit 2) and the UDP
// interface with no plant on the other end (every sample a dropout).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "slurp.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using rtmanip::test::run_cli;
using rtmanip::test::slurp;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rtmanip_rt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(RtCommand, SimulatedPlantGivesTheTrajectoryOfRun) {
  const fs::path live = fresh_dir("live"), offline = fresh_dir("offline");
  const auto r = run_cli("rt pendulum/pd_step.yaml --duration 0.5 --overrun catch_up --json --out '" +
                         live.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto o = run_cli("run pendulum/pd_step.yaml --set duration_s=0.5 --json --out '" + offline.string() + "'");
  ASSERT_EQ(o.code, 0) << o.err;
  const json jr = json::parse(r.out), jo = json::parse(o.out);

  const json& rep = jr.at("realtime");
  EXPECT_EQ(rep.at("requested").get<long>(), 501);  // k = 0 .. 500
  EXPECT_EQ(rep.at("samples").get<long>(), 501);
  EXPECT_EQ(rep.at("skipped").get<long>(), 0);
  EXPECT_EQ(rep.at("telemetry_dropped").get<long>(), 0);
  EXPECT_EQ(rep.at("overrun_policy").get<std::string>(), "catch_up");
  EXPECT_GE(rep.at("deadline_misses").get<long>(), 0);
  EXPECT_TRUE(rep.at("realtime_thread").get<bool>());
  EXPECT_TRUE(rep.at("privileges").contains("sched_fifo"));
  EXPECT_EQ(rep.at("wakeup_latency_us").at("count").get<long>(), 501);
  for (const char* d : {"wakeup_latency_us", "step_time_us", "cycle_time_us"}) {
    const json& p = rep.at(d);
    EXPECT_LE(p.at("p50").get<double>(), p.at("p99").get<double>()) << d;
    EXPECT_LE(p.at("p99").get<double>(), p.at("max").get<double>()) << d;
  }
  // The privileges line goes to stderr once, granted or not.
  EXPECT_NE(r.err.find("sched_fifo="), std::string::npos) << r.err;

  // Same samples, same commands: the same metrics and the same time series.
  EXPECT_EQ(jr.at("metrics"), jo.at("metrics"));
  const std::string csv = "pendulum_pd_step_timeseries.csv";
  ASSERT_TRUE(fs::exists(live / csv));
  EXPECT_EQ(slurp(live / csv), slurp(offline / csv));
  EXPECT_TRUE(fs::exists(live / "rt_latency_histogram.csv"));
  EXPECT_EQ(slurp(live / "rt_latency_histogram.csv").rfind("latency_us,count", 0), 0u);
  fs::remove_all(live);
  fs::remove_all(offline);
}

TEST(RtCommand, NmtOnTheDhArmRunsLive) {
  // A controller of another paper (seed 003) through the same path; skip policy (default).
  const fs::path d = fresh_dir("nmt");
  const auto r = run_cli("rt near_min_time/case_a.yaml --duration 0.3 --json --out '" + d.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  const json& rep = j.at("realtime");
  EXPECT_EQ(rep.at("requested").get<long>(), 31);  // 0.3 s at h = 10 ms: k = 0 .. 30
  // Every instant is either run or skipped, never lost.
  EXPECT_EQ(rep.at("samples").get<long>() + rep.at("skipped").get<long>(), 31);
  EXPECT_TRUE(j.at("metrics").contains("max_abs_error"));
  fs::remove_all(d);
}

TEST(RtCommand, MissingPrivilegeIsReportedNotFatal) {
  // CPU 1023 does not exist here: affinity is refused (EINVAL), the run goes on, and the
  // report and the one stderr line say so.
  const fs::path d = fresh_dir("privilege");
  const auto r = run_cli("rt pendulum/pd_step.yaml --duration 0.2 --cpu 1023 --json --out '" + d.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json rep = json::parse(r.out).at("realtime");
  EXPECT_FALSE(rep.at("privileges").at("affinity").get<bool>());
  EXPECT_NE(rep.at("privileges").at("affinity_errno").get<int>(), 0);
  EXPECT_NE(r.err.find("affinity=denied"), std::string::npos) << r.err;
  const long samples = rep.at("samples").get<long>(), skipped = rep.at("skipped").get<long>();
  EXPECT_EQ(samples + skipped, 201);  // 0.2 s at 1 ms: k = 0 .. 200
  fs::remove_all(d);
}

TEST(RtCommand, RefusesWhatCannotRunLive) {
  const fs::path d = fresh_dir("refused");
  // CVODE allocates and throws: not between deadlines.
  auto r = run_cli("rt pendulum/pd_step.yaml --set integrator=cvode --out '" + d.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("integrator"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("fixed-step"), std::string::npos) << r.err;
  // The analog feedback linearization has no period.
  r = run_cli("rt armature_arm/table1_err5_payload0.yaml --integrator rk4 --out '" + d.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("implementation"), std::string::npos) << r.err;
  // Options out of range.
  r = run_cli("rt pendulum/pd_step.yaml --priority 0 --out '" + d.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--priority"), std::string::npos) << r.err;
  r = run_cli("rt pendulum/pd_step.yaml --overrun later --out '" + d.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--overrun"), std::string::npos) << r.err;
  // Nothing was written.
  EXPECT_TRUE(!fs::exists(d) || fs::is_empty(d));
  fs::remove_all(d);
}

TEST(RtCommand, UdpWithoutAPlantCountsEveryDropout) {
  // No process answers on the peer port: every sample reuses the last measurement (a
  // dropout), the controller's sample checks see it stale, and the run still ends cleanly.
  const fs::path d = fresh_dir("udp");
  const int port = 20000 + ::getpid() % 20000;
  const auto r = run_cli("rt pendulum/pd_step.yaml --duration 0.05 --udp " + std::to_string(port) +
                         " --json --out '" + d.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  const json& rep = j.at("realtime");
  const long samples = rep.at("samples").get<long>();
  EXPECT_GT(samples, 0);
  ASSERT_TRUE(rep.contains("hardware"));
  EXPECT_EQ(rep.at("hardware").at("fresh").get<long>(), 0);
  EXPECT_EQ(rep.at("hardware").at("dropouts").get<long>(), samples);
  ASSERT_TRUE(fs::exists(d / "rt_telemetry.csv"));
  const std::string csv = slurp(d / "rt_telemetry.csv");
  EXPECT_EQ(csv.rfind("k,t_s,y0,y1,u0,fresh", 0), 0u) << csv.substr(0, 80);
  fs::remove_all(d);
}

}  // namespace
