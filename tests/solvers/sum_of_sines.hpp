#pragma once
// A recorded run for the identification tests: a sum of five harmonics of 0.1 Hz per joint
// about the middle of its limits (random coefficients of a fixed seed), with its exact
// derivatives, and the torques rnea + joint friction of the arm.
#include <cmath>
#include <numbers>
#include <random>

#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/solvers/identification.hpp"

namespace rtmanip::test {

/// The record of n samples h apart along a trajectory: `at(t, q, qd, qdd)` fills the
/// positions and their exact derivatives at t; the torques are rnea + joint friction.
template <int N, class Trajectory>
solvers::JointRecord record_along(const SerialArmModel<N>& model, int n, double h,
                                  Trajectory&& at) {
  solvers::JointRecord r;
  r.t.resize(n);
  r.q.resize(n, N);
  r.qd.resize(n, N);
  r.qdd.resize(n, N);
  r.tau.resize(n, N);
  SerialArmData<N> data;
  Vector<double, N> q, qd, qdd;
  for (int k = 0; k < n; ++k) {
    const double t = h * k;
    at(t, q, qd, qdd);
    r.t(k) = t;
    r.q.row(k) = q.transpose();
    r.qd.row(k) = qd.transpose();
    r.qdd.row(k) = qdd.transpose();
    r.tau.row(k) = (rnea(model, data, q, qd, qdd) + joint_friction(model, qd)).transpose();
  }
  return r;
}

template <int N>
solvers::JointRecord sum_of_sines(const SerialArmModel<N>& model, double duration_s, double h,
                                  double amplitude) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double wf = 2.0 * std::numbers::pi * 0.1;
  Eigen::MatrixXd a(N, 5), b(N, 5);
  Vector<double, N> q0;
  for (int j = 0; j < N; ++j) {
    const double lo = std::isfinite(model.position_lower()(j)) ? model.position_lower()(j) : -1;
    const double hi = std::isfinite(model.position_upper()(j)) ? model.position_upper()(j) : 1;
    q0(j) = 0.5 * (lo + hi);
    for (int l = 0; l < 5; ++l) {
      a(j, l) = amplitude * u(gen) / (l + 1);
      b(j, l) = amplitude * u(gen) / (l + 1);
    }
  }
  const int n = static_cast<int>(std::lround(duration_s / h)) + 1;
  return record_along(
      model, n, h,
      [&](double t, Vector<double, N>& q, Vector<double, N>& qd, Vector<double, N>& qdd) {
        q = q0;
        qd.setZero();
        qdd.setZero();
        for (int j = 0; j < N; ++j)
          for (int l = 0; l < 5; ++l) {
            const double w = wf * (l + 1), s = std::sin(w * t), c = std::cos(w * t);
            q(j) += a(j, l) * s + b(j, l) * c;
            qd(j) += w * (a(j, l) * c - b(j, l) * s);
            qdd(j) -= w * w * (a(j, l) * s + b(j, l) * c);
          }
      });
}

/// Gaussian noise of standard deviation `sd` (N m) added to every torque, from `seed`.
inline void add_torque_noise(solvers::JointRecord& r, double sd, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (Eigen::Index k = 0; k < r.tau.rows(); ++k)
    for (Eigen::Index j = 0; j < r.tau.cols(); ++j) r.tau(k, j) += sd * noise(gen);
}

}  // namespace rtmanip::test
