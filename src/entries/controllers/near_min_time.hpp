#pragma once
// The near_min_time controller: block and the paper: block of seed 003, shared by the
// controller entry and the Table 3 experiment.
#include <cmath>
#include <limits>
#include <vector>

#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/io/scenario.hpp"

namespace rtmanip::cli {

/// The search parameters (every key but u_max), checked.
struct NearMinTimeKeys {
  double eta_max = 0.999;
  int scan_points = 200, bisection_iterations = 30, max_candidates = 4;
  EtaSelection selection = EtaSelection::torque_reversal;
  double rel_step = 1e-6;  ///< linearization_rel_step
  // minimum_time_plan
  int horizon = kNearMinTimeMaxHorizon, max_pivots = 400, prediction_substeps = 2;
  double effort_weight_exponent = 2.0;
  std::vector<double> u_max;  ///< per input; empty: from the model's effort limits
};
NearMinTimeKeys read_near_min_time(const io::Params& controller, std::size_t inputs);

/// The paper's Table 3 row for a scenario (paper: {case, sample_times_s, rise_time_ms,
/// kahn_roth_rise_time_ms}), all optional.
struct PaperRow {
  std::string case_name;
  std::vector<double> periods, rise_ms;
  double kahn_roth_ms = std::numeric_limits<double>::quiet_NaN();
  bool present = false;
};
PaperRow read_paper_row(const io::Scenario& sc, double sample_time);

/// NearMinTimeParams from the keys (u_max given).
template <int N>
NearMinTimeParams<double, N> near_min_time_params(const NearMinTimeKeys& k,
                                                  const Vector<double, N>& u_max) {
  NearMinTimeParams<double, N> p;
  p.u_max = u_max;
  p.eta_max = k.eta_max;
  p.scan_points = k.scan_points;
  p.bisection_iterations = k.bisection_iterations;
  p.max_candidates = k.max_candidates;
  p.selection = k.selection;
  p.horizon = k.horizon;
  p.max_pivots = k.max_pivots;
  p.effort_weight_exponent = k.effort_weight_exponent;
  return p;
}

}  // namespace rtmanip::cli
