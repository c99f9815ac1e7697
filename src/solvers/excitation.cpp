// Excitation trajectories (include/rtmanip/solvers/excitation.hpp).
#include "rtmanip/solvers/excitation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "rtmanip/core/reference.hpp"
#include "rtmanip/io/format.hpp"
#include "rtmanip/models/serial_arm_regressor.hpp"
#include "rtmanip/solvers/optimize.hpp"

namespace rtmanip::solvers {

namespace {

/// The series as the fourier reference evaluates it (one implementation): coefficients
/// joints x harmonics into the shape's row-major spans.
template <int N>
struct Series {
  std::vector<double> a, b;
  ReferenceSignal<double, N> signal;
  Series(const Eigen::VectorXd& from, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
         double base_frequency_hz)
      : a(static_cast<std::size_t>(A.size())), b(static_cast<std::size_t>(B.size())) {
    const auto L = static_cast<int>(A.cols());
    for (int i = 0; i < N; ++i)
      for (int l = 0; l < L; ++l) {
        a[static_cast<std::size_t>(i * L + l)] = A(i, l);
        b[static_cast<std::size_t>(i * L + l)] = B(i, l);
      }
    ReferenceSpec<double, N> s;
    s.shape = ReferenceShape::fourier;
    s.from = from;
    s.to = from;
    s.base_frequency_hz = base_frequency_hz;
    s.harmonics = L;
    s.periods = 1;
    s.fourier_a = a;
    s.fourier_b = b;
    signal = ReferenceSignal<double, N>(s);
  }
  /// At instant k of n in one period (k = 0: just after the start).
  [[nodiscard]] ReferenceValue<double, N> at(int k, int n, double period) const {
    return signal.at(period * (static_cast<double>(k) + 0.5) / static_cast<double>(n));
  }
};

/// The free variables (a_il, b_il for l >= 2) to the full coefficients, the first
/// harmonic fixed by the rest conditions.
void coefficients(const std::vector<double>& x, int joints, int L, Eigen::MatrixXd& A,
                  Eigen::MatrixXd& B) {
  A.resize(joints, L);
  B.resize(joints, L);
  std::size_t k = 0;
  for (int i = 0; i < joints; ++i) {
    double sa = 0.0, sb = 0.0;
    for (int l = 1; l < L; ++l) {
      A(i, l) = x[k++];
      B(i, l) = x[k++];
      sa += A(i, l);
      sb += (l + 1) * B(i, l);
    }
    A(i, 0) = -sa;
    B(i, 0) = -sb;
  }
}

std::string joint_text(int i) { return "joint " + std::to_string(i + 1); }

}  // namespace

template <int N>
double excitation_condition(const SerialArmModel<N, double>& model, const BaseParameterSet& base,
                            const Eigen::VectorXd& from, const Eigen::MatrixXd& a,
                            const Eigen::MatrixXd& b, double base_frequency_hz, int samples) {
  const Series<N> series(from, a, b, base_frequency_hz);
  const auto r = static_cast<Eigen::Index>(base.rank);
  Eigen::MatrixXd W(static_cast<Eigen::Index>(samples) * N, r);
  SerialArmData<N, double> data;
  const double period = 1.0 / base_frequency_hz;
  for (int k = 0; k < samples; ++k) {
    const ReferenceValue<double, N> v = series.at(k, samples, period);
    const Matrix<double, N, kRegressorColumns<N>> Y =
        joint_torque_regressor(model, data, v.value, v.rate, v.acceleration);
    for (Eigen::Index c = 0; c < r; ++c)
      W.block<N, 1>(static_cast<Eigen::Index>(k) * N, c) =
          Y.col(base.columns[static_cast<std::size_t>(c)]);
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(W);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(r).triangularView<Eigen::Upper>();
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(R).singularValues();
  return s(r - 1) > 0.0 ? s(0) / s(r - 1) : std::numeric_limits<double>::infinity();
}

template <int N>
ExcitationDesign design_excitation(const SerialArmModel<N, double>& model,
                                   const Eigen::VectorXd& from, const ExcitationOptions& o) {
  const auto bad = [](const std::string& key, const std::string& why) {
    throw std::invalid_argument(key + ": " + why);
  };
  if (!(o.base_frequency_hz > 0.0) || !std::isfinite(o.base_frequency_hz))
    bad("base_frequency_hz", "must be > 0");
  if (o.harmonics < 2) bad("harmonics", "must be >= 2 (the first is fixed by the rest conditions)");
  if (o.samples < 1) bad("samples", "must be >= 1");
  if (o.limit_samples < 2 * o.harmonics) bad("limit_samples", "must be >= 2 harmonics");
  if (!(o.position_margin >= 0.0)) bad("position_margin", "must be >= 0");
  if (!(o.position_range > 0.0)) bad("position_range", "must be > 0");
  if (from.size() != N) bad("from", "needs one value per joint");
  const int L = o.harmonics;
  ExcitationDesign d;
  d.from = from;
  d.base_frequency_hz = o.base_frequency_hz;
  d.lower.resize(N);
  d.upper.resize(N);
  d.velocity_limit =
      o.velocity_limit.size() ? o.velocity_limit : Eigen::VectorXd(model.velocity_limit());
  d.acceleration_limit = o.acceleration_limit;
  if (d.velocity_limit.size() != N) bad("velocity_limit", "needs one value per joint");
  if (d.acceleration_limit.size() != N) bad("acceleration_limit", "needs one value per joint");
  for (int i = 0; i < N; ++i) {
    if (!(d.velocity_limit(i) > 0.0) || !std::isfinite(d.velocity_limit(i)))
      bad("velocity_limit", joint_text(i) + " needs a finite limit > 0");
    if (!(d.acceleration_limit(i) > 0.0) || !std::isfinite(d.acceleration_limit(i)))
      bad("acceleration_limit", joint_text(i) + " needs a finite limit > 0");
    const double lo = model.position_lower()(i), hi = model.position_upper()(i);
    d.lower(i) = std::isfinite(lo) ? lo + o.position_margin : from(i) - o.position_range;
    d.upper(i) = std::isfinite(hi) ? hi - o.position_margin : from(i) + o.position_range;
    if (!(from(i) > d.lower(i) && from(i) < d.upper(i)))
      bad("from", joint_text(i) + " at " + io::format_number(from(i)) + " is not inside [" +
                      io::format_number(d.lower(i)) + ", " + io::format_number(d.upper(i)) +
                      "] (its limits less the margin)");
  }
  const BaseParameterSet base = base_parameters(model, o.base);
  const double period = 1.0 / o.base_frequency_hz;
  const double wf = 2.0 * std::numbers::pi * o.base_frequency_hz;
  const double tighten = 1.0 - 0.5 * std::pow(std::numbers::pi * L / o.limit_samples, 2);

  // The extremes along the series at limit_samples instants.
  const auto extremes = [&](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                            ExcitationDesign& out) {
    const Series<N> series(from, A, B, o.base_frequency_hz);
    out.position_min = from;
    out.position_max = from;
    out.velocity_peak = Eigen::VectorXd::Zero(N);
    out.acceleration_peak = Eigen::VectorXd::Zero(N);
    for (int k = 0; k < o.limit_samples; ++k) {
      const ReferenceValue<double, N> v = series.at(k, o.limit_samples, period);
      for (int i = 0; i < N; ++i) {
        out.position_min(i) = std::min(out.position_min(i), v.value(i));
        out.position_max(i) = std::max(out.position_max(i), v.value(i));
        out.velocity_peak(i) = std::max(out.velocity_peak(i), std::abs(v.rate(i)));
        out.acceleration_peak(i) = std::max(out.acceleration_peak(i), std::abs(v.acceleration(i)));
      }
    }
  };
  // c <= 0 where every limit holds, each relative to its (tightened) allowance.
  const auto constraints = [&](const ExcitationDesign& e) {
    std::vector<double> c;
    c.reserve(4 * N);
    for (int i = 0; i < N; ++i) {
      const double up = tighten * (d.upper(i) - from(i)), down = tighten * (from(i) - d.lower(i));
      c.push_back((e.position_max(i) - from(i)) / up - 1.0);
      c.push_back((from(i) - e.position_min(i)) / down - 1.0);
      c.push_back(e.velocity_peak(i) / (tighten * d.velocity_limit(i)) - 1.0);
      c.push_back(e.acceleration_peak(i) / (tighten * d.acceleration_limit(i)) - 1.0);
    }
    return c;
  };

  // The box: a coefficient alone within the velocity and acceleration limits.
  const int n = 2 * N * (L - 1);
  OptimizeProblem p;
  p.lower.resize(static_cast<std::size_t>(n));
  p.upper.resize(static_cast<std::size_t>(n));
  for (int i = 0, k = 0; i < N; ++i)
    for (int l = 1; l < L; ++l)
      for (int ab = 0; ab < 2; ++ab, ++k) {
        const double m = std::min(d.velocity_limit(i), d.acceleration_limit(i) / (wf * (l + 1)));
        p.lower[static_cast<std::size_t>(k)] = -m;
        p.upper[static_cast<std::size_t>(k)] = m;
      }
  // The starts: random coefficients, each joint's scaled to 70 % of its tightest limit (its
  // excursion, rate and acceleration all scale with its coefficients): feasible, with room.
  // The local search runs from the best conditioned of them.
  std::mt19937 gen(o.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x0;
  d.initial_condition = std::numeric_limits<double>::infinity();
  for (int start = 0; start < o.starts; ++start) {
    std::vector<double> x(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k)
      x[static_cast<std::size_t>(k)] = p.upper[static_cast<std::size_t>(k)] * u(gen);
    Eigen::MatrixXd A, B;
    coefficients(x, N, L, A, B);
    ExcitationDesign e;
    extremes(A, B, e);
    const std::vector<double> c = constraints(e);
    for (int i = 0; i < N; ++i) {
      double ratio = 0.0;
      for (int m = 0; m < 4; ++m)
        ratio = std::max(ratio, 1.0 + c[static_cast<std::size_t>(4 * i + m)]);
      if (!(ratio > 0.0)) continue;
      const double scale = 0.7 / ratio;
      for (int k = 2 * i * (L - 1); k < 2 * (i + 1) * (L - 1); ++k)
        x[static_cast<std::size_t>(k)] *= scale;
    }
    coefficients(x, N, L, A, B);
    const double cond =
        excitation_condition<N>(model, base, from, A, B, o.base_frequency_hz, o.samples);
    if (cond < d.initial_condition) {
      d.initial_condition = cond;
      x0 = x;
    }
  }
  if (x0.empty())
    throw SolverError("NLopt", "excitation", "no random start excites the base parameters");
  p.x0 = x0;
  p.inequality_count = 4 * N;
  p.evaluate = [&](const std::vector<double>& x, bool) {
    Evaluation ev;
    Eigen::MatrixXd Ax, Bx;
    coefficients(x, N, L, Ax, Bx);
    ExcitationDesign e;
    extremes(Ax, Bx, e);
    ev.inequality = constraints(e);
    const double cond =
        excitation_condition<N>(model, base, from, Ax, Bx, o.base_frequency_hz, o.samples);
    ev.ok = std::isfinite(cond);
    ev.objective = ev.ok ? std::log10(cond) : 0.0;
    return ev;
  };
  OptimizeOptions opt;
  OptimizeStage stage;
  stage.algorithm = "LN_COBYLA";
  stage.max_evaluations = o.max_evaluations;
  stage.xtol_rel = 1e-6;
  stage.initial_step = 0.1;
  opt.stages.push_back(stage);
  opt.seed = o.seed;
  opt.what = "excitation";
  const OptimizeResult res = optimize(p, opt);
  if (!res.feasible)
    throw SolverError("NLopt", "excitation",
                      "no evaluated trajectory met the limits (violation " +
                          io::format_number(res.violation) + ")");
  coefficients(res.x, N, L, d.a, d.b);
  extremes(d.a, d.b, d);
  d.condition = std::pow(10.0, res.at.objective);
  d.evaluations = res.evaluations;
  d.status = res.stages.empty() ? std::string() : res.stages.back().status;
  return d;
}

#define RTMANIP_EXCITATION(N)                                                              \
  template ExcitationDesign design_excitation<N>(                                          \
      const SerialArmModel<N, double>&, const Eigen::VectorXd&, const ExcitationOptions&); \
  template double excitation_condition<N>(                                                 \
      const SerialArmModel<N, double>&, const BaseParameterSet&, const Eigen::VectorXd&,   \
      const Eigen::MatrixXd&, const Eigen::MatrixXd&, double, int);
RTMANIP_EXCITATION(1)
RTMANIP_EXCITATION(2)
RTMANIP_EXCITATION(3)
RTMANIP_EXCITATION(4)
RTMANIP_EXCITATION(5)
RTMANIP_EXCITATION(6)
RTMANIP_EXCITATION(7)
RTMANIP_EXCITATION(8)
#undef RTMANIP_EXCITATION

}  // namespace rtmanip::solvers
