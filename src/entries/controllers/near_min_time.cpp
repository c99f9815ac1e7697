// Controller entry `near_min_time`: near-minimum-time digital state feedback riding the
// input limits (seed 003, include/rtmanip/control/near_min_time.hpp) on any plant that can
// be linearized at the target (an equilibrium there) and has input limits (u_max, or the
// model's effort limits). The target is the reference's value, which must be constant.
#include "entries/controllers/near_min_time.hpp"
#include "entries/controllers/near_min_time_job.hpp"

#include "entries/controllers/common.hpp"
#include "runner/units.hpp"

// Compiled in near_min_time_job_part_*.cpp.
RTMANIP_PLANTS(RTMANIP_EXTERN_NEAR_MIN_TIME_JOB)

namespace rtmanip::cli {

NearMinTimeKeys read_near_min_time(const io::Params& c, std::size_t inputs) {
  NearMinTimeKeys k;
  if (c.has("u_max")) {
    k.u_max = read_per_joint(c, "u_max", inputs);
    for (double v : k.u_max)
      if (!(v > 0.0)) c.fail("u_max", "every input limit must be > 0");
  } else {
    (void)c.has("u_max");
  }
  k.eta_max = c.positive("eta_max", k.eta_max);
  k.scan_points = static_cast<int>(c.integer("scan_points", k.scan_points));
  k.bisection_iterations =
      static_cast<int>(c.integer("bisection_iterations", k.bisection_iterations));
  k.max_candidates = static_cast<int>(c.integer("max_candidates", k.max_candidates));
  const std::string sel = c.choice(
      "selection", {"torque_reversal", "smallest", "minimum_time_plan"}, "torque_reversal");
  k.selection = sel == "smallest"            ? EtaSelection::smallest
                : sel == "minimum_time_plan" ? EtaSelection::minimum_time_plan
                                             : EtaSelection::torque_reversal;
  k.horizon = static_cast<int>(c.integer("horizon", k.horizon));
  if (k.horizon < 1 || k.horizon > kNearMinTimeMaxHorizon)
    c.fail("horizon", "must be in [1, " + std::to_string(kNearMinTimeMaxHorizon) + "] samples");
  k.max_pivots = static_cast<int>(c.integer("max_pivots", k.max_pivots));
  k.effort_weight_exponent = c.number("effort_weight_exponent", k.effort_weight_exponent);
  k.prediction_substeps = static_cast<int>(c.integer("prediction_substeps", k.prediction_substeps));
  if (k.prediction_substeps < 1 || k.prediction_substeps > 1000)
    c.fail("prediction_substeps", "must be in [1, 1000]");
  k.rel_step = c.positive("linearization_rel_step", 1e-6);
  NearMinTimeParams<double, 1> probe = near_min_time_params<1>(k, Vector<double, 1>::Ones());
  if (const Validation v = probe.validate(); !v.ok) c.fail(v.key, v.message);
  return k;
}

PaperRow read_paper_row(const io::Scenario& sc, double sample_time) {
  PaperRow row;
  const auto p = sc.root.optional_child("paper");
  if (!p) return row;
  row.present = true;
  row.case_name = p->text("case", sc.name);
  row.periods = p->numbers("sample_times_s", {sample_time}, 0);
  row.rise_ms = p->numbers("rise_time_ms", {}, row.periods.size());
  row.kahn_roth_ms = p->number("kahn_roth_rise_time_ms", std::nan(""));
  return row;
}

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace near_min_time_entry {

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  return visit_plant<NearMinTimeNeeds>(spec, [&](const auto& plant) -> std::unique_ptr<Job> {
    return near_min_time_job(spec, plant);
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample = R"yaml(controller: {type: near_min_time, u_max: 200.0}
)yaml";

RTMANIP_REGISTER(
    controller,
    ControllerEntry{"near_min_time",
                    "near-minimum-time shifted-deadbeat control riding the input limits (seed 003)",
                    NearMinTimeNeeds::list(), prepare_job, kExample});

}  // namespace near_min_time_entry

}  // namespace rtmanip::cli
