#pragma once
// A directory of its own for each test: <temp>/rtmanip_<suite>_<test>_<pid>, created empty
// before the test and removed after it, so that tests (and ctest's parallel programs) never
// share files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace rtmanip::test {

/// The running test's own directory, created empty by the test's first call; a later call
/// in the same test returns it as it is (what the test wrote there stays). Characters of the
/// suite and test names other than letters, digits, '-' and '_' (a parameterised test's '/')
/// become '_'.
inline std::filesystem::path fresh_test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string("rtmanip_") + info->test_suite_name() + "_" + info->name();
  for (char& ch : name) {
    const bool keep = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                      (ch >= '0' && ch <= '9') || ch == '-' || ch == '_';
    if (!keep) ch = '_';
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  static const ::testing::TestInfo* emptied_for = nullptr;  // the test whose directory it is
  if (emptied_for != info) {
    std::filesystem::remove_all(dir);
    emptied_for = info;
  }
  std::filesystem::create_directories(dir);
  return dir;
}

/// A fixture whose dir_ is the test's own empty directory (fresh_test_dir), removed after
/// the test. Base: ::testing::Test, or ::testing::TestWithParam<T> for a parameterised test.
template <class Base = ::testing::Test>
class TempDirTest : public Base {
 protected:
  void SetUp() override { dir_ = fresh_test_dir(); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

}  // namespace rtmanip::test
