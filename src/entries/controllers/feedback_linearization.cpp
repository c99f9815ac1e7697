// Controller entry `feedback_linearization`: the law of seed 001, section IV
// (include/rtmanip/control/feedback_linearization.hpp), on any model with a third-order
// drive model, computed from the controller's estimate of that model (parameter_error,
// error_signs). implementation: analog applies the law continuously (the h -> 0 limit;
// sample_time_s is then the recording step), sampled holds it over each sample (ZOH).
#include "entries/controllers/feedback_linearization.hpp"

#include <array>
#include <complex>

#include "entries/controllers/analog_loop.hpp"
#include "entries/controllers/common.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {

namespace {
int read_sign(const io::Params& p, const char* key) {
  const long v = p.integer(key, 1);
  if (v < -1 || v > 1) p.fail(key, "must be -1, 0 or +1");
  return static_cast<int>(v);
}
}  // namespace

template <int N>
FeedbackLinearizationSetup<N> read_feedback_linearization(const io::Params& c) {
  FeedbackLinearizationSetup<N> s;
  const bool has_k = c.has("k1") || c.has("k2") || c.has("k3");
  const bool has_poles = c.has("poles_real");
  if (has_k && has_poles) c.fail("poles_real", "give either k1/k2/k3 or poles_real/poles_imag");
  s.integral = c.boolean("integral", false);
  if (c.has("integral_pole") && !s.integral)
    c.fail("integral_pole", "applies with integral: true only");
  if (c.has("integral_pole") && has_poles)
    c.fail("integral_pole", "poles_real/poles_imag give all four eigenvalues: drop integral_pole");
  if (s.integral && has_poles) {
    // Four eigenvalues per joint: s^4 + k3 s^3 + k2 s^2 + k1 s + k0 = prod (s - mu_i).
    const auto re = c.numbers("poles_real", 4);
    const auto im = c.numbers("poles_imag", {0.0, 0.0, 0.0, 0.0}, 4);
    std::array<std::array<std::complex<double>, 4>, N> poles{};
    for (auto& j : poles)
      for (std::size_t i = 0; i < 4; ++i) j[i] = {re[i], im[i]};
    const auto res = integral_gains_from_poles<double, N>(poles);
    if (!res.ok) c.fail("poles_real", res.error);
    s.integral_gains = res.gains;
    s.gains.k1 = res.gains.k1;  // the third-order part, for the plain law's checks
    s.gains.k2 = res.gains.k2;
    s.gains.k3 = res.gains.k3;
  } else if (has_poles) {
    const auto re = c.numbers("poles_real", 3);
    const auto im = c.numbers("poles_imag", {0.0, 0.0, 0.0}, 3);
    std::array<std::array<std::complex<double>, 3>, N> poles{};
    for (auto& j : poles)
      for (std::size_t i = 0; i < 3; ++i) j[i] = {re[i], im[i]};
    const auto res = gains_from_poles<double, N>(poles);
    if (!res.ok) c.fail("poles_real", res.error);
    s.gains = res.gains;
  } else {
    s.gains.k1 = per_joint<N>(c, "k1", s.gains.k1(0));
    s.gains.k2 = per_joint<N>(c, "k2", s.gains.k2(0));
    s.gains.k3 = per_joint<N>(c, "k3", s.gains.k3(0));
  }
  s.gains.voltage_limit = per_joint<N>(c, "voltage_limit_v", 0.0);
  if (s.integral && has_poles) {
    s.integral_gains.voltage_limit = s.gains.voltage_limit;
  } else if (s.integral) {
    // k1..k3 with one more real eigenvalue -p: by default p is the real eigenvalue k1..k3
    // place (the paper's gains: 3.611 1/s), which it then doubles.
    Vector<double, N> p;
    if (c.has("integral_pole")) {
      p = per_joint<N>(c, "integral_pole", 0.0);
    } else {
      for (int j = 0; j < N; ++j)
        p(j) = real_pole_magnitude(s.gains.k1(j), s.gains.k2(j), s.gains.k3(j));
    }
    for (int j = 0; j < N; ++j)
      if (!(std::isfinite(p(j)) && p(j) > 0.0))
        c.fail(c.has("integral_pole") ? "integral_pole" : "k1",
               "the integral's eigenvalue -p needs p finite and > 0 (give integral_pole)");
    s.integral_gains = integral_gains_with_pole<double, N>(s.gains, p);
  }
  if (s.integral) {
    if (const Validation v = s.integral_gains.validate(); !v.ok)
      c.fail(std::string(v.key) == "voltage_limit" ? "voltage_limit_v"
             : has_poles                           ? "poles_real"
                                                   : "integral_pole",
             v.message);
  } else if (const Validation v = s.gains.validate(); !v.ok) {
    c.fail(std::string(v.key) == "voltage_limit" ? "voltage_limit_v" : v.key, v.message);
  }
  s.source = c.choice("acceleration_source", {"measured", "from_current"}, "measured") == "measured"
                 ? AccelerationSource::measured
                 : AccelerationSource::from_current;
  s.analog = c.choice("implementation", {"analog", "sampled"}, "analog") == "analog";
  s.delta = c.number("parameter_error", 0.0);
  if (!(std::abs(s.delta) < 1.0)) c.fail("parameter_error", "must lie in (-1, 1)");
  if (auto e = c.optional_child("error_signs")) {
    s.signs.masses = read_sign(*e, "masses");
    s.signs.lengths = read_sign(*e, "lengths");
    s.signs.resistance = read_sign(*e, "resistance");
    s.signs.inductance = read_sign(*e, "inductance");
    s.signs.back_emf = read_sign(*e, "back_emf");
    s.signs.torque_constant = read_sign(*e, "torque_constant");
    s.signs.rotor_inertia = read_sign(*e, "rotor_inertia");
  }
  s.errors = DriveArmErrors<N, double>::from_groups(s.delta, s.signs);
  if (auto e = c.optional_child("parameter_errors")) {
    if (c.has("parameter_error") || c.has("error_signs"))
      c.fail("parameter_errors", "give either parameter_errors or parameter_error/error_signs");
    s.per_parameter = true;
    const auto read = [&](const char* key, Vector<double, N>& v) {
      v = per_joint<N>(*e, key, 0.0);
      for (int j = 0; j < N; ++j)
        if (!(std::abs(v(j)) < 1.0)) e->fail(key, "every error must lie in (-1, 1)");
    };
    read("masses", s.errors.mass);
    read("lengths", s.errors.length);
    read("resistance", s.errors.resistance);
    read("inductance", s.errors.inductance);
    read("back_emf", s.errors.back_emf);
    read("torque_constant", s.errors.torque_constant);
    read("rotor_inertia", s.errors.rotor_inertia);
  }
  return s;
}

// For the seed 001 experiments (src/experiments/armature_arm.cpp); the entry below
// instantiates the others it needs.
template FeedbackLinearizationSetup<3> read_feedback_linearization<3>(const io::Params&);

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace feedback_linearization_entry {

using N = Needs<Capability::third_order_drive>;

/// [q_d, q_d', q_d'', q_d'''] for the law.
template <int NJ>
struct FullReference {
  Vector<double, 4 * NJ> operator()(const ReferenceValue<double, NJ>& r) const noexcept {
    Vector<double, 4 * NJ> v;
    v << r.value, r.rate, r.acceleration, r.jerk;
    return v;
  }
};

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(plant)>;
    constexpr int NJ = P::kInputs;
    const FeedbackLinearizationSetup<NJ> s = read_feedback_linearization<NJ>(c);
    const auto estimate = [&] {
      if constexpr (requires { plant.drive_model().perturbed(s.errors); }) {
        return plant.drive_model().perturbed(s.errors);
      } else {
        if (s.per_parameter)
          c.fail("parameter_errors", "this model takes parameter_error and error_signs only");
        return plant.perturbed_drive_model(s.delta, s.signs);
      }
    }();
    if (s.analog && spec.options.hand_out)
      c.fail("implementation",
             "a controller object steps at its sample time: set implementation: sampled "
             "(the analog law is the h -> 0 limit and has no period)");
    if (s.analog && spec.options.live.enabled)
      c.fail("implementation",
             "rtmanip rt runs a sampled controller: set implementation: sampled "
             "(the analog law is the h -> 0 limit and has no period)");
    // With integral action the report names the fourth-order gains it placed.
    nlohmann::json extra = nlohmann::json::object();
    if (s.integral) {
      extra["integral_gains"] = {{"k0", to_json(s.integral_gains.k0)},
                                 {"k1", to_json(s.integral_gains.k1)},
                                 {"k2", to_json(s.integral_gains.k2)},
                                 {"k3", to_json(s.integral_gains.k3)}};
    }
    const auto job = [&](auto ctl) -> std::unique_ptr<Job> {
      ctl.set_sample_checks(read_sample_checks(c));
      if (s.analog) {
        return make_job([spec, plant, ctl, extra](io::OutputSet& out) {
          Result r =
              run_analog(spec, plant, ctl, FullReference<NJ>{}, out, "feedback_linearization");
          r.extra.update(extra);
          return r;
        });
      }
      return make_job([spec, plant, ctl, extra](io::OutputSet& out) mutable {
        Result r = run_closed_loop(spec, plant, ctl, PlantOutput{}, FullReference<NJ>{}, out,
                                   NoControllerReport{}, "feedback_linearization");
        r.extra.update(extra);
        return r;
      });
    };
    using Model = std::decay_t<decltype(estimate)>;
    if (s.integral)
      return job(IntegralFeedbackLinearizationController<Model>(estimate, s.integral_gains,
                                                                spec.loop.sample_time, s.source));
    return job(
        FeedbackLinearizationController<Model>(estimate, s.gains, spec.loop.sample_time, s.source));
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample =
    R"yaml(controller: {type: feedback_linearization, implementation: sampled}
)yaml";

RTMANIP_REGISTER(controller,
                 ControllerEntry{
                     "feedback_linearization",
                     "feedback linearization of a voltage-driven arm (seed 001, eq. 4-7)",
                     N::list(), prepare_job, kExample});

}  // namespace feedback_linearization_entry

}  // namespace rtmanip::cli
