#pragma once
// rtmanip identify and Python's rtmanip.identify: the base parameters of the scenario's
// serial arm estimated (rtmanip/solvers/identification.hpp) from a record, which is either
//   - a CSV with a column per joint for q and tau (and q' where recorded): the columns a run
//     writes, <joint>_<unit>, <joint>_dot_<unit>_s and the model's input columns, with the
//     time in t_s; or
//   - without one, the scenario's own run (its reference tracked by its controller on its
//     model, the "true" arm) measured as its identify: block says: Gaussian noise on q and
//     tau, q quantised to an encoder's step, q' not recorded. Then the truth is known: each
//     estimate's error is reported, and the torque the estimate predicts along a validation
//     run (identify.validation, not used for fitting) against the truth's.
#include <optional>
#include <string>
#include <vector>

#include "registry.hpp"

namespace rtmanip::cli {

struct IdentifyRequest {
  std::string data;          ///< the CSV (a path as given); "": the scenario's run, simulated
  double cutoff_hz = 10.0;   ///< the zero-phase low-pass (0: none)
  bool weighted = true;      ///< weighted least squares (else ordinary)
  bool torque_held = false;  ///< tau is a command held over each sample (a run's CSV)
  int margin = -1;           ///< samples dropped at each end (-1: the default)
  /// Also the physically consistent parameters behind the estimate
  /// (rtmanip/solvers/physical_consistency.hpp), the scenario's model as the prior.
  bool consistent = false;
  /// A second recorded CSV (the same columns as `data`), not fitted: the torques each
  /// parameter set predicts along it are scored (with `data` only).
  std::string validation;
};

/// The physically consistent parameters behind an estimate (IdentifyRequest::consistent).
struct ConsistentReport {
  bool moved = false;  ///< false: the estimate was consistent as it was
  double distance_sigma = 0.0, largest_move_sigma = 0.0;
  int iterations = 0;  ///< Newton steps
  std::string status;
  std::vector<double> base;              ///< per base parameter, K pi
  std::vector<double> standard;          ///< pi, per standard parameter
  std::vector<double> least_eigenvalue;  ///< of each link's pseudo-inertia
  double seconds = 0.0;
  /// The arm with these parameters as a URDF (io::to_urdf: the scenario model's joints,
  /// limits and tip, one inertial per moving body, the friction in <dynamics>, the
  /// armature in its opening comment), or empty with urdf_note saying why.
  std::string urdf, urdf_note;
};

/// How a simulated record was measured (the identify: block).
struct SimulationReport {
  double position_noise = 0.0, torque_noise = 0.0, position_step = 0.0;
  unsigned long long seed = 1;
  double duration_s = 0.0;
};

/// The torques predicted along a validation record, not used for fitting: the simulated
/// run of identify.validation, or a recorded CSV (IdentifyRequest::validation).
struct ValidationReport {
  std::string data;  ///< "simulated", or the CSV
  double duration_s = 0.0;
  long samples_used = 0;  ///< kept, after the margins
  /// Per joint, the RMS torque error of the estimate, of the scenario's model (of a
  /// simulated record the truth: what the noise leaves) and of the consistent parameters.
  std::vector<double> rms, rms_model, rms_consistent;
};

struct IdentifyReport {
  std::string data;   ///< the CSV, or "simulated"
  std::string model;  ///< the model's display name
  std::vector<std::string> joints;
  long samples = 0, samples_used = 0;  ///< the record's, and the rows fitted
  long decimation = 1;                 ///< every how many samples a row
  double sample_time = 0.0, cutoff_hz = 0.0;
  bool weighted = true;
  bool torque_held = false;
  bool velocity_recorded = false;
  int standard_parameters = 0;  ///< the regressor's columns
  /// One row per base parameter: its standard column's name, the scenario model's value
  /// (K pi), the estimate and its standard deviation.
  std::vector<std::string> names;
  std::vector<double> model_value, estimate, std_dev;
  std::vector<double> joint_sigma;       ///< the residual's standard deviation per joint
  std::vector<double> correlation_time;  ///< the residual's, per joint, in samples (1: white)
  double residual_rms = 0.0, condition = 0.0;
  double seconds = 0.0;                     ///< the estimation's wall time (filter to fit)
  std::vector<std::string> standard_names;  ///< the regressor's columns
  std::vector<double> standard_model;       ///< the scenario model's standard parameters
  std::optional<ConsistentReport> consistent;
  std::optional<SimulationReport> simulation;  ///< set for a simulated record
  std::optional<ValidationReport> validation;
};

/// rtmanip identify on a loaded scenario: the whole scenario checked as for run (its
/// identify: block included), its model built, the record read (request.data) or simulated
/// (its identify: block), and the arm identified. Refuses (io::ScenarioError, exit 2) a
/// model that is no torque-level serial arm, an unreadable CSV, a missing column (at the
/// header's line), a time that is not increasing or uniform (at its line), a record that
/// excites fewer parameters than the base set (with the rank), and no record at all (no
/// data and no identify: block). A simulated run that diverges throws DivergedError.
[[nodiscard]] IdentifyReport identify_scenario(const io::Scenario& scenario, const Options& options,
                                               const IdentifyRequest& request);

/// Reads and checks the scenario's identify: block (the check of the commands other than
/// identify).
void check_identify_block(const io::Scenario& scenario);

/// The report as `rtmanip identify --json` prints it (without the command's own keys):
/// data, joint_names, samples, samples_used, decimation, sample_time_s, cutoff_hz, weighted,
/// velocity_recorded, standard_parameters, base_parameters, joint_sigma, correlation_time,
/// residual_rms,
/// condition, seconds, parameters [{name, model, estimate, std_dev[, consistent]}], and
/// consistent: null, or {moved, distance_sigma, largest_move_sigma, iterations, status,
/// seconds, least_eigenvalue, standard_parameters [{name, model, consistent}], urdf (the
/// identified arm's URDF text, or null), urdf_note (why not, or "")}, and
/// simulation: null, or {position_noise_rad, torque_noise_n_m, position_step_rad, seed,
/// duration_s}, and validation: null or {data, duration_s, samples_used, torque_rms,
/// torque_rms_model, torque_rms_consistent}; a simulated record adds error (estimate - model) and
/// relative_error (null where the model's value is 0) to each parameter.
[[nodiscard]] nlohmann::json identify_json(const IdentifyReport& report);

/// The report's parameter table: name,model,estimate,std_dev[,consistent][,error], one row
/// per base parameter (error: of a simulated record, estimate - model).
[[nodiscard]] std::string identified_parameters_csv(const IdentifyReport& report);

/// The consistent standard parameters (report.consistent set): name,model,consistent, one row
/// per standard parameter. Those the base set does not determine are the prior's, moved
/// only as far as the base estimate needs.
[[nodiscard]] std::string consistent_standard_parameters_csv(const IdentifyReport& report);

}  // namespace rtmanip::cli
