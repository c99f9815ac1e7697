#pragma once
// Reference signals r(t) for N outputs, with their first three time derivatives, for any
// controller: a setpoint controller reads the value, a tracking controller the value and
// the rate, a computed-torque law also the acceleration, the feedback-linearizing law of
// seed 001 all four (value, rate, acceleration, jerk).
//
// Shapes (s = t - at, tau = s / duration, delta = to - from):
//   constant       r = to (from is ignored)
//   step           r = from for t < at, to for t >= at (derivatives zero)
//   ramp           r = from + delta tau on [0, 1], held before and after
//   minimum_jerk   r = from + delta (10 tau^3 - 15 tau^4 + 6 tau^5), zero rate and
//                  acceleration at both ends
//   cycloid        r = from + delta (tau - sin(2 pi tau) / (2 pi)), the trajectory of seed
//                  001, section V: q_i + (q_f - q_i) t/T - (q_f - q_i) sin(2 pi t/T)/(2 pi)
//   filtered_step  a step from -> to at `at` through a first-order w/(s + w) or a
//                  second-order Butterworth w^2/(s^2 + sqrt(2) w s + w^2) low-pass,
//                  w = 2 pi bandwidth_hz (seed 002's operator motion)
//   table          linear interpolation of (time, values) rows, held outside the table
//                  (rate = slope of the segment, higher derivatives zero)
//   fourier        a finite Fourier series per output over `periods` periods of the base
//                  frequency wf = 2 pi base_frequency_hz (Swevers et al., IEEE T-RA 13(5),
//                  1997), from `from` at s = 0:
//                    r_i = from_i + sum_l a_il / (wf l) sin(wf l s) - b_il / (wf l) (cos(wf l s) - 1),
//                    r_i' = sum_l a_il cos(wf l s) + b_il sin(wf l s)
//                  (l = 1..harmonics; a and b in rate units), held at `from` outside. It
//                  starts and ends at rest where sum_l a_il = 0 and sum_l l b_il = 0.
// The profiles hold `from` for s <= 0 and `to` for s > duration (at s = duration the formula
// gives the left limit), so their derivatives jump at the ends: breakpoints() returns those
// instants, where a variable-step integrator should be restarted.
//
// Evaluation is noexcept and allocation-free. A table refers to caller-owned storage (it
// is not copied): keep the rows alive as long as the signal.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>

#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

enum class ReferenceShape : std::uint8_t {
  constant,
  step,
  ramp,
  minimum_jerk,
  cycloid,
  filtered_step,
  table,
  fourier,
};

[[nodiscard]] constexpr const char* to_string(ReferenceShape s) noexcept {
  switch (s) {
    case ReferenceShape::constant: return "constant";
    case ReferenceShape::step: return "step";
    case ReferenceShape::ramp: return "ramp";
    case ReferenceShape::minimum_jerk: return "minimum_jerk";
    case ReferenceShape::cycloid: return "cycloid";
    case ReferenceShape::filtered_step: return "filtered_step";
    case ReferenceShape::table: return "table";
    case ReferenceShape::fourier: return "fourier";
  }
  return "?";
}

/// One scalar channel of a low-pass filtered unit step at tau >= 0 (value and three
/// derivatives), amplitude a, bandwidth w (rad/s), order 1 or 2. Right-continuous at 0.
template <class Scalar>
struct FilteredStepValue {
  Scalar value, rate, acceleration, jerk;
};
template <class Scalar>
[[nodiscard]] FilteredStepValue<Scalar> filtered_step_response(Scalar a, Scalar w, int order,
                                                               Scalar tau) noexcept {
  if (!(tau >= Scalar(0))) return {Scalar(0), Scalar(0), Scalar(0), Scalar(0)};
  if (order == 1) {  // w / (s + w)
    const Scalar e = std::exp(-w * tau);
    return {a * (Scalar(1) - e), a * w * e, -a * w * w * e, a * w * w * w * e};
  }
  // w^2 / (s^2 + 2 z w s + w^2), z = 1/sqrt(2): the -3 dB frequency is w.
  const Scalar z = Scalar(1) / std::sqrt(Scalar(2));
  const Scalar root = std::sqrt(Scalar(1) - z * z);
  const Scalar wd = w * root;
  const Scalar e = std::exp(-z * w * tau);
  const Scalar c = std::cos(wd * tau), s = std::sin(wd * tau);
  return {a * (Scalar(1) - e * (c + (z / root) * s)), a * (w / root) * e * s,
          a * (w / root) * e * (wd * c - z * w * s),
          a * (w / root) * e * (Scalar(-2) * z * w * wd * c + (z * z * w * w - wd * wd) * s)};
}

template <class Scalar, int N>
struct ReferenceValue {
  using Vec = Vector<Scalar, N>;
  Vec value = Vec::Zero();
  Vec rate = Vec::Zero();
  Vec acceleration = Vec::Zero();
  Vec jerk = Vec::Zero();
};

template <class Scalar, int N>
struct ReferenceSpec {
  using Vec = Vector<Scalar, N>;
  ReferenceShape shape = ReferenceShape::constant;
  Vec from = Vec::Zero();
  Vec to = Vec::Zero();
  Scalar at = Scalar(0);                   ///< s: step instant, start of a profile or filter
  Scalar duration = Scalar(1);             ///< s: ramp, minimum_jerk, cycloid
  Scalar bandwidth_hz = Scalar(1);         ///< filtered_step
  int order = 2;                           ///< filtered_step: 1 or 2
  std::span<const Scalar> table_time;      ///< table: strictly increasing times (s)
  std::span<const Scalar> table_values;    ///< table: N values per row, row-major
  Scalar base_frequency_hz = Scalar(0.1);  ///< fourier
  int harmonics = 0;                       ///< fourier: l = 1..harmonics
  int periods = 1;                         ///< fourier
  std::span<const Scalar> fourier_a;       ///< fourier: harmonics values per output, row-major
  std::span<const Scalar> fourier_b;       ///< fourier: the same layout

  [[nodiscard]] Validation validate() const noexcept {
    if (!from.allFinite()) return Validation::failure("from", "must be finite");
    if (!to.allFinite()) return Validation::failure("to", "must be finite");
    if (!std::isfinite(at)) return Validation::failure("at_s", "must be finite");
    switch (shape) {
      case ReferenceShape::ramp:
      case ReferenceShape::minimum_jerk:
      case ReferenceShape::cycloid:
        return require(positive_finite(duration), "duration_s", "must be > 0");
      case ReferenceShape::filtered_step:
        if (!positive_finite(bandwidth_hz))
          return Validation::failure("bandwidth_hz", "must be > 0");
        return require(order == 1 || order == 2, "order", "must be 1 or 2");
      case ReferenceShape::table: {
        const std::size_t rows = table_time.size();
        if (rows < 1) return Validation::failure("table", "needs at least one row");
        if (table_values.size() != rows * static_cast<std::size_t>(N))
          return Validation::failure("table", "each row needs a time and one value per output");
        for (std::size_t k = 0; k < rows; ++k) {
          if (!std::isfinite(table_time[k]))
            return Validation::failure("table", "times must be finite");
          if (k > 0 && !(table_time[k] > table_time[k - 1]))
            return Validation::failure("table", "times must be strictly increasing");
        }
        for (Scalar v : table_values)
          if (!std::isfinite(v)) return Validation::failure("table", "values must be finite");
        return {};
      }
      case ReferenceShape::fourier: {
        if (!positive_finite(base_frequency_hz))
          return Validation::failure("base_frequency_hz", "must be > 0");
        if (periods < 1) return Validation::failure("periods", "must be >= 1");
        if (harmonics < 1) return Validation::failure("a", "needs at least one harmonic");
        const auto size = static_cast<std::size_t>(harmonics) * static_cast<std::size_t>(N);
        if (fourier_a.size() != size)
          return Validation::failure("a", "needs one row of harmonics per output");
        if (fourier_b.size() != size)
          return Validation::failure("b", "needs one row of harmonics per output");
        for (std::size_t k = 0; k < size; ++k) {
          if (!std::isfinite(fourier_a[k])) return Validation::failure("a", "must be finite");
          if (!std::isfinite(fourier_b[k])) return Validation::failure("b", "must be finite");
        }
        return {};
      }
      default: return {};
    }
  }
};

template <class Scalar, int N>
class ReferenceSignal {
 public:
  using Vec = Vector<Scalar, N>;
  using Spec = ReferenceSpec<Scalar, N>;
  using Value = ReferenceValue<Scalar, N>;

  ReferenceSignal() noexcept = default;
  explicit ReferenceSignal(const Spec& spec) noexcept : s_(spec) {}
  /// A constant reference.
  [[nodiscard]] static ReferenceSignal constant(const Vec& value) noexcept {
    Spec s;
    s.shape = ReferenceShape::constant;
    s.from = value;
    s.to = value;
    return ReferenceSignal(s);
  }

  [[nodiscard]] const Spec& spec() const noexcept { return s_; }
  [[nodiscard]] Validation validate() const noexcept { return s_.validate(); }

  /// The value r(t).
  [[nodiscard]] Vec operator()(Scalar t) const noexcept { return at(t).value; }

  /// The value at the end of the signal (t -> infinity).
  [[nodiscard]] Vec final_value() const noexcept {
    if (s_.shape == ReferenceShape::table) return row(s_.table_time.size() - 1);
    if (s_.shape == ReferenceShape::fourier) return s_.from;
    return s_.to;
  }
  /// The value at t -> -infinity (before anything starts).
  [[nodiscard]] Vec initial_value() const noexcept {
    if (s_.shape == ReferenceShape::constant) return s_.to;
    if (s_.shape == ReferenceShape::table) return row(0);
    return s_.from;
  }

  /// Instants where a derivative jumps (at most 2 for the shapes here; table rows are
  /// corners too but are not listed). Returns how many were written to `out`.
  [[nodiscard]] int breakpoints(Scalar out[2]) const noexcept {
    switch (s_.shape) {
      case ReferenceShape::step:
      case ReferenceShape::filtered_step: out[0] = s_.at; return 1;
      case ReferenceShape::ramp:
      case ReferenceShape::minimum_jerk:
      case ReferenceShape::cycloid:
        out[0] = s_.at;
        out[1] = s_.at + s_.duration;
        return 2;
      case ReferenceShape::fourier:
        out[0] = s_.at;
        out[1] = s_.at + fourier_duration();
        return 2;
      default: return 0;
    }
  }

  /// fourier: the length of the series, periods / base_frequency_hz (s).
  [[nodiscard]] Scalar fourier_duration() const noexcept {
    return static_cast<Scalar>(s_.periods) / s_.base_frequency_hz;
  }

  /// Value and derivatives at t.
  [[nodiscard]] Value at(Scalar t) const noexcept {
    Value r;
    const Vec delta = s_.to - s_.from;
    switch (s_.shape) {
      case ReferenceShape::constant: r.value = s_.to; return r;
      case ReferenceShape::step: r.value = t < s_.at ? s_.from : s_.to; return r;
      case ReferenceShape::ramp:
      case ReferenceShape::minimum_jerk:
      case ReferenceShape::cycloid: {
        const Scalar s = t - s_.at;
        if (!(s > Scalar(0))) {
          r.value = s_.from;
          return r;
        }
        if (s > s_.duration) {
          r.value = s_.to;
          return r;
        }
        profile(s, delta, r);
        return r;
      }
      case ReferenceShape::filtered_step: {
        const Scalar w = Scalar(2) * std::numbers::pi_v<Scalar> * s_.bandwidth_hz;
        const Scalar tau = t - s_.at;
        for (int i = 0; i < N; ++i) {
          const FilteredStepValue<Scalar> f = filtered_step_response(delta(i), w, s_.order, tau);
          r.value(i) = s_.from(i) + f.value;
          r.rate(i) = f.rate;
          r.acceleration(i) = f.acceleration;
          r.jerk(i) = f.jerk;
        }
        return r;
      }
      case ReferenceShape::table: {
        const auto& ts = s_.table_time;
        const std::size_t n = ts.size();
        if (n == 0) return r;
        if (!(t > ts[0])) {
          r.value = row(0);
          return r;
        }
        if (!(t < ts[n - 1])) {
          r.value = row(n - 1);
          return r;
        }
        // First row with time > t (binary search; no allocation).
        const std::size_t k =
            static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
        const Scalar t0 = ts[k - 1], t1 = ts[k];
        const Vec v0 = row(k - 1), v1 = row(k);
        const Scalar f = (t - t0) / (t1 - t0);
        r.value = v0 + f * (v1 - v0);
        r.rate = (v1 - v0) / (t1 - t0);
        return r;
      }
      case ReferenceShape::fourier: {
        const Scalar s = t - s_.at;
        r.value = s_.from;
        if (!(s > Scalar(0)) || s > fourier_duration()) return r;
        const Scalar wf = Scalar(2) * std::numbers::pi_v<Scalar> * s_.base_frequency_hz;
        const auto L = static_cast<std::size_t>(s_.harmonics);
        for (int i = 0; i < N; ++i)
          for (std::size_t l = 0; l < L; ++l) {
            const std::size_t k = static_cast<std::size_t>(i) * L + l;
            const Scalar w = wf * static_cast<Scalar>(l + 1);
            const Scalar a = s_.fourier_a[k], b = s_.fourier_b[k];
            const Scalar sn = std::sin(w * s), c = std::cos(w * s);
            r.value(i) += (a * sn - b * (c - Scalar(1))) / w;
            r.rate(i) += a * c + b * sn;
            r.acceleration(i) += w * (b * c - a * sn);
            r.jerk(i) -= w * w * (a * c + b * sn);
          }
        return r;
      }
    }
    return r;
  }

 private:
  [[nodiscard]] Vec row(std::size_t k) const noexcept {
    Vec v;
    for (int i = 0; i < N; ++i)
      v(i) = s_.table_values[k * static_cast<std::size_t>(N) + static_cast<std::size_t>(i)];
    return v;
  }

  void profile(Scalar s, const Vec& delta, Value& r) const noexcept {
    const Scalar T = s_.duration;
    switch (s_.shape) {
      case ReferenceShape::ramp:
        r.value = s_.from + delta * (s / T);
        r.rate = delta / T;
        return;
      case ReferenceShape::minimum_jerk: {
        const Scalar tau = s / T, t2 = tau * tau, t3 = t2 * tau;
        r.value = s_.from + delta * (t3 * (Scalar(10) - Scalar(15) * tau + Scalar(6) * t2));
        r.rate = delta * (Scalar(30) * t2 * (Scalar(1) - Scalar(2) * tau + t2) / T);
        r.acceleration =
            delta * (Scalar(60) * tau * (Scalar(1) - Scalar(3) * tau + Scalar(2) * t2) / (T * T));
        r.jerk =
            delta * (Scalar(60) * (Scalar(1) - Scalar(6) * tau + Scalar(6) * t2) / (T * T * T));
        return;
      }
      default: {  // cycloid, seed 001 section V
        const Scalar two_pi = Scalar(2) * std::numbers::pi_v<Scalar>;
        const Scalar w = two_pi / T;
        const Scalar sn = std::sin(w * s), c = std::cos(w * s);
        r.value = s_.from + delta * (s / T - sn / two_pi);
        r.rate = delta * ((Scalar(1) - c) / T);
        r.acceleration = delta * (w * sn / T);
        r.jerk = delta * (w * w * c / T);
        return;
      }
    }
  }

  Spec s_{};
};

}  // namespace rtmanip
