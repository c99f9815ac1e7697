// The task-space laws against KDL (Debian's liborocos-kdl-dev) in one run (bench/peers/run.sh),
// and the closed-loop sample of the Panda pressing on a table. Prints one JSON object on stdout.
//
// The arm: the Panda of config/serial_arm/panda.urdf through rtmanip's URDF reader, its tip,
// gravity -9.81 m/s^2 along z (as config/serial_arm/panda_press_impedance.yaml). The KDL chain
// is built from the same model (each joint at its placement in the parent link, about its
// axis, each link's mass, centre of mass and inertia about it in the link frame, then the
// tool). The URDF gives no rotor inertia (armature 0): the KDL rows add the model's armature
// to M's diagonal, which here adds nothing.
//
// The laws (control/cartesian_impedance.hpp, control/operational_space.hpp), the same two
// written with KDL's solvers for the kinematics and dynamics (ChainFkSolverPos_recursive,
// ChainJntToJacSolver, ChainDynParam::JntToMass / JntToGravity / JntToCoriolis,
// ChainJntToJacDotSolver for J'q') and Eigen for the algebra (LDLT of M and of J M^-1 J^T, no
// inverse()), as a user of KDL writes a franka_ros-style controller:
//   - Cartesian impedance, the gains of panda_press_impedance.yaml: K = [2000, 2000, 500,
//     100, 100, 100], null-space damping 2 N m s/rad on every joint about the posture q0,
//     torques clipped to [87 x 4, 12 x 3] N m. Two rows: the damping from the damping
//     ratio (zeta = 1, the double diagonalisation of the task inertia, the default), and an
//     explicit diagonal damping D = 2 sqrt(K) (franka_ros's choice: unit mass).
//   - Operational space, Kp = 400 / s^2 and Kd = 40 / s on every task axis (w = 20 rad/s,
//     as config/serial_arm/ur5_line_operational_space.yaml), the same null-space posture and
//     torque limits; F = Lambda (a* - J'q'), tau = J^T F + C q' + g + N^T tau_0.
// The pose error is [p_d - p; log(R_d R^T)] on both sides (KDL::diff(frame, target)), the
// null-space projector the dynamically consistent one, N^T = I - J^T Lambda J M^-1.
// The states: 1000 [q, q'] with q drawn within the joint limits and |q'_i| <= 0.3 rad/s
// (fixed seed), the target within 1 cm and 0.05 rad of the tool, moving at up to 0.05 m/s
// and 0.1 rad/s (accelerating at up to 0.5 m/s^2 and 1 rad/s^2 for the OSC). A state where
// either rtmanip law finds J M^-1 J^T near singular (its regularisation engages) is drawn
// again, since the KDL rows invert the task inertia plainly; how many is printed. Every KDL
// torque is checked against rtmanip's at every state: the largest |tau_kdl - tau| / |tau| is
// printed and the run fails above 1e-8.
//
// The closed loop (rtmanip only: KDL models no contact): the press scenario's plant, the
// Panda with the table of panda_press_impedance.yaml (z = 0.59 m, 50 kN/m, 500 N s/m,
// mu = 0.3) at its tip; one sample = the impedance law's step on the contact-free model plus
// the plant in contact integrated over 1 ms by the scenario's integrator (rk4, 1 substep;
// the Panda has no joint friction, so it is the classic four-stage RK4). The target follows
// the scenario's path (from 0.2 s, 1 s down to 2 cm below the table, 1 s pressing, 2 s
// sliding 10 cm along y); the first 2.2 s are run untimed, the 2000 samples of the slide are
// timed, and every one of them is checked to be in contact.
//
// Time: the CPU time of this thread per call (per sample), the mean over the states (the
// samples), best of the repetitions; rtmanip and KDL alternate within each repetition.
// Usage: kdl_task_space [--repetitions N]
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "rtmanip/control/cartesian_impedance.hpp"
#include "rtmanip/control/operational_space.hpp"
#include "rtmanip/core/cartesian_reference.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/io/urdf.hpp"
#include "rtmanip/models/contact.hpp"
#include "rtmanip/models/serial_arm.hpp"
#include "rtmanip/models/serial_arm_description.hpp"

namespace {

using namespace rtmanip;

constexpr int N = 7;
using Vec = Vector<double, N>;
using Vec6 = Vector<double, 6>;
using Mat = SquareMatrix<double, N>;
using Mat6 = SquareMatrix<double, 6>;
using Jac = Matrix<double, 6, N>;
using Arm = SerialArmPlant<N>;
using State = Arm::State;
using ImpedanceLaw = CartesianImpedance<double, N, Arm>;
using OscLaw = OperationalSpace<double, N, Arm>;

double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

KDL::Vector to_kdl(const Eigen::Vector3d& v) { return KDL::Vector(v(0), v(1), v(2)); }

KDL::Frame to_kdl(const Placement<double>& p) {
  return KDL::Frame(KDL::Rotation(p.R(0, 0), p.R(0, 1), p.R(0, 2), p.R(1, 0), p.R(1, 1), p.R(1, 2),
                                  p.R(2, 0), p.R(2, 1), p.R(2, 2)),
                    to_kdl(p.p));
}

/// The KDL chain of the model: joint i at its placement in link i-1, about its axis (in
/// link i's frame, which at q = 0 is the placement's), link i's inertia in link i's frame
/// (KDL's segment inertia is in the segment's tip frame), then the massless tool.
KDL::Chain kdl_chain(const SerialArmModel<N>& m) {
  KDL::Chain chain;
  for (int i = 0; i < N; ++i) {
    const auto& j = m.spec().joints[static_cast<std::size_t>(i)];
    const Eigen::Vector3d axis = j.placement.R * j.axis;
    const KDL::Joint::JointType type =
        j.type == JointType::revolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis;
    const KDL::Joint joint("j" + std::to_string(i), to_kdl(j.placement.p), to_kdl(axis), type);
    const Eigen::Matrix3d& I = j.link.inertia;
    const KDL::RigidBodyInertia inertia(
        j.link.mass, to_kdl(j.link.com),
        KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
    chain.addSegment(KDL::Segment("l" + std::to_string(i), joint, to_kdl(j.placement), inertia));
  }
  chain.addSegment(KDL::Segment("tool", KDL::Joint(KDL::Joint::None), to_kdl(m.spec().tip)));
  return chain;
}

/// [v; w] of a KDL twist.
Vec6 to_eigen(const KDL::Twist& t) {
  Vec6 v;
  v << t.vel(0), t.vel(1), t.vel(2), t.rot(0), t.rot(1), t.rot(2);
  return v;
}

/// The arm seen through KDL's solvers, with their workspaces allocated once.
class KdlArm {
 public:
  KdlArm(const SerialArmModel<N>& model)
      : chain_(kdl_chain(model)),
        fk_(chain_),
        jac_solver_(chain_),
        jac_dot_solver_(chain_),
        dyn_(chain_, to_kdl(model.gravity_vector())),
        armature_(model.armature()),
        q_(N),
        g_(N),
        c_(N),
        qv_(N),
        jacobian_(N),
        mass_(N) {}
  KdlArm(const KdlArm&) = delete;  // the solvers keep a reference to the chain
  KdlArm& operator=(const KdlArm&) = delete;

  /// Everything both laws need at q: the tool frame, J (base axes, at the tool), M (with
  /// the armature on its diagonal) and g.
  void update(const Vec& q) {
    for (int j = 0; j < N; ++j) q_(static_cast<unsigned>(j)) = q(j);
    fk_.JntToCart(q_, frame_);
    jac_solver_.JntToJac(q_, jacobian_);
    dyn_.JntToMass(q_, mass_);
    dyn_.JntToGravity(q_, g_);
    J_ = jacobian_.data;
    M_ = mass_.data;
    M_.diagonal() += armature_;
    g_vec_ = g_.data;
  }
  /// C(q, q') q' and J'(q, q') q' (base axes, at the tool) at the q of the last update().
  void update_rates(const Vec& qd) {
    for (int j = 0; j < N; ++j) {
      qv_.q(static_cast<unsigned>(j)) = q_(static_cast<unsigned>(j));
      qv_.qdot(static_cast<unsigned>(j)) = qd(j);
    }
    dyn_.JntToCoriolis(q_, qv_.qdot, c_);
    jac_dot_solver_.JntToJacDot(qv_, jdot_qdot_);
    c_vec_ = c_.data;
  }

  [[nodiscard]] const KDL::Frame& frame() const { return frame_; }
  [[nodiscard]] const Jac& jacobian() const { return J_; }
  [[nodiscard]] const Mat& mass() const { return M_; }
  [[nodiscard]] const Vec& gravity() const { return g_vec_; }
  [[nodiscard]] const Vec& coriolis() const { return c_vec_; }
  [[nodiscard]] Vec6 jdot_qdot() const { return to_eigen(jdot_qdot_); }

 private:
  KDL::Chain chain_;
  KDL::ChainFkSolverPos_recursive fk_;
  KDL::ChainJntToJacSolver jac_solver_;
  KDL::ChainJntToJacDotSolver jac_dot_solver_;
  KDL::ChainDynParam dyn_;
  Vec armature_;
  KDL::JntArray q_, g_, c_;
  KDL::JntArrayVel qv_;
  KDL::Jacobian jacobian_;
  KDL::JntSpaceInertiaMatrix mass_;
  KDL::Frame frame_;
  KDL::Twist jdot_qdot_;
  Jac J_;
  Mat M_;
  Vec g_vec_, c_vec_;
};

/// One state of the comparison: the measurement, the target (as KDL sees it and as the
/// laws' reference vectors pack it).
struct Sample {
  Vector<double, 2 * N> y;  ///< [q, q']
  KDL::Frame target;
  Vec6 twist, acceleration;                  ///< the target's, base coordinates
  Vector<double, 12> impedance_reference;    ///< [p_d; w_R; v_d; w_d]
  Vector<double, 18> operational_reference;  ///< ... ; a_d; alpha_d
};

/// D = 2 zeta Lambda^(1/2) (Lambda^(-1/2) K Lambda^(-1/2))^(1/2) Lambda^(1/2): each mode of
/// Lambda e'' + D e' + K e = 0 critically damped for zeta = 1 (Albu-Schaeffer et al., 2003).
Mat6 double_diagonalization_damping(const Mat6& lambda_in, const Vec6& K, double zeta) {
  const Mat6 lambda = 0.5 * (lambda_in + lambda_in.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat6> es(lambda);
  const Vec6 ev = es.eigenvalues().cwiseMax(0.0);
  const Mat6 V = es.eigenvectors();
  const Mat6 root = V * ev.cwiseSqrt().asDiagonal() * V.transpose();
  const Vec6 inv_sqrt = ev.unaryExpr([](double v) { return v > 0.0 ? 1.0 / std::sqrt(v) : 0.0; });
  const Mat6 inv_root = V * inv_sqrt.asDiagonal() * V.transpose();
  Mat6 c = inv_root * K.asDiagonal() * inv_root;
  c = 0.5 * (c + c.transpose()).eval();
  const Eigen::SelfAdjointEigenSolver<Mat6> ec(c);
  const Mat6 c_root = ec.eigenvectors() * ec.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
                      ec.eigenvectors().transpose();
  return 2.0 * zeta * root * c_root * root;
}

Vec clip(const Vec& u, const Vec& u_max) {
  Vec out = u;
  for (int j = 0; j < N; ++j)
    if (u_max(j) > 0.0) out(j) = std::clamp(u(j), -u_max(j), u_max(j));
  return out;
}

/// Cartesian impedance through KDL: F = K e + D e', tau = J^T F + g + N^T tau_0.
Vec kdl_impedance(KdlArm& arm, const Sample& s, const CartesianImpedanceGains<double, N>& gains) {
  const Vec q = s.y.head<N>(), qd = s.y.tail<N>();
  arm.update(q);
  const Jac& J = arm.jacobian();
  const Vec6 e = to_eigen(KDL::diff(arm.frame(), s.target));
  const Vec6 e_dot = s.twist - J * qd;
  const Eigen::LDLT<Mat> m_ldlt(arm.mass());
  const Matrix<double, N, 6> m_inv_jt = m_ldlt.solve(J.transpose());
  const Eigen::LDLT<Mat6> a_ldlt(Mat6(J * m_inv_jt));
  const Mat6 D = (gains.damping.array() > 0.0).any()
                     ? Mat6(gains.damping.asDiagonal())
                     : double_diagonalization_damping(a_ldlt.solve(Mat6::Identity()),
                                                      gains.stiffness, gains.damping_ratio);
  const Vec6 F = gains.stiffness.cwiseProduct(e) + D * e_dot;
  const Vec tau0 = gains.nullspace_stiffness.cwiseProduct(gains.posture - q) -
                   gains.nullspace_damping.cwiseProduct(qd);
  const Vec6 projected = a_ldlt.solve(Vec6(m_inv_jt.transpose() * tau0));
  const Vec tau = J.transpose() * F + arm.gravity() + tau0 - J.transpose() * projected;
  return clip(tau, gains.u_max);
}

/// Operational space through KDL: F = Lambda (a* - J'q'), tau = J^T F + C q' + g + N^T tau_0.
Vec kdl_operational_space(KdlArm& arm, const Sample& s,
                          const OperationalSpaceGains<double, N>& gains) {
  const Vec q = s.y.head<N>(), qd = s.y.tail<N>();
  arm.update(q);
  arm.update_rates(qd);
  const Jac& J = arm.jacobian();
  const Vec6 e = to_eigen(KDL::diff(arm.frame(), s.target));
  const Vec6 e_dot = s.twist - J * qd;
  const Vec6 a_star = s.acceleration + gains.kd.cwiseProduct(e_dot) + gains.kp.cwiseProduct(e);
  const Eigen::LDLT<Mat> m_ldlt(arm.mass());
  const Matrix<double, N, 6> m_inv_jt = m_ldlt.solve(J.transpose());
  const Eigen::LDLT<Mat6> a_ldlt(Mat6(J * m_inv_jt));
  const Vec6 F = a_ldlt.solve(Vec6(a_star - arm.jdot_qdot()));
  const Vec tau0 = gains.nullspace_stiffness.cwiseProduct(gains.posture - q) -
                   gains.nullspace_damping.cwiseProduct(qd);
  const Vec6 projected = a_ldlt.solve(Vec6(m_inv_jt.transpose() * tau0));
  const Vec tau =
      J.transpose() * F + arm.coriolis() + arm.gravity() + tau0 - J.transpose() * projected;
  return clip(tau, gains.u_max);
}

/// The mean CPU time per call of `call(k)` over the samples (microseconds).
template <class Call>
double time_per_call(int n, Call&& call) {
  const double t0 = thread_seconds();
  for (int k = 0; k < n; ++k) call(k);
  return 1e6 * (thread_seconds() - t0) / n;
}

/// The last step held its command (a fault other than clipping to the torque limits).
bool held(const FaultStatus& f) { return f.last != Fault::none && f.last != Fault::saturated; }

double relative_difference(const Vec& a, const Vec& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

std::string number(double v, const char* format = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

/// One law's row: both times, rtmanip's target beside its time, the ratio, the largest
/// relative torque difference and how many states clip a torque to its limit.
std::string law_json(double rt_us, double kdl_us, double diff, double target_us, int clipped) {
  return "{\"rtmanip_us\": " + number(rt_us) + ", \"rtmanip_target_us\": " + number(target_us) +
         ", \"kdl_us\": " + number(kdl_us) + ", \"kdl_over_rtmanip\": " + number(kdl_us / rt_us) +
         ", \"max_relative_torque_difference\": " + number(diff, "%.3g") +
         ", \"clipped_states\": " + std::to_string(clipped) + "}";
}

}  // namespace

int main(int argc, char** argv) {
  int repetitions = 5;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--repetitions") == 0)
      repetitions = std::max(1, std::atoi(argv[i + 1]));

  const std::string dir = std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/";
  const SerialArmModel<N> model = make_serial_arm_model<N>(io::load_urdf(dir + "panda.urdf"))
                                      .model.with_gravity(Eigen::Vector3d(0.0, 0.0, -9.81));
  const Arm plant(model);
  const Vec q0(0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785);  // the press scenario's start
  Vec u_max;
  u_max << 87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0;

  // The gains of panda_press_impedance.yaml (the posture defaults to the start q0).
  CartesianImpedanceGains<double, N> impedance;
  impedance.stiffness << 2000.0, 2000.0, 500.0, 100.0, 100.0, 100.0;
  impedance.nullspace_damping.setConstant(2.0);
  impedance.posture = q0;
  impedance.u_max = u_max;
  CartesianImpedanceGains<double, N> diagonal = impedance;
  diagonal.damping = 2.0 * impedance.stiffness.cwiseSqrt();
  OperationalSpaceGains<double, N> osc;
  osc.kp.setConstant(400.0);
  osc.kd.setConstant(40.0);
  osc.nullspace_damping.setConstant(2.0);
  osc.posture = q0;
  osc.u_max = u_max;

  ImpedanceLaw rt_impedance(impedance, 1e-3, plant), rt_diagonal(diagonal, 1e-3, plant);
  OscLaw rt_osc(osc, 1e-3, plant);

  // The states, redrawn where either law regularises its task inertia.
  const int n = 1000;
  std::mt19937 gen(20241225);
  auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(gen);
  };
  const Vec lo = model.position_lower(), hi = model.position_upper();
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(n));
  int redrawn = 0;
  while (static_cast<int>(samples.size()) < n) {
    Sample s;
    for (int j = 0; j < N; ++j) {
      s.y(j) = uniform(lo(j), hi(j));
      s.y(N + j) = uniform(-0.3, 0.3);
    }
    const Placement<double> tool = plant.task_frame(s.y.head<N>()).pose;
    CartesianSample<double> t;
    const Eigen::Vector3d dw(uniform(-0.05, 0.05), uniform(-0.05, 0.05), uniform(-0.05, 0.05));
    const Eigen::Vector3d w_r = rotation_log(Eigen::Matrix3d(rotation_exp(dw) * tool.R));
    t.pose.R = rotation_exp(w_r);  // the rotation the laws rebuild from their reference
    t.pose.p =
        tool.p + Eigen::Vector3d(uniform(-0.01, 0.01), uniform(-0.01, 0.01), uniform(-0.01, 0.01));
    for (int i = 0; i < 6; ++i) {
      t.velocity(i) = i < 3 ? uniform(-0.05, 0.05) : uniform(-0.1, 0.1);
      t.acceleration(i) = i < 3 ? uniform(-0.5, 0.5) : uniform(-1.0, 1.0);
    }
    s.target = to_kdl(t.pose);
    s.twist = t.velocity;
    s.acceleration = t.acceleration;
    s.impedance_reference = cartesian_impedance_reference(t);
    s.impedance_reference.segment<3>(3) = w_r;
    s.operational_reference = operational_space_reference(t);
    s.operational_reference.segment<3>(3) = w_r;
    (void)rt_impedance.step(s.y, s.impedance_reference);
    (void)rt_osc.step(s.y, s.operational_reference);
    if (rt_impedance.singular() || rt_osc.singular() || held(rt_impedance.faults()) ||
        held(rt_osc.faults())) {
      ++redrawn;
      continue;
    }
    samples.push_back(s);
  }

  KdlArm kdl(model);
  std::vector<Vec> rt_out(static_cast<std::size_t>(n)), kdl_out(static_cast<std::size_t>(n));
  struct Row {
    double rt_us = 1e300, kdl_us = 1e300, diff = 0.0;
    int clipped = 0;
  };
  auto compare = [&](Row& row) {
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      row.diff = std::max(row.diff, relative_difference(kdl_out[i], rt_out[i]));
      if ((rt_out[i].cwiseAbs().array() >= u_max.array() * (1.0 - 1e-15)).any()) ++row.clipped;
    }
  };
  Row rows[3];
  for (int rep = 0; rep < repetitions; ++rep) {
    rows[0].rt_us = std::min(rows[0].rt_us, time_per_call(n, [&](int k) {
                               const Sample& s = samples[static_cast<std::size_t>(k)];
                               rt_out[static_cast<std::size_t>(k)] =
                                   rt_impedance.step(s.y, s.impedance_reference);
                             }));
    rows[0].kdl_us = std::min(rows[0].kdl_us, time_per_call(n, [&](int k) {
                                kdl_out[static_cast<std::size_t>(k)] = kdl_impedance(
                                    kdl, samples[static_cast<std::size_t>(k)], impedance);
                              }));
    compare(rows[0]);
    rows[1].rt_us = std::min(rows[1].rt_us, time_per_call(n, [&](int k) {
                               const Sample& s = samples[static_cast<std::size_t>(k)];
                               rt_out[static_cast<std::size_t>(k)] =
                                   rt_diagonal.step(s.y, s.impedance_reference);
                             }));
    rows[1].kdl_us = std::min(rows[1].kdl_us, time_per_call(n, [&](int k) {
                                kdl_out[static_cast<std::size_t>(k)] = kdl_impedance(
                                    kdl, samples[static_cast<std::size_t>(k)], diagonal);
                              }));
    compare(rows[1]);
    rows[2].rt_us = std::min(rows[2].rt_us, time_per_call(n, [&](int k) {
                               const Sample& s = samples[static_cast<std::size_t>(k)];
                               rt_out[static_cast<std::size_t>(k)] =
                                   rt_osc.step(s.y, s.operational_reference);
                             }));
    rows[2].kdl_us = std::min(rows[2].kdl_us, time_per_call(n, [&](int k) {
                                kdl_out[static_cast<std::size_t>(k)] = kdl_operational_space(
                                    kdl, samples[static_cast<std::size_t>(k)], osc);
                              }));
    compare(rows[2]);
  }
  const char* names[3] = {"cartesian_impedance_damping_ratio",
                          "cartesian_impedance_diagonal_damping", "operational_space"};
  for (int i = 0; i < 3; ++i) {
    if (!(rows[i].diff <= 1e-8)) {
      std::fprintf(stderr, "kdl_task_space: %s: KDL's torques differ from rtmanip's by %g\n",
                   names[i], rows[i].diff);
      return 1;
    }
    rows[i].clipped /= repetitions;
  }

  // The closed loop: the press scenario's path, plant and integrator.
  ContactEnvironment<double> table;
  table.plane_count = 1;
  table.point_count = 1;  // the tip
  table.planes[0].point = Eigen::Vector3d(0.0, 0.0, 0.59);
  table.planes[0].normal = Eigen::Vector3d::UnitZ();
  table.planes[0].stiffness = 50000.0;
  table.planes[0].damping = 500.0;
  table.planes[0].friction = 0.3;
  if (!table.validate().ok) return 1;
  const Arm arm = plant.with_contact(table);
  const double h = 1e-3;
  const int substeps = 1;
  const Placement<double> start = plant.task_frame(q0).pose;
  Placement<double> down = start, slid = start;
  down.p = Eigen::Vector3d(0.4635, 0.0, 0.57);
  slid.p = Eigen::Vector3d(0.4635, 0.10, 0.57);
  CartesianPath<double> path;
  path.reset(start, 0.2);
  if (!path.append(down, 1.0) || !path.append(down, 1.0) || !path.append(slid, 2.0)) return 1;
  const int warmup = 2200, timed = 2000;
  std::vector<Vector<double, 12>> refs(static_cast<std::size_t>(warmup + timed));
  for (int k = 0; k < warmup + timed; ++k)
    refs[static_cast<std::size_t>(k)] = cartesian_impedance_reference(path.at(k * h));
  ImpedanceLaw loop_law(impedance, h, plant);
  State x = Arm::make_state(q0);
  for (int k = 0; k < warmup; ++k) {
    const Vec u = loop_law.step(x, refs[static_cast<std::size_t>(k)]);
    advance<Rk4>(arm, k * h, x, u, h, substeps);
  }
  const State pressed = x;
  const ImpedanceLaw pressed_law = loop_law;
  std::vector<State> states(static_cast<std::size_t>(timed));
  double loop_us = 1e300;
  for (int rep = 0; rep < repetitions; ++rep) {
    x = pressed;
    loop_law = pressed_law;
    loop_us = std::min(loop_us, time_per_call(timed, [&](int k) {
                         const auto i = static_cast<std::size_t>(warmup + k);
                         const Vec u = loop_law.step(x, refs[i]);
                         advance<Rk4>(arm, static_cast<double>(warmup + k) * h, x, u, h, substeps);
                         states[static_cast<std::size_t>(k)] = x;
                       }));
  }
  int in_contact = 0;
  double f_min = 1e300, f_max = 0.0;
  for (const State& s : states) {
    const ContactSummary<double> c = arm.contact_summary(s);
    if (c.in_contact) ++in_contact;
    f_min = std::min(f_min, c.normal_force);
    f_max = std::max(f_max, c.normal_force);
  }
  if (in_contact != timed || loop_law.faults().count != 0) {
    std::fprintf(stderr, "kdl_task_space: the closed loop left the table (%d of %d samples)\n",
                 in_contact, timed);
    return 1;
  }

  std::printf(
      "{\"arm\": \"panda\", \"states\": %d, \"redrawn_near_singular\": %d, "
      "\"repetitions\": %d,\n",
      n, redrawn, repetitions);
  const double law_target_us = 3.0;
  for (int i = 0; i < 3; ++i)
    std::printf(
        " \"%s\": %s,\n", names[i],
        law_json(rows[i].rt_us, rows[i].kdl_us, rows[i].diff, law_target_us, rows[i].clipped)
            .c_str());
  std::printf(
      " \"closed_loop_in_contact\": {\"rtmanip_us_per_sample\": %s, "
      "\"target_us\": 10, \"samples\": %d, \"integrator\": \"rk4\", \"substeps\": %d, "
      "\"samples_in_contact\": %d, \"normal_force_n\": [%s, %s], \"peer\": "
      "\"none (KDL models no contact)\"}}\n",
      number(loop_us).c_str(), timed, substeps, in_contact, number(f_min).c_str(),
      number(f_max).c_str());
  return 0;
}
