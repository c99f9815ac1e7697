#pragma once
// Cartesian references: a frame's pose, twist and acceleration at time t, for task-space
// controllers. Header-only, noexcept, allocation-free (fixed capacity), double and float.
//
//   CartesianSample<S>          pose (core/pose.hpp's Placement), velocity [v; w] and
//                               acceleration [a; alpha], base coordinates
//   cartesian_hold(pose)        the pose held: zero twist and acceleration
//   CartesianLine<S>            from pose a to pose b in T seconds from t0: the position on
//                               the straight line, the rotation along the geodesic (slerp),
//                               both time-scaled by the minimum-jerk profile, at rest at
//                               both ends; a before t0, b after t0 + T
//   CartesianPath<S, K>         up to K poses with a duration per segment: one
//                               CartesianLine per segment, at rest at every via-pose
//
// The minimum-jerk profile (Flash and Hogan 1985): s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,
// tau = (t - t0) / T in [0, 1], with s' = 30 tau^2 (1 - tau)^2 / T and
// s'' = 60 tau (1 - tau) (1 - 2 tau) / T^2: zero velocity and acceleration at both ends.
// With phi = log(R_a^T R_b) (the rotation from a to b in a's frame), R(t) = R_a exp(s phi):
// exp(s [phi]x) leaves phi unchanged, so the angular velocity in the base is
// w = s' R_a phi and the angular acceleration alpha = s'' R_a phi; the position
// p = p_a + s (p_b - p_a) moves at v = s' (p_b - p_a), a = s'' (p_b - p_a).
#include <array>
#include <cmath>
#include <cstddef>

#include "rtmanip/core/pose.hpp"
#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class S = double>
struct CartesianSample {
  Placement<S> pose;
  Vector<S, 6> velocity = Vector<S, 6>::Zero();      ///< [v; w], base coordinates
  Vector<S, 6> acceleration = Vector<S, 6>::Zero();  ///< [a; alpha], base coordinates
};

/// The pose held.
template <class S>
[[nodiscard]] CartesianSample<S> cartesian_hold(const Placement<S>& pose) noexcept {
  return CartesianSample<S>{pose, Vector<S, 6>::Zero(), Vector<S, 6>::Zero()};
}

/// From a to b in `duration` seconds from `start`, minimum-jerk in time (header comment).
template <class S = double>
class CartesianLine {
 public:
  CartesianLine() noexcept = default;
  CartesianLine(const Placement<S>& a, const Placement<S>& b, S start, S duration) noexcept
      : a_(a),
        b_(b),
        dp_(b.p - a.p),
        phi_(rotation_log(SquareMatrix<S, 3>(a.R.transpose() * b.R))),
        axis_base_(a.R * phi_),
        start_(start),
        duration_(duration) {}

  /// duration > 0 and finite, start finite, both poses finite.
  [[nodiscard]] Validation validate() const noexcept {
    return first_failure(
        require(positive_finite(duration_), "duration_s", "must be > 0"),
        require(std::isfinite(start_), "start_s", "must be finite"),
        require(a_.R.allFinite() && a_.p.allFinite() && b_.R.allFinite() && b_.p.allFinite(),
                "poses", "must be finite"));
  }

  [[nodiscard]] CartesianSample<S> at(S t) const noexcept {
    if (!(t > start_)) return cartesian_hold(a_);
    if (!(t < start_ + duration_)) return cartesian_hold(b_);
    const S tau = (t - start_) / duration_;
    const S one = S(1) - tau;
    const S s = tau * tau * tau * (S(10) - S(15) * tau + S(6) * tau * tau);
    const S sd = S(30) * tau * tau * one * one / duration_;
    const S sdd = S(60) * tau * one * (S(1) - S(2) * tau) / (duration_ * duration_);
    CartesianSample<S> out;
    out.pose.p = a_.p + s * dp_;
    out.pose.R = a_.R * rotation_exp(Vector<S, 3>(s * phi_));
    out.velocity << sd * dp_, sd * axis_base_;
    out.acceleration << sdd * dp_, sdd * axis_base_;
    return out;
  }

  [[nodiscard]] const Placement<S>& from() const noexcept { return a_; }
  [[nodiscard]] const Placement<S>& to() const noexcept { return b_; }
  [[nodiscard]] S start() const noexcept { return start_; }
  [[nodiscard]] S duration() const noexcept { return duration_; }

 private:
  Placement<S> a_, b_;
  Vector<S, 3> dp_ = Vector<S, 3>::Zero();
  Vector<S, 3> phi_ = Vector<S, 3>::Zero();        ///< log(R_a^T R_b), a's frame
  Vector<S, 3> axis_base_ = Vector<S, 3>::Zero();  ///< R_a phi, base
  S start_ = S(0);
  S duration_ = S(1);
};

/// Via-poses with a duration per segment, from `start`: at rest at every pose (each segment
/// a CartesianLine). Holds at most K poses (K - 1 segments).
template <class S = double, int K = 16>
class CartesianPath {
  static_assert(K >= 2, "a path has at least two poses");

 public:
  CartesianPath() noexcept = default;

  /// Clears the path and starts it at `pose`, time `start`.
  void reset(const Placement<S>& pose, S start) noexcept {
    segments_ = 0;
    first_ = pose;
    end_time_ = start;
    valid_ = std::isfinite(start) && pose.R.allFinite() && pose.p.allFinite();
  }
  /// Appends a segment to `pose` lasting `duration` s; false (and nothing added) when the
  /// path has no valid start (reset() first), is full, or the segment is invalid.
  bool append(const Placement<S>& pose, S duration) noexcept {
    if (!valid_ || segments_ >= K - 1) return false;
    const Placement<S>& from =
        segments_ == 0 ? first_ : lines_[static_cast<std::size_t>(segments_ - 1)].to();
    const CartesianLine<S> line(from, pose, end_time_, duration);
    if (!line.validate().ok) return false;
    lines_[static_cast<std::size_t>(segments_++)] = line;
    end_time_ += duration;
    return true;
  }

  [[nodiscard]] CartesianSample<S> at(S t) const noexcept {
    if (segments_ == 0) return cartesian_hold(first_);
    for (int i = 0; i < segments_; ++i) {
      const CartesianLine<S>& l = lines_[static_cast<std::size_t>(i)];
      if (t < l.start() + l.duration()) return l.at(t);
    }
    return cartesian_hold(lines_[static_cast<std::size_t>(segments_ - 1)].to());
  }

  [[nodiscard]] int segments() const noexcept { return segments_; }
  [[nodiscard]] S end_time() const noexcept { return end_time_; }
  [[nodiscard]] bool valid() const noexcept { return valid_; }

 private:
  std::array<CartesianLine<S>, static_cast<std::size_t>(K - 1)> lines_{};
  Placement<S> first_;
  int segments_ = 0;
  S end_time_ = S(0);
  bool valid_ = false;
};

}  // namespace rtmanip
