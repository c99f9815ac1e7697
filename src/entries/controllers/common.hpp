#pragma once
// Shared by the controller entries: the capability check over the plant variant, the
// reference maps, the sample_checks: block every controller accepts, and the controller's
// own model of the arm (controller.model).
#include <memory>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <variant>
#include <vector>

#include "runner/capabilities.hpp"
#include "runner/registry.hpp"
#include "runner/run.hpp"
#include "rtmanip/core/sample_monitor.hpp"

namespace rtmanip::cli {

template <Capability... C>
struct Needs {
  [[nodiscard]] static std::vector<Capability> list() { return {C...}; }
  template <class P>
  static constexpr bool satisfied_by = (offers<P>(C) && ...);
};

/// Refuses the pair: "<controller> needs <capability>; <model> has none" at controller.type.
[[noreturn]] inline void refuse(const RunSpec& spec, Capability c) {
  spec.scenario.controller.fail("type", spec.scenario.controller_type + " needs " + phrase(c) +
                                            "; " + spec.model().type + " has none");
}

/// Calls make(plant) for the plant the model built if it offers every capability in N;
/// otherwise refuses the pair naming the first missing capability.
template <class N, class F>
std::unique_ptr<Job> visit_plant(const RunSpec& spec, F&& make) {
  return std::visit(
      [&](const auto& plant) -> std::unique_ptr<Job> {
        using P = std::decay_t<decltype(plant)>;
        if constexpr (std::is_same_v<P, std::monostate>) {
          throw std::logic_error("the model entry built no plant");
        } else if constexpr (N::template satisfied_by<P>) {
          return make(plant);
        } else {
          for (Capability c : N::list())
            if (!offers<P>(c)) refuse(spec, c);
          throw std::logic_error("capability check");
        }
      },
      spec.model().plant);
}

/// The optional sample_checks: {stale_limit, jitter_tolerance, stale_hold_max} block of a
/// controller (rtmanip/core/sample_monitor.hpp; off by default).
inline SampleChecks<double> read_sample_checks(const io::Params& c) {
  SampleChecks<double> s;
  if (auto b = c.optional_child("sample_checks")) {
    const long stale = b->integer("stale_limit", 0);
    const long hold = b->integer("stale_hold_max", 10);
    if (stale < 0 || stale > 1000000) b->fail("stale_limit", "must be in [0, 1000000]");
    if (hold < 0 || hold > 1000000) b->fail("stale_hold_max", "must be in [0, 1000000]");
    s.stale_limit = static_cast<int>(stale);
    s.stale_hold_max = static_cast<int>(hold);
    s.jitter_tolerance = b->non_negative("jitter_tolerance", 0.0);
  }
  return s;
}

/// controller.friction_compensation: add the model's joint friction to its model-based term
/// (computed torque, gravity compensation). Default: on where the model offers its friction
/// (FrictionPlant) and has some; on a model without one, true is refused.
template <class P>
bool read_friction_compensation(const RunSpec& spec, const P& plant) {
  const io::Params& c = spec.scenario.controller;
  if constexpr (FrictionPlant<P>) {
    return c.boolean("friction_compensation", plant.has_friction());
  } else {
    (void)plant;
    if (c.boolean("friction_compensation", false))
      c.fail("friction_compensation",
             spec.scenario.controller_type + " with friction_compensation needs " +
                 phrase(Capability::joint_friction) + "; " + spec.model().type + " has none");
    return false;
  }
}

/// Reference maps: what of r(t) a controller reads.
template <int N>
struct ValueOf {
  Vector<double, N> operator()(const ReferenceValue<double, N>& r) const noexcept {
    return r.value;
  }
};
template <int N>
struct ValueAndRate {
  Vector<double, 2 * N> operator()(const ReferenceValue<double, N>& r) const noexcept {
    Vector<double, 2 * N> v;
    v << r.value, r.rate;
    return v;
  }
};
template <int N>
struct ValueRateAcceleration {
  Vector<double, 3 * N> operator()(const ReferenceValue<double, N>& r) const noexcept {
    Vector<double, 3 * N> v;
    v << r.value, r.rate, r.acceleration;
    return v;
  }
};
template <int N>
struct NoReference {
  Vector<double, 0> operator()(const ReferenceValue<double, N>&) const noexcept { return {}; }
};

/// A per-joint value list (a number broadcasts) as a fixed-size vector.
template <int N>
Vector<double, N> per_joint(const io::Params& c, std::string_view key, double fallback) {
  const auto v = read_per_joint(c, key, static_cast<std::size_t>(N), fallback);
  Vector<double, N> out;
  for (int i = 0; i < N; ++i) out(i) = v[static_cast<std::size_t>(i)];
  return out;
}

/// controller.model: {urdf, armature}: the controller's own model of the arm (its estimate,
/// e.g. the identified.urdf of rtmanip identify --consistent and the armature in its
/// comment) in place of the plant: the scenario's model: block with its urdf replaced by
/// this file (relative to the scenario file) and, where given, its armature (per joint, a
/// number broadcasts),
/// built by the same model entry. Absent: the plant itself. Refused at its key where the
/// model has no model.urdf, the file does not load, or it builds another arm (another
/// number of joints, drives).
template <class P>
P read_controller_model(const RunSpec& spec, const P& plant) {
  const io::Params& c = spec.scenario.controller;
  if (!c.has("model")) return plant;
  const io::Params m = c.child("model");
  const std::string file = m.text("urdf");
  std::vector<io::Override> over{{"model.urdf", nlohmann::json(file).dump()}};
  if (m.has("armature")) {
    const Vector<double, P::kInputs> a = per_joint<P::kInputs>(m, "armature", 0.0);
    over.push_back({"model.armature",
                    nlohmann::json(std::vector<double>(a.data(), a.data() + a.size())).dump()});
  }
  if (!spec.scenario.model.has("urdf"))
    m.fail("urdf", "replaces the model's urdf, and " + spec.model().type + " has none here");
  std::optional<PreparedModel> estimate;
  try {
    estimate = build_model(io::reload(spec.scenario, over), spec.options);
  } catch (const io::ScenarioError& e) {
    // The URDF's own file:line and reason, without the replaced key's location.
    const std::string what = e.what();
    const std::string at = e.key() + ": ";
    const auto k = what.find(at);
    m.fail(e.key() == "model.armature" ? "armature" : "urdf",
           k == std::string::npos ? what : what.substr(k + at.size()));
  }
  const P* p = std::get_if<P>(&estimate->plant);
  if (p == nullptr)
    m.fail("urdf", "builds " + estimate->display + ", not the scenario's " + spec.model().display);
  return *p;
}

}  // namespace rtmanip::cli
