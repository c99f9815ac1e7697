#include "command.hpp"

namespace rtmanip::cli {

PreparedCommand prepare_command(const std::string& command, const io::Scenario& sc,
                                const Options& opt) {
  PreparedCommand p{command, sc, opt, nullptr};
  // rt runs the closed loop of a model entry and a controller entry, never an experiment.
  const CommandEntry* own = find_command(command);
  p.job = own != nullptr    ? own->prepare(p.scenario, p.options)
          : command == "rt" ? prepare_closed_loop(p.scenario, p.options)
                            : prepare(command, p.scenario, p.options);
  finish_scenario(p.scenario, own);
  return p;
}

void finish_scenario(const io::Scenario& sc, const CommandEntry* own) {
  // The blocks of other commands (a tune: block under run) are checked, then unused.
  for (const CommandEntry* c : commands())
    if (c != own && !c->block.empty() && sc.root.has(c->block) && c->check_block)
      c->check_block(sc);
  sc.finish();  // rejects keys nobody read
}

nlohmann::json report_json(const PreparedCommand& p, const Result& result,
                           const std::vector<std::filesystem::path>& written) {
  const io::Scenario& sc = p.scenario;
  nlohmann::json j;
  j["command"] = p.command;
  j["scenario"] = sc.name;
  j["file"] = sc.file;
  j["description"] = sc.description;
  j["model"] = result.model.empty() ? sc.model_type : result.model;
  j["controller"] = result.controller.empty()
                        ? (sc.controller_type.empty() ? "none" : sc.controller_type)
                        : result.controller;
  j["sample_time_s"] = sc.sample_time_s;
  j["duration_s"] = sc.duration_s;
  j["integrator"] = p.options.integrator.empty() ? sc.integrator : p.options.integrator;
  j["metrics"] = result.metrics;
  nlohmann::json outputs = nlohmann::json::array();
  for (const auto& f : written) outputs.push_back(f.string());
  j["outputs"] = outputs;
  for (auto it = result.extra.begin(); it != result.extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

MemoryRun run_in_memory(const PreparedCommand& p, bool keep_outputs) {
  MemoryRun r;
  if (keep_outputs) {
    io::OutputSet out{io::OutputSet::InMemory{}};
    const Result result = p.job->execute(out);
    (void)out.commit();
    r.report = report_json(p, result, {});
    r.outputs = out.take_memory();
  } else {
    io::OutputSet discard{std::filesystem::path()};
    const Result result = p.job->execute(discard);
    (void)discard.commit();
    r.report = report_json(p, result, {});
  }
  return r;
}

}  // namespace rtmanip::cli
