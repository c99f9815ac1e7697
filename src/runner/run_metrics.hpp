#pragma once
// The metrics every closed-loop run reports, from running accumulators over every sample
// (run.hpp): final_error (per joint, reference - measurement, output units),
// max_abs_error, max_abs_command, fault_samples, ise, iae, itae, finite, and the step
// metrics of the joints that move (the worst joint).
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/metrics.hpp"
#include "units.hpp"

namespace rtmanip::cli {

/// The accumulators of the metrics every run reports, for N joints.
template <int N>
class RunMetrics {
 public:
  RunMetrics(const Vector<double, N>& q0, const Vector<double, N>& target) {
    for (int j = 0; j < N; ++j) step_.emplace_back(q0(j), target(j));
    zero_step_ = (target - q0).cwiseAbs().maxCoeff() == 0.0;
    for (int j = 0; j < N; ++j) moving_[static_cast<std::size_t>(j)] = target(j) != q0(j);
  }
  template <class U>
  void add(double t, const Vector<double, N>& q, const Vector<double, N>& r, const U& u,
           Fault fault) {
    const Vector<double, N> e = r - q;
    integrals_.add(t, e);
    max_err_ = std::max(max_err_, e.cwiseAbs().maxCoeff());
    if (u.size() > 0) max_u_ = std::max(max_u_, static_cast<double>(u.cwiseAbs().maxCoeff()));
    finite_ = finite_ && q.allFinite() && u.allFinite();
    if (any(fault)) ++fault_samples_;
    for (int j = 0; j < N; ++j) step_[static_cast<std::size_t>(j)].add(t, q(j));
    last_error_ = e;
  }
  void put(nlohmann::json& m) const {
    m["final_error"] = to_json(last_error_);
    m["max_abs_error"] = number(max_err_);
    m["max_abs_command"] = number(max_u_);
    m["fault_samples"] = fault_samples_;
    m["ise"] = number(integrals_.ise());
    m["iae"] = number(integrals_.iae());
    m["itae"] = number(integrals_.itae());
    m["finite"] = finite_;
    // Step metrics: the worst of the joints that move.
    StepMetrics worst;
    bool have = false;
    for (int j = 0; j < N; ++j) {
      if (!moving_[static_cast<std::size_t>(j)]) continue;
      const StepMetrics s = step_[static_cast<std::size_t>(j)].result();
      if (!s.ok) continue;
      if (!have) {
        worst = s;
        have = true;
        continue;
      }
      worst.rise_time = std::max(worst.rise_time, s.rise_time);
      worst.overshoot_percent = std::max(worst.overshoot_percent, s.overshoot_percent);
      worst.settling_time = std::max(worst.settling_time, s.settling_time);
      worst.peak_time = std::max(worst.peak_time, s.peak_time);
    }
    if (have) put_step_metrics(m, worst);
  }
  [[nodiscard]] const StepMetrics step(int j) const {
    return step_[static_cast<std::size_t>(j)].result();
  }
  [[nodiscard]] double max_abs_command() const noexcept { return max_u_; }
  [[nodiscard]] double max_abs_error() const noexcept { return max_err_; }
  [[nodiscard]] const Vector<double, N>& final_error() const noexcept { return last_error_; }
  [[nodiscard]] bool finite() const noexcept { return finite_; }

 private:
  std::vector<StepMetricsAccumulator> step_;
  std::array<bool, static_cast<std::size_t>(N)> moving_{};
  bool zero_step_ = true;
  ErrorIntegrals integrals_;
  double max_err_ = 0.0, max_u_ = 0.0;
  long fault_samples_ = 0;
  bool finite_ = true;
  Vector<double, N> last_error_ = Vector<double, N>::Zero();
};

}  // namespace rtmanip::cli
