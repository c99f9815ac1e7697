// Analytical derivatives of the serial arm (models/serial_arm_derivatives.hpp): against
// exact forward-mode Dual<double> passes of rnea() and aba(), against central differences,
// a one-joint arm against its closed form, the plant's linearization with friction against
// central differences and at rest against rest_linearization(), and float against double.
// Arms: the UR5 and Panda of config/serial_arm/, the five-joint arm with prismatic joints
// about odd axes, armature and friction (arms.hpp), and a one-joint arm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "arms.hpp"
#include "rtmanip/models/serial_arm_derivatives.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::test;
using D = Dual<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();

template <int N>
using Mat = SquareMatrix<double, N>;
template <int N>
using Vec = Vector<double, N>;

template <class M>
double max_abs(const M& m) {
  return m.cwiseAbs().maxCoeff();
}

/// The Jacobian of g: R^N -> R^N (a function of dual joint vectors) with respect to one
/// of three arguments (which = 0, 1, 2) at (a, b, c), column k by one forward-mode pass
/// seeded with e_k: exact to round-off.
template <int N, class G>
Mat<N> dual_partial(G&& g, int which, const Vec<N>& a, const Vec<N>& b, const Vec<N>& c) {
  Mat<N> J;
  for (int k = 0; k < N; ++k) {
    Vector<D, N> x[3];
    const Vec<N>* v[3] = {&a, &b, &c};
    for (int w = 0; w < 3; ++w)
      for (int i = 0; i < N; ++i) x[w](i) = D((*v[w])(i), w == which && i == k ? 1.0 : 0.0);
    const Vector<D, N> y = g(x[0], x[1], x[2]);
    for (int i = 0; i < N; ++i) J(i, k) = y(i).b;
  }
  return J;
}

/// The same by central differences with step h (each column from g(. + h e_k) - g(. - h e_k)).
template <int N, class G>
Mat<N> central_partial(G&& g, int which, const Vec<N>& a, const Vec<N>& b, const Vec<N>& c,
                       double h) {
  Mat<N> J;
  for (int k = 0; k < N; ++k) {
    Vec<N> p[3] = {a, b, c}, m[3] = {a, b, c};
    p[which](k) += h;
    m[which](k) -= h;
    J.col(k) = (g(p[0], p[1], p[2]) - g(m[0], m[1], m[2])) / (2 * h);
  }
  return J;
}

template <int N>
void check_against_dual_and_differences(const SerialArmModel<N>& model, const char* name) {
  SCOPED_TRACE(name);
  const SerialArmModel<N, D> dual = model.template cast<D>();
  SerialArmData<N, D> dd;
  SerialArmData<N> d;
  SerialArmDerivativeData<N> dv;
  Random<N> rnd;
  using VD = Vector<D, N>;
  const auto rnea_dual = [&](const VD& q, const VD& qd, const VD& qdd) {
    return Vector<D, N>(rnea(dual, dd, q, qd, qdd));
  };
  const auto aba_dual = [&](const VD& q, const VD& qd, const VD& tau) {
    return Vector<D, N>(aba(dual, dd, q, qd, tau));
  };
  const auto rnea_plain = [&](const Vec<N>& q, const Vec<N>& qd, const Vec<N>& qdd) {
    return Vec<N>(rnea(model, d, q, qd, qdd));
  };
  const auto aba_plain = [&](const Vec<N>& q, const Vec<N>& qd, const Vec<N>& tau) {
    return Vec<N>(aba(model, d, q, qd, tau));
  };
  double worst_rnea = 0.0, worst_aba = 0.0, worst_fd = 0.0;
  for (int s = 0; s < 10; ++s) {
    const Vec<N> q = rnd(3.0), qd = rnd(2.0), qdd = rnd(5.0), tau = rnd(20.0);
    // ---- RNEA
    rnea_derivatives(model, dv, q, qd, qdd);
    const Vec<N> tau_ref = rnea(model, d, q, qd, qdd);
    const double tscale = 1.0 + max_abs(tau_ref);
    EXPECT_LT(max_abs(Vec<N>(dv.tau - tau_ref)), 1e-12 * tscale);
    const Mat<N> dq_dual = dual_partial<N>(rnea_dual, 0, q, qd, qdd);
    const Mat<N> dv_dual = dual_partial<N>(rnea_dual, 1, q, qd, qdd);
    // Both sides are exact up to round-off: a few hundred operations on terms bounded by the
    // derivatives' scale give differences of at most 1e3 eps scale = 2.2e-13 scale.
    const double dscale = 1.0 + std::max(max_abs(dq_dual), max_abs(dv_dual));
    EXPECT_LT(max_abs(Mat<N>(dv.dtau_dq - dq_dual)), 1e3 * kEps * dscale);
    EXPECT_LT(max_abs(Mat<N>(dv.dtau_dv - dv_dual)), 1e3 * kEps * dscale);
    worst_rnea = std::max(worst_rnea, std::max(max_abs(Mat<N>(dv.dtau_dq - dq_dual)),
                                               max_abs(Mat<N>(dv.dtau_dv - dv_dual))) /
                                          dscale);
    // Central differences, h = 1e-5: truncation h^2/6 |tau'''| ~ 2e-11 scale (the third
    // derivatives are of the order of the terms: trigonometric in q, quadratic in qd), and
    // round-off eps |tau| / h ~ 2e-11 scale; bound 1e-8 scale.
    const double h = 1e-5;
    const Mat<N> dq_fd = central_partial<N>(rnea_plain, 0, q, qd, qdd, h);
    const Mat<N> dv_fd = central_partial<N>(rnea_plain, 1, q, qd, qdd, h);
    EXPECT_LT(max_abs(Mat<N>(dv.dtau_dq - dq_fd)), 1e-8 * dscale);
    EXPECT_LT(max_abs(Mat<N>(dv.dtau_dv - dv_fd)), 1e-8 * dscale);
    worst_fd = std::max(worst_fd, std::max(max_abs(Mat<N>(dv.dtau_dq - dq_fd)),
                                           max_abs(Mat<N>(dv.dtau_dv - dv_fd))) /
                                      dscale);

    // ---- ABA
    aba_derivatives(model, dv, q, qd, tau);
    const Vec<N> ddq_ref = aba(model, d, q, qd, tau);
    EXPECT_LT(max_abs(Vec<N>(dv.ddq - ddq_ref)), 1e-10 * (1.0 + max_abs(ddq_ref)));
    const Mat<N> M = crba(model, d, q);
    EXPECT_LT(max_abs(Mat<N>(dv.M - M)), 1e-12 * (1.0 + max_abs(M)));
    EXPECT_LT(max_abs(Mat<N>(dv.Minv * M - Mat<N>::Identity())), 1e-10);
    const Mat<N> aq_dual = dual_partial<N>(aba_dual, 0, q, qd, tau);
    const Mat<N> av_dual = dual_partial<N>(aba_dual, 1, q, qd, tau);
    const Mat<N> at_dual = dual_partial<N>(aba_dual, 2, q, qd, tau);
    // Exact up to round-off, amplified by the condition of M: cond(M) ~ 1e5 on the UR5 (wrist
    // inertias of 1e-4 kg m^2 against 1 kg m^2 at the shoulder) makes 1e5 x 1e3 eps ~ 2e-8
    // the worst case; measured 2e-11. Bound 1e-9 scale.
    const double ascale = 1.0 + std::max(max_abs(aq_dual), max_abs(av_dual));
    EXPECT_LT(max_abs(Mat<N>(dv.ddq_dq - aq_dual)), 1e-9 * ascale);
    EXPECT_LT(max_abs(Mat<N>(dv.ddq_dv - av_dual)), 1e-9 * ascale);
    EXPECT_LT(max_abs(Mat<N>(dv.Minv - at_dual)), 1e-9 * (1.0 + max_abs(at_dual)));
    worst_aba = std::max(worst_aba, std::max(max_abs(Mat<N>(dv.ddq_dq - aq_dual)),
                                             max_abs(Mat<N>(dv.ddq_dv - av_dual))) /
                                        ascale);
    // Central differences of aba (h = 1e-5, as above, times the condition of M).
    const Mat<N> aq_fd = central_partial<N>(aba_plain, 0, q, qd, tau, h);
    const Mat<N> av_fd = central_partial<N>(aba_plain, 1, q, qd, tau, h);
    EXPECT_LT(max_abs(Mat<N>(dv.ddq_dq - aq_fd)), 1e-6 * ascale);
    EXPECT_LT(max_abs(Mat<N>(dv.ddq_dv - av_fd)), 1e-6 * ascale);
  }
  std::printf(
      "%s: largest difference relative to the scale: RNEA vs dual %.2e, ABA vs dual "
      "%.2e, RNEA vs central %.2e\n",
      name, worst_rnea, worst_aba, worst_fd);
}

TEST(SerialArmDerivatives, Ur5AgainstDualPassesAndCentralDifferences) {
  check_against_dual_and_differences<6>(ur5_from_urdf(), "UR5");
}
TEST(SerialArmDerivatives, PandaAgainstDualPassesAndCentralDifferences) {
  check_against_dual_and_differences<7>(panda_from_urdf(), "Panda");
}
TEST(SerialArmDerivatives, MixedArmAgainstDualPassesAndCentralDifferences) {
  check_against_dual_and_differences<5>(mixed_arm(), "five joints, prismatic, odd axes");
}

/// A pendulum: one revolute joint about z, the link's centre of mass at (l, 0, 0), gravity
/// along -y. With J = I_zz + m l^2 + armature and the angle q from the x axis, V = m g l sin q:
///   tau = J qdd + m g l cos q (+ friction),  dtau/dq = -m g l sin q,  dtau/dqd = 0;
///   qdd = (tau - m g l cos q) / J,  dqdd/dq = m g l sin q / J,  dqdd/dqd = 0,  dqdd/dtau = 1/J.
TEST(SerialArmDerivatives, OneJointArmMatchesItsClosedForm) {
  const double m = 2.5, l = 0.4, izz = 0.03, arm = 0.01, g = 9.81;
  SerialArmSpec<1> s;
  s.joints[0].link = LinkInertia<double>{m, Eigen::Vector3d(l, 0, 0),
                                         Eigen::Vector3d(0.02, 0.025, izz).asDiagonal()};
  s.joints[0].armature = arm;
  s.gravity = Eigen::Vector3d(0, -g, 0);
  const SerialArmModel<1> model = checked(make_serial_arm_model(s));
  SerialArmDerivativeData<1> dv;
  const double J = izz + m * l * l + arm;
  for (const double q : {-2.0, -0.3, 0.0, 0.7, 2.9}) {
    const Vec<1> qv(q), qd(1.3), qdd(-0.8);
    rnea_derivatives(model, dv, qv, qd, qdd);
    // Round-off of a handful of operations on terms of order m g l = 9.8: 1e-13.
    EXPECT_NEAR(dv.tau(0), J * qdd(0) + m * g * l * std::cos(q), 1e-13);
    EXPECT_NEAR(dv.dtau_dq(0, 0), -m * g * l * std::sin(q), 1e-13);
    EXPECT_NEAR(dv.dtau_dv(0, 0), 0.0, 1e-13);
    const Vec<1> tau(3.0);
    aba_derivatives(model, dv, qv, qd, tau);
    EXPECT_NEAR(dv.ddq(0), (tau(0) - m * g * l * std::cos(q)) / J, 1e-12);
    EXPECT_NEAR(dv.ddq_dq(0, 0), m * g * l * std::sin(q) / J, 1e-12);
    EXPECT_NEAR(dv.ddq_dv(0, 0), 0.0, 1e-12);
    EXPECT_NEAR(dv.Minv(0, 0), 1.0 / J, 1e-14);
  }
}

/// The plant's linearization about any state, friction included (the five-joint arm has
/// viscous friction and Coulomb friction smoothed over 0.05 rad/s), against central
/// differences of derivative() (linearize, relative step 1e-6): its error is round-off,
/// eps |f| / h ~ 2e-10 |f|, plus truncation h^2/6 |f'''|, which the tanh makes
/// coulomb / width^3 / 6 h^2 ~ 3e-10; bound 1e-7 of the largest entry.
TEST(SerialArmDerivatives, PlantLinearizationWithFrictionMatchesCentralDifferences) {
  const SerialArmModel<5> model = mixed_arm();
  const SerialArmPlant<5> plant(model);
  Random<5> rnd;
  for (int s = 0; s < 10; ++s) {
    // |qd| of the order of the Coulomb width, where the tanh bends.
    const Vec<10> x = SerialArmPlant<5>::make_state(rnd(2.0), rnd(0.2));
    const Vec<5> u = rnd(10.0);
    const auto exact = plant.linearization(x, u);
    const auto fd = linearize(plant, 0.0, x, u);
    ASSERT_TRUE(exact.ok);
    const double scale = 1.0 + std::max(max_abs(fd.A), max_abs(fd.B));
    EXPECT_LT(max_abs(Matrix<double, 10, 10>(exact.A - fd.A)), 1e-7 * scale);
    EXPECT_LT(max_abs(Matrix<double, 10, 5>(exact.B - fd.B)), 1e-7 * scale);
    EXPECT_LT(max_abs(Vec<10>(exact.f0 - plant.derivative(0.0, x, u))),
              1e-12 * (1.0 + max_abs(exact.f0)));
  }
  // At rest under the holding torque it is rest_linearization (dual-number gravity passes):
  // both exact, round-off amplified by the condition of M.
  for (int s = 0; s < 5; ++s) {
    const Vec<5> q = rnd(2.0);
    const auto rest = plant.rest_linearization(q);
    const auto any = plant.linearization(SerialArmPlant<5>::make_state(q), plant.gravity(q));
    const double scale = 1.0 + std::max(max_abs(rest.A), max_abs(rest.B));
    EXPECT_LT(max_abs(Matrix<double, 10, 10>(any.A - rest.A)), 1e-11 * scale);
    EXPECT_LT(max_abs(Matrix<double, 10, 5>(any.B - rest.B)), 1e-11 * scale);
  }
}

TEST(SerialArmDerivatives, InverseDynamicsFrictionTermIsTheDiagonalSlope) {
  // d/dqd of RNEA + tau_f = dtau_dv + diag(joint_friction_slope): central differences
  // of joint_friction (h = 1e-6, the tanh's h^2 |f'''| / 6 ~ 3e-10, round-off 2e-10).
  const SerialArmModel<5> model = mixed_arm();
  Random<5> rnd;
  for (int s = 0; s < 5; ++s) {
    const Vec<5> qd = rnd(0.1);
    const Vec<5> df = joint_friction_slope(model, qd);
    for (int i = 0; i < 5; ++i) {
      Vec<5> p = qd, m = qd;
      p(i) += 1e-6;
      m(i) -= 1e-6;
      const Vec<5> col = (joint_friction(model, p) - joint_friction(model, m)) / 2e-6;
      for (int k = 0; k < 5; ++k) EXPECT_NEAR(col(k), k == i ? df(i) : 0.0, 1e-8);
    }
  }
}

TEST(SerialArmDerivatives, FloatCompilesAndAgreesWithDouble) {
  // float rounds at 6e-8; the derivatives sum a few hundred terms and ABA's solve is
  // amplified by the condition of M (up to 1e3 here): 1e-3 of the scale bounds it.
  const SerialArmModel<7> md = panda_from_urdf();
  const SerialArmModel<7, float> mf = md.cast<float>();
  SerialArmDerivativeData<7> dd;
  SerialArmDerivativeData<7, float> df;
  Random<7> rnd;
  for (int s = 0; s < 5; ++s) {
    const Vec<7> q = rnd(2.0), qd = rnd(1.0), qdd = rnd(3.0), tau = rnd(10.0);
    rnea_derivatives(md, dd, q, qd, qdd);
    rnea_derivatives(mf, df, q.cast<float>(), qd.cast<float>(), qdd.cast<float>());
    const double rs = 1.0 + std::max(max_abs(dd.dtau_dq), max_abs(dd.dtau_dv));
    EXPECT_LT(max_abs(Mat<7>(df.dtau_dq.cast<double>() - dd.dtau_dq)), 1e-4 * rs);
    EXPECT_LT(max_abs(Mat<7>(df.dtau_dv.cast<double>() - dd.dtau_dv)), 1e-4 * rs);
    aba_derivatives(md, dd, q, qd, tau);
    aba_derivatives(mf, df, q.cast<float>(), qd.cast<float>(), tau.cast<float>());
    const double as = 1.0 + std::max(max_abs(dd.ddq_dq), max_abs(dd.ddq_dv));
    EXPECT_LT(max_abs(Mat<7>(df.ddq_dq.cast<double>() - dd.ddq_dq)), 1e-3 * as);
    EXPECT_LT(max_abs(Mat<7>(df.ddq_dv.cast<double>() - dd.ddq_dv)), 1e-3 * as);
    EXPECT_LT(max_abs(Mat<7>(df.Minv.cast<double>() - dd.Minv)), 1e-3 * (1.0 + max_abs(dd.Minv)));
  }
}

TEST(SerialArmDerivatives, SingularMassMatrixGivesNaN) {
  // A joint that moves no mass and has no armature (make_serial_arm_model refuses it; the
  // model is built unchecked here): M is singular, every result NaN.
  SerialArmSpec<1> s;
  s.joints[0].link.mass = 0.0;
  s.joints[0].link.inertia.setZero();
  const SerialArmModel<1> model(s);
  SerialArmDerivativeData<1> dv;
  aba_derivatives(model, dv, Vec<1>(0.1), Vec<1>(0.2), Vec<1>(1.0));
  EXPECT_TRUE(std::isnan(dv.ddq(0)));
  EXPECT_TRUE(std::isnan(dv.Minv(0, 0)));
  EXPECT_TRUE(std::isnan(dv.ddq_dq(0, 0)));
}

}  // namespace
