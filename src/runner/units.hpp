#pragma once
// The command line's shared helpers: units, fixed-size vector readers, JSON of Eigen
// vectors and of step metrics. Every app file uses these, none has its own. Numbers as
// text: io::format_number and io::format_fixed (rtmanip/io/format.hpp).
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "rtmanip/core/metrics.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/io/format.hpp"
#include "rtmanip/io/scenario.hpp"

namespace rtmanip::cli {

/// Degrees to radians (multiply a value in degrees) and back.
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

/// A list of exactly N numbers (times `scale`), e.g. read_vector<3>(p, "q0_deg", kRadPerDeg).
template <int N>
Vector<double, N> read_vector(const io::Params& p, std::string_view key, double scale = 1.0) {
  const auto v = p.numbers(key, N);
  Vector<double, N> out;
  for (int i = 0; i < N; ++i) out(i) = v[static_cast<std::size_t>(i)] * scale;
  return out;
}
template <int N>
Vector<double, N> read_vector(const io::Params& p, std::string_view key,
                              const Vector<double, N>& fallback, double scale = 1.0) {
  std::vector<double> fb(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) fb[static_cast<std::size_t>(i)] = fallback(i) / scale;
  const auto v = p.numbers(key, fb, N);
  Vector<double, N> out;
  for (int i = 0; i < N; ++i) out(i) = v[static_cast<std::size_t>(i)] * scale;
  return out;
}

/// N values from a number (broadcast to every joint) or a list of N numbers.
std::vector<double> read_per_joint(const io::Params& p, std::string_view key, std::size_t n,
                                   double fallback);
std::vector<double> read_per_joint(const io::Params& p, std::string_view key, std::size_t n);

template <class Derived>
nlohmann::json to_json(const Eigen::MatrixBase<Derived>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(static_cast<double>(v(i)));
  return a;
}

/// A number for JSON: NaN and infinities (not JSON numbers) become null.
inline nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

/// The step-response metrics under their report names (s, %).
inline void put_step_metrics(nlohmann::json& m, const StepMetrics& s) {
  m["rise_time_s"] = number(s.rise_time);
  m["overshoot_percent"] = number(s.overshoot_percent);
  m["settling_time_s"] = number(s.settling_time);
  m["peak_time_s"] = number(s.peak_time);
}

}  // namespace rtmanip::cli
