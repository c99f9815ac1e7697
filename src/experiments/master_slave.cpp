// Experiment of seed 002 (analyze): the modal analysis of the master-slave pair under
// bilateral PD: open-loop modes, the uncontrollable modes (PBH), closed-loop poles, the
// limits for rigid drives and K_p -> infinity, the link FRF of eq. (10), the sampled
// loop's spectral radius, the K_p sweep and the tendon selection of analysis:.
#include <cmath>
#include <sstream>

#include "entries/controllers/bilateral_pd.hpp"
#include "entries/models/master_slave.hpp"
#include "runner/registry.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace master_slave_experiments {

namespace ms = rtmanip::master_slave;
using Params = MasterSlaveParams<double>;
using nlohmann::json;

struct Setup {
  Params params;
  TendonMasterSlave<double> plant;
  BilateralPdParams<double> pd;
  std::optional<GainDesign> design;
  MasterSlaveAnalysis an;
  double sample_time = 1e-3;
};

json gains_json(double kp, double kd) { return json{{"Kp", kp}, {"Kd", kd}}; }

json vec_json(const auto& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

Result analyze_scenario(const Setup& s, const std::vector<double>& kp_at, io::OutputSet& out,
                        const std::string& name) {
  Result res;
  res.model = "master_slave";
  res.controller = "bilateral_pd";
  const Params& p = s.params;
  const double a = s.pd.alpha, kp = s.pd.kp, kd = s.pd.kd;
  std::ostringstream text;

  const ms::OpenLoopModes<double> ol = ms::open_loop_modes(p);
  res.extra["open_loop_hz"] = json{{"master", ol.master_hz}, {"slave", ol.slave_hz}};
  text << "open loop: f_m2 = " << ol.master_hz << " Hz, f_s2 = " << ol.slave_hz << " Hz\n";

  const ms::UncontrollableModes<double> um = ms::uncontrollable_modes(p, kp, kd, a);
  json unc = json::array();
  for (int i = 0; i < um.count; ++i) unc.push_back(um.hz[static_cast<std::size_t>(i)]);
  res.extra["uncontrollable_modes_hz"] = unc;
  res.extra["rigid_body_mode_uncontrollable"] = um.rigid_body;
  res.metrics["uncontrollable_oscillatory_modes"] = um.count;

  json gains = gains_json(kp, kd);
  if (s.design) {
    gains["from"] = json{{"equation", "18"},
                         {"zeta_d", s.design->zeta_d},
                         {"omega_d_hz", s.design->omega_d_hz},
                         {"rule", gain_rule_name(s.design->rule)}};
  }
  if (s.an.compare_design) {
    json cmp = json::object();
    for (ms::GainRule r : {ms::GainRule::eq17, ms::GainRule::slave_only}) {
      const auto g = ms::design_gains(p, a, s.an.compare_design->zeta_d,
                                      ms::kTwoPi<double> * s.an.compare_design->omega_d_hz, r);
      cmp[gain_rule_name(r)] = gains_json(g.kp, g.kd);
    }
    gains["eq18"] = cmp;
  }
  res.extra["gains"] = gains;
  res.metrics["Kp"] = kp;
  res.metrics["Kd"] = kd;

  const ms::ClosedLoopPoles<double> poles = ms::closed_loop_poles(p, kp, kd, a);
  json hz = json::array(), zeta = json::array();
  for (int i = 0; i < poles.count; ++i) {
    hz.push_back(poles.pole[static_cast<std::size_t>(i)].hz);
    zeta.push_back(poles.pole[static_cast<std::size_t>(i)].damping_ratio);
  }
  res.extra["closed_loop_hz"] = hz;
  res.extra["closed_loop_damping_ratio"] = zeta;

  json at = json::array();
  for (double k : kp_at) {
    at.push_back(json{{"Kp", k}, {"hz", vec_json(ms::undamped_closed_loop_hz(p, k, a))}});
  }
  res.extra["closed_loop_hz_at"] = at;

  const Vector<double, 3> rigid = ms::rigid_drives_limit_hz(p),
                          inf = ms::kp_infinity_limit_hz(p, a);
  res.extra["closed_loop_hz_rigid_drives_limit"] = vec_json(rigid);
  res.extra["closed_loop_hz_kp_inf"] = vec_json(inf);
  const ms::OrderingCheck o_rigid = ms::check_ordering(ol, rigid),
                          o_inf = ms::check_ordering(ol, inf);
  res.extra["ordering"] = json{{"rigid_drives_limit", o_rigid.all()},
                               {"kp_inf", o_inf.all()},
                               {"master_below_slave", o_inf.master_below_slave}};
  text << "K_p -> infinity (alpha = " << a << "): " << inf(1) << ", " << inf(2)
       << " Hz; rigid drives (eq. 6): " << rigid(1) << ", " << rigid(2) << " Hz\n";

  // FRF of eq. (10)
  io::Table frf_table;
  frf_table.name = "frf";
  frf_table.columns = {"f_Hz", "gain", "gain_dB"};
  const int n_frf = s.an.frf_points > 0 ? s.an.frf_points : 2000;
  const ms::FrfSummary<double> frf = ms::scan_link_frf(p, kp, kd, a, s.an.frf_f_min, s.an.frf_f_max,
                                                       n_frf, [&](double f, double mag, double db) {
                                                         frf_table.add_row({f, mag, db});
                                                       });
  json modes = json::array();
  for (const auto& m : ms::link_tracking_modes(p, kp, kd, a))
    modes.push_back(json{{"hz", m.hz}, {"zeta", m.zeta}});
  res.extra["frf"] =
      json{{"peak_gain", frf.peak_gain}, {"peak_gain_db", 20.0 * std::log10(frf.peak_gain)},
           {"peak_hz", frf.peak_hz},     {"bandwidth_hz", frf.bandwidth_hz},
           {"left_band", frf.left_band}, {"modes", modes}};
  if (s.an.frf_points > 0) out.stage(name + "_frf.csv", io::to_csv(frf_table));

  // the sampled loop
  const double rho = ms::sampled_loop_spectral_radius(p, kp, kd, a, s.sample_time);
  json sampled{{"sample_time_s", s.sample_time},
               {"spectral_radius", rho},
               {"max_stable_sample_time_s", ms::max_stable_sample_time(p, kp, kd, a)}};
  if (s.plant.wall().enabled) {
    const ms::LinearContact<double> lc{s.plant.wall().stiffness, s.plant.wall().damping};
    sampled["spectral_radius_in_contact"] =
        ms::sampled_loop_spectral_radius(p, kp, kd, a, s.sample_time, lc);
  }
  res.extra["sampled_loop"] = sampled;
  res.metrics["sampled_loop_spectral_radius"] = rho;

  if (s.an.sweep.points > 0) {
    io::Table sw;
    sw.name = "kp_sweep";
    sw.columns = {"Kp_Nm_per_rad", "f1_Hz", "f2_Hz", "f3_Hz", "f4_Hz"};
    const Vector<double, 4> f0 = ms::undamped_closed_loop_hz(p, 0.0, a);
    sw.add_row({0.0, f0(0), f0(1), f0(2), f0(3)});
    for (int i = 0; i < s.an.sweep.points; ++i) {
      const double k =
          s.an.sweep.kp_min * std::pow(s.an.sweep.kp_max / s.an.sweep.kp_min,
                                       static_cast<double>(i) / (s.an.sweep.points - 1));
      const Vector<double, 4> f = ms::undamped_closed_loop_hz(p, k, a);
      sw.add_row({k, f(0), f(1), f(2), f(3)});
    }
    out.stage(name + "_kp_sweep.csv", io::to_csv(sw));
  }

  if (s.an.tendons) {
    ms::TendonSelectionOptions<double> options;
    options.alpha = s.pd.alpha;
    options.margin = s.an.tendons->margin;
    options.zeta_d = s.an.tendons->zeta_d;
    options.omega_d = ms::kTwoPi<double> * s.an.tendons->omega_d_hz;
    options.rule = s.an.tendons->rule;
    const ms::TendonSelection<double> sel =
        ms::select_tendons(p, std::span<const double>(s.an.tendons->catalog),
                           std::span<const double>(s.an.tendons->loads), options);
    if (!sel.ok) throw std::invalid_argument(std::string("tendon selection: ") + sel.error);
    json feasible = json::array();
    for (const auto& c : sel.feasible) {
      feasible.push_back(json{{"Km", c.km},
                              {"Ks", c.ks},
                              {"min_frequency_ratio", c.min_frequency_ratio},
                              {"separation", c.separation},
                              {"Kp", c.kp},
                              {"Kd", c.kd}});
    }
    json choice{
        {"margin", options.margin}, {"feasible", feasible}, {"rule", gain_rule_name(options.rule)}};
    if (!sel.feasible.empty()) {
      choice["Km"] = sel.feasible.front().km;
      choice["Ks"] = sel.feasible.front().ks;
      text << "tendon choice: K_m = " << sel.feasible.front().km
           << ", K_s = " << sel.feasible.front().ks << " N m/rad (" << sel.feasible.size()
           << " feasible pairs)\n";
    } else {
      choice["Km"] = nullptr;
      choice["Ks"] = nullptr;
      text << "tendon choice: no feasible pair\n";
    }
    res.extra["tendon_choice"] = choice;
  }
  res.text = text.str();
  return res;
}

std::unique_ptr<Job> prepare_analyze(const io::Scenario& sc, const Options& opt) {
  (void)prepare_closed_loop(sc, opt);  // checks every key of the scenario itself
  Setup s;
  const MasterSlaveSetup m = read_master_slave(sc.model);
  s.params = m.params;
  s.plant = m.plant;
  if (sc.controller_type != "bilateral_pd")
    sc.controller.fail("type", "the master_slave analysis needs controller type bilateral_pd");
  const BilateralSetup b = read_bilateral_pd(sc.controller, m.params);
  s.pd = b.pd;
  s.design = b.design;
  s.an = read_master_slave_analysis(sc);
  s.sample_time = sc.sample_time_s;
  const std::vector<double> kp = opt.numbers_of("kp");
  for (double k : kp)
    if (!(std::isfinite(k) && k >= 0.0))
      throw io::ScenarioError("--kp", 0, "", "--kp values must be finite and >= 0");
  return make_job([s, kp_at = kp, name = sc.name](io::OutputSet& out) {
    return analyze_scenario(s, kp_at, out, name);
  });
}

RTMANIP_REGISTER(experiment,
                 ExperimentEntry{
                     "modal_analysis", "analyze", "master_slave",
                     "modes, PBH, poles, FRF, sampled loop, K_p sweep, tendon choice (seed 002)",
                     [](const io::Scenario&, const Options&) { return true; }, prepare_analyze});

}  // namespace master_slave_experiments

}  // namespace rtmanip::cli
