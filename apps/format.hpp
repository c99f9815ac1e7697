#pragma once
// What the command line prints: the text and JSON of `rtmanip <command>`, `sweep` (its
// progress bar and summary), `dynamics` and `list`, from values the commands computed
// (commands.hpp). Nothing here computes, reads a file or names the runner's registries.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rtmanip/io/scenario.hpp"

namespace rtmanip::cli {
struct IdentifyReport;
}

namespace rtmanip::app {

/// A JSON value as --json prints it: indented by two, then a newline.
void print_json(std::ostream& os, const nlohmann::json& value);

/// The line of --check: "<file>: ok (<what>, model <type>, controller <type or none>)".
void print_check(std::ostream& os, const io::Scenario& sc, const std::string& what);

/// `rtmanip <command>` without --json: the scenario, the job's text, its metrics one a line
/// and the files written.
void print_report(std::ostream& os, const io::Scenario& sc, const std::string& text,
                  const nlohmann::json& metrics, const std::vector<std::filesystem::path>& written);

/// The progress bar of `rtmanip sweep` on a terminal, redrawn in place and erased once
/// done == total.
void print_sweep_progress(std::FILE* out, long done, long total, long failed, double eta);

/// What `rtmanip sweep` reports once every sample has run.
struct SweepSummary {
  struct Axis {
    std::string option;  ///< "--grid" or "--random"
    std::string text;    ///< as written
  };
  std::vector<Axis> axes;
  long samples = 0;
  long failed = 0;
  int jobs = 1;
  unsigned long long seed = 1;
  double seconds = 0.0;
  std::vector<std::string> columns;  ///< the CSV's metric columns
  std::filesystem::path out;         ///< the CSV written
};

void print_sweep_summary(std::ostream& os, const io::Scenario& sc, const SweepSummary& s,
                         bool as_json);

/// `rtmanip dynamics`: the model's joint-space dynamics `d` (cli::joint_space_dynamics),
/// as JSON with the command, scenario, file and model added, or as text.
void print_dynamics(std::ostream& os, const io::Scenario& sc, const std::string& model,
                    nlohmann::json d, bool as_json);

/// rtmanip ik: the joint angles found, the residual and the iterations (text or JSON).
void print_ik(std::ostream& os, const io::Scenario& sc, const std::string& model, nlohmann::json r,
              bool as_json);

/// rtmanip identify: the record, the fit and the base parameters beside the scenario model's
/// values (text or JSON), and for a simulated record each one's error and the validation
/// run; `written` lists the files written (the parameter tables).
void print_identify(std::ostream& os, const io::Scenario& sc, const cli::IdentifyReport& r,
                    const std::vector<std::string>& written, bool as_json);

/// What `rtmanip list` prints: the registries' entries and the scenarios of the config
/// directory, as the commands gathered them.
struct Listing {
  struct Model {
    std::string type, summary;
    nlohmann::json dof;  ///< a number, or a string such as "N + 1 (N = 1..4)"
    std::vector<std::string> inputs, outputs;
    std::vector<std::string> offers;  ///< capability names
  };
  struct Controller {
    std::string type, summary;
    std::vector<std::string> needs;  ///< capability names
  };
  struct Pair {
    std::string model, controller;
  };
  struct Experiment {
    std::string name, command, model, summary;
  };
  struct Scenario {
    std::string file;  ///< relative to the config directory
    std::string name, model, controller, description;
    std::optional<std::string> error;  ///< set: the file does not load (the message)
  };
  std::filesystem::path config_dir;
  std::vector<Model> models;
  std::vector<Controller> controllers;
  std::vector<Pair> pairs;
  std::vector<Experiment> experiments;
  std::vector<Scenario> scenarios;
};

void print_listing(std::ostream& os, const Listing& l, bool as_json);

}  // namespace rtmanip::app
