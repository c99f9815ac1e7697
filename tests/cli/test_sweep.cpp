// rtmanip sweep, run as a user would: every sample's metrics are those of `rtmanip run --set
// ... --json` bit for bit, on one thread or several; a bad key or range exits 2 before any
// run and writes nothing; a failed sample is a row with its error; the same seed draws the
// same samples; the CSV is renamed into place (no temporary left).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "slurp.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using rtmanip::test::slurp;

namespace {

/// A CSV with quoted cells (as sweep_csv writes text): rows of cells.
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1);
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(cell);
      cell.clear();
    } else if (c == '\n') {
      rows.back().push_back(cell);
      cell.clear();
      rows.emplace_back();
    } else {
      cell += c;
    }
  }
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

int column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

/// What `rtmanip <args>` (a shell command line, run in `dir`) wrote to its stderr when that
/// is a terminal (a pseudo-terminal; stdout to /dev/null), and its exit code (-1 if it did
/// not exit). On a terminal `rtmanip sweep` draws its progress bar ("<done> / <total>
/// samples"), at the latest once every sample has run: a sweep that ran anything has it.
rtmanip::test::CliRun run_on_terminal(const std::string& args, const fs::path& dir) {
  rtmanip::test::CliRun r;
  int master = -1, slave = -1;
  if (::openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) {
    ADD_FAILURE() << "openpty: " << std::strerror(errno);
    return r;
  }
  const std::string cmd = "cd '" + dir.string() + "' && exec '" + RTMANIP_CLI + "' " + args;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(master);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null < 0 || ::dup2(null, STDOUT_FILENO) < 0 || ::dup2(slave, STDERR_FILENO) < 0)
      ::_exit(127);
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(slave);
  std::array<char, 4096> buf{};
  for (;;) {
    const ssize_t n = ::read(master, buf.data(), buf.size());
    if (n > 0) {
      r.err.append(buf.data(), static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;  // EIO: every writer of the terminal has closed it
    }
  }
  ::close(master);
  int status = 0;
  if (::waitpid(pid, &status, 0) == pid && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  return r;
}

class Sweep : public rtmanip::test::TempDirTest<> {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    std::ofstream(dir_ / "p.yaml") << kScenario;
  }
  rtmanip::test::CliRun rtmanip(const std::string& args) const {
    return rtmanip::test::run_cli(args, dir_);
  }
  std::size_t files() const {
    std::size_t n = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) n += e.is_regular_file() ? 1 : 0;
    return n;
  }
  // Line numbers matter for the messages checked below.
  static constexpr const char* kScenario =
      "name: sweep_pendulum\n"                                              // 1
      "sample_time_s: 0.001\n"                                              // 2
      "duration_s: 0.3\n"                                                   // 3
      "integrator: rk4\n"                                                   // 4
      "model: {type: pendulum, mass: 1.0, length: 0.5, damping: 0.05}\n"    // 5
      "reference: {type: step, from: [0.0], to: [0.8], at_s: 0.05}\n"       // 6
      "controller: {type: pid, kp: 40.0, ki: 5.0, kd: 3.0, u_max: 6.0}\n";  // 7
};

// Every metric of every row equals the metric `rtmanip run --set key=value --json` reports
// for the same values (the CSV's 17 digits read back to the same double).
TEST_F(Sweep, RowsAreTheMetricsOfRunBitForBit) {
  const auto r = rtmanip(
      "sweep p.yaml --grid controller.kp=20:80:4 --grid model.mass=0.5:1.5:2 "
      "--jobs 2 --out res/grid.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // not a terminal: no progress bar
  const auto rows = parse_csv(slurp(dir_ / "res/grid.csv"));
  ASSERT_EQ(rows.size(), 1u + 8u);
  const auto& head = rows[0];
  EXPECT_EQ(head[0], "sample");
  EXPECT_EQ(head[1], "controller.kp");
  EXPECT_EQ(head[2], "model.mass");
  EXPECT_EQ(head.back(), "error");
  const std::vector<double> kp{20, 40, 60, 80}, mass{0.5, 1.5};
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto& row = rows[i];
    ASSERT_EQ(row.size(), head.size());
    EXPECT_EQ(std::stod(row[1]), kp[(i - 1) / 2]);  // the last grid fastest
    EXPECT_EQ(std::stod(row[2]), mass[(i - 1) % 2]);
    EXPECT_EQ(row.back(), "");
    const auto run = rtmanip("run p.yaml --json --out o --set controller.kp=" + row[1] +
                             " --set model.mass=" + row[2]);
    ASSERT_EQ(run.code, 0) << run.err;
    const json m = json::parse(run.out)["metrics"];
    int compared = 0;
    for (auto it = m.begin(); it != m.end(); ++it) {
      if (it.value().is_array()) {
        for (std::size_t j = 0; j < it.value().size(); ++j) {
          const int c = column(head, it.key() + "." + std::to_string(j));
          ASSERT_GE(c, 0) << it.key();
          EXPECT_EQ(std::stod(row[static_cast<std::size_t>(c)]), it.value()[j].get<double>())
              << it.key();
          ++compared;
        }
        continue;
      }
      const int c = column(head, it.key());
      ASSERT_GE(c, 0) << it.key();
      const std::string& cell = row[static_cast<std::size_t>(c)];
      if (it.value().is_null()) {
        EXPECT_EQ(cell, "") << it.key();
      } else if (it.value().is_boolean()) {
        EXPECT_EQ(cell, it.value().get<bool>() ? "true" : "false");
      } else {
        EXPECT_EQ(std::stod(cell), it.value().get<double>()) << it.key() << " row " << i;
      }
      ++compared;
    }
    EXPECT_GE(compared, 10);  // final_error.0, max_abs_error, ..., the step metrics
  }
}

TEST_F(Sweep, OneThreadAndSeveralWriteTheSameBytes) {
  const std::string axes =
      "sweep p.yaml --grid controller.kd=1:5:3 --random 'model.mass=relative(0.1)' --samples 3 "
      "--seed 7";
  ASSERT_EQ(rtmanip(axes + " --jobs 1 --out a.csv").code, 0);
  ASSERT_EQ(rtmanip(axes + " --jobs 2 --out b.csv").code, 0);
  const std::string a = slurp(dir_ / "a.csv");
  EXPECT_EQ(a, slurp(dir_ / "b.csv"));
  EXPECT_EQ(parse_csv(a).size(), 1u + 9u);
  EXPECT_EQ(files(), 3u);  // p.yaml, a.csv, b.csv: no temporary left behind
}

TEST_F(Sweep, TheSameSeedDrawsTheSameSamplesWithinTheirRange) {
  const std::string axes =
      "sweep p.yaml --random 'model.mass=relative(0.1)' --random 'controller.kp=uniform(30,50)' "
      "--random 'model.damping=normal(0.05,0.01)' --samples 40 --jobs 2";
  ASSERT_EQ(rtmanip(axes + " --seed 3 --out a.csv").code, 0);
  ASSERT_EQ(rtmanip(axes + " --seed 3 --out b.csv").code, 0);
  ASSERT_EQ(rtmanip(axes + " --seed 4 --out c.csv").code, 0);
  EXPECT_EQ(slurp(dir_ / "a.csv"), slurp(dir_ / "b.csv"));
  const auto a = parse_csv(slurp(dir_ / "a.csv")), c = parse_csv(slurp(dir_ / "c.csv"));
  ASSERT_EQ(a.size(), 41u);
  EXPECT_NE(a[1][1], c[1][1]);
  double lo = 1e9, hi = -1e9, sum = 0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    const double m = std::stod(a[i][1]), kp = std::stod(a[i][2]);
    EXPECT_GE(m, 0.9);
    EXPECT_LT(m, 1.1);
    EXPECT_GE(kp, 30.0);
    EXPECT_LT(kp, 50.0);
    lo = std::min(lo, m);
    hi = std::max(hi, m);
    sum += std::stod(a[i][3]);
  }
  EXPECT_LT(lo, 0.95);  // 40 draws spread over the range (each side misses with p = 0.75^40)
  EXPECT_GT(hi, 1.05);
  EXPECT_NEAR(sum / 40, 0.05, 4 * 0.01 / std::sqrt(40.0));  // the normal axis's mean, 4 sigma
}

// A sample that fails (its draw is out of range, or its solver gives up) is a row with its
// error; the others still have their metrics.
TEST_F(Sweep, AFailedSampleIsARowWithItsError) {
  const auto r = rtmanip(
      "sweep p.yaml --random 'model.mass=normal(0.5,0.5)' --samples 20 --seed 1 --out r.csv "
      "--json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  const auto rows = parse_csv(slurp(dir_ / "r.csv"));
  ASSERT_EQ(rows.size(), 21u);
  const int err = column(rows[0], "error"), ise = column(rows[0], "ise");
  ASSERT_GE(ise, 0);
  long failed = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const bool bad_mass = std::stod(rows[i][1]) <= 0.0;
    const std::string& e = rows[i][static_cast<std::size_t>(err)];
    EXPECT_EQ(bad_mass, !e.empty()) << e;
    if (bad_mass) {
      ++failed;
      EXPECT_NE(e.find("p.yaml"), std::string::npos) << e;
      EXPECT_NE(e.find("model.mass: must be > 0"), std::string::npos) << e;
      EXPECT_EQ(rows[i][static_cast<std::size_t>(ise)], "");
    } else {
      EXPECT_GT(std::stod(rows[i][static_cast<std::size_t>(ise)]), 0.0);
    }
  }
  EXPECT_GT(failed, 0);
  EXPECT_LT(failed, 20);
  EXPECT_EQ(j["failed"].get<long>(), failed);
  EXPECT_EQ(j["samples"].get<long>(), 20);
}

TEST_F(Sweep, ASolverFailureIsARowNamingTheSolver) {
  const auto r =
      rtmanip("sweep p.yaml --set integrator=cvode --grid cvode.max_steps=1:2001:2 --out r.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = parse_csv(slurp(dir_ / "r.csv"));
  ASSERT_EQ(rows.size(), 3u);
  const auto err = static_cast<std::size_t>(column(rows[0], "error"));
  EXPECT_EQ(rows[1][err].rfind("solver failed: CVODE", 0), 0u) << rows[1][err];
  EXPECT_EQ(rows[2][err], "");
}

// A hinge damping c = 1e5 N m s/rad on m l^2 = 0.25 kg m^2 is a decay rate of 4e5 1/s, h c /
// (m l^2) = 400 at h = 1 ms, which RK4 (taking the pendulum's damping explicitly) amplifies by
// |1 - 400 + 400^2/2 - 400^3/6 + 400^4/24| = 1.06e9 a sample. The rate leaves rest when the
// step at 0.05 s brings the command (u_max 6 N m), and passes 1.8e308 from |q'| < 1e2 within
// 35 samples: before t = 0.09 s. c = 0.05 is the scenario's own. The diverged sample is a row
// with its error (the time, the state, the probable cause) and the sweep goes on (exit 0).
TEST_F(Sweep, ADivergedRunIsAFailedRow) {
  const auto r = rtmanip("sweep p.yaml --grid model.damping=0.05:100000:2 --out r.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["failed"].get<long>(), 1);
  const auto rows = parse_csv(slurp(dir_ / "r.csv"));
  ASSERT_EQ(rows.size(), 3u);
  const auto err = static_cast<std::size_t>(column(rows[0], "error"));
  const auto ise = static_cast<std::size_t>(column(rows[0], "ise"));
  EXPECT_EQ(rows[1][err], "");
  EXPECT_EQ(rows[2][err].rfind("the run diverged at t = 0.08", 0), 0u) << rows[2][err];
  EXPECT_NE(rows[2][err].find("probable cause: "), std::string::npos) << rows[2][err];
  EXPECT_EQ(rows[2][ise], "");
}

// The progress bar on a terminal is what BadKeysAndRangesExit2BeforeAnyRun looks for to
// see whether samples ran: a sweep that runs draws it.
TEST_F(Sweep, ASweepOnATerminalDrawsItsProgressBar) {
  const auto r = run_on_terminal("sweep p.yaml --grid controller.kp=20:80:2 --out r.csv", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("2 / 2 samples, 0 failed"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "r.csv"));
}

// Bad input: exit 2, one line naming the option or file and the key, nothing written, and
// no run: stderr is a terminal, where running any sample would have drawn the progress bar
// (ASweepOnATerminalDrawsItsProgressBar); the terminal shows the one error line only.
TEST_F(Sweep, BadKeysAndRangesExit2BeforeAnyRun) {
  struct Case {
    std::string args, message;
  } cases[] = {
      {"--grid controller.kq=1:2:3",
       "p.yaml: controller.kq: unknown key (--grid controller.kq=1:2:3, at 1)"},
      {"--grid controller.kp=20:80:3 --grid model.mass=-1:1:3",
       "p.yaml: model.mass: must be > 0, got -1 (--grid model.mass=-1:1:3, at -1)"},
      {"--grid controller.kp=80:20:3", "--grid: controller.kp: lo must be <= hi, got 80 > 20"},
      {"--grid controller.kp=1:2", "--grid: controller.kp: expected lo:hi:n, got '1:2'"},
      {"--grid controller.kp=1:2:0",
       "--grid: controller.kp: the number of points must be an integer in [1, 1e8], got '0'"},
      {"--grid controller.kp=a:2:3", "--grid: controller.kp: 'a' is not a finite number"},
      {"--grid controller.kp=nan:2:3", "--grid: controller.kp: 'nan' is not a finite number"},
      {"--grid controller.kp=1:inf:3", "--grid: controller.kp: 'inf' is not a finite number"},
      {"--grid controller.kp=-inf:2:3", "--grid: controller.kp: '-inf' is not a finite number"},
      {"--random 'model.mass=gauss(1,2)' --samples 3",
       "--random: model.mass: unknown distribution 'gauss' (normal, uniform, relative)"},
      {"--random 'model.mass=normal(1)' --samples 3",
       "--random: model.mass: normal takes 2 arguments, got 'normal(1)'"},
      {"--random 'model.mass=uniform(2,1)' --samples 3",
       "--random: model.mass: uniform(lo,hi) needs lo < hi"},
      {"--random 'model.mass=uniform(-1,1)' --samples 3",
       "p.yaml: model.mass: must be > 0, got -1 (--random model.mass=uniform(-1,1), at -1)"},
      {"--random 'model.theta0=relative(0.1)' --samples 3",
       "--random: model.theta0: relative(delta) needs a number at model.theta0 in p.yaml"},
      {"--random 'model.mass=normal(1,0.1)'", "--samples: random axes need --samples N (N >= 1)"},
      {"--grid controller.kp=1:2:2 --samples 4",
       "--samples: --samples draws random axes; there is no --random"},
      {"--grid controller.kp=1:2:2 --grid controller.kp=3:4:2",
       "--grid: controller.kp: the key is swept twice"},
      {"", "--grid: give at least one --grid or --random axis"},
  };
  for (const auto& c : cases) {
    const auto r = run_on_terminal("sweep p.yaml " + c.args + " --out r.csv", dir_);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    // The terminal turns the line's \n into \r\n; a progress bar would be here as well.
    EXPECT_EQ(r.err, "rtmanip: error: " + c.message + "\r\n") << c.args;
    EXPECT_EQ(r.err.find(" samples"), std::string::npos) << c.args << ": samples ran";
    EXPECT_FALSE(fs::exists(dir_ / "r.csv")) << c.args;
  }
  EXPECT_EQ(files(), 1u);
}

}  // namespace
