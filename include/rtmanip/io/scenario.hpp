#pragma once
// Scenario files (YAML). A scenario has the top-level keys
//   name, description, sample_time_s, duration_s, integrator, substeps,
//   model: {type: ..., <model keys>}, controller: {type: ..., <controller keys>}
// and optional sections (cvode:, analysis:, ...) that a system reads through `root`.
//
// Every value is read through Params, which checks its type and range, remembers which
// keys were read, and reports any problem as a ScenarioError naming the file, the line
// and the key path. Values given with --set key.path=value report "--set" as their file.
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rtmanip::io {

class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, int line, std::string key, const std::string& message);
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int line() const noexcept { return line_; }  ///< 1-based; 0 if unknown
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

/// A mapping of a scenario, with typed, checked accessors. Copies share the same tree.
class Params {
 public:
  Params();  ///< an empty mapping with no file

  // Required values (a missing key is an error).
  [[nodiscard]] double number(std::string_view key) const;        ///< finite
  [[nodiscard]] double positive(std::string_view key) const;      ///< finite, > 0
  [[nodiscard]] double non_negative(std::string_view key) const;  ///< finite, >= 0
  [[nodiscard]] long integer(std::string_view key) const;
  [[nodiscard]] std::string text(std::string_view key) const;
  [[nodiscard]] bool boolean(std::string_view key) const;
  /// A sequence of finite numbers; expected_size 0 accepts any non-empty length.
  [[nodiscard]] std::vector<double> numbers(std::string_view key,
                                            std::size_t expected_size = 0) const;
  /// A non-empty sequence of strings.
  [[nodiscard]] std::vector<std::string> texts(std::string_view key) const;

  // Optional values with a fallback.
  [[nodiscard]] double number(std::string_view key, double fallback) const;
  [[nodiscard]] double positive(std::string_view key, double fallback) const;
  [[nodiscard]] double non_negative(std::string_view key, double fallback) const;
  [[nodiscard]] long integer(std::string_view key, long fallback) const;
  [[nodiscard]] std::string text(std::string_view key, std::string fallback) const;
  [[nodiscard]] bool boolean(std::string_view key, bool fallback) const;
  [[nodiscard]] std::vector<double> numbers(std::string_view key, std::vector<double> fallback,
                                            std::size_t expected_size) const;
  /// A string that must be one of `choices`.
  [[nodiscard]] std::string choice(std::string_view key, const std::vector<std::string>& choices,
                                   std::string fallback) const;

  // Nested mappings.
  [[nodiscard]] bool has(std::string_view key) const;
  [[nodiscard]] bool is_list(std::string_view key) const;     ///< present and a sequence
  [[nodiscard]] bool is_mapping(std::string_view key) const;  ///< present and a mapping
  [[nodiscard]] int line(std::string_view key) const;         ///< 1-based, 0 if unknown
  [[nodiscard]] Params child(std::string_view key) const;     ///< required mapping
  /// A required mapping whose keys the author chooses (e.g. the dotted scenario paths under
  /// tune.parameters): each key is addressed as "<path>[<key>]" in messages and reported to
  /// the key log as "<path>[]", like a list item.
  [[nodiscard]] Params named_entries(std::string_view key) const;
  [[nodiscard]] std::optional<Params> optional_child(std::string_view key) const;
  /// A sequence of mappings (e.g. a list of load cases).
  [[nodiscard]] std::vector<Params> list(std::string_view key) const;
  /// Keys of this mapping, in file order.
  [[nodiscard]] std::vector<std::string> keys() const;

  /// The dotted path of a key of this mapping, e.g. "model.length".
  [[nodiscard]] std::string path(std::string_view key) const;
  [[nodiscard]] const std::string& file() const;
  /// Throws a ScenarioError located at `key` (or at this mapping if key is empty).
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;
  /// Throws for the first key of this mapping that was never read ("unknown key").
  /// Nested mappings that were read are checked recursively.
  void finish() const;

  struct Impl;

 private:
  explicit Params(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
  friend struct ScenarioLoader;
};

/// One `--set key.path=value` override. The value is parsed as YAML (so lists work).
struct Override {
  std::string path;
  std::string value;
};
/// Parses "a.b.c=value"; throws ScenarioError (file "--set") when malformed.
[[nodiscard]] Override parse_override(std::string_view text);

struct Scenario {
  std::string file;  ///< as given, or "<default>" for the embedded one
  std::string name;
  std::string description;
  double sample_time_s = 0.0;
  double duration_s = 0.0;
  std::string integrator;  ///< euler | heun | rk4 | semi_implicit_euler | cvode
  int substeps = 1;
  Params model;       ///< model: mapping (its "type" already read)
  Params controller;  ///< controller: mapping (its "type" already read); may be empty
  std::string model_type;
  std::string controller_type;      ///< "" when the scenario has no controller
  Params root;                      ///< the whole document, for optional sections
  std::string source;               ///< the YAML text it was loaded from
  std::vector<Override> overrides;  ///< the overrides applied, in order
  /// Checks that every key of the document was read. Call after the system has parsed.
  void finish() const { root.finish(); }
};

/// The same scenario again from its text, with `more` overrides applied after its own
/// (the way a sweep, a tuner or a paper table varies one scenario). Messages keep the
/// scenario's file name; relative paths in it stay relative to that file.
[[nodiscard]] Scenario reload(const Scenario& scenario, const std::vector<Override>& more);

/// The scenario's YAML document with `more` overrides applied after its own and the
/// top-level keys in `drop` removed, as text that load_scenario() reads back to the same
/// values (scalars keep their text, so override_number()'s 17 digits round-trip exactly).
/// Comments are not kept. Throws ScenarioError as reload() does for a bad override.
[[nodiscard]] std::string scenario_yaml(const Scenario& scenario, const std::vector<Override>& more,
                                        const std::vector<std::string>& drop = {});

/// The number at a dotted path (a list item by its index, e.g. "controller.kp.0") of the
/// scenario's document with its overrides applied; nullopt where there is none (the key is
/// absent, its value is not a finite number). A sweep reads a relative error's nominal here.
[[nodiscard]] std::optional<double> number_at(const Scenario& scenario, const std::string& path);
/// The value at a dotted path, as YAML text (flow style) that an Override's value reads
/// back to the same node; nullopt where there is none. A mapping found in one place of the
/// scenario is moved to another this way (identify.validation.reference to reference).
[[nodiscard]] std::optional<std::string> yaml_at(const Scenario& scenario, const std::string& path);

/// A number as override text that reads back to the same double (17 digits).
[[nodiscard]] std::string override_number(double v);
/// A list of numbers as override text, e.g. "[0.1, 0.2]".
[[nodiscard]] std::string override_numbers(const std::vector<double>& v);

/// Calls `log` with the dotted path of every key read (list indices as "[]"), for
/// checking that the documentation names every key the code reads; empty to stop.
void set_key_log(std::function<void(const std::string&)> log);

/// The integrators a scenario may name.
[[nodiscard]] const std::vector<std::string>& integrator_names();

/// Loads and validates a scenario file, applying the overrides first.
[[nodiscard]] Scenario load_scenario(const std::string& file,
                                     const std::vector<Override>& overrides = {});
/// The same from text in memory; `display_name` is used as the file in messages.
[[nodiscard]] Scenario load_scenario_text(const std::string& yaml, const std::string& display_name,
                                          const std::vector<Override>& overrides = {});

}  // namespace rtmanip::io
