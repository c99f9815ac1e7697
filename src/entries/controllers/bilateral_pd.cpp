// Controller entry `bilateral_pd`: bilateral PD with force reflection for a master-slave
// pair (seed 002, eq. (4), include/rtmanip/control/bilateral_pd.hpp). It reads the two
// drives [thm, ths, thm', ths'] and no reference (the slave follows the master).
#include "entries/controllers/bilateral_pd.hpp"

#include "entries/controllers/common.hpp"
#include "entries/models/master_slave.hpp"

namespace rtmanip::cli {

namespace ms = rtmanip::master_slave;

ms::GainRule read_gain_rule(const io::Params& p) { return read_master_slave_rule(p); }
const char* gain_rule_name(ms::GainRule r) {
  return r == ms::GainRule::eq17 ? "eq17" : "slave_only";
}

GainDesign read_gain_design(const io::Params& p) {
  GainDesign d;
  d.zeta_d = p.positive("zeta_d");
  d.omega_d_hz = p.positive("omega_d_hz");
  d.rule = read_gain_rule(p);
  return d;
}

BilateralSetup read_bilateral_pd(const io::Params& c, const MasterSlaveParams<double>& model) {
  BilateralSetup s;
  s.pd.alpha = c.number("alpha");
  if (s.pd.alpha < 0.0) c.fail("alpha", "alpha (force-reflection ratio) must be >= 0");
  if (c.has("design")) {
    if (c.has("kp") || c.has("kd")) c.fail("design", "give either kp and kd, or design, not both");
    s.design = read_gain_design(c.child("design"));
    const ms::PdGainPair<double> g =
        ms::design_gains(model, s.pd.alpha, s.design->zeta_d,
                         ms::kTwoPi<double> * s.design->omega_d_hz, s.design->rule);
    s.pd.kp = g.kp;
    s.pd.kd = g.kd;
  } else {
    s.pd.kp = c.non_negative("kp");
    s.pd.kd = c.non_negative("kd");
  }
  s.pd.rates = c.choice("rates", {"measured", "differenced"}, "measured") == "measured"
                   ? RateSource::measured
                   : RateSource::differenced;
  s.pd.master_torque_limit = c.non_negative("master_torque_limit", 0.0);
  s.pd.slave_torque_limit = c.non_negative("slave_torque_limit", 0.0);
  if (const Validation v = s.pd.validate(); !v.ok) c.fail(v.key, v.message);
  return s;
}

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace bilateral_pd_entry {

using N = Needs<Capability::master_slave>;

/// Gains, the sampled loop's spectral radius, eq. (18) gains for comparison
/// (analysis.compare_design) and, with a wall, the static contact relations of sec. 5.3.
struct BilateralReport {
  TendonMasterSlave<double> plant;
  BilateralPdParams<double> pd;
  double h = 1e-3;
  std::optional<MasterSlaveAnalysis::GainDesignKeys> compare;
  [[nodiscard]] std::vector<std::string> columns() const { return {}; }
  template <class X, class Q>
  void sample(const BilateralPd<double>&, double, const X&, const Q&, double*) {}
  void finish(const BilateralPd<double>& c, nlohmann::json& m, std::ostream& text) const {
    const MasterSlaveParams<double>& p = plant.params();
    m["Kp"] = pd.kp;
    m["Kd"] = pd.kd;
    m["alpha"] = pd.alpha;
    m["controller_faults"] = c.faults().count;
    m["sampled_loop_spectral_radius"] =
        ms::sampled_loop_spectral_radius(p, pd.kp, pd.kd, pd.alpha, h);
    if (compare) {
      for (ms::GainRule r : {ms::GainRule::eq17, ms::GainRule::slave_only}) {
        const auto g = ms::design_gains(p, pd.alpha, compare->zeta_d,
                                        ms::kTwoPi<double> * compare->omega_d_hz, r);
        m[std::string("eq18_") + gain_rule_name(r) + "_Kp"] = g.kp;
        m[std::string("eq18_") + gain_rule_name(r) + "_Kd"] = g.kd;
      }
    }
    if (plant.wall().enabled && pd.alpha > 0 && pd.kp > 0) {
      const double tau_h = plant.operator_params().torque;
      const double tau_e = tau_h / pd.alpha;
      m["static_tau_e_expected_nm"] = tau_e;
      m["static_drive_offset_expected_rad"] = tau_e / pd.kp;
      m["static_link_offset_expected_rad"] = tau_e / pd.kp + tau_e / p.ks + tau_h / p.km;
      m["static_penetration_expected_rad"] = tau_e / plant.wall().stiffness;
    }
    text << "  K_p = " << pd.kp << " N m/rad, K_d = " << pd.kd << " N m s/rad, alpha = " << pd.alpha
         << "\n";
  }
};

std::unique_ptr<Job> prepare_job(const RunSpec& spec) {
  const io::Params& c = spec.scenario.controller;
  return visit_plant<N>(spec, [&](const auto& plant) -> std::unique_ptr<Job> {
    using P = std::decay_t<decltype(plant)>;
    if constexpr (std::is_same_v<P, TendonMasterSlave<double>>) {
      const BilateralSetup s = read_bilateral_pd(c, plant.params());
      BilateralPd<double> ctl(s.pd, spec.loop.sample_time);
      ctl.set_sample_checks(read_sample_checks(c));
      BilateralReport report{
          plant, s.pd, spec.loop.sample_time,
          std::any_cast<const MasterSlaveAnalysis&>(spec.model().extra).compare_design};
      return make_job([spec, plant, ctl, report](io::OutputSet& out) mutable {
        return run_closed_loop(spec, plant, ctl, JointState{}, NoReference<2>{}, out, report);
      });
    } else {
      refuse(spec, Capability::master_slave);
    }
  });
}

/// The controller: block of a minimal scenario (the pairing test pairs it with every model).
const char* const kExample = R"yaml(controller: {type: bilateral_pd, kp: 1.0, kd: 0.05, alpha: 0.1}
)yaml";

RTMANIP_REGISTER(controller, ControllerEntry{"bilateral_pd",
                                             "bilateral PD with force reflection (seed 002, eq. 4)",
                                             N::list(), prepare_job, kExample});

}  // namespace bilateral_pd_entry

}  // namespace rtmanip::cli
