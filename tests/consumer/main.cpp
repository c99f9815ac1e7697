// Closes a PD loop around the pendulum with RK4 from the installed headers and checks the
// settled angle against the static balance Kp (r - theta) = m g l sin(theta).
#include <cmath>
#include <cstdio>

#include <rtmanip/control/pd.hpp>
#include <rtmanip/core/integrators.hpp>
#include <rtmanip/core/simulate.hpp>
#include <rtmanip/models/pendulum.hpp>
#include <rtmanip/c/rtmanip.h>
#ifdef CONSUMER_USES_IO_SOLVERS
#include <rtmanip/io/version.hpp>
#include <rtmanip/solvers/root_finding.hpp>
#endif

int main() {
  using namespace rtmanip;
  const Pendulum<double> plant({1.0, 0.5, 0.2, 9.81});
  PdGains<double, 1> gains;
  gains.kp << 20.0;
  gains.kd << 2.0;
  PdController<double, 1> pd(gains, 1e-3);
  const Vector<double, 2> r(0.5, 0.0);  // the set-point [q_d, 0]
  const auto x = simulate(
      plant, pd, [&](double) { return r; }, FixedStep<Rk4>{1}, 1e-3, Vector<double, 2>::Zero(),
      20000, NullSink{});
  // Static balance: 20 (0.5 - th) = 9.81*0.5 sin(th); solve by bisection.
  double lo = 0.0, hi = 0.5;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (20.0 * (0.5 - mid) - 4.905 * std::sin(mid) > 0 ? lo : hi) = mid;
  }
  const double err = std::abs(x(0) - lo);
  std::printf("consumer: theta(20 s) = %.9f rad, static balance %.9f rad, |diff| = %.2e\n", x(0),
              lo, err);
#ifdef CONSUMER_USES_IO_SOLVERS
  // rtmanip::solvers (NLopt underneath): the static balance again, by its root finder.
  const auto root = rtmanip::solvers::find_root(
      [](double th) { return 20.0 * (0.5 - th) - 4.905 * std::sin(th); }, 0.0, 0.5);
  std::printf("consumer: linked rtmanip::io %s; rtmanip::solvers root %.9f rad\n",
              rtmanip::io::version(), root.x);
  if (std::abs(root.x - lo) > 1e-9) return 1;
#endif
  // The C API from the installed rtmanip::c: one proportional step, u = kp (b r - y).
  rtmanip_modified_pid_params cp;
  rtmanip_modified_pid_default_params(&cp);
  cp.kp = 2.0;
  rtmanip_modified_pid_storage storage;
  rtmanip_status status = RTMANIP_OK;
  rtmanip_modified_pid* cpid =
      rtmanip_modified_pid_create(&storage, sizeof storage, &cp, 1e-3, &status);
  const double cu = cpid != nullptr ? rtmanip_modified_pid_step(cpid, 0.25, 1.0) : 0.0;
  std::printf("consumer: rtmanip::c PID step u = %.6f (expected 1.5)\n", cu);
  return err < 1e-6 && status == RTMANIP_OK && std::abs(cu - 1.5) < 1e-12 ? 0 : 1;
}
