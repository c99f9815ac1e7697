// Scenario loading: typed access, errors with file/line/key, unknown keys, overrides, and
// the atomic output files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "rtmanip/io/output.hpp"
#include "rtmanip/io/scenario.hpp"
#include "temp_dir.hpp"

namespace {
using namespace rtmanip::io;
namespace fs = std::filesystem;

const std::string kDoc =
    "name: demo\n"            // 1
    "sample_time_s: 0.002\n"  // 2
    "duration_s: 1.5\n"       // 3
    "integrator: heun\n"      // 4
    "substeps: 3\n"           // 5
    "model:\n"                // 6
    "  type: toy\n"           // 7
    "  length: 0.8\n"         // 8
    "  gains: [1, 2, 3]\n"    // 9
    "  cases:\n"              // 10
    "    - {inertia: 0.3}\n"  // 11
    "    - {inertia: 0.1}\n"  // 12
    "  nested:\n"             // 13
    "    depth: 2\n"          // 14
    "    flag: true\n";       // 15

template <class F>
ScenarioError capture(F f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "no ScenarioError";
  return ScenarioError("", 0, "", "");
}

TEST(Scenario, TopLevelKeysAreRead) {
  const Scenario s = load_scenario_text(kDoc, "demo.yaml");
  EXPECT_EQ(s.name, "demo");
  EXPECT_DOUBLE_EQ(s.sample_time_s, 0.002);
  EXPECT_DOUBLE_EQ(s.duration_s, 1.5);
  EXPECT_EQ(s.integrator, "heun");
  EXPECT_EQ(s.substeps, 3);
  EXPECT_EQ(s.model_type, "toy");
  EXPECT_EQ(s.controller_type, "");
}

TEST(Scenario, TypedAccessAndFinish) {
  const Scenario s = load_scenario_text(kDoc, "demo.yaml");
  EXPECT_DOUBLE_EQ(s.model.positive("length"), 0.8);
  EXPECT_EQ(s.model.numbers("gains", 3), (std::vector<double>{1, 2, 3}));
  const auto cases = s.model.list("cases");
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_DOUBLE_EQ(cases[1].positive("inertia"), 0.1);
  EXPECT_DOUBLE_EQ(cases[0].positive("inertia"), 0.3);
  const Params n = s.model.child("nested");
  EXPECT_EQ(n.integer("depth"), 2);
  // 'flag' not read yet: finish reports it with its line.
  const auto e = capture([&] { s.finish(); });
  EXPECT_EQ(e.line(), 15);
  EXPECT_EQ(e.key(), "model.nested.flag");
  EXPECT_TRUE(n.boolean("flag"));
  EXPECT_NO_THROW(s.finish());
  EXPECT_DOUBLE_EQ(s.model.number("absent", 4.5), 4.5);
}

TEST(Scenario, ErrorsNameFileLineAndKey) {
  const Scenario s = load_scenario_text(kDoc, "demo.yaml");
  auto e = capture([&] { (void)s.model.positive("missing"); });
  EXPECT_EQ(e.file(), "demo.yaml");
  EXPECT_EQ(e.line(), 6);  // the line naming the mapping
  EXPECT_EQ(e.key(), "model.missing");
  e = capture([&] { (void)s.model.numbers("gains", 2); });
  EXPECT_EQ(e.line(), 9);
  EXPECT_NE(std::string(e.what()).find("expected 2 numbers"), std::string::npos);
  e = capture([&] { (void)s.model.integer("length"); });
  EXPECT_EQ(e.line(), 8);
  e = capture([&] { (void)s.model.choice("type", {"a", "b"}, "a"); });
  EXPECT_NE(std::string(e.what()).find("must be one of {a, b}"), std::string::npos);
  EXPECT_EQ(std::string(e.what()).rfind("demo.yaml:7: model.type:", 0), 0u) << e.what();
}

TEST(Scenario, InvalidTopLevelValues) {
  auto bad = [](int line, const std::string& with) {
    std::istringstream in(kDoc);
    std::string l, out;
    for (int i = 1; std::getline(in, l); ++i) out += (i == line ? with : l) + "\n";
    return out;
  };
  EXPECT_EQ(capture([&] { (void)load_scenario_text(bad(2, "sample_time_s: -1"), "x.yaml"); }).key(),
            "sample_time_s");
  EXPECT_EQ(capture([&] { (void)load_scenario_text(bad(3, "duration_s: .nan"), "x.yaml"); }).key(),
            "duration_s");
  EXPECT_EQ(
      capture([&] { (void)load_scenario_text(bad(4, "integrator: leapfrog"), "x.yaml"); }).line(),
      4);
  EXPECT_EQ(capture([&] { (void)load_scenario_text(bad(5, "substeps: 0"), "x.yaml"); }).key(),
            "substeps");
  EXPECT_EQ(capture([&] { (void)load_scenario_text(bad(7, "  typo: toy"), "x.yaml"); }).key(),
            "model.type");
  EXPECT_EQ(capture([&] { (void)load_scenario_text("- a\n- b\n", "x.yaml"); }).key(), "(document)");
  EXPECT_EQ(capture([&] { (void)load_scenario_text("name: [unclosed\n", "x.yaml"); }).file(),
            "x.yaml");
  EXPECT_EQ(capture([&] { (void)load_scenario("/no/such/file.yaml"); }).key(), "(file)");
}

TEST(Scenario, OverridesReplaceCreateAndIndex) {
  const Scenario s = load_scenario_text(
      kDoc, "demo.yaml",
      {parse_override("model.length=1.25"), parse_override("model.gains.1=7"),
       parse_override("model.gains=[4, 5, 6, 7]"), parse_override("duration_s=3")});
  EXPECT_DOUBLE_EQ(s.model.positive("length"), 1.25);
  EXPECT_EQ(s.model.numbers("gains").size(), 4u);
  EXPECT_DOUBLE_EQ(s.duration_s, 3.0);
  const Scenario t = load_scenario_text(kDoc, "demo.yaml", {parse_override("model.gains.1=7")});
  EXPECT_EQ(t.model.numbers("gains"), (std::vector<double>{1, 7, 3}));
  // A bad overridden value names the key and says it came from --set.
  const Scenario u = load_scenario_text(kDoc, "demo.yaml", {parse_override("model.length=-1")});
  const auto e = capture([&] { (void)u.model.positive("length"); });
  EXPECT_EQ(e.key(), "model.length");
  EXPECT_NE(std::string(e.what()).find("--set"), std::string::npos);
  // A new key given with --set that nobody reads is unknown (top-level keys are checked
  // before nested ones).
  const Scenario v = load_scenario_text(kDoc, "demo.yaml", {parse_override("colour=red")});
  const auto ev = capture([&] { v.finish(); });
  EXPECT_EQ(ev.key(), "colour");
  EXPECT_NE(std::string(ev.what()).find("--set"), std::string::npos);
  EXPECT_EQ(capture([] { (void)parse_override("novalue"); }).file(), "--set");
  EXPECT_EQ(capture([] { (void)parse_override("a..b=1"); }).file(), "--set");
  EXPECT_EQ(capture([&] {
              (void)load_scenario_text(kDoc, "d.yaml", {parse_override("model.gains.9=1")});
            }).key(),
            "model.gains.9");
  EXPECT_EQ(capture([&] {
              (void)load_scenario_text(kDoc, "d.yaml", {parse_override("name.x=1")});
            }).key(),
            "name.x");
}

// Found by fuzz_scenario (tests/fuzz/corpus/finding_set_index_overflow.yaml): a list index
// too large for an unsigned long made std::stoul throw std::out_of_range past the loader.
TEST(Scenario, HugeOverrideIndexIsAScenarioError) {
  const auto e = capture([&] {
    (void)load_scenario_text(kDoc, "d.yaml",
                             {parse_override("model.gains.99999999999999999999=1")});
  });
  EXPECT_EQ(e.key(), "model.gains.99999999999999999999");
  EXPECT_NE(std::string(e.what()).find("not an index"), std::string::npos);
}

TEST(Output, CsvHasHeaderAndFullPrecision) {
  Table t;
  t.columns = {"t_s", "x_m"};
  t.add_row({0.0, 0.1});
  t.add_row({1e-3, -2.0 / 3.0});
  const std::string csv = to_csv(t);
  EXPECT_EQ(csv, "t_s,x_m\n0,0.10000000000000001\n0.001,-0.66666666666666663\n");
}

TEST(Output, AtomicSetLeavesNothingUntilCommit) {
  const fs::path dir = rtmanip::test::fresh_test_dir() / "set";
  {
    AtomicFileSet set;
    set.stage(dir / "a.csv", "1\n");
    set.stage(dir / "b.csv", "2\n");
    EXPECT_FALSE(fs::exists(dir / "a.csv"));
    // destroyed without commit: the temporaries are removed
  }
  EXPECT_TRUE(fs::is_empty(dir));
  {
    AtomicFileSet set;
    set.stage(dir / "a.csv", "1\n");
    const auto done = set.commit();
    ASSERT_EQ(done.size(), 1u);
  }
  std::ifstream f(dir / "a.csv");
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "1");
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  EXPECT_EQ(n, 1u);
  fs::remove_all(dir.parent_path());
}

// An in-memory set keeps a streamed table column by column (what the Python module hands
// out as one contiguous array per column): with the expected number of rows, with fewer
// (the columns packed together) and with more (the storage grown as the rows come).
TEST(Output, InMemoryStreamKeepsEachColumnContiguous) {
  for (const long expected : {0L, 1L, 7L, 25L, 5000L}) {
    OutputSet set{OutputSet::InMemory{}};
    CsvStream& s = set.stream("t.csv", {"a", "b", "c"});
    s.expect_rows(expected);
    const long rows = 2500;  // past the first growth (1024 rows) and the second
    for (long r = 0; r < rows; ++r) {
      const double row[3] = {static_cast<double>(r), -0.5 * static_cast<double>(r),
                             1e6 + static_cast<double>(r)};
      s.write_row(row, 3);
    }
    (void)set.commit();
    const std::vector<MemoryOutput> out = set.take_memory();
    ASSERT_EQ(out.size(), 1u);
    const MemoryOutput& m = out[0];
    EXPECT_EQ(m.file_name, "t.csv");
    ASSERT_EQ(m.rows, rows);
    ASSERT_EQ(m.values.size(), static_cast<std::size_t>(3 * rows)) << "expected " << expected;
    for (long r = 0; r < rows; ++r) {
      ASSERT_EQ(m.values[static_cast<std::size_t>(r)], static_cast<double>(r))
          << "expected " << expected << ", row " << r;
      ASSERT_EQ(m.values[static_cast<std::size_t>(rows + r)], -0.5 * static_cast<double>(r));
      ASSERT_EQ(m.values[static_cast<std::size_t>(2 * rows + r)], 1e6 + static_cast<double>(r));
    }
  }
}

TEST(Output, InMemoryStreamWithNoRowsIsEmpty) {
  OutputSet set{OutputSet::InMemory{}};
  set.stream("t.csv", {"a", "b"}).expect_rows(100);
  (void)set.commit();
  const std::vector<MemoryOutput> out = set.take_memory();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].rows, 0);
  EXPECT_TRUE(out[0].values.empty());
  EXPECT_EQ(out[0].columns, (std::vector<std::string>{"a", "b"}));
}

}  // namespace
