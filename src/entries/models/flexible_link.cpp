// Model entry `flexible_link`: the flexible one-link arm of seed 000 (assumed modes,
// include/rtmanip/models/flexible_link.hpp), nonlinear or linearized (eq. 27), 1..4 modes.
#include "entries/models/flexible_link.hpp"

#include "rtmanip/solvers/assumed_modes.hpp"
#include "runner/registry.hpp"
#include "runner/run.hpp"

namespace rtmanip::cli {

FlexibleLinkParams<double> read_flexible_link_params(const io::Params& m) {
  FlexibleLinkParams<double> p;
  p.rho = m.positive("rho");
  p.E = m.positive("E");
  p.I = m.positive("I");
  p.A = m.positive("A");
  p.length = m.positive("length");
  p.hub_inertia = m.non_negative("hub_inertia");
  p.end_mass = m.non_negative("end_mass");
  p.end_inertia = m.non_negative("end_inertia");
  p.g = m.number("g", 9.81);
  const std::string sh = m.choice("shortening", {"none", "paper", "exact"}, "paper");
  p.shortening = sh == "none"    ? Shortening::none
                 : sh == "exact" ? Shortening::exact
                                 : Shortening::paper;
  if (const Validation v = p.validate(); !v.ok) m.fail(v.key, v.message);
  return p;
}

int read_mode_count(const io::Params& m) {
  const long n = m.integer("modes", 2);
  if (n < 1 || n > 4) m.fail("modes", "must be 1, 2, 3 or 4 (assumed modes)");
  return static_cast<int>(n);
}

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace flexible_link_entry {

template <int N>
void build(const io::Scenario& sc, const FlexibleLinkParams<double>& p, PreparedModel& out) {
  const io::Params& m = sc.model;
  const FlexibleLink<N> link(p, solvers::flexible_link_modal_data<N>(p));
  if (const Validation v = link.validate(); !v.ok) m.fail("", v.message);
  const bool linearized =
      m.choice("plant", {"nonlinear", "linearized"}, "nonlinear") == "linearized";
  typename FlexibleLink<N>::State x0 = FlexibleLink<N>::State::Zero();
  x0(0) = m.number("theta0", 0.0);
  x0(N + 1) = m.number("theta_dot0", 0.0);
  out.x0 = x0;
  FlexibleLinkExtra extra;
  extra.params = p;
  extra.modes = N;
  if (!linearized) {
    (void)m.number("linearization_angle", 0.0);  // meaningful for plant: linearized only
    out.plant = link;
    out.report = model_report<FlexibleLink<N>, FlexibleLinkReport<N>>();
    out.display = "flexible_link";
  } else {
    // About the given angle, or else the reference's final value (the setpoint).
    const double target = read_reference(sc, {x0(0)}).to[0];
    const double angle = m.number("linearization_angle", target);
    const auto eq = link.equilibrium_at_angle(angle);
    if (!eq.ok) m.fail("linearization_angle", eq.error);
    const auto lin = link.linearize_at(eq.q, eq.torque);
    if (!lin.ok) m.fail("linearization_angle", lin.error);
    out.plant = FlexibleLinkLinearized<N>(lin);
    out.report = model_report<FlexibleLinkLinearized<N>, FlexibleLinkReport<N>>();
    out.display = "flexible_link (linearized, eq. 27)";
  }
  extra.link = std::make_shared<const std::any>(link);
  out.extra = extra;
  out.state_columns.push_back("theta_rad");
  for (int i = 1; i <= N; ++i) out.state_columns.push_back("a" + std::to_string(i) + "_m");
  out.state_columns.push_back("theta_dot_rad_per_s");
  for (int i = 1; i <= N; ++i)
    out.state_columns.push_back("a" + std::to_string(i) + "_dot_m_per_s");
}

PreparedModel prepare_model(const io::Scenario& sc, const Options&) {
  const FlexibleLinkParams<double> p = read_flexible_link_params(sc.model);
  PreparedModel out;
  out.type = "flexible_link";
  out.joint_names = {"theta"};
  out.joint_units = {"rad"};
  out.input_columns = {"torque_Nm"};
  switch (read_mode_count(sc.model)) {
    case 1: build<1>(sc, p, out); break;
    case 2: build<2>(sc, p, out); break;
    case 3: build<3>(sc, p, out); break;
    default: build<4>(sc, p, out); break;
  }
  return out;
}

/// The model in a minimal scenario (the pairing test runs it with every controller).
const char* const kExample =
    R"yaml(model: {type: flexible_link, rho: 7.9e3, E: 1.93e11, I: 6.6133e-12, A: 0.3723e-4, length: 1.0,
        hub_inertia: 6.5081e-4, end_mass: 3.2164e-3, end_inertia: 2.80346e-9, modes: 2}
reference: {type: constant, value: [0.3]}
)yaml";

RTMANIP_REGISTER(model,
                 ModelEntry{{"flexible_link",
                             "flexible one-link arm in a vertical plane, assumed modes (seed 000)",
                             "N + 1 (hub angle and N = modes = 1..4 modal coordinates)",
                             {"hub torque (N m)"},
                             {"theta, the hub angle (rad)"},
                             offered<FlexibleLink<2>>()},
                            prepare_model,
                            kExample});

}  // namespace flexible_link_entry

}  // namespace rtmanip::cli

// The runner's per-plant parts (integrators, recorder), compiled here once.
RTMANIP_INSTANTIATE_RUN(rtmanip::FlexibleLink<1>)
RTMANIP_INSTANTIATE_RUN(rtmanip::FlexibleLink<2>)
RTMANIP_INSTANTIATE_RUN(rtmanip::FlexibleLink<3>)
RTMANIP_INSTANTIATE_RUN(rtmanip::FlexibleLink<4>)
// The linearized plants' parts: flexible_link_linearized_run.cpp.
