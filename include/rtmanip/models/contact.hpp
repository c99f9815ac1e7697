#pragma once
// A contact environment for an arm: planes fixed in the world and points fixed in the
// arm's links that may touch them. Header-only, noexcept, allocation-free (fixed capacity).
//
// A point at p moving at v against a plane through c with unit normal n (pointing out of
// the solid, into free space):
//     penetration  delta  = (c - p) . n          (> 0: in contact)
//     normal force f_n    = max(0, k delta + d delta')      delta' = -v . n
//                           (Hunt-Crossley: k delta + d delta delta', so that the force
//                           starts at 0 on impact instead of jumping to d delta')
//     friction     f_t    = -mu f_n v_t / sqrt(|v_t|^2 + v_s^2)   v_t = v - (v . n) n
// (Coulomb's law regularised below the slip velocity v_s, so it is smooth and, sliding
// faster than v_s, |f_t| -> mu f_n); the force on the arm is f = f_n n + f_t, zero out of
// contact. The spring stores 1/2 k delta^2 (contact_energy): with no motion commanded, the
// damper and the friction only dissipate, so an arm under a passive controller pressing on a
// plane never gains energy.
#include <array>
#include <cmath>

#include "rtmanip/core/types.hpp"
#include "rtmanip/core/validation.hpp"

namespace rtmanip {

template <class S = double>
struct ContactPlane {
  Vector<S, 3> point = Vector<S, 3>::Zero();    ///< a point of the plane (base frame, m)
  Vector<S, 3> normal = Vector<S, 3>::UnitZ();  ///< into free space (normalised by validate)
  S stiffness = S(1e4);                         ///< k (N/m)
  S damping = S(0);                             ///< d (N s/m; Hunt-Crossley: N s/m^2)
  S friction = S(0);                            ///< mu
  bool hunt_crossley = false;
};

/// A point fixed in link `link` (0-based; -1: the tip frame) at `offset` in its frame.
template <class S = double>
struct ContactPoint {
  int link = -1;
  Vector<S, 3> offset = Vector<S, 3>::Zero();
};

/// What a plane does to a point.
template <class S = double>
struct ContactForce {
  Vector<S, 3> force = Vector<S, 3>::Zero();  ///< on the arm at the point (base frame, N)
  S normal_force = S(0);                      ///< f_n >= 0 (N)
  S penetration = S(0);                       ///< delta, 0 out of contact (m)
  bool in_contact = false;
};

/// The contact of an arm at a state, summed over its points and planes.
template <class S = double>
struct ContactSummary {
  Vector<S, 3> force = Vector<S, 3>::Zero();  ///< on the arm (base frame, N)
  S normal_force = S(0);                      ///< sum of f_n (N)
  S penetration = S(0);                       ///< the largest delta (m)
  bool in_contact = false;
  S energy = S(0);  ///< sum of 1/2 k delta^2 (J)
};

template <class S = double, int KPlanes = 4, int KPoints = 4>
struct ContactEnvironment {
  std::array<ContactPlane<S>, KPlanes> planes{};
  int plane_count = 0;
  std::array<ContactPoint<S>, KPoints> points{};
  int point_count = 0;
  S slip_velocity = S(1e-3);  ///< v_s (m/s)

  [[nodiscard]] bool empty() const noexcept { return plane_count == 0 || point_count == 0; }
  [[nodiscard]] Validation validate() const noexcept {
    if (plane_count < 0 || plane_count > KPlanes)
      return Validation::failure("planes", "too many planes");
    if (point_count < 0 || point_count > KPoints)
      return Validation::failure("points", "too many points");
    for (int i = 0; i < plane_count; ++i) {
      const ContactPlane<S>& p = planes[static_cast<std::size_t>(i)];
      const Validation v =
          first_failure(require(p.point.allFinite(), "point_m", "must be finite"),
                        require(p.normal.allFinite() && p.normal.norm() > S(1e-9), "normal",
                                "must be a finite, non-zero vector"),
                        require(positive_finite(p.stiffness), "stiffness_n_m", "must be > 0"),
                        require(non_negative_finite(p.damping), "damping_n_s_m", "must be >= 0"),
                        require(non_negative_finite(p.friction), "friction", "must be >= 0"));
      if (!v.ok) return v;
    }
    for (int i = 0; i < point_count; ++i)
      if (!points[static_cast<std::size_t>(i)].offset.allFinite())
        return Validation::failure("offset_m", "must be finite");
    return require(positive_finite(slip_velocity), "slip_velocity_m_s", "must be > 0");
  }
  /// The same environment with every plane's normal of unit length.
  [[nodiscard]] ContactEnvironment normalized() const noexcept {
    ContactEnvironment e = *this;
    for (int i = 0; i < plane_count; ++i) {
      Vector<S, 3>& n = e.planes[static_cast<std::size_t>(i)].normal;
      const S len = n.norm();
      if (len > S(0)) n /= len;
    }
    return e;
  }
};

/// The force of `plane` on a point at p moving at v (the header's comment); `plane.normal`
/// must be a unit vector.
template <class S>
[[nodiscard]] ContactForce<S> contact_force(const ContactPlane<S>& plane, const Vector<S, 3>& p,
                                            const Vector<S, 3>& v, S slip_velocity) noexcept {
  ContactForce<S> out;
  const Vector<S, 3>& n = plane.normal;
  const S delta = (plane.point - p).dot(n);
  if (!(delta > S(0))) return out;
  const S vn = v.dot(n);
  const S rate = -vn;
  const S fn = plane.hunt_crossley ? plane.stiffness * delta + plane.damping * delta * rate
                                   : plane.stiffness * delta + plane.damping * rate;
  out.penetration = delta;
  out.in_contact = true;
  if (!(fn > S(0))) return out;  // separating faster than the spring pushes: no pull
  out.normal_force = fn;
  const Vector<S, 3> vt = v - vn * n;
  out.force =
      fn * n -
      (plane.friction * fn / std::sqrt(vt.squaredNorm() + slip_velocity * slip_velocity)) * vt;
  return out;
}

/// 1/2 k delta^2 of a point at p (0 out of contact).
template <class S>
[[nodiscard]] S contact_energy(const ContactPlane<S>& plane, const Vector<S, 3>& p) noexcept {
  const S delta = (plane.point - p).dot(plane.normal);
  return delta > S(0) ? S(0.5) * plane.stiffness * delta * delta : S(0);
}

}  // namespace rtmanip
