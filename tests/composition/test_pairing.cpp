// The pairing matrix: every (model, controller) pair of the registries either runs for
// 0.1 s with finite outputs or is refused at prepare time with a ScenarioError (exit 2 on
// the command line) that names the controller, the model and the missing capability. The
// refused pairs are listed here, so a pair that stops working (or starts) fails the test.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "alloc_counter.hpp"
#include "runner/registry.hpp"

namespace {

using namespace rtmanip;

// A small scenario body per model type (the reference is the default: hold, unless given).
const std::map<std::string, std::string> kModels = {
    {"pendulum",
     "model: {type: pendulum, mass: 1.0, length: 0.5, damping: 0.05, theta0: 0.2}\n"
     "reference: {type: constant, value: [0.5]}\n"},
    {"flexible_link",
     "model: {type: flexible_link, rho: 7.9e3, E: 1.93e11, I: 6.6133e-12, A: 0.3723e-4, length: "
     "1.0,\n"
     "        hub_inertia: 6.5081e-4, end_mass: 3.2164e-3, end_inertia: 2.80346e-9, modes: 2}\n"
     "reference: {type: constant, value: [0.3]}\n"},
    {"armature_arm",
     "model: {type: armature_arm}\n"
     "reference: {type: cycloid, to: [0.2, 0.9, 0.3], duration_s: 0.1}\n"},
    {"master_slave",
     "model: {type: master_slave, j1: 318.5e-6, jm: 1152e-6, js: 1152e-6, j2: 318.5e-6, km: 70.6,\n"
     "        ks: 70.6, initial: {theta1_deg: 5}}\n"},
    {"dh_arm",
     "model:\n"
     "  type: dh_arm\n"
     "  links:\n"
     "    - {a_m: 0.1568, alpha_deg: 90, mass_kg: 13.1339, com_m: [-0.0493, 0, 0],\n"
     "       gyration_radius_sq_m2: [5.6064e-3, 8.9196e-3, 13.2387e-3]}\n"
     "    - {a_m: 0.4443, alpha_deg: 0, mass_kg: 10.3320, com_m: [-0.1618, 0, 0],\n"
     "       gyration_radius_sq_m2: [3.9290e-3, 47.8064e-3, 45.4838e-3]}\n"
     "    - {a_m: 0.0, alpha_deg: 90, mass_kg: 6.4443, com_m: [0, 0, 0.2718],\n"
     "       gyration_radius_sq_m2: [82.0644e-3, 81.9353e-3, 1.4000e-3]}\n"
     "  initial_q_deg: [-7.7, -24.8, 73.55]\n"
     "reference: {type: constant, value: [0.0, 0.0, 1.5707963267948966]}\n"},
    {"serial_arm",
     "model:\n"
     "  type: serial_arm\n"
     "  dh:\n"
     "    - {a_m: 0.3, alpha_rad: 1.5707963267948966, mass_kg: 2.0, com_m: [-0.15, 0, 0],\n"
     "       inertia_kg_m2: [0.01, 0.02, 0.02, 0, 0, 0], effort_limit: 200}\n"
     "    - {a_m: 0.25, alpha_rad: 0, mass_kg: 1.5, com_m: [-0.12, 0, 0],\n"
     "       inertia_kg_m2: [0.005, 0.01, 0.01, 0, 0, 0], effort_limit: 200}\n"
     "  initial_q: [0.1, 0.2]\n"
     "reference: {type: cycloid, to: [0.3, 0.5], duration_s: 0.1}\n"},
};

const std::map<std::string, std::string> kControllers = {
    {"none", "controller: {type: none}\n"},
    {"pd", "controller: {type: pd, kp: 5.0, kd: 0.5}\n"},
    {"pid", "controller: {type: pid, kp: 5.0, ki: 1.0, kd: 0.5}\n"},
    {"modified_pid",
     "controller: {type: modified_pid, kp: 1.0, ki: 0.5, kd: 0.2, b: 0.5, n: 10}\n"},
    {"bilateral_pd", "controller: {type: bilateral_pd, kp: 1.0, kd: 0.05, alpha: 0.1}\n"},
    {"feedback_linearization",
     "controller: {type: feedback_linearization, implementation: sampled}\n"},
    {"near_min_time", "controller: {type: near_min_time, u_max: 200.0}\n"},
    {"computed_torque", "controller: {type: computed_torque, kp: 100.0, kd: 20.0}\n"},
};

// Refused pairs: (model, controller) -> the capability the message must name.
const std::map<std::pair<std::string, std::string>, std::string> kRefused = {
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

std::string scenario(const std::string& model, const std::string& controller) {
  std::string body = kModels.at(model);
  // near_min_time steers to a constant target: the trajectory's end for the armature arm.
  if (model == "armature_arm" && controller == "near_min_time")
    body = "model: {type: armature_arm}\nreference: {type: constant, value: [0.2, 0.9, 0.3]}\n";
  if (model == "serial_arm" && controller == "near_min_time")
    body.replace(body.find("{type: cycloid"), std::string::npos,
                 "{type: constant, value: [0.3, 0.5]}\n");
  // near_min_time's deadbeat at 1 ms is numerically uncontrollable for the 6-state link
  // (config/combos/flexible_link_near_min_time.yaml): it runs at its own period.
  const std::string period = controller == "near_min_time" ? "0.05" : "0.001";
  // Every controller with its sample checks on (stale measurement, jitter), so that the
  // loop's allocation count covers them too.
  std::string ctl = kControllers.at(controller);
  if (controller != "none")
    ctl.replace(ctl.rfind('}'), 1,
                ", sample_checks: {stale_limit: 2, stale_hold_max: 5, jitter_tolerance: 0.1}}");
  return "name: pair\nsample_time_s: " + period +
         "\nduration_s: 0.1\nintegrator: rk4\nsubsteps: 10\n" + body + ctl;
}

TEST(Pairing, EveryRegisteredEntryHasACase) {
  for (const auto* m : cli::models()) EXPECT_TRUE(kModels.count(m->info.type)) << m->info.type;
  for (const auto* c : cli::controllers()) EXPECT_TRUE(kControllers.count(c->type)) << c->type;
}

TEST(Pairing, EveryPairRunsOrIsRefusedAtPrepare) {
  for (const auto* m : cli::models()) {
    for (const auto* c : cli::controllers()) {
      const std::string& mt = m->info.type;
      const std::string& ct = c->type;
      SCOPED_TRACE(mt + " / " + ct);
      const io::Scenario sc = io::load_scenario_text(scenario(mt, ct), "pair.yaml");
      const auto refused = kRefused.find({mt, ct});
      if (refused != kRefused.end()) {
        try {
          (void)cli::prepare("run", sc, cli::Options{});
          ADD_FAILURE() << "expected a refusal";
        } catch (const io::ScenarioError& e) {
          const std::string msg = e.what();
          EXPECT_NE(msg.find("controller.type"), std::string::npos) << msg;
          EXPECT_NE(msg.find(ct + " needs " + refused->second), std::string::npos) << msg;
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

TEST(Pairing, CompatibilityListedByTheRegistriesMatchesWhatRuns) {
  // `rtmanip list` derives the pairs from the declared capabilities; they must be exactly
  // the pairs that are not refused.
  for (const auto* m : cli::models()) {
    for (const auto* c : cli::controllers()) {
      bool listed = true;
      for (auto need : c->needs)
        if (std::find(m->info.offers.begin(), m->info.offers.end(), need) == m->info.offers.end())
          listed = false;
      EXPECT_EQ(listed, kRefused.count({m->info.type, c->type}) == 0)
          << m->info.type << " / " << c->type;
    }
  }
}

}  // namespace
