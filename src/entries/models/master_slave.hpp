#pragma once
// What the seed 002 teleoperator adds to every run on it:
//   - columns contact_torque_Nm, reflected_torque_Nm (-tau_mc), operator_torque_Nm,
//     link_error_deg (th1 - th2), drive_error_deg (thm - ths);
//   - metrics max_link_error_deg, max_drive_error_deg, final_theta1_deg, final_theta2_deg;
//   - with analysis.residual_oscillation_from_s: the frequency and amplitude of the
//     master drive's oscillation after that time (over residual_oscillation_window_s,
//     default to the end; samples kept only for that window);
//   - with a wall: the contact instant (CVODE's event, or the first sample past the wall),
//     the peak contact torque, and the contact torque, reflected torque, drive and link
//     offsets and penetration at the end, averaged over analysis.settle_window_s (a ring
//     of that many samples).
#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "runner/reports.hpp"
#include "runner/units.hpp"
#include "rtmanip/analysis/master_slave_modes.hpp"
#include "rtmanip/models/tendon_master_slave.hpp"

namespace rtmanip::cli {

struct MasterSlaveSetup {
  MasterSlaveParams<double> params;
  TendonMasterSlave<double> plant;
  TendonMasterSlave<double>::State x0 = TendonMasterSlave<double>::State::Zero();
};
/// The model: block (joint parameters, operator, wall, initial angles).
MasterSlaveSetup read_master_slave(const io::Params& model);

/// The scenario's analysis: section (read by every command, so no key goes unchecked).
struct MasterSlaveAnalysis {
  std::optional<double> residual_from_s;  ///< residual_oscillation_from_s
  double residual_window_s = 0.0;         ///< residual_oscillation_window_s
  double settle_window_s = 0.0;
  struct GainDesignKeys {
    double zeta_d = 0.0, omega_d_hz = 0.0;
    master_slave::GainRule rule = master_slave::GainRule::eq17;
  };
  std::optional<GainDesignKeys> compare_design;  ///< eq. (18) gains to report beside given ones
  struct Sweep {
    double kp_min = 0.1, kp_max = 1e4;
    int points = 0;
  } sweep;
  double frf_f_min = 0.01, frf_f_max = 1000.0;
  int frf_points = 0;
  struct Tendons {
    std::vector<double> catalog, loads;
    double margin = 0.1, zeta_d = 0.0, omega_d_hz = 0.0;
    master_slave::GainRule rule = master_slave::GainRule::eq17;
  };
  std::optional<Tendons> tendons;
};
MasterSlaveAnalysis read_master_slave_analysis(const io::Scenario& sc);
master_slave::GainRule read_master_slave_rule(const io::Params& p);

struct MasterSlaveReport {
  using P = TendonMasterSlave<double>;
  explicit MasterSlaveReport(const RunSpec& spec)
      : plant_(std::get<P>(spec.model().plant)),
        keys_(std::any_cast<const MasterSlaveAnalysis&>(spec.model().extra)),
        h_(spec.loop.sample_time) {
    if (keys_.residual_from_s) {
      const auto n = static_cast<std::size_t>(keys_.residual_window_s / h_) + 2;
      osc_t_.reserve(n);
      osc_y_.reserve(n);
    }
    ring_capacity_ = static_cast<std::size_t>(keys_.settle_window_s / h_) + 2;
  }
  [[nodiscard]] std::vector<std::string> columns() const {
    return {"contact_torque_Nm", "reflected_torque_Nm", "operator_torque_Nm", "link_error_deg",
            "drive_error_deg"};
  }
  void sample(double t, const P::State& x, const P::Input& u, double* cols) {
    const bool prescribed = plant_.operator_params().mode == OperatorMode::prescribed_motion;
    const double contact = plant_.contact_torque(x);
    cols[0] = contact;
    cols[1] = -u(0);
    cols[2] = prescribed ? plant_.prescribed_operator_torque(t, x) : plant_.operator_torque(t);
    cols[3] = (x(0) - x(3)) * kDegPerRad;
    cols[4] = (x(1) - x(2)) * kDegPerRad;
    max_link_ = std::max(max_link_, std::abs(x(0) - x(3)));
    max_drive_ = std::max(max_drive_, std::abs(x(1) - x(2)));
    peak_contact_ = std::max(peak_contact_, contact);
    if (keys_.residual_from_s && t >= *keys_.residual_from_s &&
        t <= *keys_.residual_from_s + keys_.residual_window_s + 1e-12 &&
        osc_t_.size() < osc_t_.capacity()) {
      osc_t_.push_back(t);
      osc_y_.push_back(x(1));  // master drive: the fixed mode moves both drives
    }
    if (plant_.wall().enabled) {
      if (first_in_contact_ < 0.0 && x(3) > plant_.wall().position) {
        first_in_contact_ = t;
        first_contact_sample_ = k_;
      }
      ring_.push_back({t, contact, -u(0), x(1) - x(2), x(0) - x(3), x(3) - plant_.wall().position});
      if (ring_.size() > ring_capacity_) ring_.pop_front();
    }
    final_ = x;
    ++k_;
  }
  void finish(const ModelOutcome& o, nlohmann::json& m, std::ostream& text) {
    m["max_link_error_deg"] = max_link_ * kDegPerRad;
    m["max_drive_error_deg"] = max_drive_ * kDegPerRad;
    m["final_theta1_deg"] = final_(0) * kDegPerRad;
    m["final_theta2_deg"] = final_(3) * kDegPerRad;
    if (o.cvode) {
      m["cvode_steps"] = o.cvode_stats.steps;
      m["cvode_root_events"] = static_cast<double>(o.events.size());
    }
    if (keys_.residual_from_s) {
      const master_slave::MeasuredOscillation osc = master_slave::measure_oscillation(
          std::span<const double>(osc_t_), std::span<const double>(osc_y_), *keys_.residual_from_s);
      m["residual_oscillation_hz"] = osc.ok ? osc.hz : 0.0;
      m["residual_oscillation_amplitude_deg"] = osc.amplitude * kDegPerRad;
      m["residual_oscillation_crossings"] = osc.crossings;
      text << "  residual oscillation of th_m after " << *keys_.residual_from_s << " s: " << osc.hz
           << " Hz, amplitude " << osc.amplitude * kDegPerRad << " deg\n";
    }
    if (plant_.wall().enabled) {
      double t_contact = -1.0;
      std::string how = "none";
      for (const auto& e : o.events) {
        if (e.g_index == 0 && e.direction > 0) {
          t_contact = e.t;
          how = "cvode_event";
          break;
        }
      }
      if (t_contact < 0.0 && first_in_contact_ >= 0.0) {
        t_contact = first_in_contact_;
        how = "first_sample_in_contact";
        m["contact_sample"] = static_cast<double>(first_contact_sample_);
      }
      m["contact_time_s"] = t_contact;
      m["contact_detected_by"] = how;
      // Final values averaged over the last settle_window_s (0: the last sample).
      double te = 0, tr = 0, dr = 0, lk = 0, pen = 0;
      int cnt = 0;
      const double t_last = ring_.empty() ? 0.0 : ring_.back().t;
      for (auto it = ring_.rbegin(); it != ring_.rend(); ++it) {
        if (cnt > 0 && it->t < t_last - keys_.settle_window_s) break;
        te += it->contact;
        tr += it->reflected;
        dr += it->drive;
        lk += it->link;
        pen += it->penetration;
        ++cnt;
      }
      const double c = std::max(1, cnt);
      m["contact_torque_final_nm"] = te / c;
      m["reflected_torque_final_nm"] = tr / c;
      m["drive_offset_final_rad"] = dr / c;
      m["link_offset_final_rad"] = lk / c;
      m["penetration_final_rad"] = pen / c;
      m["contact_torque_peak_nm"] = peak_contact_;
      text << "  contact at t = " << t_contact << " s (" << how << "); final contact torque "
           << te / c << " N m, reflected " << tr / c << " N m\n";
    }
  }

 private:
  struct Held {
    double t, contact, reflected, drive, link, penetration;
  };
  P plant_;
  MasterSlaveAnalysis keys_;
  double h_;
  double max_link_ = 0.0, max_drive_ = 0.0, peak_contact_ = 0.0;
  std::vector<double> osc_t_, osc_y_;
  std::deque<Held> ring_;
  std::size_t ring_capacity_ = 2;
  double first_in_contact_ = -1.0;
  long k_ = 0, first_contact_sample_ = -1;
  P::State final_ = P::State::Zero();
};

}  // namespace rtmanip::cli
