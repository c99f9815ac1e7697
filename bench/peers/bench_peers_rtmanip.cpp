// The rtmanip side of the peer comparison (bench/peers/run.sh). Prints one JSON object on
// stdout with the data the Python side needs to do the same work (the discrete 6-state
// matrices, the 3-link arm's parameters and check points, the closed-loop law) and the
// rtmanip timings (CPU time of this thread, best of the repetitions) and results:
//   linear6   1 ms discrete closed loop of a 6-state plant, u_k = K (r - x_k), 10 s:
//             a DiscreteLti loop and the ClosedLoop of core/simulate.hpp with an exact-ZOH
//             advancer (x <- Phi x + Gamma u), both with the same Phi, Gamma.
//   arm       DhArm<3> (seed 003): RNEA, mass matrix, forward dynamics per call, and their
//             values at fixed-seed random points for the cross-check; the CRBA and the RNEA
//             and ABA derivatives of its serial model (serial_arm_spec_from_dh_arm) likewise.
//   arm_sim   2 s of the arm under the continuous law u = Kp (q_d - q) - Kd q_dot + g(q):
//             RK4 at 1 ms through simulate(), CVODE (BDF and Adams, rtol 1e-8), and a tight
//             CVODE run (BDF, rtol 1e-12) as a cross-check of the Python reference; states
//             at every 0.1 s.
//   serial_arms  the six- and seven-joint arms of config/serial_arm/ (ur5.urdf, panda.urdf)
//             through rtmanip's URDF reader: RNEA, CRBA, ABA (and CRBA + Cholesky, gravity,
//             the Coriolis matrix, kinematics + the last link's Jacobian, rnea_derivatives,
//             aba_derivatives and joint_torque_regressor) per call, and their values at
//             fixed-seed random points for the cross-check.
// Usage: bench_peers_rtmanip [--repetitions N]
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/core/discretization.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/core/linear_plant.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_derivatives.hpp"
#include "rtmanip/models/serial_arm_description.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"
#include "rtmanip/models/serial_arm_regressor.hpp"
#include "rtmanip/io/urdf.hpp"
#include "rtmanip/solvers/cvode.hpp"

namespace {
using namespace rtmanip;

int g_repetitions = 5;

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Smallest over the repetitions of the CPU time of `calls` calls of f, divided by `calls`
/// (the least disturbed repetition on a shared machine).
template <class F>
double best_seconds_per_call(long calls, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < g_repetitions; ++r) {
    const double t0 = thread_cpu_seconds();
    for (long i = 0; i < calls; ++i) f();
    t.push_back((thread_cpu_seconds() - t0) / static_cast<double>(calls));
  }
  return *std::min_element(t.begin(), t.end());
}

/// Smallest CPU time per call over 400 batches of 500 calls: on a shared machine the least
/// disturbed batch (section d, the serial arms; the same rule in pinocchio_cpp.cpp).
template <class F>
double min_batch_seconds_per_call(F&& f) {
  double best = 1e300;
  for (int b = 0; b < 400; ++b) {
    const double t0 = thread_cpu_seconds();
    for (int i = 0; i < 500; ++i) f();
    best = std::min(best, (thread_cpu_seconds() - t0) / 500.0);
  }
  return best;
}

// ---- JSON output ----------------------------------------------------------------------

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
template <class Derived>
std::string vec(const Eigen::MatrixBase<Derived>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i));
  return s + "]";
}
template <class Derived>
std::string mat(const Eigen::MatrixBase<Derived>& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) s += (i ? ", " : "") + vec(m.row(i).transpose());
  return s + "]";
}

// ---- a: 6-state discrete closed loop ---------------------------------------------------

using Linear6 = LinearPlant<double, 6, 2>;

// The plant of bench_cvode.cpp: three lightly damped modes (1, 3, 10 rad/s; damping ratios
// 0.05, 0.1, 0.2) coupled to two inputs, x = [p1, v1, p2, v2, p3, v3].
Linear6 make_linear6() {
  Linear6::MatA a = Linear6::MatA::Zero();
  const double wn[3] = {1.0, 3.0, 10.0};
  const double zeta[3] = {0.05, 0.1, 0.2};
  for (int i = 0; i < 3; ++i) {
    a(2 * i, 2 * i + 1) = 1.0;
    a(2 * i + 1, 2 * i) = -wn[i] * wn[i];
    a(2 * i + 1, 2 * i + 1) = -2.0 * zeta[i] * wn[i];
  }
  Linear6::MatB b = Linear6::MatB::Zero();
  b(1, 0) = 1.0;
  b(3, 0) = 0.5;
  b(3, 1) = 0.5;
  b(5, 1) = 1.0;
  return Linear6(a, b);
}

struct StateFeedback {
  using Reference = Vector<double, 6>;
  Matrix<double, 2, 6> k;
  void reset() noexcept {}
  [[nodiscard]] Vector<double, 2> step(const Vector<double, 6>& y, const Reference& r) noexcept {
    return k * (r - y);
  }
};

/// Exact ZOH advancer for the ClosedLoop: one sample is x <- Phi x + Gamma u.
struct ZohAdvancer {
  Matrix<double, 6, 6> phi;
  Matrix<double, 6, 2> gamma;
  void advance(const Linear6&, double, Linear6::State& x, const Linear6::Input& u, double) {
    const Linear6::State next = phi * x + gamma * u;
    x = next;
  }
};

std::string linear6_section() {
  const double h = 1e-3;
  const long n = 10000;  // 10 s
  const Linear6 plant = make_linear6();
  const DiscretePair<double, 6, 2> d = c2d_zoh(plant.A(), plant.B(), h);
  if (!d.ok) {
    std::fprintf(stderr, "c2d_zoh failed: %s\n", d.error);
    std::exit(1);
  }
  StateFeedback fb;
  fb.k.setZero();
  fb.k(0, 0) = 2.0;
  fb.k(0, 1) = 0.5;
  fb.k(1, 4) = 5.0;
  fb.k(1, 5) = 0.5;
  Vector<double, 6> r = Vector<double, 6>::Zero();
  r(0) = 1.0;
  r(4) = -0.5;
  Vector<double, 6> x0;
  x0 << 0.1, 0.0, -0.2, 0.0, 0.3, 0.0;

  // DiscreteLti as the plant, the full state measured: u_k = K (r - x_k).
  Vector<double, 6> x_lti;
  const double t_lti = best_seconds_per_call(1, [&] {
    DiscreteLti<double, 6, 2, 6> sys(d, Matrix<double, 6, 6>::Identity(),
                                     Matrix<double, 6, 2>::Zero());
    sys.reset(x0);
    for (long k = 0; k < n; ++k) {
      const Vector<double, 2> u = fb.k * (r - sys.state());
      (void)sys.step(u);  // advances x to x_{k+1}
    }
    x_lti = sys.state();
  });

  // The one simulation loop with the exact-ZOH advancer.
  Vector<double, 6> x_loop;
  const double t_loop = best_seconds_per_call(1, [&] {
    StateFeedback c = fb;
    ClosedLoop loop(
        plant, c, [&r](double) { return r; }, ZohAdvancer{d.Phi, d.Gamma}, h, x0);
    for (long k = 0; k < n; ++k) loop.step(NullSink{});
    x_loop = loop.state();
  });

  std::string s = "{\n";
  s += "  \"h\": " + num(h) + ", \"n_samples\": " + std::to_string(n) + ",\n";
  s += "  \"a\": " + mat(plant.A()) + ",\n  \"b\": " + mat(plant.B()) + ",\n";
  s += "  \"phi\": " + mat(d.Phi) + ",\n  \"gamma\": " + mat(d.Gamma) + ",\n";
  s += "  \"k\": " + mat(fb.k) + ",\n  \"r\": " + vec(r) + ",\n  \"x0\": " + vec(x0) + ",\n";
  s += "  \"x_final\": {\"discrete_lti\": " + vec(x_lti) + ", \"closed_loop\": " + vec(x_loop) +
       "},\n";
  s += "  \"time_s\": {\"discrete_lti\": " + num(t_lti) + ", \"closed_loop\": " + num(t_loop) +
       "}\n}";
  return s;
}

/// The derivative values at (q, qd, qdd) and (q, qd, u) as JSON members (leading comma), in
/// the names of pinocchio_cpp.cpp.
template <int N>
std::string derivative_values(const SerialArmModel<N>& model, const Vector<double, N>& q,
                              const Vector<double, N>& qd, const Vector<double, N>& qdd,
                              const Vector<double, N>& u) {
  SerialArmDerivativeData<N> dv;
  rnea_derivatives(model, dv, q, qd, qdd);
  std::string s =
      ", \"rnea_dtau_dq\": " + mat(dv.dtau_dq) + ", \"rnea_dtau_dv\": " + mat(dv.dtau_dv);
  aba_derivatives(model, dv, q, qd, u);
  return s + ", \"aba_ddq_dq\": " + mat(dv.ddq_dq) + ", \"aba_ddq_dv\": " + mat(dv.ddq_dv) +
         ", \"aba_minv\": " + mat(dv.Minv);
}

/// The per-call times of rnea_derivatives and aba_derivatives (JSON members, leading comma).
template <int N>
std::string derivative_times(const SerialArmModel<N>& model, Vector<double, N> q,
                             const Vector<double, N>& qd, const Vector<double, N>& qdd,
                             const Vector<double, N>& u, double& sink) {
  SerialArmDerivativeData<N> dv;
  const double t_rd = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    rnea_derivatives(model, dv, q, qd, qdd);
    sink += dv.dtau_dq(0, 0);
  });
  const double t_ad = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    aba_derivatives(model, dv, q, qd, u);
    sink += dv.ddq_dq(0, 0);
  });
  return ", \"rnea_derivatives\": " + num(t_rd) + ", \"aba_derivatives\": " + num(t_ad);
}

// ---- b: the 3-link arm ------------------------------------------------------------------

using Arm = DhArm<3>;
using Vec3 = Eigen::Vector3d;
using X6 = Vector<double, 6>;

std::string arm_section(const Arm& arm) {
  const auto& p = arm.params();
  std::string s = "{\n  \"links\": [";
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& l = p.links[i];
    s += std::string(i ? ",\n    " : "\n    ") + "{\"a\": " + num(l.a) +
         ", \"alpha\": " + num(l.alpha) + ", \"d\": " + num(l.d) +
         ", \"theta_offset\": " + num(l.theta_offset) + ", \"mass\": " + num(l.mass) +
         ", \"com\": " + vec(l.com) + ", \"inertia_com\": " + mat(l.inertia_com) + "}";
  }
  s += "],\n  \"gravity\": " + vec(p.gravity) + ",\n  \"checks\": [";
  // The derivatives come from the arm's serial model (the same dynamics to 1e-12).
  const SerialArmModel<3> serial(serial_arm_spec_from_dh_arm(p));
  SerialArmData<3> sd;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-2.0, 2.0), acc(-5.0, 5.0),
      torque(-50.0, 50.0);
  for (int c = 0; c < 5; ++c) {
    Vec3 q, qd, qdd, u;
    for (int i = 0; i < 3; ++i) {
      q(i) = angle(rng);
      qd(i) = rate(rng);
      qdd(i) = acc(rng);
      u(i) = torque(rng);
    }
    s += std::string(c ? ",\n    " : "\n    ") + "{\"q\": " + vec(q) + ", \"qd\": " + vec(qd) +
         ", \"qdd\": " + vec(qdd) + ", \"u\": " + vec(u) +
         ", \"mass_matrix\": " + mat(arm.mass_matrix(q)) +
         ", \"mass_matrix_serial\": " + mat(crba(serial, sd, q)) +
         ", \"rnea\": " + vec(arm.inverse_dynamics(q, qd, qdd)) +
         ", \"gravity\": " + vec(arm.gravity(q)) +
         ", \"forward_dynamics\": " + vec(arm.forward_dynamics(q, qd, u)) +
         derivative_values(serial, q, qd, qdd, u) + "}";
  }
  // Per-call timings (the inputs change each call so that nothing is hoisted).
  Vec3 q(0.1, 0.2, 0.3), qd(0.4, -0.5, 0.6), qdd(1.0, 2.0, -3.0), u(10.0, 50.0, 20.0);
  double sink = 0.0;
  const long calls = 200000;
  const double t_rnea = best_seconds_per_call(calls, [&] {
    q(0) += 1e-9;
    sink += arm.inverse_dynamics(q, qd, qdd)(0);
  });
  const double t_mass = best_seconds_per_call(calls, [&] {
    q(0) += 1e-9;
    sink += arm.mass_matrix(q)(0, 0);
  });
  const double t_mass_serial = best_seconds_per_call(calls, [&] {
    q(0) += 1e-9;
    sink += crba(serial, sd, q)(0, 0);
  });
  const double t_fd = best_seconds_per_call(calls, [&] {
    q(0) += 1e-9;
    sink += arm.forward_dynamics(q, qd, u)(0);
  });
  const std::string t_deriv = derivative_times(serial, q, qd, qdd, u, sink);
  s += "],\n  \"time_s\": {\"rnea\": " + num(t_rnea) + ", \"mass_matrix\": " + num(t_mass) +
       ", \"mass_matrix_serial\": " + num(t_mass_serial) + ", \"forward_dynamics\": " + num(t_fd) +
       t_deriv + "},\n  \"sink\": " + num(sink) + "\n}";
  return s;
}

// ---- d: six- and seven-joint arms from URDF ------------------------------------------------

/// The arm of config/serial_arm/<file> (loaded by rtmanip's URDF reader; peers.py builds
/// Pinocchio's model from the same file): values at fixed-seed random points and per-call
/// CPU times (min_batch_seconds_per_call) of RNEA, CRBA, ABA (forward_dynamics), CRBA +
/// Cholesky, gravity, the Coriolis matrix, the Jacobian and the joint torque regressor (all
/// 13 N columns), timed at the first check point (as pinocchio_cpp does).
/// The Jacobian of the last link frame's origin (kinematics included), as Pinocchio's
/// computeJointJacobians + getJointJacobian(LOCAL_WORLD_ALIGNED) of the last joint.
template <int N>
Matrix<double, 6, N> last_link_jacobian(const SerialArmModel<N>& model, SerialArmData<N>& d,
                                        const Vector<double, N>& q) {
  forward_kinematics(model, d, q);
  return frame_jacobian(model, d, N - 1);
}

template <int N>
std::string serial_arm_section(const std::string& file) {
  using V = Vector<double, N>;
  const std::string path = std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/" + file;
  const auto built = make_serial_arm_model<N>(io::load_urdf(path));
  if (!built.ok) throw std::runtime_error(built.error);
  const SerialArmModel<N>& model = built.model;
  SerialArmData<N> d;
  std::string s = "{\"urdf\": \"" + path + "\", \"dof\": " + std::to_string(N) +
                  ", \"gravity\": " + vec(model.gravity_vector()) +
                  ", \"armature\": " + vec(model.armature()) + ",\n    \"checks\": [";
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), rate(-2.0, 2.0), acc(-5.0, 5.0),
      torque(-20.0, 20.0);
  std::vector<V> qs, qds, qdds, us;
  for (int c = 0; c < 5; ++c) {
    V q, qd, qdd, u;
    for (int i = 0; i < N; ++i) {
      q(i) = angle(rng);
      qd(i) = rate(rng);
      qdd(i) = acc(rng);
      u(i) = torque(rng);
    }
    qs.push_back(q);
    qds.push_back(qd);
    qdds.push_back(qdd);
    us.push_back(u);
    s += std::string(c ? ",\n      " : "\n      ") + "{\"q\": " + vec(q) + ", \"qd\": " + vec(qd) +
         ", \"qdd\": " + vec(qdd) + ", \"u\": " + vec(u) +
         ", \"mass_matrix\": " + mat(crba(model, d, q)) +
         ", \"rnea\": " + vec(rnea(model, d, q, qd, qdd)) +
         ", \"gravity\": " + vec(gravity(model, d, q)) +
         ", \"forward_dynamics\": " + vec(aba(model, d, q, qd, u)) +
         ", \"forward_dynamics_crba\": " + vec(forward_dynamics_crba(model, d, q, qd, u)) +
         ", \"coriolis_matrix\": " + mat(coriolis_matrix(model, d, q, qd)) +
         ", \"last_link_jacobian\": " + mat(last_link_jacobian(model, d, q)) +
         ", \"joint_torque_regressor\": " + mat(joint_torque_regressor(model, d, q, qd, qdd)) +
         derivative_values(model, q, qd, qdd, u) + "}";
  }
  V q = qs[0];
  const V qd = qds[0], qdd = qdds[0], u = us[0];
  double sink = 0.0;
  const double t_rnea = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += rnea(model, d, q, qd, qdd)(0);
  });
  const double t_crba = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += crba(model, d, q)(0, 0);
  });
  const double t_aba = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += aba(model, d, q, qd, u)(0);
  });
  const double t_fd_crba = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += forward_dynamics_crba(model, d, q, qd, u)(0);
  });
  const double t_grav = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += gravity(model, d, q)(0);
  });
  const double t_cor = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += coriolis_matrix(model, d, q, qd)(0, 0);
  });
  const double t_jac = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += last_link_jacobian(model, d, q)(0, 0);
  });
  const double t_reg = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += joint_torque_regressor(model, d, q, qd, qdd)(0, 0);
  });
  s += "],\n    \"time_s\": {\"rnea\": " + num(t_rnea) + ", \"mass_matrix\": " + num(t_crba) +
       ", \"coriolis_matrix\": " + num(t_cor) + ", \"last_link_jacobian\": " + num(t_jac) +
       ", \"forward_dynamics\": " + num(t_aba) + ", \"forward_dynamics_crba\": " + num(t_fd_crba) +
       ", \"gravity\": " + num(t_grav) + ", \"joint_torque_regressor\": " + num(t_reg) +
       derivative_times(model, qs[0], qd, qdd, u, sink) + "}, \"sink\": " + num(sink) + "}";
  return s;
}

std::string serial_arms_section() {
  return "{\n  \"ur5\": " + serial_arm_section<6>("ur5.urdf") +
         ",\n  \"panda\": " + serial_arm_section<7>("panda.urdf") + "\n}";
}

// ---- c: 2 s closed-loop arm simulation --------------------------------------------------

/// The arm under u = Kp (q_d - q) - Kd q_dot + g(q) + w (w: an extra input, zero here).
struct PdGravityArm : PlantTypes<double, 6, 3, 6> {
  const Arm* arm;
  Vec3 kp, kd, q_d;
  [[nodiscard]] Vec3 law(const State& x) const noexcept {
    const Vec3 q = x.head<3>();
    return kp.cwiseProduct(q_d - q) - kd.cwiseProduct(x.tail<3>()) + arm->gravity(q);
  }
  [[nodiscard]] State derivative(double t, const State& x, const Input& w) const noexcept {
    return arm->derivative(t, x, Input(law(x) + w));
  }
  [[nodiscard]] Output output(double, const State& x) const noexcept { return x; }
};

struct CvodeRun {
  double time_s;
  std::vector<X6> states;  // at every output time
  solvers::CvodeStats stats;
};

CvodeRun run_cvode(const PdGravityArm& plant, const X6& x0, const std::vector<double>& t_out,
                   solvers::CvodeOptions o) {
  CvodeRun out{};
  struct User {
    const PdGravityArm* p;
  } user{&plant};
  auto rhs = [](void* up, double t, const double* x, double* xdot) {
    const auto* u = static_cast<const User*>(up);
    Eigen::Map<X6> dx(xdot);
    dx = u->p->derivative(t, X6(Eigen::Map<const X6>(x)), Vec3::Zero());
  };
  out.time_s = best_seconds_per_call(1, [&] {
    solvers::CvodeSolver solver(6, rhs, &user, o);
    X6 x = x0;
    solver.reset(0.0, x.data());
    out.states.clear();
    out.states.push_back(x);
    for (std::size_t i = 1; i < t_out.size(); ++i) {
      solver.advance_to(t_out[i], x.data());
      out.states.push_back(x);
    }
    out.stats = solver.stats();
  });
  return out;
}

std::string states_json(const std::vector<X6>& xs) {
  std::string s = "[";
  for (std::size_t i = 0; i < xs.size(); ++i) s += (i ? ", " : "") + vec(xs[i]);
  return s + "]";
}

std::string arm_sim_section(const Arm& arm) {
  const double kDeg = 3.14159265358979323846 / 180.0;
  PdGravityArm plant;
  plant.arm = &arm;
  plant.kp = Vec3(400.0, 400.0, 200.0);
  plant.kd = Vec3(40.0, 40.0, 20.0);
  plant.q_d = Vec3(0.0, 0.0, 90.0) * kDeg;  // case A target
  X6 x0;
  x0 << -7.7, -24.8, 73.55, 2.03, 314.55, 1.41;  // case A initial state (deg, deg/s)
  x0 *= kDeg;
  const double duration = 2.0, h = 1e-3;
  const long n = sample_count(duration, h);
  std::vector<double> t_out;
  for (int i = 0; i <= 20; ++i) t_out.push_back(0.1 * i);

  // RK4 at 1 ms through the one simulation loop (the law is inside the plant, the
  // discrete controller commands zero); states recorded every 0.1 s.
  std::vector<X6> rk4_states;
  const double t_rk4 = best_seconds_per_call(1, [&] {
    ZeroCommand<double, 3, Vector<double, 1>> none;
    rk4_states.clear();
    auto sink = [&](const auto& sample) {
      if (sample.k % 100 == 0) rk4_states.push_back(sample.x);
    };
    (void)simulate(
        plant, none, [](double) { return Vector<double, 1>::Zero().eval(); }, FixedStep<Rk4>{1}, h,
        x0, n, sink);
  });

  solvers::CvodeOptions bdf8;
  bdf8.rtol = 1e-8;
  bdf8.atol = 1e-10;
  solvers::CvodeOptions adams8 = bdf8;
  adams8.method = solvers::CvodeOptions::Method::adams;
  solvers::CvodeOptions bdf12;
  bdf12.rtol = 1e-12;
  bdf12.atol = 1e-14;
  bdf12.max_steps = 10000000;
  const CvodeRun c_bdf = run_cvode(plant, x0, t_out, bdf8);
  const CvodeRun c_adams = run_cvode(plant, x0, t_out, adams8);
  const CvodeRun c_ref = run_cvode(plant, x0, t_out, bdf12);

  auto run_json = [&](const std::string& name, double t, const std::vector<X6>& xs, long rhs,
                      bool last) {
    return "    \"" + name + "\": {\"time_s\": " + num(t) +
           ", \"rhs_evals\": " + std::to_string(rhs) + ", \"states\": " + states_json(xs) + "}" +
           (last ? "\n" : ",\n");
  };
  std::string s = "{\n  \"kp\": " + vec(plant.kp) + ", \"kd\": " + vec(plant.kd) +
                  ", \"q_d\": " + vec(plant.q_d) + ",\n  \"x0\": " + vec(x0) +
                  ", \"duration\": " + num(duration) + ",\n  \"t_out\": " +
                  vec(Eigen::Map<const Eigen::VectorXd>(t_out.data(),
                                                        static_cast<Eigen::Index>(t_out.size()))) +
                  ",\n  \"runs\": {\n";
  s += run_json("rtmanip RK4 h=1ms", t_rk4, rk4_states, 4 * n, false);
  s += run_json("rtmanip CVODE BDF rtol=1e-8", c_bdf.time_s, c_bdf.states, c_bdf.stats.rhs_evals,
                false);
  s += run_json("rtmanip CVODE Adams rtol=1e-8", c_adams.time_s, c_adams.states,
                c_adams.stats.rhs_evals, false);
  s += run_json("rtmanip CVODE BDF rtol=1e-12", c_ref.time_s, c_ref.states, c_ref.stats.rhs_evals,
                true);
  s += "  }\n}";
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repetitions") == 0 && i + 1 < argc) {
      g_repetitions = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: %s [--repetitions N]\n", argv[0]);
      return 2;
    }
  }
  try {
    const Arm arm(paper_three_link_params<double>());
    std::printf(
        "{\n\"repetitions\": %d,\n\"linear6\": %s,\n\"arm\": %s,\n\"arm_sim\": %s,\n"
        "\"serial_arms\": %s\n}\n",
        g_repetitions, linear6_section().c_str(), arm_section(arm).c_str(),
        arm_sim_section(arm).c_str(), serial_arms_section().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_peers_rtmanip: %s\n", e.what());
    return 1;
  }
  return 0;
}
