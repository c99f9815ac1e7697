// The assumed-mode model of the flexible link (seed 000, eqs. 7-13 and 27).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "alloc_counter.hpp"
#include "rtmanip/analysis/flexible_modes.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/linear_control.hpp"
#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/solvers/cvode.hpp"
#include "rtmanip/solvers/assumed_modes.hpp"

namespace {

using rtmanip::FlexibleLink;
using rtmanip::FlexibleLinkParams;
using rtmanip::Shortening;
using rtmanip::solvers::flexible_link_modal_data;
using rtmanip::solvers::paper_table1;
constexpr double kPi = std::numbers::pi;

template <int N>
FlexibleLink<N> make_link(const FlexibleLinkParams<double>& p) {
  return FlexibleLink<N>(p, flexible_link_modal_data<N>(p));
}

template <int N>
typename FlexibleLink<N>::State swing_start(double theta0) {
  typename FlexibleLink<N>::State x = FlexibleLink<N>::State::Zero();
  x(0) = theta0;
  return x;
}

TEST(FlexibleLinkModel, DerivativeDoesNotAllocate) {
  const auto link = make_link<2>(paper_table1(1, 1));
  FlexibleLink<2>::State x;
  x << 0.3, 0.01, -0.002, 0.5, 0.1, -0.3;
  const FlexibleLink<2>::Input u = FlexibleLink<2>::Input::Constant(0.7);
  FlexibleLink<2>::State dx;
  {
    rtmanip::test::AllocationCounter guard;
    for (int i = 0; i < 100; ++i) dx = link.derivative(0.0, x, u);
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_TRUE(dx.allFinite());
}

TEST(FlexibleLinkModel, FloatCompilesAndAgreesWithDouble) {
  const FlexibleLinkParams<double> p = paper_table1(1, 1);
  const auto d = flexible_link_modal_data<2>(p);
  const FlexibleLink<2, float> lf(rtmanip::cast_params<float>(p), d.cast<float>());
  const FlexibleLink<2, double> ld(p, d);
  FlexibleLink<2>::State x;
  x << 0.3, 0.01, -0.002, 0.5, 0.1, -0.3;
  const auto dxd = ld.derivative(0.0, x, FlexibleLink<2>::Input::Constant(0.7));
  const auto dxf =
      lf.derivative(0.0f, x.cast<float>(), FlexibleLink<2, float>::Input::Constant(0.7f));
  // float keeps ~7 digits; the mass matrix condition number (~1e3) leaves ~1e-3 relative.
  EXPECT_LT((dxf.cast<double>() - dxd).norm(), 2e-3 * dxd.norm());
}

TEST(FlexibleLinkModel, RestHangingIsAnEquilibriumAndTipIsAtTheLinkEnd) {
  const auto link = make_link<3>(paper_table1(1, 2));
  const auto x = FlexibleLink<3>::State::Zero().eval();
  const auto dx = link.derivative(0.0, x, FlexibleLink<3>::Input::Zero());
  EXPECT_LT(dx.norm(), 1e-14);
  const auto tip = link.tip_position(x);
  EXPECT_NEAR(tip(0), 0.0, 1e-15);
  EXPECT_NEAR(tip(1), -1.0, 1e-15);
  EXPECT_DOUBLE_EQ(link.energy(x), 0.0);
  // A rotated rigid configuration: the tip is at l (sin, -cos).
  auto xr = x;
  xr(0) = 0.7;
  EXPECT_NEAR(link.tip_position(xr)(0), std::sin(0.7), 1e-15);
  EXPECT_NEAR(link.tip_position(xr)(1), -std::cos(0.7), 1e-15);
}

// Free swing with no damping and no input: T + Pi is conserved.
template <int N>
double energy_drift_cvode(Shortening s, double theta0, double duration) {
  const auto link = make_link<N>(paper_table1(1, 1, s));
  const auto x0 = swing_start<N>(theta0);
  std::vector<double> times;
  for (int k = 0; k <= 1000; ++k) times.push_back(duration * k / 1000.0);
  rtmanip::solvers::CvodeOptions opt;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  opt.max_steps = 1000000;
  const auto xs =
      rtmanip::solvers::integrate_open_loop(link, x0, FlexibleLink<N>::Input::Zero(), times, opt);
  const double e0 = link.energy(x0);
  double drift = 0.0;
  for (const auto& x : xs) drift = std::max(drift, std::abs(link.energy(x) - e0));
  return drift / e0;
}

TEST(FlexibleLinkModel, EnergyConservedUnderCvode) {
  // The issue asks for 1e-8 relative under CVODE; with rtol 1e-12 the integration error is
  // far below it, so a wrong term in the equations (not consistent with T + Pi) shows.
  EXPECT_LT(energy_drift_cvode<1>(Shortening::paper, kPi / 6, 10.0), 1e-8);
  EXPECT_LT(energy_drift_cvode<2>(Shortening::none, kPi / 6, 10.0), 1e-8);
  EXPECT_LT(energy_drift_cvode<2>(Shortening::paper, kPi / 6, 10.0), 1e-8);
  EXPECT_LT(energy_drift_cvode<2>(Shortening::exact, kPi / 6, 10.0), 1e-8);
  EXPECT_LT(energy_drift_cvode<4>(Shortening::exact, kPi / 3, 5.0), 1e-8);
}

TEST(FlexibleLinkModel, EnergyConservedUnderRk4AtOneMillisecond) {
  // Classic RK4 at h = 1 ms over 10 s: the bound 1e-4 relative.
  const auto link = make_link<2>(paper_table1(1, 1, Shortening::paper));
  auto x = swing_start<2>(kPi / 6);
  const double e0 = link.energy(x);
  double drift = 0.0;
  for (int k = 0; k < 10000; ++k) {
    x = rtmanip::Rk4::step(link, 1e-3 * k, x, FlexibleLink<2>::Input::Zero(), 1e-3);
    drift = std::max(drift, std::abs(link.energy(x) - e0));
  }
  EXPECT_LT(drift / e0, 1e-4);
  // And the energy error shrinks when h is halved (it is the integrator's, not the model's).
  auto y = swing_start<2>(kPi / 6);
  double drift_half = 0.0;
  for (int k = 0; k < 20000; ++k) {
    y = rtmanip::Rk4::step(link, 5e-4 * k, y, FlexibleLink<2>::Input::Zero(), 5e-4);
    drift_half = std::max(drift_half, std::abs(link.energy(y) - e0));
  }
  EXPECT_LT(drift_half, drift);
}

TEST(FlexibleLinkModel, WorkOfTheHubTorqueEqualsTheEnergyChange) {
  // dE/dt = Q theta_dot: integrate Q theta_dot along the trajectory with a constant torque.
  const auto link = make_link<2>(paper_table1(1, 1, Shortening::exact));
  auto x = swing_start<2>(0.0);
  const FlexibleLink<2>::Input u = FlexibleLink<2>::Input::Constant(0.4);
  const double h = 1e-4;
  double work = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double w0 = x(3);
    x = rtmanip::Rk4::step(link, h * k, x, u, h);
    work += 0.5 * h * (w0 + x(3)) * u(0);  // trapezoid rule, O(h^2)
  }
  EXPECT_NEAR(link.energy(x), work, 1e-5 * std::abs(work));
}

TEST(FlexibleLinkModel, EquilibriumTorqueMatchesTheStaticBeamSolution) {
  // Without shortening the static elastic problem at theta* is linear beam bending under
  // the uniform load q = rho A g sin(theta*) and the tip load P = Me g sin(theta*), with the
  // closed-form deflection w = -q x^2 (6l^2 - 4lx + x^2)/(24 EI) - P x^2 (3l - x)/(6 EI):
  //   int w = -q l^5/(20 EI) - P l^4/(8 EI),  w(l) = -q l^4/(8 EI) - P l^3/(3 EI).
  // The hub torque is Q* = g [sin m_x + cos (rho A int w + Me w(l))]. The Ritz solution
  // with 4 modes agrees to 1e-4 relative (static loads converge fast). The sag is large:
  // this link bends by about 0.2 m at 45 deg, and Q* is 15 % below the rigid value.
  const FlexibleLinkParams<double> p = paper_table1(1, 1, Shortening::none);
  const auto link = make_link<4>(p);
  const double th = kPi / 4, l = p.length, ei = p.flexural_rigidity(), ra = p.mass_per_length();
  const double q = ra * p.g * std::sin(th), pt = p.end_mass * p.g * std::sin(th);
  const double int_w = -q * std::pow(l, 5) / (20 * ei) - pt * std::pow(l, 4) / (8 * ei);
  const double w_l = -q * std::pow(l, 4) / (8 * ei) - pt * l * l * l / (3 * ei);
  const double mx = ra * l * l / 2 + p.end_mass * l;
  const double torque = p.g * (std::sin(th) * mx + std::cos(th) * (ra * int_w + p.end_mass * w_l));
  const auto e = link.equilibrium_at_angle(th);
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_NEAR(e.torque, torque, 1e-4 * torque);
  FlexibleLink<4>::State xe = FlexibleLink<4>::State::Zero();
  xe.head<5>() = e.q;
  EXPECT_NEAR(link.tip_deflection(xe), w_l, 1e-4 * std::abs(w_l));
}

TEST(FlexibleLinkModel, EquilibriumAtAngleAndForTorqueAgree) {
  const auto link = make_link<2>(paper_table1(1, 1, Shortening::paper));
  const auto e = link.equilibrium_at_angle(kPi / 4);
  ASSERT_TRUE(e.ok) << e.error;
  FlexibleLink<2>::State xe = FlexibleLink<2>::State::Zero();
  xe.head<3>() = e.q;
  const auto dx = link.derivative(0.0, xe, FlexibleLink<2>::Input::Constant(e.torque));
  EXPECT_LT(dx.norm(), 1e-9);
  EXPECT_LT(e.q(1), 0.0);  // gravity bends the link back towards the hanging side
  const auto f = link.equilibrium_for_torque(e.torque);
  ASSERT_TRUE(f.ok) << f.error;
  EXPECT_NEAR(f.q(0), kPi / 4, 1e-10);
  EXPECT_NEAR(f.q(1), e.q(1), 1e-12);
  EXPECT_NEAR(f.q(2), e.q(2), 1e-12);
}

TEST(FlexibleLinkModel, AnalyticLinearizationMatchesCentralDifferences) {
  for (Shortening s : {Shortening::none, Shortening::paper, Shortening::exact}) {
    const auto link = make_link<2>(paper_table1(1, 1, s));
    const auto e = link.equilibrium_at_angle(kPi / 4);
    ASSERT_TRUE(e.ok);
    const auto lin = link.linearize_at(e.q, e.torque);
    ASSERT_TRUE(lin.ok) << lin.error;
    const auto num =
        rtmanip::linearize(link, 0.0, lin.x0, FlexibleLink<2>::Input::Constant(e.torque));
    ASSERT_TRUE(num.ok);
    // Central differences with a 1e-6 relative step: truncation ~1e-12 relative to the
    // stiffest entry (|A| ~ 1e5), rounding ~1e-10: tolerance 1e-7 of the matrix norm.
    EXPECT_LT((lin.A - num.A).norm(), 1e-7 * lin.A.norm()) << rtmanip::to_string(s);
    EXPECT_LT((lin.B - num.B).norm(), 1e-7 * lin.B.norm()) << rtmanip::to_string(s);
    // K is the Hessian of Pi: compare with central differences of the static forces.
    for (int j = 0; j < 3; ++j) {
      const double hj = 1e-6;
      auto qp = e.q, qm = e.q;
      qp(j) += hj;
      qm(j) -= hj;
      const Eigen::Vector3d col =
          (link.potential_gradient(qp) - link.potential_gradient(qm)) / (2 * hj);
      EXPECT_LT((col - lin.K.col(j)).norm(), 1e-6 * lin.K.norm()) << "column " << j;
    }
    EXPECT_LT((lin.K - lin.K.transpose()).norm(), 1e-12 * lin.K.norm());
  }
}

// Exact natural frequencies of the link with the hub free (inertia J_h, no gravity), from
// the beam equation with y(x) = x theta + w: y(0) = 0, EI y''(0) + J_h w^2 y'(0) = 0 (hub),
// and the tip conditions of eqs. (3)-(4). Written here independently of the implementation.
std::vector<double> exact_free_hub_lambdas(const FlexibleLinkParams<double>& p, int n) {
  const double ra = p.mass_per_length(), l = p.length;
  const double mu = p.end_mass / (ra * l), j = p.end_inertia / (ra * l * l * l);
  const double hj = p.hub_inertia / (ra * l * l * l);
  const auto det = [=](double lam) {
    const double s = std::sin(lam), c = std::cos(lam), sh = std::sinh(lam), ch = std::cosh(lam);
    const double l3 = lam * lam * lam;
    Eigen::Matrix4d m;
    m << 0, 1, 0, 1,                                                           //
        l3 * hj, -1, l3 * hj, 1,                                               //
        -s - l3 * j * c, -c + l3 * j * s, sh - l3 * j * ch, ch - l3 * j * sh,  //
        -c + lam * mu * s, s + lam * mu * c, ch + lam * mu * sh, sh + lam * mu * ch;
    return m.determinant() / (ch * ch);
  };
  std::vector<double> roots;
  const double h = kPi / 500;
  for (double a = 0.05; static_cast<int>(roots.size()) < n; a += h) {
    double lo = a, hi = a + h, flo = det(lo);
    if ((flo < 0) == (det(hi) < 0)) continue;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi), fm = det(mid);
      if ((fm < 0) == (flo < 0)) {
        lo = mid;
        flo = fm;
      } else {
        hi = mid;
      }
    }
    roots.push_back(0.5 * (lo + hi));
  }
  return roots;
}

template <int N>
Eigen::Vector2d free_hub_flexible_frequencies(const FlexibleLinkParams<double>& p) {
  const auto link = make_link<N>(p);
  const auto f = rtmanip::free_frequencies(link, FlexibleLink<N>::Coordinates::Zero().eval());
  EXPECT_TRUE(f.ok);
  EXPECT_NEAR(f.omega(0), 0.0, 1e-6);  // g = 0: the rigid-body mode
  if constexpr (N >= 2) {
    return Eigen::Vector2d(f.omega(1), f.omega(2));
  } else {
    return Eigen::Vector2d(f.omega(1), std::nan(""));
  }
}

TEST(FlexibleLinkModel, HubFreeFrequenciesConvergeWithModeCount) {
  FlexibleLinkParams<double> p = paper_table1(1, 1, Shortening::none);
  p.g = 0.0;
  const std::vector<double> lam = exact_free_hub_lambdas(p, 2);
  const double c = std::sqrt(p.flexural_rigidity() / p.mass_per_length()) / (p.length * p.length);
  const Eigen::Vector2d exact(lam[0] * lam[0] * c, lam[1] * lam[1] * c);
  const Eigen::Vector2d w1 = free_hub_flexible_frequencies<1>(p);
  const Eigen::Vector2d w2 = free_hub_flexible_frequencies<2>(p);
  const Eigen::Vector2d w3 = free_hub_flexible_frequencies<3>(p);
  const Eigen::Vector2d w4 = free_hub_flexible_frequencies<4>(p);
  const Eigen::Vector2d w6 = free_hub_flexible_frequencies<6>(p);
  const auto err = [&](const Eigen::Vector2d& w, int i) { return (w(i) - exact(i)) / exact(i); };
  // Rayleigh-Ritz: upper bounds that decrease with N.
  EXPECT_GT(err(w1, 0), err(w2, 0));
  EXPECT_GT(err(w2, 0), err(w3, 0));
  EXPECT_GT(err(w3, 0), err(w4, 0));
  EXPECT_GT(err(w4, 0), err(w6, 0));
  EXPECT_GT(err(w3, 1), err(w4, 1));
  EXPECT_GT(err(w4, 1), err(w6, 1));
  EXPECT_GT(err(w6, 0), -1e-9);
  EXPECT_GT(err(w6, 1), -1e-9);
  // The bound: below 0.1 % for the first two (flexible) modes at N = 4.
  EXPECT_LT(err(w4, 0), 1e-3) << "first flexible mode, N = 4";
  EXPECT_LT(err(w4, 1), 1e-3) << "second flexible mode, N = 4";
}

TEST(FlexibleLinkModel, ClampedFrequenciesWithoutGravityAreTheCantileverRoots) {
  // At theta = 0 without shortening, gravity does not enter the clamped elastic problem
  // and the comparison functions are its exact eigenfunctions: every N gives
  // omega_i = alpha_i^2 sqrt(EI / rho A) (to the quadrature's rounding, 1e-10).
  const FlexibleLinkParams<double> p = paper_table1(2, 3, Shortening::none);
  const auto link = make_link<4>(p);
  const auto f = rtmanip::clamped_frequencies(link, FlexibleLink<4>::Coordinates::Zero().eval());
  ASSERT_TRUE(f.ok);
  const double c = std::sqrt(p.flexural_rigidity() / p.mass_per_length());
  for (int i = 0; i < 4; ++i) {
    const double a = link.modal_data().alpha(i);
    EXPECT_NEAR(f.omega(i), a * a * c, 1e-10 * a * a * c);
  }
}

TEST(FlexibleLinkModel, HangingShorteningStiffensAndConvergesFromAbove) {
  // The exact foreshortening adds the geometric stiffness of the hanging link's own weight:
  // every clamped frequency rises, and the Ritz values decrease monotonically with N.
  const FlexibleLinkParams<double> p = paper_table1(1, 4, Shortening::exact);
  const auto f2 = rtmanip::clamped_frequencies(make_link<2>(p), Eigen::Vector3d::Zero().eval());
  const auto f3 = rtmanip::clamped_frequencies(make_link<3>(p), Eigen::Vector4d::Zero().eval());
  const auto f4 =
      rtmanip::clamped_frequencies(make_link<4>(p), rtmanip::Vector<double, 5>::Zero().eval());
  const auto f6 =
      rtmanip::clamped_frequencies(make_link<6>(p), rtmanip::Vector<double, 7>::Zero().eval());
  FlexibleLinkParams<double> pn = p;
  pn.shortening = Shortening::none;
  const auto fn =
      rtmanip::clamped_frequencies(make_link<4>(pn), rtmanip::Vector<double, 5>::Zero().eval());
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(f4.omega(i), fn.omega(i));
    EXPECT_GE(f2.omega(i), f3.omega(i));
    EXPECT_GE(f3.omega(i), f4.omega(i));
    EXPECT_GE(f4.omega(i), f6.omega(i));
    EXPECT_LT((f4.omega(i) - f6.omega(i)) / f6.omega(i), 1e-3);
  }
}

TEST(FlexibleLinkModel, PaperShorteningIsBelowTheExactForeshortening) {
  // h = w^2/(2x) uses the chord slope w/x, whose square never exceeds the mean of w'^2
  // (Cauchy-Schwarz): the paper's S_11 is below the exact one.
  const auto pe = make_link<2>(paper_table1(1, 1, Shortening::exact));
  const auto pp = make_link<2>(paper_table1(1, 1, Shortening::paper));
  EXPECT_GT(pp.shortening_matrix()(0, 0), 0.0);
  EXPECT_LT(pp.shortening_matrix()(0, 0), pe.shortening_matrix()(0, 0));
  EXPECT_EQ(pp.shortening_matrix()(1, 1), 0.0);  // first mode only
}

TEST(FlexibleLinkModel, BadParametersAreReported) {
  FlexibleLinkParams<double> p = paper_table1(1, 1);
  const auto d = flexible_link_modal_data<2>(p);
  p.length = -1.0;
  auto c = FlexibleLink<2>(p, d).validate();
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(std::string(c.key), "length");
  p = paper_table1(1, 1);
  p.E = 0.0;
  c = FlexibleLink<2>(p, d).validate();
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(std::string(c.key), "E");
  p = paper_table1(1, 1);
  p.end_mass = std::nan("");
  c = FlexibleLink<2>(p, d).validate();
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(std::string(c.key), "end_mass");
  auto bad = d;
  bad.stiffness(0, 0) = std::nan("");
  EXPECT_FALSE(FlexibleLink<2>(paper_table1(1, 1), bad).validate().ok);
  EXPECT_TRUE(FlexibleLink<2>(paper_table1(1, 1), d).validate().ok);
}

}  // namespace
