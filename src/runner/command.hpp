#pragma once
// One command on one loaded scenario, as the command line runs it and as the Python module
// and the sweep engine run it: prepare (parse, validate, refuse impossible pairs, reject
// unread keys), then execute into an OutputSet (files, in memory or discarded), then the
// report that `rtmanip <command> --json` prints. Sharing these three steps is what makes a
// run from Python or a sweep give the metrics of `rtmanip run --json` bit for bit.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "registry.hpp"
#include "rtmanip/io/output.hpp"
#include "rtmanip/io/scenario.hpp"

namespace rtmanip::cli {

/// A scenario prepared for one command: nothing computed yet.
struct PreparedCommand {
  std::string command;  ///< run | modes | analyze | rt | tune
  io::Scenario scenario;
  Options options;
  std::unique_ptr<Job> job;
};

/// The prepare phase of `rtmanip <command>`: the experiment or the model and controller
/// entries, the tune: block checked when the command is not tune, then Scenario::finish().
/// Throws io::ScenarioError (exit 2).
[[nodiscard]] PreparedCommand prepare_command(const std::string& command,
                                              const io::Scenario& scenario, const Options& options);

/// The blocks of the commands other than `own` (a tune: or excitation: block) read and
/// checked, then Scenario::finish() (unread keys refused): the end of every prepare phase,
/// prepare_command's and that of the commands that read the model alone (dynamics, ik,
/// identify; own: nullptr). Throws io::ScenarioError (exit 2).
void finish_scenario(const io::Scenario& scenario, const CommandEntry* own);

/// The JSON object `rtmanip <command> --json` prints for a result and the files written.
[[nodiscard]] nlohmann::json report_json(const PreparedCommand& prepared, const Result& result,
                                         const std::vector<std::filesystem::path>& written);

/// A command run with its outputs in memory: the --json report (its "outputs" empty) and,
/// with keep_outputs, every table streamed (e.g. <name>_timeseries.csv) and file staged.
struct MemoryRun {
  nlohmann::json report;
  std::vector<io::MemoryOutput> outputs;
};

/// Executes a prepared command without writing a file. Throws what the job throws
/// (solvers::SolverError for a solver failure).
[[nodiscard]] MemoryRun run_in_memory(const PreparedCommand& prepared, bool keep_outputs);

}  // namespace rtmanip::cli
