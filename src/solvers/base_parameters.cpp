// The base parameters of a serial arm (include/rtmanip/solvers/base_parameters.hpp).
#include "rtmanip/solvers/base_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/QR>

namespace rtmanip::solvers {

BaseParameterSet base_parameters_of(const Eigen::MatrixXd& W, double tolerance) {
  BaseParameterSet out;
  const Eigen::Index P = W.cols();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W);
  qr.setThreshold(tolerance);
  out.rank = static_cast<int>(qr.rank());
  const Eigen::VectorXi perm = qr.colsPermutation().indices();
  for (int k = 0; k < out.rank; ++k) out.columns.push_back(perm(k));
  std::sort(out.columns.begin(), out.columns.end());
  const Eigen::VectorXd pivots = qr.matrixR().diagonal().cwiseAbs();
  out.pivot_ratio = out.rank > 0 ? pivots(0) / pivots(out.rank - 1) : 0.0;
  out.map = Eigen::MatrixXd::Zero(out.rank, P);
  if (out.rank == 0) return out;
  Eigen::MatrixXd Wb(W.rows(), out.rank);
  for (int k = 0; k < out.rank; ++k) Wb.col(k) = W.col(out.columns[static_cast<std::size_t>(k)]);
  const Eigen::HouseholderQR<Eigen::MatrixXd> base(Wb);
  std::vector<bool> kept(static_cast<std::size_t>(P), false);
  for (int k = 0; k < out.rank; ++k) {
    kept[static_cast<std::size_t>(out.columns[static_cast<std::size_t>(k)])] = true;
    out.map(k, out.columns[static_cast<std::size_t>(k)]) = 1.0;
  }
  const double scale = W.cwiseAbs().maxCoeff();
  for (Eigen::Index c = 0; c < P; ++c) {
    if (kept[static_cast<std::size_t>(c)]) continue;
    if (W.col(c).cwiseAbs().maxCoeff() <= 1e-14 * scale) continue;  // never excited: beta = 0
    out.map.col(c) = base.solve(W.col(c));
  }
  // beta's entries are lengths and their products (m, m^2: l1, l1^2 of the planar arm's
  // ZZ1 + m2 l1^2); one below 1e-10 is the round-off of a zero.
  out.map = out.map.unaryExpr([](double v) { return std::abs(v) < 1e-10 ? 0.0 : v; });
  return out;
}

template <int N>
BaseParameterSet base_parameters(const SerialArmModel<N, double>& model,
                                 const BaseParameterOptions& options) {
  constexpr int P = kRegressorColumns<N>;
  std::mt19937 gen(options.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::MatrixXd W(static_cast<Eigen::Index>(options.samples) * N, P);
  SerialArmData<N, double> data;
  for (int k = 0; k < options.samples; ++k) {
    Vector<double, N> q, qd, qdd;
    for (int i = 0; i < N; ++i) {
      const double lo = model.position_lower()(i), hi = model.position_upper()(i);
      const double a = std::isfinite(lo) ? lo : -std::numbers::pi;
      const double b = std::isfinite(hi) ? hi : std::numbers::pi;
      q(i) = 0.5 * (a + b) + 0.5 * (b - a) * unit(gen);
      qd(i) = options.velocity_range * unit(gen);
      qdd(i) = options.acceleration_range * unit(gen);
    }
    W.middleRows(static_cast<Eigen::Index>(k) * N, N) =
        joint_torque_regressor(model, data, q, qd, qdd);
  }
  return base_parameters_of(W, options.tolerance);
}

std::vector<std::string> standard_parameter_names(int joints) {
  std::vector<std::string> names;
  for (int j = 1; j <= joints; ++j)
    for (const char* p : kLinkParameterNames)
      names.push_back(std::string(p) + "_" + std::to_string(j));
  for (const char* p : {"armature", "viscous", "coulomb"})
    for (int j = 1; j <= joints; ++j) names.push_back(std::string(p) + "_" + std::to_string(j));
  return names;
}

#define RTMANIP_BASE_PARAMETERS(N)                                               \
  template BaseParameterSet base_parameters<N>(const SerialArmModel<N, double>&, \
                                               const BaseParameterOptions&);
RTMANIP_BASE_PARAMETERS(1)
RTMANIP_BASE_PARAMETERS(2)
RTMANIP_BASE_PARAMETERS(3)
RTMANIP_BASE_PARAMETERS(4)
RTMANIP_BASE_PARAMETERS(5)
RTMANIP_BASE_PARAMETERS(6)
RTMANIP_BASE_PARAMETERS(7)
RTMANIP_BASE_PARAMETERS(8)
#undef RTMANIP_BASE_PARAMETERS

}  // namespace rtmanip::solvers
