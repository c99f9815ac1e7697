// Long runs: memory does not grow with duration, the streamed CSV is the one the in-memory
// writer gives for the same run (made here by the runner, linked in), and a run killed
// mid-way leaves nothing behind.
//
// Peak resident memory is measured by the kernel for the child process (wait4's rusage,
// ru_maxrss), not by timing anything. The bound, 100 MB, is what issue 13 states; the
// streamed writer keeps one row and a 1 MiB buffer, so the peak is the program's own size
// (about 7 MB in an optimised build, a few tens of MB under AddressSanitizer), whatever the
// duration. Before streaming, a 1e6 s pendulum run held its whole table (9.8 GB).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "rtmanip/io/output.hpp"
#include "rtmanip/io/scenario.hpp"
#include "runner/command.hpp"
#include "slurp.hpp"
#include "temp_dir.hpp"

namespace {
namespace fs = std::filesystem;

using rtmanip::test::slurp;

constexpr long kRssBoundKb = 100 * 1024;

struct Child {
  pid_t pid = -1;
};

/// Starts rtmanip with args in dir, stdout and stderr to files there.
Child spawn(const std::vector<std::string>& args, const fs::path& dir) {
  Child c;
  c.pid = ::fork();
  if (c.pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(127);
    if (std::freopen("stdout.txt", "w", stdout) == nullptr) ::_exit(127);
    if (std::freopen("stderr.txt", "w", stderr) == nullptr) ::_exit(127);
    std::vector<char*> argv;
    std::string exe = RTMANIP_CLI;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return c;
}

struct Outcome {
  bool exited = false;
  int code = -1;
  bool signalled = false;
  int signal = 0;
  long max_rss_kb = 0;
};

Outcome wait_for(const Child& c) {
  int status = 0;
  rusage ru{};
  Outcome o;
  if (::wait4(c.pid, &status, 0, &ru) != c.pid) return o;
  o.exited = WIFEXITED(status);
  o.code = o.exited ? WEXITSTATUS(status) : -1;
  o.signalled = WIFSIGNALED(status);
  o.signal = o.signalled ? WTERMSIG(status) : 0;
  o.max_rss_kb = ru.ru_maxrss;
  return o;
}

class LongRun : public rtmanip::test::TempDirTest<> {
 protected:
  // The shipped pendulum PD scenario (1 ms samples), with its duration and decimation set.
  std::string scenario_ = (fs::path(RTMANIP_SOURCE_DIR) / "config/pendulum/pd_step.yaml").string();
};

TEST_F(LongRun, TenMillionSamplesDecimatedStayUnderTheMemoryBound) {
  // 1e4 s at 1 ms = 1e7 samples; every 1000th recorded (10001 rows).
  const Outcome o = wait_for(spawn(
      {"run", scenario_, "--set", "duration_s=10000", "--set", "record_every=1000", "--out", "out"},
      dir_));
  ASSERT_TRUE(o.exited) << slurp(dir_ / "stderr.txt");
  ASSERT_EQ(o.code, 0) << slurp(dir_ / "stderr.txt");
  std::printf("peak RSS, 1e7 samples, record_every 1000: %ld KB\n", o.max_rss_kb);
  EXPECT_LT(o.max_rss_kb, kRssBoundKb);
  const auto table = rtmanip::io::read_csv(dir_ / "out/pendulum_pd_step_timeseries.csv");
  EXPECT_EQ(table.rows.size(), 10001u);
}

TEST_F(LongRun, TwoMillionStreamedRowsAreTheInMemoryWritersCsv) {
  // 2000 s at 1 ms, every sample recorded: 2e6 + 1 rows streamed as the run goes.
  const Outcome o =
      wait_for(spawn({"run", scenario_, "--set", "duration_s=2000", "--out", "out"}, dir_));
  ASSERT_TRUE(o.exited) << slurp(dir_ / "stderr.txt");
  ASSERT_EQ(o.code, 0) << slurp(dir_ / "stderr.txt");
  std::printf("peak RSS, 2e6 rows streamed: %ld KB\n", o.max_rss_kb);
  EXPECT_LT(o.max_rss_kb, kRssBoundKb);
  // The same scenario and override run here, in this process, by the runner the CLI is
  // built from, with its outputs in memory (cli::run_in_memory, the Python module's path:
  // the rows kept as numbers, no file, no stream). The file the CLI streamed is, byte for
  // byte, what the in-memory writer (to_csv, as before streaming) makes of those numbers.
  // Compared 10^4 rows at a time: the whole text is about 200 MB.
  namespace io = rtmanip::io;
  namespace cli = rtmanip::cli;
  const cli::PreparedCommand prepared = cli::prepare_command(
      "run", io::load_scenario(scenario_, {io::parse_override("duration_s=2000")}), cli::Options{});
  const cli::MemoryRun mem = cli::run_in_memory(prepared, true);
  const io::MemoryOutput* series = nullptr;
  for (const auto& m : mem.outputs)
    if (m.file_name == "pendulum_pd_step_timeseries.csv") series = &m;
  ASSERT_NE(series, nullptr) << "the in-memory run has no time series";
  ASSERT_EQ(series->rows, 2000001);
  const auto rows = static_cast<std::size_t>(series->rows);
  std::ifstream streamed(dir_ / "out/pendulum_pd_step_timeseries.csv", std::ios::binary);
  ASSERT_TRUE(streamed);
  const auto read = [&streamed](std::size_t n) {
    std::string s(n, '\0');
    streamed.read(s.data(), static_cast<std::streamsize>(n));
    s.resize(static_cast<std::size_t>(streamed.gcount()));
    return s;
  };
  io::Table chunk{"", series->columns, {}};
  const std::string header = io::to_csv(chunk);
  ASSERT_EQ(read(header.size()), header);
  for (std::size_t begin = 0; begin < rows; begin += 10000) {
    chunk.rows.clear();
    for (std::size_t k = begin; k < std::min(rows, begin + 10000); ++k) {
      std::vector<double> row(series->columns.size());
      for (std::size_t c = 0; c < row.size(); ++c) row[c] = series->values[c * rows + k];
      chunk.rows.push_back(std::move(row));
    }
    const std::string expected = io::to_csv(chunk).substr(header.size());
    const std::string got = read(expected.size());
    ASSERT_TRUE(got == expected) << "streamed and in-memory CSV differ in rows " << begin << " .. "
                                 << begin + chunk.rows.size() - 1;
  }
  EXPECT_EQ(read(1), "") << "the streamed file has more than " << rows << " rows";
}

void kill_mid_way(const fs::path& dir, const std::string& scenario, int sig, int expected_code) {
  // Long enough (1e5 s) that it is still running when the signal comes.
  const Child c = spawn(
      {"run", scenario, "--set", "duration_s=100000", "--set", "record_every=10", "--out", "out"},
      dir);
  // Wait until the temporary output exists: the run is writing.
  bool writing = false;
  for (int i = 0; i < 600 && !writing; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(dir / "out"))
      for (const auto& e : fs::directory_iterator(dir / "out"))
        writing = writing || e.path().string().find(".tmp-") != std::string::npos;
  }
  EXPECT_TRUE(writing) << "the run never started writing";
  ::kill(c.pid, sig);
  const Outcome o = wait_for(c);
  EXPECT_TRUE(o.exited) << "killed by signal " << o.signal;
  EXPECT_EQ(o.code, expected_code);
  std::size_t left = 0;
  if (fs::exists(dir / "out"))
    for (const auto& e : fs::directory_iterator(dir / "out")) {
      ADD_FAILURE() << "left behind: " << e.path();
      ++left;
    }
  EXPECT_EQ(left, 0u);
}

TEST_F(LongRun, TerminatedRunLeavesNoOutput) {
  kill_mid_way(dir_, scenario_, SIGTERM, 128 + SIGTERM);
}
TEST_F(LongRun, InterruptedRunLeavesNoOutput) {
  kill_mid_way(dir_, scenario_, SIGINT, 128 + SIGINT);
}

}  // namespace
