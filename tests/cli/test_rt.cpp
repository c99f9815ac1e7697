// rtmanip rt: the scenario's closed loop live on a periodic thread. With the catch_up
// overrun policy no sample instant is skipped, so whatever the machine's timing, the live
// run must give the controller the samples rtmanip run gives it: the same time series,
// byte for byte, and the same metrics. Also: what rt refuses (exit 2) and the UDP
// interface with no plant on the other end (every sample a dropout).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_run.hpp"
#include "slurp.hpp"
#include "temp_dir.hpp"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using rtmanip::test::run_cli;
using rtmanip::test::slurp;

/// What the timing report of any live run must satisfy, whatever the machine's timing: each
/// sample instant run or skipped; the loop never wakes before a deadline; the last sample
/// run is not before its deadline, so the run lasts at least (its index) periods; a deadline
/// miss (a cycle ending after the next deadline) needs a wake-up latency plus a cycle time
/// above one period (1 ns rounding of the deadlines, 1 ns of the report's %.3f us); under the
/// skip policy each miss skips at least one instant, except a miss of the run's last sample
/// (the instants it would skip are past the run), and nothing is skipped without a miss.
void expect_consistent_timing(const json& rep) {
  const long requested = rep.at("requested").get<long>(), samples = rep.at("samples").get<long>(),
             skipped = rep.at("skipped").get<long>(),
             misses = rep.at("deadline_misses").get<long>();
  const double h_us = rep.at("sample_time_s").get<double>() * 1e6;
  EXPECT_EQ(samples + skipped, requested);
  EXPECT_GE(samples, 1);
  EXPECT_LE(misses, samples);
  EXPECT_GE(rep.at("wakeup_latency_us").at("min").get<double>(), 0.0);
  EXPECT_GE(rep.at("wall_time_s").get<double>(),
            static_cast<double>(samples - 1) * h_us * 1e-6 - 1e-6);
  const double worst = rep.at("wakeup_latency_us").at("max").get<double>() +
                       rep.at("cycle_time_us").at("max").get<double>();
  if (misses > 0) EXPECT_GT(worst, h_us - 0.002) << misses << " deadline misses";
  if (rep.at("overrun_policy").get<std::string>() == "skip") {
    EXPECT_GE(skipped, misses - 1) << skipped << " skipped, " << misses << " misses";
    if (misses == 0) EXPECT_EQ(skipped, 0) << "skipped without a deadline miss";
  } else {
    EXPECT_EQ(skipped, 0);
  }
}

fs::path fresh_dir(const std::string& name) { return rtmanip::test::fresh_test_dir() / name; }

TEST(RtCommand, SimulatedPlantGivesTheTrajectoryOfRun) {
  const fs::path live = fresh_dir("live"), offline = fresh_dir("offline");
  const auto r =
      run_cli("rt pendulum/pd_step.yaml --duration 0.5 --overrun catch_up --json --out '" +
              live.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto o = run_cli("run pendulum/pd_step.yaml --set duration_s=0.5 --json --out '" +
                         offline.string() + "'");
  ASSERT_EQ(o.code, 0) << o.err;
  const json jr = json::parse(r.out), jo = json::parse(o.out);

  const json& rep = jr.at("realtime");
  EXPECT_EQ(rep.at("requested").get<long>(), 501);  // k = 0 .. 500
  EXPECT_EQ(rep.at("samples").get<long>(), 501);
  EXPECT_EQ(rep.at("skipped").get<long>(), 0);
  EXPECT_EQ(rep.at("telemetry_dropped").get<long>(), 0);
  EXPECT_EQ(rep.at("overrun_policy").get<std::string>(), "catch_up");
  expect_consistent_timing(rep);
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
  const auto r =
      run_cli("rt near_min_time/case_a.yaml --duration 0.3 --json --out '" + d.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  const json& rep = j.at("realtime");
  EXPECT_EQ(rep.at("requested").get<long>(), 31);  // 0.3 s at h = 10 ms: k = 0 .. 30
  expect_consistent_timing(rep);
  EXPECT_TRUE(j.at("metrics").contains("max_abs_error"));
  // With no instant skipped the controller saw the samples rtmanip run gives it: every
  // metric the live run reports (the loop's; rtmanip run adds the controller's report) is
  // rtmanip run's. (A skipped instant holds the command one period longer: another run.)
  if (rep.at("skipped").get<long>() == 0) {
    const fs::path off = fresh_dir("nmt_offline");
    const auto o = run_cli("run near_min_time/case_a.yaml --set duration_s=0.3 --json --out '" +
                           off.string() + "'");
    ASSERT_EQ(o.code, 0) << o.err;
    const json offline = json::parse(o.out).at("metrics");
    EXPECT_GE(j.at("metrics").size(), 10u);
    for (auto it = j.at("metrics").begin(); it != j.at("metrics").end(); ++it) {
      ASSERT_TRUE(offline.contains(it.key())) << it.key();
      EXPECT_EQ(it.value(), offline.at(it.key())) << it.key();
    }
    fs::remove_all(off);
  } else {
    std::printf("%ld instants skipped: the live metrics are not rtmanip run's\n",
                rep.at("skipped").get<long>());
  }
  fs::remove_all(d);
}

TEST(RtCommand, MissingPrivilegeIsReportedNotFatal) {
  // CPU 1023 does not exist here: affinity is refused (EINVAL), the run goes on, and the
  // report and the one stderr line say so.
  const fs::path d = fresh_dir("privilege");
  const auto r = run_cli("rt pendulum/pd_step.yaml --duration 0.2 --cpu 1023 --json --out '" +
                         d.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json rep = json::parse(r.out).at("realtime");
  EXPECT_FALSE(rep.at("privileges").at("affinity").get<bool>());
  EXPECT_NE(rep.at("privileges").at("affinity_errno").get<int>(), 0);
  EXPECT_NE(r.err.find("affinity=denied"), std::string::npos) << r.err;
  EXPECT_EQ(rep.at("requested").get<long>(), 201);  // 0.2 s at 1 ms: k = 0 .. 200
  expect_consistent_timing(rep);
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
  r = run_cli("rt armature_arm/table1_err5_payload0.yaml --integrator rk4 --out '" + d.string() +
              "'");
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
