#pragma once
// The scenario's integrator as one advancer for ClosedLoop: a fixed-step method with
// sub-steps, or CVODE (solvers::CvodeAdvancer), chosen at run time. Instantiated once
// per plant of PlantVariant (advance.cpp), so every controller shares the integrators.
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "plants.hpp"
#include "registry.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/solvers/cvode.hpp"

namespace rtmanip::cli {

enum class IntegratorKind { euler, heun, rk4, semi_implicit_euler, cvode };

/// Throws std::invalid_argument for a name that is not an integrator.
IntegratorKind integrator_kind(const std::string& name);

/// The largest h lambda on the negative real axis that the integrator's explicit treatment of
/// a decay rate lambda stays stable at (core/integrators.hpp): euler 2, heun 2, rk4 2.785,
/// semi_implicit_euler 2 (its velocity update); 0 for cvode (no bound).
double real_axis_bound(IntegratorKind kind) noexcept;

/// The stiffest decay the integrator takes explicitly, against its stability bound: a joint's
/// damping D (viscous + coulomb / width, the friction slope at rest) over its inertia M (the
/// diagonal of the mass matrix), or a drive's R / L, times the plant step h / substeps.
struct Stiffness {
  double ratio = 0.0;  ///< the largest h lambda taken explicitly (0: none)
  double bound = 0.0;  ///< the integrator's bound (real_axis_bound)
  std::string what;    ///< what has that ratio, e.g. "joint7's friction: D/M = 102 / 0.00014 1/s"
  [[nodiscard]] bool beyond() const noexcept { return bound > 0.0 && ratio > bound; }
};

/// The friction slope D = friction_slope(0) of a SeparableFrictionPlant over the diagonal of
/// M at the state x (rk4 and semi_implicit_euler take the friction implicitly: no bound),
/// and R / L of a driven arm's drives (explicit in every fixed-step method; rk4 is checked
/// against RK4's 2.785, less than the 4.23 of its explicit part on a plant with friction).
template <Plant P>
Stiffness explicit_stiffness(const P& plant, const typename P::State& x, const LoopSettings& ls,
                             const std::vector<std::string>& joint_names) {
  Stiffness s;
  if (ls.integrator == "cvode") return s;
  const IntegratorKind kind = integrator_kind(ls.integrator);
  s.bound = real_axis_bound(kind);
  const double h = ls.sample_time / static_cast<double>(ls.substeps < 1 ? 1 : ls.substeps);
  const auto name = [&](int i) {
    const auto k = static_cast<std::size_t>(i);
    return k < joint_names.size() ? joint_names[k] : "joint " + std::to_string(i + 1);
  };
  const auto consider = [&](double rate, std::string what) {
    if (std::isfinite(rate) && h * rate > s.ratio) {
      s.ratio = h * rate;
      s.what = std::move(what);
    }
  };
  if constexpr (SeparableFrictionPlant<P>) {
    const bool implicit =
        kind == IntegratorKind::rk4 || kind == IntegratorKind::semi_implicit_euler;
    if (!implicit && plant.has_friction()) {
      constexpr int n = P::kDof;
      using Joint = Vector<typename P::Scalar, n>;
      const auto M = plant.mass_matrix(Joint(x.template head<n>()));
      const Joint d = plant.friction_slope(Joint::Zero());
      for (int i = 0; i < n; ++i) {
        std::ostringstream w;
        w << name(i) << "'s friction slope over its inertia, D/M = " << d(i) << " / " << M(i, i)
          << " 1/s";
        consider(d(i) / M(i, i), w.str());
      }
    }
  }
  if constexpr (requires { plant.drives().inductance; }) {
    const auto& dr = plant.drives();
    for (int i = 0; i < dr.inductance.size(); ++i) {
      std::ostringstream w;
      w << name(i) << "'s drive, R/L = " << dr.resistance(i) << " / " << dr.inductance(i) << " 1/s";
      consider(dr.resistance(i) / dr.inductance(i), w.str());
    }
  }
  return s;
}

/// One line on a Stiffness beyond its bound: what, h lambda against the bound, and the cures
/// (the implicit treatments, or the substeps that bring the explicit one within the bound).
std::string stiffness_message(const Stiffness& s, const LoopSettings& ls);

template <Plant P>
class AnyAdvancer {
 public:
  using Scalar = typename P::Scalar;
  using State = typename P::State;
  using Input = typename P::Input;

  explicit AnyAdvancer(const LoopSettings& s);

  /// Advances the plant, or a ProjectedPlant of it (same dynamics), by h holding u.
  template <class Q>
  void advance(const Q& plant, Scalar t, State& x, const Input& u, Scalar h) {
    if constexpr (requires { plant.base(); }) {
      advance_base(plant.base(), t, x, u, h);
    } else {
      advance_base(plant, t, x, u, h);
    }
  }
  void advance_base(const P& plant, Scalar t, State& x, const Input& u, Scalar h);

  [[nodiscard]] IntegratorKind kind() const noexcept { return kind_; }
  /// CVODE's root events so far (empty for a fixed-step method).
  [[nodiscard]] const std::vector<solvers::CvodeEvent>& events() const noexcept;
  [[nodiscard]] solvers::CvodeStats stats() const;

 private:
  IntegratorKind kind_;
  int substeps_;
  std::shared_ptr<solvers::CvodeAdvancer<P>> cvode_;  ///< shared: ClosedLoop copies advancers
};

template <Plant P>
AnyAdvancer<P>::AnyAdvancer(const LoopSettings& s)
    : kind_(integrator_kind(s.integrator)), substeps_(s.substeps) {
  if (kind_ == IntegratorKind::semi_implicit_euler && !MechanicalPlant<P>)
    throw std::invalid_argument("integrator semi_implicit_euler needs a mechanical plant");
  if (kind_ == IntegratorKind::cvode) cvode_ = std::make_shared<solvers::CvodeAdvancer<P>>(s.cvode);
}

template <Plant P>
void AnyAdvancer<P>::advance_base(const P& plant, Scalar t, State& x, const Input& u, Scalar h) {
  switch (kind_) {
    case IntegratorKind::euler:
      rtmanip::advance<ExplicitEuler>(plant, t, x, u, h, substeps_);
      return;
    case IntegratorKind::heun: rtmanip::advance<Heun>(plant, t, x, u, h, substeps_); return;
    case IntegratorKind::rk4: rtmanip::advance<Rk4>(plant, t, x, u, h, substeps_); return;
    case IntegratorKind::semi_implicit_euler:
      if constexpr (MechanicalPlant<P>) {
        rtmanip::advance<SemiImplicitEuler>(plant, t, x, u, h, substeps_);
      }
      return;
    case IntegratorKind::cvode: cvode_->advance(plant, t, x, u, h); return;
  }
}

template <Plant P>
const std::vector<solvers::CvodeEvent>& AnyAdvancer<P>::events() const noexcept {
  static const std::vector<solvers::CvodeEvent> none;
  return cvode_ ? cvode_->events() : none;
}

template <Plant P>
solvers::CvodeStats AnyAdvancer<P>::stats() const {
  return cvode_ ? cvode_->stats() : solvers::CvodeStats{};
}

}  // namespace rtmanip::cli

#define RTMANIP_EXTERN_ADVANCER(...) extern template class rtmanip::cli::AnyAdvancer<__VA_ARGS__>;
RTMANIP_PLANTS(RTMANIP_EXTERN_ADVANCER)
#undef RTMANIP_EXTERN_ADVANCER
