// Model entry `master_slave`: the tendon-driven master-slave teleoperator of seed 002
// (include/rtmanip/models/tendon_master_slave.hpp): an operator at the master link, an
// optional push-only wall at the slave link, both drives actuated.
#include "entries/models/master_slave.hpp"

#include "runner/registry.hpp"
#include "runner/run.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {

MasterSlaveSetup read_master_slave(const io::Params& m) {
  MasterSlaveSetup s;
  MasterSlaveParams<double>& p = s.params;
  p.j1 = m.number("j1");
  p.jm = m.number("jm");
  p.js = m.number("js");
  p.j2 = m.number("j2");
  p.km = m.number("km");
  p.ks = m.number("ks");
  p.cm = m.number("cm", 0.0);
  p.cs = m.number("cs", 0.0);
  if (const Validation v = p.validate(); !v.ok) m.fail(v.key, v.message);
  OperatorParams<double> op;
  if (auto o = m.optional_child("operator")) {
    const std::string mode = o->choice("mode", {"torque", "prescribed_motion"}, "torque");
    op.mode = mode == "torque" ? OperatorMode::torque : OperatorMode::prescribed_motion;
    op.onset_time = o->number("onset_time_s", 0.0);
    if (op.mode == OperatorMode::torque) {
      op.torque = o->number("torque", 0.0);
    } else {
      op.step_amplitude = o->number("step_amplitude_deg") * kRadPerDeg;
      op.filter_bandwidth_hz = o->positive("filter_bandwidth_hz");
      const long order = o->integer("filter_order", 2);
      if (order != 1 && order != 2) o->fail("filter_order", "must be 1 or 2");
      op.filter_order = static_cast<int>(order);
    }
    if (const Validation v = op.validate(); !v.ok) o->fail(v.key, v.message);
  }
  WallParams<double> wall;
  if (auto w = m.optional_child("wall")) {
    wall.enabled = true;
    wall.position = w->number("position_deg") * kRadPerDeg;
    wall.stiffness = w->positive("stiffness");
    wall.damping = w->non_negative("damping", 0.0);
  }
  s.plant = TendonMasterSlave<double>(p, op, wall);
  TendonMasterSlave<double>::State x0 = TendonMasterSlave<double>::State::Zero();
  if (auto i = m.optional_child("initial")) {
    x0(0) = i->number("theta1_deg", 0.0) * kRadPerDeg;
    x0(1) = i->number("thetam_deg", 0.0) * kRadPerDeg;
    x0(2) = i->number("thetas_deg", 0.0) * kRadPerDeg;
    x0(3) = i->number("theta2_deg", 0.0) * kRadPerDeg;
  }
  s.x0 = s.plant.consistent_state(0.0, x0);
  return s;
}

master_slave::GainRule read_master_slave_rule(const io::Params& p) {
  return p.choice("rule", {"eq17", "slave_only"}, "eq17") == "slave_only"
             ? master_slave::GainRule::slave_only
             : master_slave::GainRule::eq17;
}

MasterSlaveAnalysis read_master_slave_analysis(const io::Scenario& sc) {
  MasterSlaveAnalysis s;
  const auto a = sc.root.optional_child("analysis");
  if (!a) return s;
  if (a->has("residual_oscillation_from_s")) {
    s.residual_from_s = a->non_negative("residual_oscillation_from_s");
    s.residual_window_s = a->positive("residual_oscillation_window_s",
                                      std::max(1e-300, sc.duration_s - *s.residual_from_s));
  }
  s.settle_window_s = a->non_negative("settle_window_s", 0.0);
  if (auto d = a->optional_child("compare_design")) {
    MasterSlaveAnalysis::GainDesignKeys g;
    g.zeta_d = d->positive("zeta_d");
    g.omega_d_hz = d->positive("omega_d_hz");
    g.rule = read_master_slave_rule(*d);
    s.compare_design = g;
  }
  if (auto w = a->optional_child("kp_sweep")) {
    s.sweep.kp_min = w->positive("kp_min");
    s.sweep.kp_max = w->positive("kp_max");
    const long n = w->integer("points", 200);
    if (n < 2 || n > 100000) w->fail("points", "must be in [2, 100000]");
    if (s.sweep.kp_max <= s.sweep.kp_min) w->fail("kp_max", "must be > kp_min");
    s.sweep.points = static_cast<int>(n);
  }
  if (auto f = a->optional_child("frf")) {
    s.frf_f_min = f->positive("f_min_hz");
    s.frf_f_max = f->positive("f_max_hz");
    const long n = f->integer("points", 2000);
    if (n < 2 || n > 1000000) f->fail("points", "must be in [2, 1000000]");
    if (s.frf_f_max <= s.frf_f_min) f->fail("f_max_hz", "must be > f_min_hz");
    s.frf_points = static_cast<int>(n);
  }
  if (auto t = a->optional_child("tendon_selection")) {
    MasterSlaveAnalysis::Tendons ts;
    if (!t->has("catalog")) t->fail("catalog", "missing: the list of tendon stiffnesses (N m/rad)");
    ts.catalog = t->numbers("catalog");
    ts.loads = t->numbers("loads");
    for (double k : ts.catalog)
      if (!(k > 0.0)) t->fail("catalog", "every stiffness must be > 0");
    for (double j : ts.loads)
      if (!(j > 0.0)) t->fail("loads", "every slave link inertia must be > 0");
    ts.margin = t->non_negative("margin", 0.1);
    ts.zeta_d = t->positive("zeta_d");
    ts.omega_d_hz = t->positive("omega_d_hz");
    ts.rule = read_master_slave_rule(*t);
    s.tendons = ts;
  }
  return s;
}

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace master_slave_entry {

PreparedModel prepare_model(const io::Scenario& sc, const Options&) {
  const MasterSlaveSetup s = read_master_slave(sc.model);
  PreparedModel out;
  out.type = "master_slave";
  out.display = "master_slave";
  out.plant = s.plant;
  out.report = model_report<TendonMasterSlave<double>, MasterSlaveReport>();
  out.x0 = s.x0;
  out.state_columns = {"theta1_rad",       "thetam_rad",       "thetas_rad",
                       "theta2_rad",       "omega1_rad_per_s", "omegam_rad_per_s",
                       "omegas_rad_per_s", "omega2_rad_per_s"};
  out.joint_names = {"thetam", "thetas"};
  out.joint_units = {"rad", "rad"};
  out.input_columns = {"tau_mc_Nm", "tau_sc_Nm"};
  out.extra = read_master_slave_analysis(sc);
  return out;
}

/// The model in a minimal scenario (the pairing test runs it with every controller).
const char* const kExample =
    R"yaml(model: {type: master_slave, j1: 318.5e-6, jm: 1152e-6, js: 1152e-6, j2: 318.5e-6, km: 70.6,
        ks: 70.6, initial: {theta1_deg: 5}}
)yaml";

RTMANIP_REGISTER(model,
                 ModelEntry{
                     {"master_slave",
                      "tendon-driven master-slave teleoperator, one joint pair (seed 002)",
                      4,
                      {"master drive torque tau_mc (N m)", "slave drive torque tau_sc (N m)"},
                      {"thetam, thetas: the master and slave drive angles (rad)"},
                      offered<TendonMasterSlave<double>>()},
                     prepare_model,
                     kExample});

}  // namespace master_slave_entry

}  // namespace rtmanip::cli

// The runner's per-plant parts (integrators, recorder), compiled here once.
RTMANIP_INSTANTIATE_RUN(rtmanip::TendonMasterSlave<double>)
