// Physically consistent parameters behind a base estimate (physical_consistency.hpp).
#include "rtmanip/solvers/physical_consistency.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "rtmanip/solvers/solver_error.hpp"

namespace rtmanip::solvers {

namespace {

using Vector10 = Eigen::Matrix<double, 10, 1>;

/// The least eigenvalue of J, and whether it is >= -1e-12 of the largest magnitude.
double least_eigenvalue(const Eigen::Matrix4d& J) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(J, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

bool semi_definite(const Eigen::Matrix4d& J) {
  const Eigen::Vector4d l =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(J, Eigen::EigenvaluesOnly).eigenvalues();
  return l(0) >= -1e-12 * l.cwiseAbs().maxCoeff();
}

/// The positive definite part of J: its eigenvalues below 1e-9 of the largest (or `floor`
/// where none is positive) raised to that.
Eigen::Matrix4d positive_part(const Eigen::Matrix4d& J, double floor) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(J);
  const double top = es.eigenvalues()(3);
  const double least = top > 0.0 ? 1e-9 * top : floor;
  const Eigen::Vector4d l = es.eigenvalues().cwiseMax(least);
  return es.eigenvectors() * l.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace

Eigen::Matrix4d pseudo_inertia(const Vector10& p) {
  Eigen::Matrix3d I;
  I << p(4), p(5), p(7), p(5), p(6), p(8), p(7), p(8), p(9);
  Eigen::Matrix4d J;
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Eigen::Matrix3d::Identity() - I;
  J.topRightCorner<3, 1>() = p.segment<3>(1);
  J.bottomLeftCorner<1, 3>() = p.segment<3>(1).transpose();
  J(3, 3) = p(0);
  return J;
}

Vector10 link_parameters(const Eigen::Matrix4d& Jin) {
  const Eigen::Matrix4d J = 0.5 * (Jin + Jin.transpose());
  const Eigen::Matrix3d S = J.topLeftCorner<3, 3>();
  const Eigen::Matrix3d I = S.trace() * Eigen::Matrix3d::Identity() - S;
  Vector10 p;
  p << J(3, 3), J(0, 3), J(1, 3), J(2, 3), I(0, 0), I(0, 1), I(1, 1), I(0, 2), I(1, 2), I(2, 2);
  return p;
}

ConsistentParameters physically_consistent(const BaseParameterSet& base,
                                           const Eigen::VectorXd& prior,
                                           const Eigen::VectorXd& estimate,
                                           const Eigen::VectorXd& std_dev,
                                           const ConsistencyOptions& options) {
  const Eigen::MatrixXd& K = base.map;
  const Eigen::Index n = K.cols(), r = K.rows();
  if (n % 13 != 0 || prior.size() != n || estimate.size() != r || std_dev.size() != r)
    throw std::invalid_argument(
        "physically_consistent: the prior needs the 13 N standard parameters of the base "
        "set's map, the estimate and its standard deviations one per base parameter");
  if (!(options.prior_weight > 0.0) || options.max_iterations < 1)
    throw std::invalid_argument(
        "physically_consistent: prior_weight must be > 0 and max_iterations >= 1");
  const int N = static_cast<int>(n / 13);

  // The kinds' floors (header comment).
  double mass = 0.0, trace = 0.0;
  for (int j = 0; j < N; ++j) {
    mass += prior(10 * j);
    trace += prior(10 * j + 4) + prior(10 * j + 6) + prior(10 * j + 9);
  }
  const double m_r = std::max(mass / N, 1e-12);
  const double l_r =
      std::max(std::sqrt(std::max(trace, 0.0) / (2.0 * std::max(mass, 1e-12))), 1e-6);
  const double floor_of_kind[6] = {1e-2 * m_r,
                                   1e-2 * m_r * l_r,
                                   1e-2 * m_r * l_r * l_r,
                                   1e-2 * m_r * l_r * l_r,
                                   1e-2 * m_r * l_r * l_r,
                                   1e-2 * m_r * l_r * 9.81};
  const auto kind = [&](Eigen::Index i) {
    if (i >= 10 * N) return static_cast<int>(3 + (i - 10 * N) / N);  // armature, viscous, Coulomb
    const Eigen::Index c = i % 10;
    return c == 0 ? 0 : (c <= 3 ? 1 : 2);
  };
  Eigen::VectorXd largest = Eigen::VectorXd::Zero(6);
  for (Eigen::Index i = 0; i < n; ++i)
    largest(kind(i)) = std::max(largest(kind(i)), std::abs(prior(i)));
  Eigen::VectorXd s(n);
  for (Eigen::Index i = 0; i < n; ++i)
    s(i) = std::max({std::abs(prior(i)), 1e-2 * largest(kind(i)), floor_of_kind[kind(i)]});
  Eigen::VectorXd sigma(r);
  for (Eigen::Index k = 0; k < r; ++k)
    sigma(k) = std::max({std_dev(k), 1e-9 * std::abs(estimate(k)), 1e-15});

  ConsistentParameters out;
  const auto finish = [&](const Eigen::VectorXd& pi) {
    out.standard = pi;
    out.base = K * pi;
    const Eigen::VectorXd z = (out.base - estimate).cwiseQuotient(sigma);
    out.distance_sigma = z.norm();
    out.largest_move_sigma = z.cwiseAbs().maxCoeff();
    out.least_eigenvalue.resize(N);
    for (int j = 0; j < N; ++j)
      out.least_eigenvalue(j) = least_eigenvalue(pseudo_inertia(pi.segment<10>(10 * j)));
    return out;
  };

  // Step 1: the least change of the prior that meets the estimate.
  const Eigen::VectorXd s2 = s.cwiseAbs2();
  const Eigen::MatrixXd KS2 = K * s2.asDiagonal();
  const Eigen::MatrixXd KS2Kt = KS2 * K.transpose();
  const Eigen::VectorXd pi1 = prior + KS2.transpose() * KS2Kt.ldlt().solve(estimate - K * prior);
  bool consistent = true;
  for (int j = 0; j < N && consistent; ++j)
    consistent = semi_definite(pseudo_inertia(pi1.segment<10>(10 * j)));
  for (Eigen::Index i = 10 * N; i < n && consistent; ++i) consistent = pi1(i) >= -1e-12 * s(i);
  if (consistent) {
    out.moved = false;
    out.status = "consistent as estimated";
    return finish(pi1);
  }

  // Step 2: Newton's method on f + tau phi, phi = -sum log det J_j - sum log p_i (the
  // barrier of the pseudo-inertias and the joint parameters), tau / 10 per stage.
  const double mu = options.prior_weight;
  // T = [S Q_1 R^-T, S Q_2] from the QR of A^T = (W K S)^T = Q R, W = diag(1 / sigma):
  // W K T = [I 0], so the data curve f as the identity along y_1 and not at all along y_2
  // (K's null space, where only the prior and the barrier do). Their scales, twelve orders
  // apart on a noisy Panda estimate, then do not mix in Newton's system.
  const Eigen::MatrixXd At = (sigma.cwiseInverse().asDiagonal() * K * s.asDiagonal()).transpose();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(At);
  const Eigen::MatrixXd Q = qr.householderQ();
  // U = S^-1 T = [Q_1 R^-T, Q_2]. In y, f's Hessian is 2 diag(I, 0) + 2 mu U^T U, formed so
  // (T^T K^T W^2 K T computed would drown the small curvatures in its round-off).
  Eigen::MatrixXd U(n, n);
  U.leftCols(r) = qr.matrixQR()
                      .topLeftCorner(r, r)
                      .triangularView<Eigen::Upper>()
                      .solve(Q.leftCols(r).transpose())
                      .transpose();
  U.rightCols(n - r) = Q.rightCols(n - r);
  const Eigen::MatrixXd T = s.asDiagonal() * U;
  Eigen::MatrixXd hess_fy = 2.0 * mu * (U.transpose() * U);
  hess_fy.diagonal().head(r).array() += 2.0;
  const auto f_of = [&](const Eigen::VectorXd& x) {
    return (K * x - estimate).cwiseQuotient(sigma).squaredNorm() +
           mu * (x - prior).cwiseQuotient(s).squaredNorm();
  };
  std::array<Eigen::Matrix4d, 10> dJ;  // dJ / dpi_a: J is linear in a link's parameters
  for (int a = 0; a < 10; ++a) dJ[static_cast<std::size_t>(a)] = pseudo_inertia(Vector10::Unit(a));
  // The barrier at x (false where x is outside: a J not positive definite, a p <= 0), and
  // with `derivatives` its gradient and Hessian.
  const auto barrier = [&](const Eigen::VectorXd& x, double& phi, Eigen::VectorXd* g,
                           Eigen::MatrixXd* H) {
    phi = 0.0;
    if (g) g->setZero(n);
    if (H) H->setZero(n, n);
    for (int j = 0; j < N; ++j) {
      const Eigen::LLT<Eigen::Matrix4d> llt(pseudo_inertia(x.segment<10>(10 * j)));
      if (llt.info() != Eigen::Success) return false;
      const Eigen::Matrix4d L = llt.matrixL();
      if (!(L.diagonal().minCoeff() > 0.0)) return false;
      phi -= 2.0 * L.diagonal().array().log().sum();
      if (!g) continue;
      std::array<Eigen::Matrix4d, 10> B;
      for (int a = 0; a < 10; ++a)
        B[static_cast<std::size_t>(a)] = llt.solve(dJ[static_cast<std::size_t>(a)]);
      for (int a = 0; a < 10; ++a) {
        (*g)(10 * j + a) = -B[static_cast<std::size_t>(a)].trace();
        for (int b = 0; b <= a; ++b)
          (*H)(10 * j + a, 10 * j + b) = (*H)(10 * j + b, 10 * j + a) =
              (B[static_cast<std::size_t>(a)].array() *
               B[static_cast<std::size_t>(b)].transpose().array())
                  .sum();
      }
    }
    for (Eigen::Index i = 10 * N; i < n; ++i) {
      if (!(x(i) > 0.0)) return false;
      phi -= std::log(x(i));
      if (!g) continue;
      (*g)(i) = -1.0 / x(i);
      (*H)(i, i) = 1.0 / (x(i) * x(i));
    }
    return true;
  };

  // A strictly feasible start: pi_1 with each J's positive part and the joint parameters at
  // least 1e-6 of their size.
  Eigen::VectorXd x = pi1;
  for (int j = 0; j < N; ++j)
    x.segment<10>(10 * j) =
        link_parameters(positive_part(pseudo_inertia(pi1.segment<10>(10 * j)), floor_of_kind[2]));
  for (Eigen::Index i = 10 * N; i < n; ++i) x(i) = std::max(pi1(i), 1e-6 * s(i));
  double phi = 0.0;
  if (!barrier(x, phi, nullptr, nullptr))
    throw SolverError("Newton (log-det barrier)", "physically consistent parameters",
                      "no strictly feasible start");
  const double m = 4.0 * N + 3.0 * N;  // the barrier's parameter: the gap is m tau
  double tau = std::max(f_of(x), 1.0) / m;
  const double gap = 1e-10;  // f's units: squared standard deviations
  int steps = 0;
  bool converged = false;
  Eigen::VectorXd gb(n);
  Eigen::MatrixXd Hb(n, n);
  while (steps < options.max_iterations) {
    // Centre for this tau.
    bool centred = false;
    while (steps < options.max_iterations) {
      ++steps;
      (void)barrier(x, phi, &gb, &Hb);
      // f + tau phi's gradient in y: 2 W (K x - beta) on y_1, the prior's and the barrier's.
      Eigen::VectorXd gy =
          2.0 * mu * (U.transpose() * (x - prior).cwiseQuotient(s)) + tau * (T.transpose() * gb);
      gy.head(r) += 2.0 * (K * x - estimate).cwiseQuotient(sigma);
      // The Newton system in the coordinates y of a step T y (T below), where the data's
      // curvature is the identity on y_1 and zero on y_2; then equilibrated (its diagonal
      // scaled to 1) and, where round-off still leaves it indefinite, regularised by
      // delta I (1e-14, up by 10).
      const Eigen::MatrixXd Hy = hess_fy + tau * (T.transpose() * Hb * T);
      const Eigen::VectorXd e = Hy.diagonal().cwiseSqrt().cwiseInverse();
      const Eigen::MatrixXd Hs = e.asDiagonal() * Hy * e.asDiagonal();
      Eigen::LLT<Eigen::MatrixXd> llt(Hs);
      for (double delta = 1e-14; llt.info() != Eigen::Success && delta <= 1e-4; delta *= 10.0)
        llt.compute(Hs + delta * Eigen::MatrixXd::Identity(n, n));
      if (llt.info() != Eigen::Success)
        throw SolverError("Newton (log-det barrier)", "physically consistent parameters",
                          "the Newton system is not positive definite");
      const Eigen::VectorXd dy = e.asDiagonal() * llt.solve(-(e.asDiagonal() * gy));
      const Eigen::VectorXd d = T * dy;
      const double decrement = -gy.dot(dy);  // lambda^2
      if (!std::isfinite(decrement))
        throw SolverError("Newton (log-det barrier)", "physically consistent parameters",
                          "the Newton step is not finite");
      if (decrement <= 1e-11) {
        centred = true;
        break;
      }
      // Backtracking (Armijo), staying inside.
      const double F = f_of(x) + tau * phi;
      double t = 1.0, phi_t = 0.0;
      bool accepted = false;
      Eigen::VectorXd xt;
      for (int k = 0; k < 60 && !accepted; ++k, t *= 0.5) {
        xt = x + t * d;
        accepted = barrier(xt, phi_t, nullptr, nullptr) &&
                   f_of(xt) + tau * phi_t <= F - 0.25 * t * decrement;
      }
      if (!accepted) {  // F's round-off: centred as far as it can tell
        centred = true;
        break;
      }
      x = xt;
    }
    if (centred && m * tau <= gap) {
      converged = true;
      break;
    }
    tau *= 0.1;
  }
  out.moved = true;
  out.iterations = steps;
  out.status = converged ? "converged" : "iteration limit";
  return finish(x);
}

}  // namespace rtmanip::solvers
