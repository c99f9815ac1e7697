// Experiments of seed 000 on the flexible link:
//   modes: the mode shapes (eqs. 1-6, NLopt roots) and natural frequencies, with
//     --compare-paper the paper's Tables 2-4 and the alpha / C table;
//   analyze: the rigid-link coefficients (eq. 23), the dominant-pole design (eqs. 24-26,
//     analysis: {zeta, omega0}) and the poles of the rigid and the flexible (eq. 27)
//     closed loops with the scenario's ideal PID;
//   run with experiment: mode_count_comparison (config/flexible_link/free_swing.yaml): the
//     free swing with 1..4 assumed modes through the one runner, compared against 4 modes.
#include <unistd.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "entries/models/flexible_link.hpp"
#include "rtmanip/analysis/flexible_modes.hpp"
#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/solvers/assumed_modes.hpp"
#include "runner/registry.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {

std::vector<ModifiedPidParams<double>> read_modified_pid(const io::Params& c, std::size_t joints);

// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace flexible_link_experiments {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
using nlohmann::json;

/// What the experiments read of a flexible_link scenario.
struct Config {
  FlexibleLinkParams<double> params;
  int modes = 2;
  bool has_controller = false;
  ModifiedPidParams<double> pid;
  double setpoint = 0.0;    ///< rad: the reference's final value
  bool has_design = false;  ///< analysis: {zeta, omega0}
  double zeta = 0.0, omega0 = 0.0;
};

Config read_config(const io::Scenario& sc, const Options& opt) {
  (void)prepare_closed_loop(sc, opt);  // checks every key of the scenario itself
  Config c;
  c.params = read_flexible_link_params(sc.model);
  c.modes = read_mode_count(sc.model);
  const double theta0 = sc.model.number("theta0", 0.0);
  c.setpoint = read_reference(sc, {theta0}).to[0];
  if (sc.controller_type == "modified_pid") {
    c.has_controller = true;
    c.pid = read_modified_pid(sc.controller, 1)[0];
  }
  if (auto a = sc.root.optional_child("analysis")) {
    c.has_design = true;
    c.zeta = a->positive("zeta");
    c.omega0 = a->positive("omega0");
    if (c.zeta >= 1.0) a->fail("zeta", "must be in (0, 1)");
  }
  return c;
}

template <int N>
FlexibleLink<N> build_link(const FlexibleLinkParams<double>& p) {
  FlexibleLink<N> link(p, solvers::flexible_link_modal_data<N>(p));
  const Validation c = link.validate();
  if (!c.ok) throw std::invalid_argument(c.message);
  return link;
}

struct Frequencies {
  std::vector<double> clamped_hz;
  std::vector<double> free_hz;
};

template <int N>
Frequencies frequencies(const FlexibleLinkParams<double>& p, double theta) {
  const FlexibleLink<N> link = build_link<N>(p);
  const auto e = link.equilibrium_at_angle(theta);
  if (!e.ok) throw std::runtime_error(e.error);
  const auto fc = clamped_frequencies(link, e.q);
  const auto ff = free_frequencies(link, e.q);
  if (!fc.ok) throw std::runtime_error(fc.error);
  Frequencies f;
  for (int i = 0; i < N; ++i) f.clamped_hz.push_back(fc.omega(i) / kTwoPi);
  if (ff.ok) {
    for (int i = 0; i < N + 1; ++i) f.free_hz.push_back(ff.omega(i) / kTwoPi);
  }
  return f;
}

Frequencies frequencies_n(int n, const FlexibleLinkParams<double>& p, double theta) {
  switch (n) {
    case 1: return frequencies<1>(p, theta);
    case 2: return frequencies<2>(p, theta);
    case 3: return frequencies<3>(p, theta);
    default: return frequencies<4>(p, theta);
  }
}

FlexibleLinkParams<double> with_shortening(FlexibleLinkParams<double> p, Shortening s) {
  p.shortening = s;
  return p;
}

void compare_paper(Result& res) {
  std::ostringstream s;
  json rows = json::array();
  const auto& tables = solvers::paper_frequency_tables();
  s << "\nComparison with the paper (Table 1 read as documented; hub clamped, link hanging,\n"
       "4 assumed modes). rel. err. = (measured - computed) / measured, in %.\n";
  for (const auto& tab : tables) {
    const int lcase = tab.length == 1.0 ? 1 : tab.length == 0.8 ? 2 : 3;
    const Shortening sh = tab.shortening ? Shortening::paper : Shortening::none;
    Frequencies f[4], fx[4];
    for (int mc = 1; mc <= 4; ++mc) {
      f[mc - 1] = frequencies<4>(solvers::paper_table1(lcase, mc, sh), 0.0);
      fx[mc - 1] = frequencies<4>(solvers::paper_table1(lcase, mc, Shortening::exact), 0.0);
    }
    s << "\nTable " << tab.table << " (L = " << tab.length << " m, "
      << (tab.shortening ? "with the paper's shortening effect on mode 1"
                         : "without shortening effect")
      << ")\n  mode  mass  measured  paper comp.  paper err%  rtmanip  rtmanip err%  "
         "exact-shortening\n";
    double worst = 0.0;
    for (int mode = 0; mode < 4; ++mode) {
      for (int mc = 0; mc < 4; ++mc) {
        const double meas = tab.measured[mode][mc], pc = tab.computed[mode][mc];
        const double ours = f[mc].clamped_hz[static_cast<std::size_t>(mode)];
        const double ex = fx[mc].clamped_hz[static_cast<std::size_t>(mode)];
        const double perr = 100.0 * (meas - pc) / meas, oerr = 100.0 * (meas - ours) / meas;
        if (!std::isnan(oerr)) worst = std::max(worst, std::abs(oerr));
        s << "  " << std::setw(4) << mode + 1 << "  " << std::setw(4) << mc + 1 << "  "
          << std::setw(8) << io::format_fixed(meas, 2) << "  " << std::setw(11)
          << io::format_fixed(pc, 2) << "  " << std::setw(10) << io::format_fixed(perr, 2) << "  "
          << std::setw(7) << io::format_fixed(ours, 3) << "  " << std::setw(12)
          << io::format_fixed(oerr, 2) << "  " << std::setw(16) << io::format_fixed(ex, 3) << "\n";
        json row{{"table", tab.table},         {"length_m", tab.length},
                 {"mode", mode + 1},           {"end_mass_case", mc + 1},
                 {"computed_hz", ours},        {"computed_exact_shortening_hz", ex},
                 {"shortening", to_string(sh)}};
        row["measured_hz"] = std::isnan(meas) ? json(nullptr) : json(meas);
        row["paper_computed_hz"] = std::isnan(pc) ? json(nullptr) : json(pc);
        row["rel_err_percent"] = std::isnan(oerr) ? json(nullptr) : json(oerr);
        row["paper_rel_err_percent"] = std::isnan(perr) ? json(nullptr) : json(perr);
        rows.push_back(row);
      }
    }
    res.metrics["max_abs_rel_err_percent_table" + std::to_string(tab.table)] = worst;
  }
  // The printed alpha / C table (L = 1 m, end mass 1).
  const auto modes = solvers::flexible_modes(solvers::paper_table1(1, 1), 3);
  const auto& pt = solvers::paper_mode_table();
  s << "\nalpha / C table (L = 1 m, end mass 1): printed | rtmanip\n";
  json at = json::array();
  for (int k = 0; k < 3; ++k) {
    s << "  mode " << k + 1 << ": alpha " << io::format_fixed(pt.alpha[k], 5) << " | "
      << io::format_fixed(modes.alpha[static_cast<std::size_t>(k)], 5) << "   C2 "
      << io::format_fixed(pt.c[1][k], 5) << " | " << io::format_fixed(modes.coefficients(1, k), 5)
      << "   C4 " << io::format_fixed(pt.c[3][k], 5) << " | "
      << io::format_fixed(modes.coefficients(3, k), 5) << "\n";
    at.push_back({{"mode", k + 1},
                  {"alpha_printed", pt.alpha[k]},
                  {"alpha", modes.alpha[static_cast<std::size_t>(k)]},
                  {"c_printed", {pt.c[0][k], pt.c[1][k], pt.c[2][k], pt.c[3][k]}},
                  {"c",
                   {modes.coefficients(0, k), modes.coefficients(1, k), modes.coefficients(2, k),
                    modes.coefficients(3, k)}}});
  }
  res.extra["paper_comparison"] = rows;
  res.extra["paper_alpha_table"] = at;
  res.text += s.str();
}

std::unique_ptr<Job> prepare_modes(const io::Scenario& sc, const Options& opt) {
  const Config c = read_config(sc, opt);
  const bool paper = opt.flag("compare_paper");
  return make_job([c, paper](io::OutputSet&) {
    const FlexibleLinkParams<double>& p = c.params;
    const int n = c.modes;
    const Shortening sh = p.shortening == Shortening::none ? Shortening::paper : p.shortening;
    const auto modes = solvers::flexible_modes(p, n);
    const Frequencies none = frequencies_n(n, with_shortening(p, Shortening::none), 0.0);
    const Frequencies with = frequencies_n(n, with_shortening(p, sh), 0.0);
    const Frequencies exact = frequencies_n(n, with_shortening(p, Shortening::exact), 0.0);
    Result res;
    res.model = "flexible_link";
    res.controller = "none";
    json alpha = json::array(), coeffs = json::array();
    std::ostringstream s;
    s << "flexible link L = " << p.length << " m, Me = " << p.end_mass
      << " kg, Je = " << p.end_inertia << " kg m^2, " << n << " modes (hub clamped, hanging)\n"
      << "  mode  alpha (1/m)  alpha*L     C1        C2          C3        C4          f (Hz)   f "
      << to_string(sh) << " shortening (Hz)   f exact shortening (Hz)\n";
    for (int i = 0; i < n; ++i) {
      const double a = modes.alpha[static_cast<std::size_t>(i)];
      alpha.push_back(a);
      coeffs.push_back({modes.coefficients(0, i), modes.coefficients(1, i),
                        modes.coefficients(2, i), modes.coefficients(3, i)});
      s << "  " << std::setw(4) << i + 1 << "  " << std::setw(11) << io::format_fixed(a, 6) << "  "
        << std::setw(8) << io::format_fixed(a * p.length, 6) << "  " << std::setw(8)
        << io::format_fixed(modes.coefficients(0, i), 5) << "  " << std::setw(10)
        << io::format_fixed(modes.coefficients(1, i), 6) << "  " << std::setw(8)
        << io::format_fixed(modes.coefficients(2, i), 5) << "  " << std::setw(10)
        << io::format_fixed(modes.coefficients(3, i), 6) << "  " << std::setw(8)
        << io::format_fixed(none.clamped_hz[static_cast<std::size_t>(i)]) << "  " << std::setw(22)
        << io::format_fixed(with.clamped_hz[static_cast<std::size_t>(i)]) << "  " << std::setw(22)
        << io::format_fixed(exact.clamped_hz[static_cast<std::size_t>(i)]) << "\n";
    }
    s << "  hub free (J_h = " << p.hub_inertia << " kg m^2, " << to_string(sh)
      << " shortening), Hz:";
    for (double f : with.free_hz) s << " " << io::format_fixed(f);
    s << "\n";
    res.text = s.str();
    res.extra["alpha"] = alpha;
    res.extra["coefficients"] = coeffs;
    res.extra["frequencies_hz"] = none.clamped_hz;
    res.extra["frequencies_shortening_hz"] = with.clamped_hz;
    res.extra["frequencies_exact_shortening_hz"] = exact.clamped_hz;
    res.extra["frequencies_hub_free_hz"] = with.free_hz;
    res.extra["shortening"] = to_string(sh);
    res.metrics["f1_hz"] = none.clamped_hz[0];
    res.metrics["f1_shortening_hz"] = with.clamped_hz[0];
    if (paper) compare_paper(res);
    return res;
  });
}

json complex_list(const Eigen::VectorXcd& ev) {
  json a = json::array();
  for (Eigen::Index i = 0; i < ev.size(); ++i) a.push_back({ev(i).real(), ev(i).imag()});
  return a;
}

Eigen::VectorXcd sorted(Eigen::VectorXcd ev) {
  std::sort(ev.data(), ev.data() + ev.size(),
            [](const auto& a, const auto& b) { return std::abs(a) < std::abs(b); });
  return ev;
}

template <int N>
Result analyze_n(const Config& c) {
  const FlexibleLink<N> link = build_link<N>(c.params);
  const double th = c.setpoint;
  const auto eq = link.equilibrium_at_angle(th);
  if (!eq.ok) throw std::runtime_error(eq.error);
  const auto lin = link.linearize_at(eq.q, eq.torque);
  if (!lin.ok) throw std::runtime_error(lin.error);
  const auto rc = rigid_link_coefficients(c.params, th);
  Result res;
  res.model = "flexible_link";
  res.controller = c.has_controller ? "modified_pid" : "none";
  std::ostringstream s;
  s << "rigid link at theta* = " << th << " rad (eq. 23): xi1 = " << rc.xi1
    << " kg m^2, xi2 = " << rc.xi2 << " N m/rad\n";
  res.metrics["xi1_kg_m2"] = rc.xi1;
  res.metrics["xi2_Nm_per_rad"] = rc.xi2;
  res.metrics["holding_torque_Nm"] = eq.torque;
  const auto fc = clamped_frequencies(link, eq.q);
  json fch = json::array();
  for (int i = 0; i < N; ++i) fch.push_back(fc.omega(i) / kTwoPi);
  res.extra["clamped_frequencies_hz"] = fch;
  if (c.has_controller) {
    // Rigid closed loop with the ideal PID: xi1 s^3 + Kd s^2 + (xi2 + Kp) s + Ki.
    Eigen::Matrix3d a;
    a << 0, 1, 0, -(rc.xi2 + c.pid.kp) / rc.xi1, -c.pid.kd / rc.xi1, c.pid.ki / rc.xi1, -1, 0, 0;
    const Eigen::VectorXcd rigid = sorted(a.eigenvalues());
    res.extra["rigid_closed_loop_poles"] = complex_list(rigid);
    s << "rigid closed-loop poles with kp = " << c.pid.kp << ", ki = " << c.pid.ki
      << ", kd = " << c.pid.kd << ":";
    for (Eigen::Index i = 0; i < rigid.size(); ++i) s << " " << rigid(i);
    s << "\n";
    // Flexible linear closed loop (eq. 27) with the same ideal PID on theta.
    constexpr int n = 2 * (N + 1);
    Eigen::MatrixXd acl = Eigen::MatrixXd::Zero(n + 1, n + 1);
    acl.topLeftCorner(n, n) = lin.A;
    Eigen::RowVectorXd kx = Eigen::RowVectorXd::Zero(n);
    kx(0) = -c.pid.kp;
    kx(N + 1) = -c.pid.kd;
    acl.topLeftCorner(n, n) += lin.B * kx;
    acl.block(0, n, n, 1) = lin.B * c.pid.ki;
    acl(n, 0) = -1.0;
    const Eigen::VectorXcd flex = sorted(Eigen::EigenSolver<Eigen::MatrixXd>(acl).eigenvalues());
    res.extra["flexible_closed_loop_poles"] = complex_list(flex);
    double max_re = -1e300;
    for (Eigen::Index i = 0; i < flex.size(); ++i) max_re = std::max(max_re, flex(i).real());
    res.metrics["flexible_closed_loop_max_real"] = max_re;
    s << "flexible linear closed loop (eq. 27, " << N << " modes, ideal PID) poles:";
    for (Eigen::Index i = 0; i < flex.size(); ++i) s << " " << flex(i);
    s << "\n";
  }
  if (c.has_design) {
    const auto g = dominant_pole_pid(rc.xi1, rc.xi2, c.zeta, c.omega0);
    if (!g.ok) throw std::runtime_error(g.error);
    res.metrics["design_kp"] = g.kp;
    res.metrics["design_ki"] = g.ki;
    res.metrics["design_kd"] = g.kd;
    s << "dominant-pole design (zeta = " << c.zeta << ", omega0 = " << c.omega0
      << " rad/s): kp = " << g.kp << ", ki = " << g.ki << ", kd = " << g.kd << "\n";
  }
  res.text = s.str();
  return res;
}

std::unique_ptr<Job> prepare_analyze(const io::Scenario& sc, const Options& opt) {
  const Config c = read_config(sc, opt);
  return make_job([c](io::OutputSet&) {
    switch (c.modes) {
      case 1: return analyze_n<1>(c);
      case 2: return analyze_n<2>(c);
      case 3: return analyze_n<3>(c);
      default: return analyze_n<4>(c);
    }
  });
}

// ---------------------------------------------------------------------------------------
// The free swing with 1..4 modes.

std::unique_ptr<Job> prepare_mode_comparison(const io::Scenario& sc, const Options& opt) {
  (void)prepare_closed_loop(sc, opt);
  Options inner = opt;
  inner.progress = false;
  std::vector<std::shared_ptr<Job>> jobs;
  for (int n = 1; n <= 4; ++n)
    jobs.push_back(
        prepare_closed_loop(io::reload(sc, {{"model.modes", std::to_string(n)}}), inner));
  const int mine = read_mode_count(sc.model);
  return make_job([name = sc.name, jobs, mine, sc](io::OutputSet& out) {
    // Each run writes its time series to a scratch set; the comparison reads them back.
    std::vector<Result> got;
    std::vector<io::Table> series;
    const std::filesystem::path scratch =
        std::filesystem::temp_directory_path() /
        ("rtmanip_modes_" + std::to_string(::getpid()) + "_" + name);
    std::filesystem::create_directories(scratch);
    struct Cleanup {
      std::filesystem::path p;
      ~Cleanup() {
        std::error_code ec;
        std::filesystem::remove_all(p, ec);
      }
    } cleanup{scratch};
    for (int n = 1; n <= 4; ++n) {
      const std::filesystem::path d = scratch / std::to_string(n);
      std::filesystem::create_directories(d);
      io::OutputSet set(d);
      got.push_back(jobs[static_cast<std::size_t>(n - 1)]->execute(set));
      set.commit();
      series.push_back(io::read_csv(d / (name + "_timeseries.csv")));
    }
    Result res = got[static_cast<std::size_t>(mine - 1)];
    const auto column = [](const io::Table& t, const std::string& c) {
      std::vector<double> v;
      const auto it = std::find(t.columns.begin(), t.columns.end(), c);
      const std::size_t i = static_cast<std::size_t>(it - t.columns.begin());
      for (const auto& r : t.rows) v.push_back(r[i]);
      return v;
    };
    const auto max_abs_diff = [](const std::vector<double>& a, const std::vector<double>& b) {
      double d = 0.0;
      for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
        d = std::max(d, std::abs(a[k] - b[k]));
      return d;
    };
    std::vector<std::vector<double>> th, tx, ty;
    for (const auto& s : series) {
      th.push_back(column(s, "theta_rad"));
      tx.push_back(column(s, "tip_x_m"));
      ty.push_back(column(s, "tip_y_m"));
    }
    const auto k = static_cast<std::size_t>(mine - 1);
    res.metrics["tip_x_diff_vs_n4_m"] = max_abs_diff(tx[k], tx[3]);
    res.metrics["tip_y_diff_vs_n4_m"] = max_abs_diff(ty[k], ty[3]);
    res.metrics["theta_diff_vs_n4_rad"] = max_abs_diff(th[k], th[3]);
    res.metrics["final_theta_rad"] = th[k].back();
    json cmp = json::array();
    std::ostringstream txt;
    txt << "free swing, " << sc.duration_s << " s, " << sc.integrator << "\n"
        << "  modes  energy drift (rel)  max |dX| vs n=4 (m)  max |dY| vs n=4 (m)  max |dtheta| "
           "(rad)\n";
    io::Table ct;
    ct.name = "mode_comparison";
    ct.columns.push_back("t_s");
    for (int n = 1; n <= 4; ++n) ct.columns.push_back("theta_n" + std::to_string(n) + "_rad");
    for (int n = 1; n <= 4; ++n) ct.columns.push_back("tip_x_n" + std::to_string(n) + "_m");
    for (int n = 1; n <= 4; ++n) ct.columns.push_back("tip_y_n" + std::to_string(n) + "_m");
    const std::vector<double> t = column(series[3], "t_s");
    for (std::size_t i = 0; i < t.size(); ++i) {
      std::vector<double> row{t[i]};
      for (const auto& v : th) row.push_back(v[i]);
      for (const auto& v : tx) row.push_back(v[i]);
      for (const auto& v : ty) row.push_back(v[i]);
      ct.rows.push_back(std::move(row));
    }
    for (int n = 1; n <= 4; ++n) {
      const auto i = static_cast<std::size_t>(n - 1);
      const double drift = got[i].metrics["energy_drift_rel"].get<double>();
      const double dx = max_abs_diff(tx[i], tx[3]), dy = max_abs_diff(ty[i], ty[3]);
      const double dth = max_abs_diff(th[i], th[3]);
      cmp.push_back({{"modes", n},
                     {"energy_drift_rel", drift},
                     {"tip_x_diff_vs_n4_m", dx},
                     {"tip_y_diff_vs_n4_m", dy},
                     {"theta_diff_vs_n4_rad", dth}});
      txt << "  " << std::setw(5) << n << "  " << std::setw(18) << drift << "  " << std::setw(19)
          << dx << "  " << std::setw(19) << dy << "  " << std::setw(18) << dth << "\n";
    }
    res.extra["mode_count_comparison"] = cmp;
    res.text = txt.str();
    out.stage(name + "_timeseries.csv", io::to_csv(series[k]));
    out.stage(name + "_mode_comparison.csv", io::to_csv(ct));
    return res;
  });
}

RTMANIP_REGISTER(experiment,
                 ExperimentEntry{
                     "mode_shapes", "modes", "flexible_link",
                     "mode shapes and natural frequencies (eqs. 1-6), --compare-paper: Tables 2-4",
                     [](const io::Scenario&, const Options&) { return true; }, prepare_modes});
RTMANIP_REGISTER(experiment,
                 ExperimentEntry{
                     "dominant_pole_design", "analyze", "flexible_link",
                     "rigid-link design (eqs. 23-26) and the closed-loop poles (eq. 27)",
                     [](const io::Scenario&, const Options&) { return true; }, prepare_analyze});
RTMANIP_REGISTER(experiment,
                 ExperimentEntry{"mode_count_comparison", "run", "flexible_link",
                                 "free swing with 1..4 assumed modes compared against 4",
                                 [](const io::Scenario& sc, const Options&) {
                                   return names_experiment(sc, "mode_count_comparison");
                                 },
                                 prepare_mode_comparison});

}  // namespace flexible_link_experiments

}  // namespace rtmanip::cli
