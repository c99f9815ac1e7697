#pragma once
// Runs the rtmanip command line of this build tree as a user would (RTMANIP_CLI is its
// path, defined for every test that mentions it; tests/CMakeLists.txt builds such a test
// only when the CLI is built). The exit status is only read after checking that the
// process exited (a crash is reported as code -1, never as a success).
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "slurp.hpp"

namespace rtmanip::test {

struct CliRun {
  int code = -1;    ///< the exit status, or -1 if the process did not exit normally
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// rtmanip <args> in `dir` (the current directory if empty); stderr captured apart.
inline CliRun run_cli(const std::string& args, const std::filesystem::path& dir = {}) {
  const std::filesystem::path err = std::filesystem::temp_directory_path() /
                                    ("rtmanip_cli_stderr_" + std::to_string(::getpid()) + ".txt");
  std::string cmd;
  if (!dir.empty()) cmd = "cd '" + dir.string() + "' && ";
  cmd += std::string("'") + RTMANIP_CLI + "' " + args + " 2>'" + err.string() + "'";
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err);
  std::filesystem::remove(err);
  return r;
}

}  // namespace rtmanip::test
