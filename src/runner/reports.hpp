#pragma once
// Model reports: what a model adds to every run on it (extra time-series columns, metrics,
// text). A model entry that has one gives it in PreparedModel::report, made by
// model_report<P, R>() from its own report type R (src/entries/models/<type>.hpp):
//
//   explicit R(const RunSpec&);
//   std::vector<std::string> columns() const;              extra column names (with units)
//   void sample(double t, const State& x, const Input& u, double* cols);   every sample
//   void finish(const ModelOutcome&, nlohmann::json& metrics, std::ostream& text);
//
// The runner sees only ModelReport, the plant's state and input as plain vectors, so it
// names no model. A model without a report adds nothing.
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "registry.hpp"
#include "rtmanip/solvers/cvode.hpp"

namespace rtmanip::cli {

/// What the model report sees at the end of a run.
struct ModelOutcome {
  Eigen::VectorXd final_state;
  const std::vector<solvers::CvodeEvent>& events;  ///< CVODE root events (or empty)
  solvers::CvodeStats cvode_stats;
  bool cvode = false;
};

/// A model's report as the runner holds it. sample() runs at every sample and must not
/// allocate.
class ModelReport {
 public:
  virtual ~ModelReport() = default;
  [[nodiscard]] virtual std::vector<std::string> columns() const = 0;
  virtual void sample(double t, Eigen::Ref<const Eigen::VectorXd> x,
                      Eigen::Ref<const Eigen::VectorXd> u, double* cols) = 0;
  virtual void finish(const ModelOutcome& outcome, nlohmann::json& metrics, std::ostream& text) = 0;
};

/// A report of plant type P written against P's own State and Input.
template <class P, class R>
class TypedModelReport final : public ModelReport {
 public:
  explicit TypedModelReport(const RunSpec& spec) : r_(spec) {}
  [[nodiscard]] std::vector<std::string> columns() const override { return r_.columns(); }
  void sample(double t, Eigen::Ref<const Eigen::VectorXd> x, Eigen::Ref<const Eigen::VectorXd> u,
              double* cols) override {
    r_.sample(t, typename P::State(x), typename P::Input(u), cols);
  }
  void finish(const ModelOutcome& outcome, nlohmann::json& metrics, std::ostream& text) override {
    r_.finish(outcome, metrics, text);
  }

 private:
  R r_;
};

/// What a model entry stores in PreparedModel::report.
template <class P, class R>
[[nodiscard]] ModelReportFactory model_report() {
  return [](const RunSpec& spec) -> std::unique_ptr<ModelReport> {
    return std::make_unique<TypedModelReport<P, R>>(spec);
  };
}

}  // namespace rtmanip::cli
