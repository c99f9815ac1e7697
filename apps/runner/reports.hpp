#pragma once
// Model reports: what a model adds to every run on it (extra time-series columns, metrics,
// text). The primary template adds nothing; apps/models/<type>.hpp specialise it.
//
//   explicit ModelReport(const RunSpec&);
//   std::vector<std::string> columns() const;              extra column names (with units)
//   void sample(double t, const State& x, const Input& u, double* cols);   every sample
//   void finish(const ModelOutcome&, nlohmann::json& metrics, std::ostream& text);
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "registry.hpp"
#include "rtmanip/reference/cvode.hpp"

namespace rtmanip::cli {

/// What the model report sees at the end of a run.
struct ModelOutcome {
  Eigen::VectorXd final_state;
  const std::vector<reference::CvodeEvent>& events;  ///< CVODE root events (or empty)
  reference::CvodeStats cvode_stats;
  bool cvode = false;
};

template <class P>
struct ModelReport {
  explicit ModelReport(const RunSpec&) {}
  [[nodiscard]] std::vector<std::string> columns() const { return {}; }
  void sample(double, const typename P::State&, const typename P::Input&, double*) {}
  void finish(const ModelOutcome&, nlohmann::json&, std::ostream&) {}
};

}  // namespace rtmanip::cli

#include "models/flexible_link.hpp"
#include "models/master_slave.hpp"
#include "models/armature_arm.hpp"
#include "models/pendulum.hpp"
#include "models/serial_arm.hpp"
