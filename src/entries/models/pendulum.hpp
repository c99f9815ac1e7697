#pragma once
// What the pendulum adds to every run on it: the final angle, and without a controller the
// largest relative change of the energy T + V (an integrator check).
#include <algorithm>
#include <cmath>

#include "runner/reports.hpp"
#include "rtmanip/models/pendulum.hpp"

namespace rtmanip::cli {

struct PendulumReport {
  using P = Pendulum<double>;
  explicit PendulumReport(const RunSpec& spec)
      : plant_(std::get<P>(spec.model().plant)),
        e0_(plant_.energy(P::State(spec.model().x0))),
        open_loop_(spec.scenario.controller_type.empty() ||
                   spec.scenario.controller_type == "none") {}
  [[nodiscard]] std::vector<std::string> columns() const { return {}; }
  void sample(double, const P::State& x, const P::Input&, double*) {
    if (open_loop_)
      drift_ = std::max(drift_, std::abs(plant_.energy(x) - e0_));  // reported only then
  }
  void finish(const ModelOutcome& o, nlohmann::json& m, std::ostream& text) {
    m["final_theta_rad"] = o.final_state(0);
    if (open_loop_) {
      const double rel = e0_ > 0.0 ? drift_ / e0_ : drift_;
      m["energy_drift_rel"] = rel;
      text << "free response: max relative energy drift " << rel << "\n";
    }
  }

 private:
  P plant_;
  double e0_;
  bool open_loop_;
  double drift_ = 0.0;
};

}  // namespace rtmanip::cli
