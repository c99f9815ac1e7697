#pragma once
// Step-response metrics of a sampled signal y(t) for a step from y_initial to y_target.
// Off the real-time path (analysis and reporting), double precision only; nothing throws
// and nothing allocates.
//
// With the step size d = y_target - y_initial and the normalised response
// r(t) = (y(t) - y_initial) / d (so a negative step is handled like a positive one):
//   rise_time          time from r first reaching rise_low to r first reaching rise_high
//                      (10 % -> 90 % by default); crossings are linearly interpolated
//                      between samples. +inf if r never reaches rise_high (never rises).
//   overshoot_percent  100 max(0, max_k r_k - 1): the peak beyond the target in the step
//                      direction, in percent of |d| (measured against the target, not the
//                      final sample; the difference is steady_state_error).
//   peak_time          time (from t.front()) of the largest r_k.
//   settling_time      time (from t.front()) after which |y - y_target| <= band |d| holds
//                      for the rest of the record; the last exit from the band is linearly
//                      interpolated. 0 if the record is in the band throughout; +inf if the
//                      last sample is outside the band (never settles within the record).
//   steady_state_error y_target - y.back()
//   peak_abs_error     max_k |y_target - y_k| (includes the initial error |d|)
// A zero step (d == 0) makes rise_time, overshoot_percent, peak_time and settling_time NaN
// (they are relative to d); the two errors are still computed. Invalid input (empty or
// mismatched spans, non-finite samples, decreasing t, bad options) gives ok = false, an
// error message, and NaN everywhere.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>

#include <Eigen/Core>

namespace rtmanip {

struct MetricsOptions {
  double settling_band = 0.02;  ///< settling band as a fraction of |y_target - y_initial|
  double rise_low = 0.1;        ///< rise-time start, fraction of the step
  double rise_high = 0.9;       ///< rise-time end, fraction of the step
};

struct StepMetrics {
  double rise_time = std::numeric_limits<double>::quiet_NaN();           ///< s
  double overshoot_percent = std::numeric_limits<double>::quiet_NaN();   ///< %
  double peak_time = std::numeric_limits<double>::quiet_NaN();           ///< s
  double settling_time = std::numeric_limits<double>::quiet_NaN();       ///< s
  double steady_state_error = std::numeric_limits<double>::quiet_NaN();  ///< units of y
  double peak_abs_error = std::numeric_limits<double>::quiet_NaN();      ///< units of y
  bool ok = false;
  const char* error = nullptr;
};

namespace detail {
/// Time at which the linear interpolant between (t0, v0) and (t1, v1) reaches `level`.
[[nodiscard]] inline double crossing_time(double t0, double v0, double t1, double v1,
                                          double level) noexcept {
  const double dv = v1 - v0;
  if (dv == 0.0) return t1;
  return t0 + (level - v0) / dv * (t1 - t0);
}
}  // namespace detail

/// Step-response metrics; see the header comment for the definitions. t and y accept
/// std::vector<double> (or any contiguous double range) through std::span.
[[nodiscard]] inline StepMetrics step_metrics(std::span<const double> t, std::span<const double> y,
                                              double y_initial, double y_target,
                                              const MetricsOptions& options = {}) noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  StepMetrics m;
  const std::size_t n = t.size();
  if (n == 0 || y.size() != n) {
    m.error = "step_metrics: t and y must be non-empty and of equal length";
    return m;
  }
  if (!std::isfinite(y_initial) || !std::isfinite(y_target)) {
    m.error = "step_metrics: y_initial and y_target must be finite";
    return m;
  }
  if (!(options.settling_band > 0.0) || !std::isfinite(options.settling_band) ||
      !(options.rise_low >= 0.0) || !(options.rise_high > options.rise_low) ||
      !std::isfinite(options.rise_high)) {
    m.error = "step_metrics: need settling_band > 0 and 0 <= rise_low < rise_high";
    return m;
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(y[k])) {
      m.error = "step_metrics: t and y must be finite";
      return m;
    }
    if (k > 0 && t[k] < t[k - 1]) {
      m.error = "step_metrics: t must be non-decreasing";
      return m;
    }
  }

  m.steady_state_error = y_target - y[n - 1];
  double peak_err = 0.0;
  for (std::size_t k = 0; k < n; ++k) peak_err = std::max(peak_err, std::abs(y_target - y[k]));
  m.peak_abs_error = peak_err;
  m.ok = true;

  const double d = y_target - y_initial;
  if (d == 0.0) return m;  // relative metrics undefined for a zero step (stay NaN)
  const auto r = [&](std::size_t k) { return (y[k] - y_initial) / d; };

  // Rise time: first reaching rise_low, then first reaching rise_high.
  const auto first_reach = [&](double level) {
    for (std::size_t k = 0; k < n; ++k) {
      if (r(k) >= level) {
        return k == 0 ? t[0] : detail::crossing_time(t[k - 1], r(k - 1), t[k], r(k), level);
      }
    }
    return inf;
  };
  const double t_low = first_reach(options.rise_low);
  const double t_high = first_reach(options.rise_high);
  m.rise_time = (t_low == inf || t_high == inf) ? inf : t_high - t_low;

  // Overshoot and peak time.
  std::size_t k_peak = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (r(k) > r(k_peak)) k_peak = k;
  }
  m.overshoot_percent = 100.0 * std::max(0.0, r(k_peak) - 1.0);
  m.peak_time = t[k_peak] - t[0];

  // Settling time: the last sample outside the band, and the interpolated exit from it.
  const double band = options.settling_band * std::abs(d);
  std::size_t last_out = n;  // n = none outside
  for (std::size_t k = n; k-- > 0;) {
    if (std::abs(y[k] - y_target) > band) {
      last_out = k;
      break;
    }
  }
  if (last_out == n) {
    m.settling_time = 0.0;
  } else if (last_out == n - 1) {
    m.settling_time = inf;
  } else {
    const std::size_t k = last_out;
    const double e0 = y[k] - y_target, e1 = y[k + 1] - y_target;
    const double edge = std::copysign(band, e0);
    m.settling_time = detail::crossing_time(t[k], e0, t[k + 1], e1, edge) - t[0];
  }
  return m;
}

// ---------------------------------------------------------------------------------------
// Running (one-pass) forms, for runs too long to keep: each add(t, y) costs O(1) and the
// result equals the batch function on the same samples, bit for bit.

/// step_metrics() computed one sample at a time.
class StepMetricsAccumulator {
 public:
  StepMetricsAccumulator(double y_initial, double y_target,
                         const MetricsOptions& options = {}) noexcept
      : y0_(y_initial), target_(y_target), opt_(options), d_(y_target - y_initial) {
    valid_ = std::isfinite(y_initial) && std::isfinite(y_target) && options.settling_band > 0.0 &&
             std::isfinite(options.settling_band) && options.rise_low >= 0.0 &&
             options.rise_high > options.rise_low && std::isfinite(options.rise_high);
    band_ = options.settling_band * std::abs(d_);
  }

  void add(double t, double y) noexcept {
    if (!std::isfinite(t) || !std::isfinite(y) || (n_ > 0 && t < t_prev_)) finite_ = false;
    if (n_ == 0) t_first_ = t;
    peak_err_ = std::max(peak_err_, std::abs(target_ - y));
    if (d_ != 0.0) {
      const double r = (y - y0_) / d_;
      reach(t_low_, opt_.rise_low, t, r);
      reach(t_high_, opt_.rise_high, t, r);
      if (n_ == 0 || r > r_peak_) {
        r_peak_ = r;
        t_peak_ = t;
      }
      const double e = y - target_;
      if (awaiting_exit_) {  // the sample after the last one outside the band so far
        t_after_ = t;
        e_after_ = e;
        awaiting_exit_ = false;
      }
      if (std::abs(e) > band_) {
        any_out_ = true;
        t_out_ = t;
        e_out_ = e;
        awaiting_exit_ = true;
      }
      r_prev_ = r;
    }
    t_prev_ = t;
    y_last_ = y;
    ++n_;
  }

  [[nodiscard]] StepMetrics result() const noexcept {
    constexpr double inf = std::numeric_limits<double>::infinity();
    StepMetrics m;
    if (n_ == 0) {
      m.error = "step_metrics: t and y must be non-empty and of equal length";
      return m;
    }
    if (!valid_) {
      m.error = "step_metrics: bad target or options";
      return m;
    }
    if (!finite_) {
      m.error = "step_metrics: t and y must be finite";
      return m;
    }
    m.steady_state_error = target_ - y_last_;
    m.peak_abs_error = peak_err_;
    m.ok = true;
    if (d_ == 0.0) return m;
    m.rise_time = (t_low_ == inf || t_high_ == inf) ? inf : t_high_ - t_low_;
    m.overshoot_percent = 100.0 * std::max(0.0, r_peak_ - 1.0);
    m.peak_time = t_peak_ - t_first_;
    if (!any_out_) {
      m.settling_time = 0.0;
    } else if (awaiting_exit_) {
      m.settling_time = inf;
    } else {
      const double edge = std::copysign(band_, e_out_);
      m.settling_time = detail::crossing_time(t_out_, e_out_, t_after_, e_after_, edge) - t_first_;
    }
    return m;
  }

 private:
  void reach(double& t_at, double level, double t, double r) const noexcept {
    if (t_at != std::numeric_limits<double>::infinity()) return;
    if (r >= level) t_at = n_ == 0 ? t : detail::crossing_time(t_prev_, r_prev_, t, r, level);
  }

  double y0_, target_;
  MetricsOptions opt_;
  double d_;
  double band_ = 0.0;
  bool valid_ = true;
  bool finite_ = true;
  long n_ = 0;
  double t_first_ = 0.0, t_prev_ = 0.0, r_prev_ = 0.0, y_last_ = 0.0;
  double peak_err_ = 0.0;
  double t_low_ = std::numeric_limits<double>::infinity();
  double t_high_ = std::numeric_limits<double>::infinity();
  double r_peak_ = 0.0, t_peak_ = 0.0;
  bool any_out_ = false, awaiting_exit_ = false;
  double t_out_ = 0.0, e_out_ = 0.0, t_after_ = 0.0, e_after_ = 0.0;
};

/// The time at which a signal has first come within `band` x |target - initial| of its
/// target, the crossing interpolated linearly between samples (seed 003's rise time of
/// one joint, errata). +inf until it gets there; NaN for a zero displacement.
class BandEntryAccumulator {
 public:
  BandEntryAccumulator(double y_initial, double y_target, double band = 0.01) noexcept
      : target_(y_target),
        tol_(band * std::abs(y_target - y_initial)),
        zero_(y_target == y_initial) {}
  void add(double t, double y) noexcept {
    if (zero_ || done_) return;
    const double e = std::abs(y - target_);
    if (e <= tol_) {
      t_entry_ = first_ ? t : t_prev_ + (e_prev_ - tol_) / (e_prev_ - e) * (t - t_prev_);
      done_ = true;
      return;
    }
    first_ = false;
    t_prev_ = t;
    e_prev_ = e;
  }
  [[nodiscard]] bool zero_displacement() const noexcept { return zero_; }
  [[nodiscard]] double entry_time() const noexcept {
    return zero_ ? std::numeric_limits<double>::quiet_NaN() : t_entry_;
  }

 private:
  double target_, tol_;
  bool zero_;
  bool first_ = true, done_ = false;
  double t_prev_ = 0.0, e_prev_ = 0.0;
  double t_entry_ = std::numeric_limits<double>::infinity();
};

/// Integral error measures of e(t) = r(t) - y(t) over a run, summed over the outputs,
/// by the trapezoidal rule on the samples: ISE = int sum e_i^2, IAE = int sum |e_i|,
/// ITAE = int t sum |e_i| (t from the first sample).
class ErrorIntegrals {
 public:
  template <class Derived>
  void add(double t, const Eigen::MatrixBase<Derived>& e) noexcept {
    double sq = 0.0, ab = 0.0;
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      const double v = static_cast<double>(e(i));
      sq += v * v;
      ab += std::abs(v);
    }
    if (n_ == 0) {
      t0_ = t;
    } else {
      const double dt = t - t_prev_;
      ise_ += 0.5 * dt * (sq_prev_ + sq);
      iae_ += 0.5 * dt * (ab_prev_ + ab);
      itae_ += 0.5 * dt * ((t_prev_ - t0_) * ab_prev_ + (t - t0_) * ab);
    }
    t_prev_ = t;
    sq_prev_ = sq;
    ab_prev_ = ab;
    ++n_;
  }
  [[nodiscard]] double ise() const noexcept { return ise_; }
  [[nodiscard]] double iae() const noexcept { return iae_; }
  [[nodiscard]] double itae() const noexcept { return itae_; }

 private:
  long n_ = 0;
  double t0_ = 0.0, t_prev_ = 0.0, sq_prev_ = 0.0, ab_prev_ = 0.0;
  double ise_ = 0.0, iae_ = 0.0, itae_ = 0.0;
};

}  // namespace rtmanip
