// Experiments of seed 001 on the armature-controlled arm:
//   run with a table1: section (config/armature_arm/table1.yaml), or one case with
//     --table: Table 1, the max and final joint errors (deg) under parameter error and
//     payload, each case the scenario run through the one runner with its payload_kg and
//     parameter_error set as overrides;
//   analyze: Theorem 4.2 and condition 1 (the Lyapunov robustness bound) for the
//     scenario's gains, over its reference trajectory.
#include <iomanip>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "entries/controllers/feedback_linearization.hpp"
#include "entries/models/armature_arm.hpp"
#include "rtmanip/analysis/lyapunov_robustness.hpp"
#include "rtmanip/models/serial_arm_seeds.hpp"
#include "runner/registry.hpp"
#include "runner/units.hpp"

namespace rtmanip::cli {
// Named, not anonymous, so that the command line builds as one unit per group
// (cmake/RtmanipRunner.cmake); the registrations below belong to it too.
namespace armature_arm_experiments {

using Vec3 = Vector<double, 3>;
using nlohmann::json;

Vec3 vec3(const json& a) {
  return Vec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
}

std::unique_ptr<Job> prepare_table1(const io::Scenario& sc, const Options& opt) {
  (void)prepare_closed_loop(sc, opt);  // checks every key of the scenario itself
  std::vector<Table1Case> cases;
  if (auto t1 = sc.root.optional_child("table1")) {
    cases = read_table1_cases(*t1);
  } else {
    Table1Case c;
    c.name = sc.name;
    c.delta = sc.controller.number("parameter_error", 0.0);
    c.payload = sc.model.non_negative("payload_kg", 0.0);
    c.paper = read_armature_paper_row(sc);
    cases.push_back(c);
  }
  Options inner = opt;
  inner.progress = false;
  std::vector<std::shared_ptr<Job>> jobs;
  for (const auto& c : cases) {
    jobs.push_back(prepare_closed_loop(
        io::reload(sc, {{"model.payload_kg", io::override_number(c.payload)},
                        {"controller.parameter_error", io::override_number(c.delta)}}),
        inner));
  }
  const bool analog = sc.controller.text("implementation", "analog") == "analog";
  return make_job([name = sc.name, cases, jobs, analog](io::OutputSet& out) {
    std::vector<Result> got;
    for (const auto& j : jobs) {
      io::OutputSet discard{std::filesystem::path()};
      got.push_back(j->execute(discard));
    }
    Result res;
    res.model = "armature_arm";
    res.controller = "feedback_linearization";
    io::Table tab;
    tab.name = "table1";
    tab.columns = {"joint",
                   "payload_kg",
                   "parameter_error",
                   "max_error_deg",
                   "paper_max_error_deg",
                   "final_error_deg",
                   "paper_final_error_deg"};
    json cases_json = json::array();
    std::ostringstream s;
    s << "Table 1 (seed 001): position error of each joint (deg), "
      << (analog ? "analog law" : "sampled law") << ", computed | paper\n"
      << "joint payload  case            max error            final error\n";
    for (int j = 0; j < 3; ++j) {
      for (std::size_t i = 0; i < cases.size(); ++i) {
        const auto& c = cases[i];
        const Vec3 mx = vec3(got[i].metrics["max_error_deg"]);
        const Vec3 fe = vec3(got[i].metrics["final_error_deg"]);
        const double pm = c.paper.present ? c.paper.max_error_deg(j) : std::nan("");
        const double pf = c.paper.present ? c.paper.final_error_deg(j) : std::nan("");
        s << "  " << j + 1 << "   " << std::setw(4) << c.payload << " kg  " << std::setw(5)
          << io::format_fixed(c.delta * 100, 0) << " %   " << std::setw(9)
          << io::format_fixed(mx(j)) << " | " << std::setw(7) << io::format_fixed(pm) << "   "
          << std::setw(9) << io::format_fixed(fe(j)) << " | " << std::setw(7)
          << io::format_fixed(pf) << "\n";
        tab.rows.push_back({static_cast<double>(j + 1), c.payload, c.delta, mx(j), pm, fe(j), pf});
      }
    }
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const auto& m = got[i].metrics;
      json row{{"name", cases[i].name},
               {"parameter_error", cases[i].delta},
               {"payload_kg", cases[i].payload},
               {"max_error_deg", m["max_error_deg"]},
               {"final_error_deg", m["final_error_deg"]},
               {"max_voltage_v", m["max_voltage_v"]}};
      if (cases[i].paper.present) {
        row["paper_max_error_deg"] = to_json(cases[i].paper.max_error_deg);
        row["paper_final_error_deg"] = to_json(cases[i].paper.final_error_deg);
      }
      cases_json.push_back(row);
      res.metrics[cases[i].name + "_max_error_deg_worst"] = vec3(m["max_error_deg"]).maxCoeff();
      res.metrics[cases[i].name + "_final_error_deg"] = m["final_error_deg"];
      res.metrics[cases[i].name + "_max_error_deg"] = m["max_error_deg"];
    }
    res.extra["table1"] = cases_json;
    res.text = s.str();
    out.stage(name + "_table1.csv", io::to_csv(tab));
    return res;
  });
}

std::unique_ptr<Job> prepare_analyze(const io::Scenario& sc, const Options& opt) {
  (void)prepare_closed_loop(sc, opt);  // checks every key of the scenario itself
  if (auto t1 = sc.root.optional_child("table1")) (void)read_table1_cases(*t1);
  const ArmatureArmParams<double> params = read_armature_arm_params(sc.model);
  const FeedbackLinearizationSetup<3> cs = read_feedback_linearization<3>(sc.controller);
  if (cs.per_parameter)
    sc.controller.fail("parameter_errors",
                       "analyze certifies one error delta over the parameter groups: "
                       "give parameter_error and error_signs");
  const ArmatureAnalysis an = read_armature_analysis(sc);
  // The trajectory the Lyapunov condition is evaluated along: the reference.
  const Vec3 q0 = read_vector<3>(sc.model, "q0_rad", Vec3(0.0, 1.0, 0.1));
  const ReferenceBlock ref = read_reference(sc, {q0(0), q0(1), q0(2)});
  const double T = ref.shape == ReferenceShape::constant ? sc.duration_s : ref.at + ref.duration;
  return make_job([params, cs, an, ref, T](io::OutputSet&) {
    // The general model of the arm, as `run` uses it; the estimate is the controller's
    // (DrivenSerialArmDynamics::perturbed, as in the feedback_linearization entry).
    using Model = DrivenSerialArmDynamics<3, double>;
    const Model truth = seed001_arm(params);
    const FeedbackLinearizationGains<double, 3>& g = cs.gains;
    const double a = an.a, b = an.b;
    const ReferenceSignal<double, 3> traj = ref.as_signal<3>();
    const SquareMatrix<double, 9> ac = closed_loop_matrix(g);
    const Eigen::EigenSolver<SquareMatrix<double, 9>> es(ac, false);
    const double mu = es.eigenvalues().real().maxCoeff();
    const auto num = theorem_4_2_numeric(g, a);
    const SquareMatrix<double, 9> closed = theorem_4_2_closed_form(g, a);
    const double p_diff =
        num.ok ? (num.P - closed).cwiseAbs().maxCoeff() : std::numeric_limits<double>::quiet_NaN();
    const auto worst = [&](double delta, SquareMatrix<double, 3>* pattern) {
      const Model est = truth.perturbed(delta, cs.signs);
      SquareMatrix<double, 9> worst_h = SquareMatrix<double, 9>::Zero();
      double eps = -1.0;
      for (long k = 0; k < an.samples; ++k) {
        const double t = T * static_cast<double>(k) / static_cast<double>(an.samples - 1);
        const Vec3 q = traj(t);
        const auto dm = inertia_mismatch_at(truth, est, q);
        const SquareMatrix<double, 9> h = perturbation_matrix<double, 3>(dm, g);
        const double e = condition_1_epsilon<double, 3>(h, a, b);
        if (e > eps) {
          eps = e;
          worst_h = h;
        }
        if (pattern)
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
              if (std::abs(dm(i, j)) > 1e-14) (*pattern)(i, j) = 1.0;
      }
      return worst_h;
    };
    SquareMatrix<double, 3> pattern = SquareMatrix<double, 3>::Zero();
    (void)worst(0.05, &pattern);
    const SquareMatrix<double, 9> u = perturbation_structure<double, 3>(pattern, a != b);
    const auto check = [&](double delta) {
      return condition_1<double, 3>(g, worst(delta, nullptr), u, a, b);
    };
    const auto at = check(cs.delta);
    const double certified = at.ok ? largest_true<double>([&](double d) { return check(d).holds; },
                                                          an.sweep_max, 400, 1e-9)
                                   : 0.0;
    Result res;
    res.model = "armature_arm";
    res.controller = "feedback_linearization";
    std::ostringstream integral_text;
    if (cs.integral) {
      // With integral action: the same condition for the fourth-order A_c, H = B Delta
      // [k0 k1 k2 k3] (analysis/lyapunov_robustness.hpp), over the same configurations.
      const IntegralFeedbackLinearizationGains<double, 3>& ig = cs.integral_gains;
      const SquareMatrix<double, 12> ac4 = integral_closed_loop_matrix(ig);
      const Eigen::EigenSolver<SquareMatrix<double, 12>> es4(ac4, false);
      const double mu4 = es4.eigenvalues().real().maxCoeff();
      const auto lyap = integral_theorem_4_2(ig, a);
      const SquareMatrix<double, 12> u4 =
          integral_perturbation_structure<double, 3>(pattern, a != b);
      const auto check4 = [&](double delta) {
        const Model est = truth.perturbed(delta, cs.signs);
        Condition1Result<double> worst_r;
        for (long k = 0; k < an.samples; ++k) {
          const double t = T * static_cast<double>(k) / static_cast<double>(an.samples - 1);
          const auto dm = inertia_mismatch_at(truth, est, traj(t));
          const auto r = integral_condition_1<double, 3>(
              ig, lyap, integral_perturbation_matrix<double, 3>(dm, ig), u4, a, b);
          if (!r.ok) return r;
          if (k == 0 || r.epsilon > worst_r.epsilon) worst_r = r;
        }
        return worst_r;
      };
      const auto at4 = check4(cs.delta);
      const double certified4 =
          at4.ok ? largest_true<double>([&](double d) { return check4(d).holds; }, an.sweep_max,
                                        400, 1e-9)
                 : 0.0;
      res.metrics["integral_epsilon"] = at4.epsilon;
      res.metrics["integral_epsilon_bound"] = at4.bound;
      res.metrics["integral_robust_condition_holds"] = at4.holds;
      res.metrics["integral_max_certified_uncertainty"] = certified4;
      res.metrics["integral_max_real_eigenvalue_ac"] = mu4;
      res.metrics["integral_lyapunov_residual"] = lyap.residual;
      res.extra["integral_gains"] = {{"k0", to_json(ig.k0)},
                                     {"k1", to_json(ig.k1)},
                                     {"k2", to_json(ig.k2)},
                                     {"k3", to_json(ig.k3)}};
      integral_text << "with integral action (k0 = " << ig.k0.transpose()
                    << ", k1 = " << ig.k1.transpose() << ", k2 = " << ig.k2.transpose()
                    << ", k3 = " << ig.k3.transpose() << "): max real part of eig(A_c) " << mu4
                    << "\n";
      if (!at4.ok) {
        integral_text << "  condition 1 not evaluated: " << (at4.error ? at4.error : "") << "\n";
      } else {
        integral_text << "  parameter error " << cs.delta << ": epsilon = " << at4.epsilon
                      << ", bound 1/s = " << at4.bound << " -> robust stability "
                      << (at4.holds ? "certified" : "NOT certified")
                      << "\n  largest certified parameter error (sweep up to " << an.sweep_max
                      << "): " << certified4 << "\n";
      }
    }
    res.metrics["epsilon"] = at.epsilon;
    res.metrics["epsilon_bound"] = at.bound;
    res.metrics["robust_condition_holds"] = at.holds;
    res.metrics["max_certified_uncertainty"] = certified;
    res.metrics["margin_a"] = a;
    res.metrics["margin_b"] = b;
    res.metrics["parameter_error"] = cs.delta;
    res.metrics["max_real_eigenvalue_ac"] = mu;
    res.metrics["lyapunov_residual"] = num.residual;
    res.metrics["lyapunov_closed_form_difference"] = p_diff;
    json re = json::array(), im = json::array();
    for (int i = 0; i < 9; ++i) {
      re.push_back(es.eigenvalues()(i).real());
      im.push_back(es.eigenvalues()(i).imag());
    }
    res.metrics["eigenvalues_ac_real"] = re;
    res.metrics["eigenvalues_ac_imag"] = im;
    res.extra["gains"] = {{"k1", to_json(g.k1)}, {"k2", to_json(g.k2)}, {"k3", to_json(g.k3)}};
    std::ostringstream s;
    s << "Theorem 4.2 / condition 1 for k1 = " << g.k1.transpose() << ", k2 = " << g.k2.transpose()
      << ", k3 = " << g.k3.transpose() << "\neig(A_c) (each joint): ";
    for (int i = 0; i < 3; ++i) s << es.eigenvalues()(i) << " ";
    s << "(max real part " << mu << ")\n";
    if (!at.ok) {
      s << "condition 1 not evaluated: " << (at.error ? at.error : "") << "\n";
    } else {
      s << "margins a = " << a << ", b = " << b << "; Lyapunov residual " << num.residual
        << ", |P_numeric - P_closed| = " << p_diff << "\nparameter error " << cs.delta
        << ": epsilon = " << at.epsilon << ", bound 1/s = " << at.bound << " -> robust stability "
        << (at.holds ? "certified" : "NOT certified")
        << "\nlargest certified parameter error (sweep up to " << an.sweep_max << "): " << certified
        << "\n";
    }
    s << integral_text.str();
    res.text = s.str();
    return res;
  });
}

RTMANIP_REGISTER(experiment,
                 ExperimentEntry{
                     "table1", "run", "armature_arm",
                     "Table 1 of seed 001: joint errors under parameter error and payload",
                     [](const io::Scenario& sc, const Options& opt) {
                       return sc.root.has("table1") || opt.flag("table") ||
                              names_experiment(sc, "table1");
                     },
                     prepare_table1});
RTMANIP_REGISTER(experiment,
                 ExperimentEntry{"lyapunov_robustness", "analyze", "armature_arm",
                                 "Theorem 4.2 and condition 1: the certified parameter error",
                                 [](const io::Scenario&, const Options&) { return true; },
                                 prepare_analyze});

}  // namespace armature_arm_experiments

}  // namespace rtmanip::cli
