#pragma once
// The seed 001 arm's scenario sections (model parameters, paper:, analysis:, table1:) and
// the report of every run on a voltage-driven arm: the joint errors in degrees (columns
// e1_deg..eN_deg and the Table 1 metrics max_error_deg, final_error_deg, error_at_T_deg
// with T the end of the reference trajectory) and the largest voltage.
#include <algorithm>
#include <string>

#include "entries/models/serial_arm_build.hpp"
#include "runner/reports.hpp"
#include "runner/units.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/models/serial_arm_drive.hpp"

namespace rtmanip::cli {

ArmatureArmParams<double> read_armature_arm_params(const io::Params& model);

/// The paper's Table 1 row of a scenario (paper: {max_error_deg, final_error_deg}).
struct ArmaturePaperRow {
  bool present = false;
  Vector<double, 3> max_error_deg = Vector<double, 3>::Zero();
  Vector<double, 3> final_error_deg = Vector<double, 3>::Zero();
};
ArmaturePaperRow read_armature_paper_row(const io::Scenario& sc);

/// analysis: {margin_a, margin_b, sweep_max, samples} for the Lyapunov analysis.
struct ArmatureAnalysis {
  double a = 0.5, b = 0.5, sweep_max = 0.2;
  long samples = 201;
};
ArmatureAnalysis read_armature_analysis(const io::Scenario& sc);

/// table1: {cases: [{name, parameter_error, payload_kg, paper_max_error_deg,
/// paper_final_error_deg}]}.
struct Table1Case {
  std::string name;
  double delta = 0.0, payload = 0.0;
  ArmaturePaperRow paper;
};
std::vector<Table1Case> read_table1_cases(const io::Params& table1);

/// What every run on a voltage-driven arm adds (the seed 001 arm of `armature_arm`, and a
/// `serial_arm` with `drives:`): the joint errors in degrees as Table 1 gives them, columns
/// e1_deg..eN_deg, metrics max_error_deg, final_error_deg, error_at_T_deg (T the end of the
/// reference trajectory) and max_voltage_v; on a serial_arm model, its build
/// (serial_arm_build.hpp).
template <int N>
struct DrivenArmReport {
  using P = DrivenSerialArm<N>;
  using Vec = Vector<double, N>;
  explicit DrivenArmReport(const RunSpec& spec)
      : build_(serial_arm_build(spec.model())),
        signal_(spec.reference.as_signal<N>()),
        t_traj_(spec.reference.shape == ReferenceShape::constant
                    ? 0.0
                    : spec.reference.at + spec.reference.duration) {}
  [[nodiscard]] std::vector<std::string> columns() const {
    std::vector<std::string> c;
    for (int j = 1; j <= N; ++j) c.push_back("e" + std::to_string(j) + "_deg");
    return c;
  }
  void sample(double t, const typename P::State& x, const typename P::Input& u, double* cols) {
    const Vec e = (signal_(t) - x.template segment<N>(0)) * kDegPerRad;
    for (int j = 0; j < N; ++j) cols[j] = e(j);
    max_error_ = max_error_.cwiseMax(e.cwiseAbs());
    max_voltage_ = std::max(max_voltage_, u.cwiseAbs().maxCoeff());
    if (t <= t_traj_ + 1e-9) error_at_T_ = e;
    final_error_ = e;
  }
  void finish(const ModelOutcome&, nlohmann::json& m, std::ostream& text) {
    m["max_error_deg"] = to_json(max_error_);
    m["final_error_deg"] = to_json(final_error_);
    m["error_at_T_deg"] = to_json(error_at_T_);
    m["max_voltage_v"] = max_voltage_;
    text << "  max |error| (deg): " << max_error_.transpose() << "\n"
         << "  final error (deg): " << final_error_.transpose() << "\n";
    if (build_ != nullptr) report_serial_arm_build(*build_, m, &text);
  }

 private:
  const SerialArmBuild* build_;
  ReferenceSignal<double, N> signal_;
  double t_traj_;
  Vec max_error_ = Vec::Zero();
  Vec final_error_ = Vec::Zero();
  Vec error_at_T_ = Vec::Zero();
  double max_voltage_ = 0.0;
};

}  // namespace rtmanip::cli
