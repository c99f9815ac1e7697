// Identification of a serial arm's base parameters from a recorded run
// (include/rtmanip/solvers/identification.hpp).
#include "rtmanip/solvers/identification.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/QR>
#include <Eigen/SVD>

namespace rtmanip::solvers {

namespace {

/// The second-order Butterworth low-pass, bilinear with the cutoff prewarped, in the
/// transposed direct form II.
struct Biquad {
  double b0, b1, b2, a1, a2;
  Biquad(double sample_time, double cutoff_hz) {
    const double k = std::tan(std::numbers::pi * cutoff_hz * sample_time);
    const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
    b0 = k * k * norm;
    b1 = 2.0 * b0;
    b2 = b0;
    a1 = 2.0 * (k * k - 1.0) * norm;
    a2 = (1.0 - std::numbers::sqrt2 * k + k * k) * norm;
  }
  /// x filtered in place, from the steady state of its first value.
  void run(Eigen::Ref<Eigen::VectorXd> x) const {
    const double x0 = x(0);
    double z2 = (b2 - a2) * x0;
    double z1 = (b1 - a1) * x0 + z2;
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      const double in = x(k);
      const double out = b0 * in + z1;
      z1 = b1 * in - a1 * out + z2;
      z2 = b2 * in - a2 * out;
      x(k) = out;
    }
  }
};

std::string joint_text(int j) { return "joint " + std::to_string(j + 1); }

}  // namespace

Eigen::MatrixXd zero_phase_lowpass(const Eigen::MatrixXd& x, double sample_time, double cutoff_hz) {
  const Eigen::Index n = x.rows();
  if (n < 2 || !(cutoff_hz > 0.0)) return x;
  if (!(cutoff_hz < 0.5 / sample_time))
    throw IdentificationError("the low-pass cutoff " + std::to_string(cutoff_hz) +
                              " Hz is not below the Nyquist frequency " +
                              std::to_string(0.5 / sample_time) + " Hz");
  const Biquad f(sample_time, cutoff_hz);
  const auto pad = static_cast<Eigen::Index>(
      std::min<double>(static_cast<double>(n - 1), std::ceil(3.0 / (sample_time * cutoff_hz))));
  Eigen::MatrixXd out(n, x.cols());
  Eigen::VectorXd e(n + 2 * pad);
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const auto col = x.col(c);
    for (Eigen::Index k = 0; k < pad; ++k) {
      e(k) = 2.0 * col(0) - col(pad - k);
      e(n + pad + k) = 2.0 * col(n - 1) - col(n - 2 - k);
    }
    e.segment(pad, n) = col;
    f.run(e);
    e.reverseInPlace();
    f.run(e);
    e.reverseInPlace();
    out.col(c) = e.segment(pad, n);
  }
  return out;
}

Eigen::MatrixXd central_difference(const Eigen::MatrixXd& x, double h, int order) {
  const Eigen::Index n = x.rows();
  if (n < order + 2)
    throw IdentificationError("a derivative of order " + std::to_string(order) + " needs " +
                              std::to_string(order + 2) + " samples; the record has " +
                              std::to_string(n));
  Eigen::MatrixXd d(n, x.cols());
  if (order == 1) {
    d.row(0) = (-3.0 * x.row(0) + 4.0 * x.row(1) - x.row(2)) / (2.0 * h);
    d.middleRows(1, n - 2) = (x.bottomRows(n - 2) - x.topRows(n - 2)) / (2.0 * h);
    d.row(n - 1) = (3.0 * x.row(n - 1) - 4.0 * x.row(n - 2) + x.row(n - 3)) / (2.0 * h);
  } else {
    const double h2 = h * h;
    d.row(0) = (2.0 * x.row(0) - 5.0 * x.row(1) + 4.0 * x.row(2) - x.row(3)) / h2;
    d.middleRows(1, n - 2) =
        (x.bottomRows(n - 2) - 2.0 * x.middleRows(1, n - 2) + x.topRows(n - 2)) / h2;
    d.row(n - 1) =
        (2.0 * x.row(n - 1) - 5.0 * x.row(n - 2) + 4.0 * x.row(n - 3) - x.row(n - 4)) / h2;
  }
  return d;
}

LeastSquaresFit least_squares(const Eigen::MatrixXd& W, const Eigen::VectorXd& y, int joints,
                              bool weighted, int correlation_lags) {
  const Eigen::Index m = W.rows(), b = W.cols();
  if (m <= b)
    throw IdentificationError("the record gives " + std::to_string(m) + " equations for " +
                              std::to_string(b) + " base parameters; more samples are needed");
  LeastSquaresFit fit;
  fit.rows = m;
  fit.correlation_time = Eigen::VectorXd::Ones(joints);
  // rows: (W theta = rhs)'s residual variance of row i is s^2 times variance(i % joints)
  // (step 7: the correlation time, 1 for a white residual).
  const auto solve = [&](const Eigen::MatrixXd& A, const Eigen::VectorXd& rhs,
                         const Eigen::VectorXd& variance) {
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    qr.setThreshold(1e-10);
    if (qr.rank() < b)
      throw IdentificationError("the record excites rank " + std::to_string(qr.rank()) +
                                " of the " + std::to_string(b) +
                                " base parameters; a longer or richer motion is needed");
    fit.estimate = qr.solve(rhs);
    const Eigen::MatrixXd R = qr.matrixR().topLeftCorner(b, b).triangularView<Eigen::Upper>();
    const Eigen::MatrixXd Rinv =
        R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(b, b));
    const Eigen::VectorXd rho = rhs - A * fit.estimate;
    double sum = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) sum += rho(i) * rho(i) * variance(i % joints);
    const double sigma2 = sum / static_cast<double>(m - b);
    const Eigen::VectorXd var_z = Rinv.rowwise().squaredNorm() * sigma2;
    fit.std_dev.resize(b);
    const Eigen::VectorXi perm = qr.colsPermutation().indices();
    for (Eigen::Index k = 0; k < b; ++k) fit.std_dev(perm(k)) = std::sqrt(var_z(k));
    const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(R).singularValues();
    fit.condition = s(0) / s(b - 1);
  };
  const auto joint_sigmas = [&](const Eigen::VectorXd& rho) {
    Eigen::VectorXd sig(joints);
    for (int j = 0; j < joints; ++j) {
      double sum = 0.0;
      long r = 0;
      for (Eigen::Index i = j; i < m; i += joints, ++r) sum += rho(i) * rho(i);
      sig(j) = std::sqrt(sum / static_cast<double>(std::max<long>(r - b, 1)));
    }
    return sig;
  };
  const Eigen::VectorXd white = Eigen::VectorXd::Ones(joints);
  solve(W, y, white);
  Eigen::VectorXd rho = y - W * fit.estimate;
  fit.joint_sigma = joint_sigmas(rho);
  // Step 7: each joint's integrated correlation time, 1 + 2 sum_k (1 - k / (L + 1)) r(k) / r(0)
  // over lags k = 1..L (Bartlett's window: the spectral density at 0, >= 0), floored at
  // 1 / (L + 1).
  const long samples = m / joints;
  const long lags = std::min<long>(correlation_lags, samples - 1);
  if (lags > 0) {
    Eigen::VectorXd x(samples);
    for (int j = 0; j < joints; ++j) {
      for (long k = 0; k < samples; ++k) x(k) = rho(k * joints + j);
      const double r0 = x.squaredNorm();
      if (!(r0 > 0.0)) continue;
      double sum = 0.0;
      for (long lag = 1; lag <= lags; ++lag) {
        const double r = x.head(samples - lag).dot(x.tail(samples - lag));
        sum += (1.0 - static_cast<double>(lag) / static_cast<double>(lags + 1)) * r;
      }
      fit.correlation_time(j) = std::max(1.0 + 2.0 * sum / r0, 1.0 / static_cast<double>(lags + 1));
    }
  }
  bool reweighted = false;
  if (weighted) {
    // Not reweighted where a joint's residual is zero to round-off: the fit is exact there.
    bool exact = false;
    for (int j = 0; j < joints; ++j) {
      double scale = 0.0;
      for (Eigen::Index i = j; i < m; i += joints) scale = std::max(scale, std::abs(y(i)));
      if (fit.joint_sigma(j) <= 1e-12 * std::max(scale, 1e-300)) exact = true;
    }
    if (!exact) {
      // Each joint's rows weighted by its effective deviation sigma_j sqrt(tau_j).
      Eigen::MatrixXd Ww = W;
      Eigen::VectorXd yw = y;
      for (Eigen::Index i = 0; i < m; ++i) {
        const int j = static_cast<int>(i % joints);
        const double w = 1.0 / (fit.joint_sigma(j) * std::sqrt(fit.correlation_time(j)));
        Ww.row(i) *= w;
        yw(i) *= w;
      }
      solve(Ww, yw, fit.correlation_time);
      rho = y - W * fit.estimate;
      reweighted = true;
    }
  }
  if (!reweighted && lags > 0) solve(W, y, fit.correlation_time);  // the same estimate
  fit.residual_rms = std::sqrt(rho.squaredNorm() / static_cast<double>(m));
  return fit;
}

namespace {

/// A record through steps 0 to 4: the base regressor W stacked at the samples kept, with
/// the torques y it is to explain.
struct StackedRecord {
  Eigen::MatrixXd W;
  Eigen::VectorXd y;
  double sample_time = 0.0;
  long margin = 0, decimation = 1, samples_used = 0;
};

template <int N>
StackedRecord stack_record(const SerialArmModel<N, double>& model, const BaseParameterSet& base,
                           const JointRecord& rec, const IdentificationOptions& o) {
  const Eigen::Index n = rec.t.size();
  const auto check_shape = [&](const Eigen::MatrixXd& x, const char* what, bool optional) {
    if (optional && x.size() == 0) return;
    if (x.rows() != n || x.cols() != N)
      throw IdentificationError(std::string(what) + " has " + std::to_string(x.rows()) + " x " +
                                std::to_string(x.cols()) + " values; " + std::to_string(n) +
                                " samples x " + std::to_string(N) + " joints expected");
    for (Eigen::Index k = 0; k < n; ++k)
      for (int j = 0; j < N; ++j)
        if (!std::isfinite(x(k, j)))
          throw IdentificationError(std::string(what) + " of " + joint_text(j) + " is not finite",
                                    static_cast<long>(k));
  };
  check_shape(rec.q, "q", false);
  check_shape(rec.tau, "tau", false);
  check_shape(rec.qd, "q'", true);
  check_shape(rec.qdd, "q''", true);
  if (n < 4)
    throw IdentificationError("the record has " + std::to_string(n) +
                              " samples; identification needs many more");
  for (Eigen::Index k = 0; k < n; ++k)
    if (!std::isfinite(rec.t(k)) || (k > 0 && !(rec.t(k) > rec.t(k - 1))))
      throw IdentificationError("the time is not strictly increasing", static_cast<long>(k));
  const double h = (rec.t(n - 1) - rec.t(0)) / static_cast<double>(n - 1);
  for (Eigen::Index k = 1; k < n; ++k)
    if (std::abs(rec.t(k) - rec.t(k - 1) - h) > 1e-3 * h)
      throw IdentificationError("the time is not uniform: step " +
                                    std::to_string(rec.t(k) - rec.t(k - 1)) + " s against " +
                                    std::to_string(h) + " s on average",
                                static_cast<long>(k));

  const auto filtered = [&](const Eigen::MatrixXd& x) {
    return zero_phase_lowpass(x, h, o.cutoff_hz);
  };
  const Eigen::MatrixXd q = filtered(rec.q);
  Eigen::MatrixXd held = rec.tau;
  if (o.torque_held)
    held.bottomRows(n - 1) = 0.5 * (rec.tau.topRows(n - 1) + rec.tau.bottomRows(n - 1));
  const Eigen::MatrixXd tau = filtered(held);
  const Eigen::MatrixXd qd = rec.qd.size() ? filtered(rec.qd) : central_difference(q, h, 1);
  const Eigen::MatrixXd qdd = rec.qdd.size()  ? filtered(rec.qdd)
                              : rec.qd.size() ? central_difference(qd, h, 1)
                                              : central_difference(q, h, 2);
  StackedRecord st;
  st.sample_time = h;
  st.margin =
      o.margin >= 0
          ? o.margin
          : (o.cutoff_hz > 0.0 ? static_cast<long>(std::ceil(0.5 / (h * o.cutoff_hz))) : 1L);
  const long first = st.margin, last = static_cast<long>(n) - st.margin;  // [first, last)
  st.decimation = o.decimation > 0    ? o.decimation
                  : o.cutoff_hz > 0.0 ? std::max(1L, std::lround(0.6 / (h * o.cutoff_hz)))
                                      : 1L;
  st.samples_used = last > first ? (last - first - 1) / st.decimation + 1 : 0;
  const auto b = static_cast<Eigen::Index>(base.rank);
  if (st.samples_used * N <= b)
    throw IdentificationError("the record keeps " + std::to_string(st.samples_used) +
                              " samples after dropping " + std::to_string(st.margin) +
                              " at each end and keeping every " + std::to_string(st.decimation) +
                              ": " + std::to_string(st.samples_used * N) + " equations for " +
                              std::to_string(b) + " base parameters; more samples are needed");
  st.W.resize(st.samples_used * N, b);
  st.y.resize(st.samples_used * N);
  SerialArmData<N, double> data;
  for (long k = first, i = 0; k < last; k += st.decimation, ++i) {
    const Eigen::Index row = i * N;
    const Matrix<double, N, kRegressorColumns<N>> Y = joint_torque_regressor(
        model, data, Vector<double, N>(q.row(k).transpose()),
        Vector<double, N>(qd.row(k).transpose()), Vector<double, N>(qdd.row(k).transpose()));
    for (Eigen::Index c = 0; c < b; ++c)
      st.W.block<N, 1>(row, c) = Y.col(base.columns[static_cast<std::size_t>(c)]);
    st.y.segment<N>(row) = tau.row(k).transpose();
  }
  return st;
}

}  // namespace

template <int N>
Identification identify(const SerialArmModel<N, double>& model, const JointRecord& rec,
                        const IdentificationOptions& o) {
  Identification id;
  id.base = base_parameters(model, o.base);
  const std::vector<std::string> all = standard_parameter_names(N);
  for (int c : id.base.columns) id.names.push_back(all[static_cast<std::size_t>(c)]);
  id.model_value = id.base.map * standard_parameters(model);
  const StackedRecord st = stack_record(model, id.base, rec, o);
  id.sample_time = st.sample_time;
  id.samples_used = st.samples_used;
  id.decimation = st.decimation;
  const long lags = o.correlation_lags >= 0 ? o.correlation_lags : o.cutoff_hz > 0.0 ? 3L : 0L;
  id.fit = least_squares(st.W, st.y, N, o.weighted, static_cast<int>(lags));
  return id;
}

template <int N>
PredictionError prediction_error(const SerialArmModel<N, double>& model,
                                 const BaseParameterSet& base, const Eigen::VectorXd& theta,
                                 const JointRecord& rec, const IdentificationOptions& o) {
  if (theta.size() != static_cast<Eigen::Index>(base.rank))
    throw IdentificationError("theta has " + std::to_string(theta.size()) + " values; " +
                              std::to_string(base.rank) + " base parameters expected");
  const StackedRecord st = stack_record(model, base, rec, o);
  const Eigen::VectorXd rho = st.y - st.W * theta;
  PredictionError e;
  e.samples_used = st.samples_used;
  e.rms = Eigen::VectorXd::Zero(N);
  for (Eigen::Index i = 0; i < rho.size(); ++i) e.rms(i % N) += rho(i) * rho(i);
  e.rms = (e.rms / static_cast<double>(st.samples_used)).cwiseSqrt();
  return e;
}

#define RTMANIP_IDENTIFY(N)                                                                     \
  template Identification identify<N>(const SerialArmModel<N, double>&, const JointRecord&,     \
                                      const IdentificationOptions&);                            \
  template PredictionError prediction_error<N>(const SerialArmModel<N, double>&,                \
                                               const BaseParameterSet&, const Eigen::VectorXd&, \
                                               const JointRecord&, const IdentificationOptions&);
RTMANIP_IDENTIFY(1)
RTMANIP_IDENTIFY(2)
RTMANIP_IDENTIFY(3)
RTMANIP_IDENTIFY(4)
RTMANIP_IDENTIFY(5)
RTMANIP_IDENTIFY(6)
RTMANIP_IDENTIFY(7)
RTMANIP_IDENTIFY(8)
#undef RTMANIP_IDENTIFY

}  // namespace rtmanip::solvers
