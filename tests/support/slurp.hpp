#pragma once
// The whole of a file as one string, for tests that compare outputs.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rtmanip::test {

/// The bytes of `p` as stored; empty if it cannot be read (the caller's next check fails).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace rtmanip::test
