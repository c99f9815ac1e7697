#pragma once
// What the flexible link adds to every run on it (seed 000):
//   - columns tip_x_m, tip_y_m: the tip of the nonlinear link (also under the linearized
//     plant, whose state has the same meaning);
//   - under control, for a move from theta0 to the reference's final value: tip reverse
//     motion (the tip angle psi = atan2(X, -Y) first leaves a band of 0.1 % of the step in
//     the direction opposite to the move), its peak (rad) and the tip's reverse X (m), the
//     holding torque at the target, the final tip position;
//   - without control: the largest relative change of the energy T + Pi (nonlinear plant).
#include <algorithm>
#include <any>
#include <cmath>
#include <memory>

#include "runner/reports.hpp"
#include "rtmanip/models/flexible_link.hpp"

namespace rtmanip::cli {

/// Kept by the model entry for the report: the nonlinear link (a FlexibleLink<modes>).
struct FlexibleLinkExtra {
  FlexibleLinkParams<double> params;
  int modes = 2;
  std::shared_ptr<const std::any> link;
};

FlexibleLinkParams<double> read_flexible_link_params(const io::Params& model);
int read_mode_count(const io::Params& model);

template <int N>
struct FlexibleLinkReport {
  using Link = FlexibleLink<N>;
  explicit FlexibleLinkReport(const RunSpec& spec)
      : link_(std::any_cast<const Link&>(
            *std::any_cast<const FlexibleLinkExtra&>(spec.model().extra).link)),
        controlled_(!spec.scenario.controller_type.empty() &&
                    spec.scenario.controller_type != "none"),
        theta0_(spec.model().x0(0)),
        target_(spec.reference.to.empty() ? theta0_ : spec.reference.to[0]) {
    const typename Link::State x0 = spec.model().x0;
    e0_ = link_.energy(x0);
    const Vector<double, 2> tip = link_.tip_position(x0);
    psi0_ = std::atan2(tip(0), -tip(1));
    x_tip0_ = tip(0);
    dir_ = target_ >= theta0_ ? 1.0 : -1.0;
    threshold_ = 1e-3 * std::abs(target_ - theta0_);
    linearized_ = spec.model().display != "flexible_link";
  }
  [[nodiscard]] std::vector<std::string> columns() const { return {"tip_x_m", "tip_y_m"}; }
  void sample(double, const typename Link::State& x, const Vector<double, 1>& u, double* cols) {
    const Vector<double, 2> tip = link_.tip_position(x);
    cols[0] = tip(0);
    cols[1] = tip(1);
    last_tip_ = tip;
    last_u_ = u(0);
    if (!linearized_) drift_ = std::max(drift_, std::abs(link_.energy(x) - e0_));
    const double dpsi = (std::atan2(tip(0), -tip(1)) - psi0_) * dir_;
    if (!decided_ && std::abs(dpsi) > threshold_) {
      reverse_ = dpsi < 0.0;
      decided_ = true;
    }
    peak_rad_ = std::max(peak_rad_, -dpsi);
    peak_x_ = std::max(peak_x_, -(tip(0) - x_tip0_) * dir_);
  }
  void finish(const ModelOutcome&, nlohmann::json& m, std::ostream& text) {
    m["final_tip_x_m"] = last_tip_(0);
    m["final_tip_y_m"] = last_tip_(1);
    if (!controlled_) {
      if (!linearized_) m["energy_drift_rel"] = e0_ > 0.0 ? drift_ / e0_ : drift_;
      return;
    }
    const auto eq = link_.equilibrium_at_angle(target_);
    if (eq.ok) m["holding_torque_Nm"] = eq.torque;
    m["final_torque_Nm"] = last_u_;
    m["tip_reverse_motion"] = reverse_;
    m["tip_reverse_peak_rad"] = peak_rad_;
    m["tip_reverse_x_m"] = peak_x_;
    text << "  tip reverse motion " << (reverse_ ? "yes" : "no") << " (" << peak_x_ << " m, "
         << peak_rad_ << " rad)\n";
  }

 private:
  Link link_;
  bool controlled_;
  double theta0_, target_;
  double e0_ = 0.0, drift_ = 0.0;
  double psi0_ = 0.0, x_tip0_ = 0.0, dir_ = 1.0, threshold_ = 0.0;
  bool linearized_ = false;
  bool decided_ = false, reverse_ = false;
  double peak_rad_ = 0.0, peak_x_ = 0.0, last_u_ = 0.0;
  Vector<double, 2> last_tip_ = Vector<double, 2>::Zero();
};

}  // namespace rtmanip::cli
