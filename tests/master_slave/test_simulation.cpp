// Time-domain checks of the master-slave pair under CVODE and RK4: energy conservation,
// simulation 1's residual oscillation measured from the signal, the contact event and the
// static force-reflection relations, and RK4/CVODE agreement.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "rtmanip/analysis/master_slave_modes.hpp"
#include "rtmanip/control/bilateral_pd.hpp"
#include "rtmanip/models/tendon_master_slave.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/solvers/cvode.hpp"

namespace {
using namespace rtmanip;
namespace ms = rtmanip::master_slave;
using Plant = TendonMasterSlave<double>;
using Ref = Vector<double, 0>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

MasterSlaveParams<double> case1() {
  MasterSlaveParams<double> p;
  p.km = 40.2;
  p.ks = 296.0;
  p.j2 = 0.338;
  return p;
}
BilateralPdParams<double> paper_gains() {
  BilateralPdParams<double> g;
  g.kp = 53.6;
  g.kd = 15.3;
  g.alpha = 0.1;
  return g;
}
Plant contact_plant(double damping) {
  MasterSlaveParams<double> p = case1();
  p.cm = p.cs = damping;
  OperatorParams<double> op;
  op.torque = 0.1;
  return Plant(p, op, WallParams<double>{true, 10 * kDeg, 20.0, 10.0});
}

solvers::CvodeOptions tight() {
  solvers::CvodeOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  return o;
}

struct Trace {
  std::vector<double> t;
  std::vector<Plant::State> x;
  std::vector<Plant::Input> u;
  void operator()(const Sample<Plant, Ref>& s) {
    t.push_back(s.t);
    x.push_back(s.x);
    u.push_back(s.u);
  }
};

template <class Advancer>
Trace run(const Plant& plant, const BilateralPdParams<double>& g, double h, double duration,
          Advancer adv, std::vector<solvers::CvodeEvent>* events = nullptr) {
  BilateralPd<double> pd(g, h);
  Trace tr;
  const long n = sample_count(duration, h);
  tr.t.reserve(static_cast<std::size_t>(n) + 1);
  tr.x.reserve(static_cast<std::size_t>(n) + 1);
  tr.u.reserve(static_cast<std::size_t>(n) + 1);
  ClosedLoop loop(
      plant, pd, [](double) { return Ref(); }, std::move(adv), h,
      plant.consistent_state(0.0, Plant::State::Zero()));
  for (long k = 0; k < n; ++k) loop.step(tr);
  loop.sample(tr);
  if constexpr (std::is_same_v<Advancer, solvers::CvodeAdvancer<Plant>>) {
    if (events != nullptr) *events = loop.advancer().events();
  }
  return tr;
}

TEST(Energy, ConservedWithoutControlCvode) {
  const Plant plant{MasterSlaveParams<double>{}};
  Plant::State x0 = Plant::State::Zero();
  x0(0) = 10 * kDeg;
  x0(6) = 0.3;
  std::vector<double> times;
  for (int k = 0; k <= 100; ++k) times.push_back(0.01 * k);
  solvers::CvodeOptions o;
  o.method = solvers::CvodeOptions::Method::adams;
  o.rtol = 1e-12;
  o.atol = 1e-15;
  const auto xs = solvers::integrate_open_loop(plant, x0, Plant::Input::Zero(), times, o);
  const double e0 = plant.energy(x0);
  double worst = 0;
  for (const auto& x : xs) worst = std::max(worst, std::abs(plant.energy(x) - e0) / e0);
  EXPECT_LT(worst, 1e-9);
}

TEST(Simulation1, ResidualOscillationMeasuredFromTheSignal) {
  MasterSlaveParams<double> p;  // Table 1, 70.6 / 70.6
  const double alpha = 0.1;
  const auto gains = ms::design_gains(p, alpha, 2.0, 2 * kPi * 5.0);  // eq. (18)
  BilateralPdParams<double> g{gains.kp, gains.kd, alpha};
  Plant::State x0 = Plant::State::Zero();
  x0(0) = 10 * kDeg;
  const Plant plant(p);
  BilateralPd<double> pd(g, 1e-3);
  Trace tr;
  simulate(
      plant, pd, [](double) { return Ref(); }, FixedStep<Rk4>{4}, 1e-3, x0, 3000, tr);
  std::vector<double> thm;
  for (const auto& x : tr.x) thm.push_back(x(1));
  const ms::MeasuredOscillation m = ms::measure_oscillation(tr.t, thm, 1.5);
  ASSERT_TRUE(m.ok);
  std::cout << "measured residual oscillation " << m.hz << " Hz, amplitude " << m.amplitude / kDeg
            << " deg\n";
  // RK4 at 0.25 ms shifts 85 Hz by ~3e-6 relative; zero crossings over 1.5 s at 1 kHz
  // sampling resolve ~1e-4: 0.02 Hz. The analysis predicts the fixed mode at f_m2.
  EXPECT_NEAR(m.hz, ms::open_loop_modes(p).master_hz, 0.02);
  EXPECT_NEAR(m.hz, 84.7, 0.05);        // the paper's figure, one decimal
  EXPECT_GT(m.amplitude, 1e-3 * kDeg);  // it really is still oscillating
}

TEST(Contact, CvodeStopsAtTheContactEvent) {
  const Plant plant = contact_plant(0.0);
  std::vector<solvers::CvodeEvent> ev;
  const Trace tr =
      run(plant, paper_gains(), 1e-4, 0.6, solvers::CvodeAdvancer<Plant>(tight()), &ev);
  double t_contact = -1;
  for (const auto& e : ev)
    if (e.g_index == 0 && e.direction > 0) {
      t_contact = e.t;
      break;
    }
  ASSERT_GT(t_contact, 0.0);
  std::cout << "contact event at t = " << t_contact << " s\n";
  // the paper reads 0.35 s off Fig. 8: +-0.005 s (two printed decimals)
  EXPECT_NEAR(t_contact, 0.35, 0.005);
  // the event lies between the last sample before and the first sample after the wall
  std::size_t k = 0;
  while (tr.x[k](3) <= plant.wall().position) ++k;
  EXPECT_GT(t_contact, tr.t[k - 1]);
  EXPECT_LE(t_contact, tr.t[k]);
}

// Final values against the static relations of sec. 5.3.
void expect_static_relations(const Plant& plant, const Trace& tr, double tol) {
  const Plant::State& x = tr.x.back();
  const double tau_h = 0.1, alpha = 0.1, kp = 53.6, ks = 296.0, km = 40.2;
  const double tau_e = tau_h / alpha;
  EXPECT_NEAR(plant.contact_torque(x), tau_e, tol);
  EXPECT_NEAR(-tr.u.back()(0), tau_h, tol);                             // reflected torque
  EXPECT_NEAR(x(1) - x(2), tau_e / kp, tol);                            // drive offset
  EXPECT_NEAR(x(0) - x(3), tau_e / kp + tau_e / ks + tau_h / km, tol);  // link offset
  EXPECT_NEAR(x(3) - plant.wall().position, tau_e / 20.0, tol);         // wall compression
}

TEST(Contact, StaticRelationsHoldUnderCvodeWithLightTendonDamping) {
  // 0.01 N m s/rad of tendon damping (about 1.2 % on the 64 Hz master-link mode), chosen as
  // "light" before running; without it that mode decays as exp(-0.05 t) (next test).
  const Plant plant = contact_plant(0.01);
  const Trace tr = run(plant, paper_gains(), 1e-4, 8.0, solvers::CvodeAdvancer<Plant>(tight()));
  expect_static_relations(plant, tr, 1e-6);
}

TEST(Contact, StaticRelationsHoldUndampedAfterLongSettlingRk4) {
  // The paper's undamped case: 300 s at 0.1 ms (3e6 RK4 steps; the slowest mode decays as
  // exp(-0.051 t), so its amplitude falls by ~1e-6 over 270 s).
  const Plant plant = contact_plant(0.0);
  BilateralPd<double> pd(paper_gains(), 1e-4);
  struct Last {
    Plant::State x;
    Plant::Input u;
    void operator()(const Sample<Plant, Ref>& s) {
      x = s.x;
      u = s.u;
    }
  } last;
  simulate(
      plant, pd, [](double) { return Ref(); }, FixedStep<Rk4>{1}, 1e-4, Plant::State::Zero(),
      3000000, last);
  Trace tr;
  tr.x.push_back(last.x);
  tr.u.push_back(last.u);
  expect_static_relations(plant, tr, 1e-6);
}

TEST(Contact, Rk4AgreesWithCvode) {
  const Plant plant = contact_plant(0.01);
  const Trace cv = run(plant, paper_gains(), 1e-4, 2.0, solvers::CvodeAdvancer<Plant>(tight()));
  auto max_diff = [&](int substeps) {
    const Trace rk = run(plant, paper_gains(), 1e-4, 2.0, FixedStep<Rk4>{substeps});
    double d = 0;
    for (std::size_t k = 0; k < cv.x.size(); ++k)
      d = std::max(d, (rk.x[k].head<4>() - cv.x[k].head<4>()).cwiseAbs().maxCoeff());
    return d;
  };
  const double d1 = max_diff(1), d4 = max_diff(4);
  std::cout << "max |RK4 - CVODE| over 2 s: " << d1 << " rad (h_s = 0.1 ms), " << d4
            << " rad (h_s = 0.025 ms)\n";
  // The contact switch falls inside an RK4 step, which is what limits the agreement (the
  // smooth parts contribute ~(w h_s)^4, far less). The damping torque jumps by C_c v at the
  // switch: the slave link arrives at v ~ 1 rad/s (contact.yaml's first contact sample
  // shows 9.94 N m), so C_c v ~ 10 N m on J2 = 0.338 kg m^2, an acceleration jump of
  // 10 / 0.338 = 29.6 rad/s^2. Misplaced by at most one step h_s it leaves a velocity error
  // of at most 29.6 h_s rad/s, which the contact dynamics carry into an angle error of that
  // times their slow time constant (J2 s^2 + C_c s + K_c: slow pole -2.16 1/s, 0.46 s,
  // rounded up to 0.5 s): 29.6 h_s * 0.5 = 14.8 h_s, so the bound is 15 h_s rad.
  const auto bound = [](double h_s) { return (10.0 / 0.338) * h_s * 0.5; };
  EXPECT_LT(d1, bound(1e-4));
  EXPECT_LT(d4, bound(0.25e-4));
  // and it converges with the plant step: at least first order (the switch), so 4x smaller
  // steps must cut the error by more than 3x
  EXPECT_LT(d4, d1 / 3.0);
}

}  // namespace
