#pragma once
// Identification of a serial arm's base parameters from a recorded run: the joint angles and
// torques sampled on a uniform grid, the velocities and accelerations estimated (or taken
// where recorded), the regressor stacked and reduced to the base set, and the base
// parameters estimated by (weighted) least squares with their standard deviations. Compiled
// in src/solvers/identification.cpp (it allocates: design time).
//
// The steps (Gautier and Poignet, "Extended Kalman filtering and weighted least squares
// dynamic identification of robot", Control Engineering Practice 9, 2001; Swevers et al.,
// IEEE T-RA 13(5), 1997):
//   0. A held torque. With torque_held the record's torque is a command held over each
//      sample (zero-order hold: a run's CSV), so the motion between samples k - 1 and k + 1,
//      whose rates the central differences at k average, is driven by the commands k - 1
//      and k: the torque at sample k is taken as their mean (k >= 1). Without it the record
//      is a measured torque, sampled with q. (A held command compared with central
//      differences as it is is half a sample late: on the Panda that reads as viscous
//      friction of 0.5 ms times dg/dq, 0.02 N m s on joint 2.)
//   1. Filter. With cutoff_hz > 0 every recorded signal (q, and q', q'', tau where given) is
//      low-passed by a second-order Butterworth filter (bilinear, prewarped to cutoff_hz) run
//      forward and then backward: zero phase, magnitude 1 / (1 + (tan(pi f h) / tan(pi fc h))^4)
//      of the sample time h and fc = cutoff_hz (-6 dB at the cutoff). Each end is extended by its odd reflection over 3 fs / cutoff_hz
//      samples and each pass starts in the steady state of its first value, so the ends
//      carry no step.
//      tau goes through the same filter as q ("parallel filtering"), so both see the same
//      attenuation. cutoff_hz = 0 filters nothing.
//   2. Differentiate. Where q' is not recorded it is the central difference of the filtered
//      q, q'_k = (q_k+1 - q_k-1) / 2h; where q'' is not, it is the central difference of the
//      filtered recorded q', or else q''_k = (q_k+1 - 2 q_k + q_k-1) / h^2 (errors, relative
//      to the derivative, (w h)^2 / 6 and (w h)^2 / 12 for a sinusoid of frequency w).
//   3. Drop `margin` samples at each end (by default fs / (2 cutoff_hz), and 1 without a
//      filter, where the central differences have no neighbour), and keep every
//      `decimation`-th sample of the rest (Gautier's decimation; by default
//      round(0.6 fs / cutoff_hz), and 1 without a filter). The low-pass turns white
//      measurement noise into noise correlated over many samples: at 10 Hz and 1 kHz its
//      autocorrelation is 0.94 at lag 10, 0.16 at 50, 0.038 at 60 (0.6 fs / fc) and within
//      +-0.05 beyond. The rows kept carry nearly independent noise, so that steps 5 and 6,
//      which take the rows as independent, hold; the regressor, slow against the filter, is
//      as well determined by them (its variance is that of all rows within the noise's
//      correlation).
//   4. Stack the base regressor Y_b (the base set of the model's regressor,
//      solvers/base_parameters.hpp) at the samples kept, rows sample by sample, and solve
//      Y_b pi_b = tau by least squares (Householder QR, with column pivoting to check the
//      rank first: fewer than the base set's rank excited is refused, naming both).
//   5. Weight. With weighted = true each joint's rows are divided by its residual's standard
//      deviation sigma_j, sigma_j^2 = |rho_j|^2 / (r_j - b) (r_j rows of joint j, b base
//      parameters), and the problem is solved again. When a joint's residual is zero to
//      round-off (noise-free data) the fit is exact and is not reweighted.
//   6. The covariance of the estimate is sigma^2 (W^T W)^-1 with sigma^2 = |rho|^2 / (m - b)
//      of the (weighted) rows W and residual rho, m rows; its diagonal's square roots are the
//      standard deviations (from the QR's R: no normal equations are formed).
//   7. What correlation is left. Each joint's residual rho_j (of the first, ordinary fit, at
//      the rows kept) gives its integrated correlation time
//      tau_j = 1 + 2 sum_k (1 - k / (L + 1)) r_j(k) / r_j(0), k = 1..L, r_j(k) its
//      autocorrelation at lag k (Bartlett's window: the residual's spectral density at zero
//      frequency over its variance, >= 0), floored at 1 / (L + 1); L = 3 rows with a filter,
//      0 without (tau = 1). The weights of step 5 become 1 / (sigma_j sqrt(tau_j)) and
//      step 6's sigma^2 is sum_i tau_j(i) rho_i^2 / (m - b): the covariance of a least
//      squares on rows whose noise is correlated over a time short against the regressor's
//      own variation. (Taken without decimation, over 4 fs / fc lags of every sample, the
//      same estimate reads low: the fit absorbs the noise at the regressor's own
//      frequencies, which a window that wide averages in, and on the Panda's excitation it
//      found 48 of the filtered noise's 60 on a 20 s record and 36 on 10 s.)
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rtmanip/solvers/base_parameters.hpp"

namespace rtmanip::solvers {

/// Refused identification input (the record, or what it excites). what() gives the reason;
/// `sample` is the 0-based sample the reason is at, or -1.
class IdentificationError : public std::invalid_argument {
 public:
  explicit IdentificationError(const std::string& reason, long sample = -1)
      : std::invalid_argument(reason), sample_(sample) {}
  [[nodiscard]] long sample() const noexcept { return sample_; }

 private:
  long sample_;
};

/// A recorded run: samples x joints. qd and qdd are empty where not recorded.
struct JointRecord {
  Eigen::VectorXd t;  ///< s, strictly increasing, uniform
  Eigen::MatrixXd q, qd, qdd, tau;
};

struct IdentificationOptions {
  double cutoff_hz = 10.0;    ///< the zero-phase low-pass (0: none)
  bool weighted = true;       ///< per-joint weighted least squares (else ordinary)
  bool torque_held = false;   ///< tau is a command held over each sample (step 0)
  int margin = -1;            ///< samples dropped at each end (-1: see step 3)
  int decimation = -1;        ///< every how many samples a row (-1: see step 3)
  int correlation_lags = -1;  ///< L of step 7, in rows (-1: 3 with a filter, 0 without)
  BaseParameterOptions base;
};

/// A (weighted) least-squares fit of W theta = y, rows joint by joint in each sample.
struct LeastSquaresFit {
  Eigen::VectorXd estimate;          ///< theta
  Eigen::VectorXd std_dev;           ///< of theta (step 6)
  Eigen::VectorXd joint_sigma;       ///< sigma_j of the unweighted residual, per joint
  Eigen::VectorXd correlation_time;  ///< tau_j of step 7, in rows (1: white)
  double residual_rms = 0.0;         ///< of the unweighted residual tau - W theta
  long rows = 0;
  /// The condition number of the (weighted) stacked regressor (its singular values' ratio).
  double condition = 0.0;
};

/// Solves W theta = y (steps 4 to 7), W's rows ordered sample by sample over `joints`
/// joints, the residual's correlation summed over `correlation_lags` lags (0: taken as
/// white). Throws IdentificationError when W's rank is below its column count.
[[nodiscard]] LeastSquaresFit least_squares(const Eigen::MatrixXd& W, const Eigen::VectorXd& y,
                                            int joints, bool weighted, int correlation_lags = 0);

/// Step 1: each column of x through the zero-phase low-pass.
[[nodiscard]] Eigen::MatrixXd zero_phase_lowpass(const Eigen::MatrixXd& x, double sample_time,
                                                 double cutoff_hz);

/// Step 2: the first (order 1) or second (order 2) central difference of each column; at the
/// two ends the one-sided second-order formulas.
[[nodiscard]] Eigen::MatrixXd central_difference(const Eigen::MatrixXd& x, double sample_time,
                                                 int order);

struct Identification {
  BaseParameterSet base;           ///< of the model's regressor
  std::vector<std::string> names;  ///< each base parameter's standard column's name
  Eigen::VectorXd model_value;     ///< K pi of the model given (its URDF's values)
  LeastSquaresFit fit;             ///< the base parameters identified
  double sample_time = 0.0;
  long samples_used = 0;  ///< the rows: samples kept after the margins and the decimation
  long decimation = 1;
};

/// The base parameters of `model`'s structure (its joints, placements, gravity, friction
/// smoothing; its own parameters only as model_value) identified from `record`. Throws
/// IdentificationError on a record it cannot use: a size that does not match the joints,
/// non-finite values, a time that is not strictly increasing or not uniform (to 1e-6 of the
/// step), too few samples, or a rank below the base set's. Instantiated for N = 1 to 8.
template <int N>
[[nodiscard]] Identification identify(const SerialArmModel<N, double>& model,
                                      const JointRecord& record,
                                      const IdentificationOptions& options = {});

struct PredictionError {
  Eigen::VectorXd rms;  ///< per joint, of tau - Y_b theta
  long samples_used = 0;
};

/// How well base parameters theta (of `base`, the base set of `model`'s regressor) predict
/// the torques of another record (a validation run): the record filtered, differentiated,
/// trimmed and decimated as identify() does (steps 0 to 3), and per joint the RMS of
/// tau - Y_b theta over the samples kept. Throws IdentificationError as identify() does, and for a theta
/// of another size.
template <int N>
[[nodiscard]] PredictionError prediction_error(const SerialArmModel<N, double>& model,
                                               const BaseParameterSet& base,
                                               const Eigen::VectorXd& theta,
                                               const JointRecord& record,
                                               const IdentificationOptions& options = {});

}  // namespace rtmanip::solvers
