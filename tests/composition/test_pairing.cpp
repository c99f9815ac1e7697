// The pairing matrix: every (model, controller) pair of the registries either runs for
// 0.1 s with finite outputs and no allocation in its loop, or is refused at prepare time with
// a ScenarioError (exit 2 on the command line) that names the controller, the model and the
// first capability the controller needs and the model lacks. The cases come from the
// entries: each model and controller entry carries its example (ModelEntry::example,
// ControllerEntry::example), so a new entry is paired with every other without an edit here.
// The refusals the papers' systems must keep are listed as an anchor (kKnownRefusals): a
// model that starts to claim a capability it lacks fails there.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>

#include "alloc_counter.hpp"
#include "runner/capabilities.hpp"
#include "runner/registry.hpp"

namespace {

using namespace rtmanip;

/// The first capability controller c needs and model m does not offer, if any.
std::optional<cli::Capability> missing(const cli::ModelEntry& m, const cli::ControllerEntry& c) {
  for (auto need : c.needs)
    if (std::find(m.info.offers.begin(), m.info.offers.end(), need) == m.info.offers.end())
      return need;
  return std::nullopt;
}

// Pairs that must stay refused, with the capability the message names.
const std::map<std::pair<std::string, std::string>, std::string> kKnownRefusals = {
    {{"pendulum", "bilateral_pd"}, "a master-slave pair"},
    {{"pendulum", "feedback_linearization"}, "a third-order drive model"},
    {{"flexible_link", "bilateral_pd"}, "a master-slave pair"},
    {{"flexible_link", "feedback_linearization"}, "a third-order drive model"},
    {{"armature_arm", "bilateral_pd"}, "a master-slave pair"},
    {{"dh_arm", "bilateral_pd"}, "a master-slave pair"},
    {{"dh_arm", "feedback_linearization"}, "a third-order drive model"},
    {{"master_slave", "feedback_linearization"}, "a third-order drive model"},
    {{"master_slave", "near_min_time"}, "a linearization"},
    {{"serial_arm", "bilateral_pd"}, "a master-slave pair"},
    {{"serial_arm", "feedback_linearization"}, "a third-order drive model"},
    {{"flexible_link", "computed_torque"}, "inverse dynamics"},
    {{"armature_arm", "computed_torque"}, "inverse dynamics"},
    {{"master_slave", "computed_torque"}, "inverse dynamics"},
};

std::string scenario(const cli::ModelEntry& m, const cli::ControllerEntry& c) {
  std::string body = m.example;
  // near_min_time steers to a constant target: a trajectory's end (cycloid to: [...]).
  const bool near_min_time = c.type == "near_min_time";
  if (near_min_time)
    body = std::regex_replace(
        body, std::regex(R"(\{type: cycloid, to: (\[[^\]]*\]), duration_s: [^}]*\})"),
        "{type: constant, value: $1}");
  // near_min_time's deadbeat at 1 ms is numerically uncontrollable for the 6-state link
  // (config/combos/flexible_link_near_min_time.yaml): it runs at its own period.
  const std::string period = near_min_time ? "0.05" : "0.001";
  // Every controller with its sample checks on (stale measurement, jitter), so that the
  // loop's allocation count covers them too.
  std::string ctl = c.example;
  if (c.type != "none")
    ctl.replace(ctl.rfind('}'), 1,
                ", sample_checks: {stale_limit: 2, stale_hold_max: 5, jitter_tolerance: 0.1}}");
  return "name: pair\nsample_time_s: " + period +
         "\nduration_s: 0.1\nintegrator: rk4\nsubsteps: 10\n" + body + ctl;
}

TEST(Pairing, EveryEntryCarriesAnExampleThatLoads) {
  for (const auto* m : cli::models()) {
    EXPECT_NE(m->example.find("model:"), std::string::npos) << m->info.type;
    EXPECT_NO_THROW((void)io::load_scenario_text(
        "name: x\nsample_time_s: 0.001\nduration_s: 0.1\n" + m->example, "x.yaml"))
        << m->info.type;
  }
  for (const auto* c : cli::controllers())
    EXPECT_NE(c->example.find("controller: {type: " + c->type), std::string::npos) << c->type;
}

TEST(Pairing, TheKnownRefusalsFollowFromTheDeclaredCapabilities) {
  for (const auto& [pair, phrase] : kKnownRefusals) {
    const cli::ModelEntry* m = cli::find_model(pair.first);
    const cli::ControllerEntry* c = cli::find_controller(pair.second);
    ASSERT_TRUE(m != nullptr && c != nullptr) << pair.first << " / " << pair.second;
    const auto need = missing(*m, *c);
    ASSERT_TRUE(need.has_value()) << pair.first << " / " << pair.second << " is not refused";
    EXPECT_NE(std::string(cli::phrase(*need)).find(phrase), std::string::npos) << cli::name(*need);
  }
}

TEST(Pairing, EveryPairRunsOrIsRefusedAtPrepare) {
  for (const auto* m : cli::models()) {
    for (const auto* c : cli::controllers()) {
      const std::string& mt = m->info.type;
      const std::string& ct = c->type;
      SCOPED_TRACE(mt + " / " + ct);
      const io::Scenario sc = io::load_scenario_text(scenario(*m, *c), "pair.yaml");
      if (const auto need = missing(*m, *c)) {
        try {
          (void)cli::prepare("run", sc, cli::Options{});
          ADD_FAILURE() << "expected a refusal";
        } catch (const io::ScenarioError& e) {
          const std::string msg = e.what();
          EXPECT_NE(msg.find("controller.type"), std::string::npos) << msg;
          EXPECT_NE(msg.find(ct + " needs " + cli::phrase(*need)), std::string::npos) << msg;
          EXPECT_NE(msg.find(mt + " has none"), std::string::npos) << msg;
        }
        continue;
      }
      // Every sample after the first allocates nothing: controller step (with its sample
      // checks), plant, integrator and the recorder's metrics and row.
      std::size_t at_start = 0, at_end = 0, c_start = 0, c_end = 0;
      int probes = 0;
      cli::Options opt;
      opt.loop_probe = [&](bool running) {
        ++probes;
        (running ? at_start : at_end) = test::allocation_count();
        (running ? c_start : c_end) = test::c_allocation_count();
      };
      std::unique_ptr<cli::Job> job;
      ASSERT_NO_THROW(job = cli::prepare("run", sc, opt));
      sc.finish();
      io::OutputSet discard{std::filesystem::path()};
      const cli::Result r = job->execute(discard);
      EXPECT_EQ(probes, 2) << "the sampled loop did not run";
      EXPECT_EQ(at_end - at_start, 0u) << "operator new calls in the loop";
      EXPECT_EQ(c_end - c_start, 0u) << "malloc calls in the loop";
      EXPECT_TRUE(r.metrics.at("finite").get<bool>());
      for (const char* k :
           {"final_error", "max_abs_error", "max_abs_command", "fault_samples", "ise"})
        EXPECT_TRUE(r.metrics.contains(k)) << k;
      for (const auto& e : r.metrics.at("final_error")) EXPECT_TRUE(std::isfinite(e.get<double>()));
      EXPECT_TRUE(std::isfinite(r.metrics.at("max_abs_command").get<double>()));
      // A prepared job runs again from its prepared state (a Python Scenario's every run):
      // the same metrics to the bit.
      io::OutputSet again{std::filesystem::path()};
      EXPECT_EQ(job->execute(again).metrics, r.metrics) << "a second execute differs";
    }
  }
}

TEST(Jobs, AMutableJobStartsEveryExecuteFromItsPreparedState) {
  // A job that changes what it captured (here a count; in the entries, the controller it
  // steps) runs on a copy of it, so every execute sees the state it was prepared with.
  const auto job = cli::make_job([n = 10](io::OutputSet&) mutable {
    cli::Result r;
    r.metrics["n"] = ++n;
    return r;
  });
  io::OutputSet discard{std::filesystem::path()};
  EXPECT_EQ(job->execute(discard).metrics.at("n").get<int>(), 11);
  EXPECT_EQ(job->execute(discard).metrics.at("n").get<int>(), 11);
}

}  // namespace
