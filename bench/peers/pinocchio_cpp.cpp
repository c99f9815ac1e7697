// Pinocchio's C++ API on the arms of bench_peers_rtmanip, so that the arm dynamics are also
// compared compiled code against compiled code (the Python bindings add a per-call cost).
// Built by bench/peers/run.sh against the headers of the pip package `pin` (not by CMake:
// the package lives in the script's virtual environment).
//
// Two inputs on stdin (whitespace-separated, written by peers.py):
//  * the 3-link arm from rtmanip's DH parameters:
//      n_links; per link: a alpha d theta_offset mass com(3) inertia_com(3x3, row major);
//      gravity(3); n_checks; per check: q(3) qd(3) qdd(3) u(3)
//  * "model" and a Pinocchio model built by Python's pinocchio.buildModelFromUrdf (so from the
//    same URDF as rtmanip's), joint by joint:
//      model n_joints; per joint: parent type [axis(3) for RU/PU] placement_R(3x3, row major)
//      placement_p(3) mass lever(3) inertia_about_lever(3x3, row major);
//      gravity(3) armature(n); n_checks; per check: q qd qdd u (n each)
//    type: RX RY RZ PX PY PZ RU (revolute about an unaligned axis) PU (prismatic).
// stdout: JSON with, per check, the mass matrix, RNEA, gravity and ABA results, and the
// CPU time per call (best of 5 repetitions) of rnea, crba and aba; for "model" inputs, crba
// and aba in both of Pinocchio's conventions (LOCAL, the default, and WORLD), the
// mass_matrix and forward_dynamics times being the faster of the two, and also gravity,
// computeCoriolisMatrix and the last joint's Jacobian (computeJointJacobians +
// getJointJacobian, LOCAL_WORLD_ALIGNED), computeRNEADerivatives and computeABADerivatives
// (values: dtau/dq, dtau/dv, dqdd/dq, dqdd/dv, M^-1) and computeJointTorqueRegressor (value:
// the N x 10N regressor, each joint's body parameters in toDynamicParameters order), each the
// smallest time per call over 400 batches of 500 calls. The DH input (the 3-link arm) also
// gives the two derivative algorithms' values and times by the same rule.
#include <time.h>

#include <algorithm>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

namespace {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <class F>
double best_seconds_per_call(long calls, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < 5; ++r) {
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

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string json(const Eigen::MatrixXd& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if (m.cols() == 1) {
      s += (i ? ", " : "") + num(m(i, 0));
      continue;
    }
    s += i ? ", [" : "[";
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += (j ? ", " : "") + num(m(i, j));
    s += "]";
  }
  return s + "]";
}

/// The derivative values at (q, qd, qdd) and (q, qd, u): JSON members (leading comma).
std::string derivative_values(const pinocchio::Model& model, pinocchio::Data& data,
                              const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                              const Eigen::VectorXd& qdd, const Eigen::VectorXd& u) {
  pinocchio::computeRNEADerivatives(model, data, q, qd, qdd);
  const Eigen::MatrixXd dq = data.dtau_dq, dv = data.dtau_dv;
  pinocchio::computeABADerivatives(model, data, q, qd, u);
  Eigen::MatrixXd minv = data.Minv;
  minv.triangularView<Eigen::StrictlyLower>() =
      minv.transpose().triangularView<Eigen::StrictlyLower>();
  return ", \"rnea_dtau_dq\": " + json(dq) + ", \"rnea_dtau_dv\": " + json(dv) +
         ", \"aba_ddq_dq\": " + json(data.ddq_dq) + ", \"aba_ddq_dv\": " + json(data.ddq_dv) +
         ", \"aba_minv\": " + json(minv);
}

/// The times of computeRNEADerivatives and computeABADerivatives (JSON members, leading comma).
std::string derivative_times(const pinocchio::Model& model, pinocchio::Data& data,
                             Eigen::VectorXd q, const Eigen::VectorXd& qd,
                             const Eigen::VectorXd& qdd, const Eigen::VectorXd& u, double& sink) {
  const double t_rd = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    pinocchio::computeRNEADerivatives(model, data, q, qd, qdd);
    sink += data.dtau_dq(0, 0);
  });
  const double t_ad = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    pinocchio::computeABADerivatives(model, data, q, qd, u);
    sink += data.ddq_dq(0, 0);
  });
  return ", \"rnea_derivatives\": " + num(t_rd) + ", \"aba_derivatives\": " + num(t_ad);
}

Eigen::Matrix3d rot_x(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// The checks and timings of an n-joint model read from "model" input (see the header).
int run_model_input() {
  int n = 0;
  if (!(std::cin >> n) || n < 1) {
    std::fprintf(stderr, "pinocchio_cpp: bad model input\n");
    return 1;
  }
  pinocchio::Model model;
  for (int i = 0; i < n; ++i) {
    int parent = 0;
    std::string type;
    std::cin >> parent >> type;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    if (type == "RU" || type == "PU") std::cin >> axis(0) >> axis(1) >> axis(2);
    Eigen::Matrix3d R, I;
    Eigen::Vector3d p, lever;
    double mass = 0.0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) std::cin >> R(r, c);
    std::cin >> p(0) >> p(1) >> p(2) >> mass >> lever(0) >> lever(1) >> lever(2);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) std::cin >> I(r, c);
    if (!std::cin) {
      std::fprintf(stderr, "pinocchio_cpp: bad joint %d\n", i + 1);
      return 1;
    }
    const pinocchio::SE3 placement(R, p);
    const auto pid = static_cast<pinocchio::JointIndex>(parent);
    const std::string name = "joint" + std::to_string(i + 1);
    pinocchio::JointIndex jid = 0;
    if (type == "RX")
      jid = model.addJoint(pid, pinocchio::JointModelRX(), placement, name);
    else if (type == "RY")
      jid = model.addJoint(pid, pinocchio::JointModelRY(), placement, name);
    else if (type == "RZ")
      jid = model.addJoint(pid, pinocchio::JointModelRZ(), placement, name);
    else if (type == "PX")
      jid = model.addJoint(pid, pinocchio::JointModelPX(), placement, name);
    else if (type == "PY")
      jid = model.addJoint(pid, pinocchio::JointModelPY(), placement, name);
    else if (type == "PZ")
      jid = model.addJoint(pid, pinocchio::JointModelPZ(), placement, name);
    else if (type == "RU")
      jid = model.addJoint(pid, pinocchio::JointModelRevoluteUnaligned(axis), placement, name);
    else if (type == "PU")
      jid = model.addJoint(pid, pinocchio::JointModelPrismaticUnaligned(axis), placement, name);
    else {
      std::fprintf(stderr, "pinocchio_cpp: unsupported joint type %s\n", type.c_str());
      return 1;
    }
    model.appendBodyToJoint(jid, pinocchio::Inertia(mass, lever, I), pinocchio::SE3::Identity());
  }
  Eigen::Vector3d g;
  std::cin >> g(0) >> g(1) >> g(2);
  model.gravity = pinocchio::Motion(g, Eigen::Vector3d::Zero());
  for (int i = 0; i < n; ++i) std::cin >> model.armature(i);
  pinocchio::Data data(model);
  int checks = 0;
  std::cin >> checks;
  std::string out = "{\"checks\": [";
  Eigen::VectorXd q(n), qd(n), qdd(n), u(n);
  Eigen::VectorXd q0, qd0, qdd0, u0;
  for (int c = 0; c < checks; ++c) {
    for (auto* v : {&q, &qd, &qdd, &u})
      for (int i = 0; i < n; ++i) std::cin >> (*v)(i);
    if (!std::cin) {
      std::fprintf(stderr, "pinocchio_cpp: bad check input\n");
      return 1;
    }
    if (c == 0) {
      q0 = q;
      qd0 = qd;
      qdd0 = qdd;
      u0 = u;
    }
    Eigen::MatrixXd m = pinocchio::crba(model, data, q);
    m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
    const Eigen::VectorXd tau = pinocchio::rnea(model, data, q, qd, qdd);
    const Eigen::VectorXd grav = pinocchio::computeGeneralizedGravity(model, data, q);
    const Eigen::VectorXd acc = pinocchio::aba(model, data, q, qd, u);
    const Eigen::VectorXd acc_world =
        pinocchio::aba(model, data, q, qd, u, pinocchio::Convention::WORLD);
    Eigen::MatrixXd mw = pinocchio::crba(model, data, q, pinocchio::Convention::WORLD);
    mw.triangularView<Eigen::StrictlyLower>() =
        mw.transpose().triangularView<Eigen::StrictlyLower>();
    const Eigen::MatrixXd cor = pinocchio::computeCoriolisMatrix(model, data, q, qd);
    pinocchio::computeJointJacobians(model, data, q);
    Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(6, n);
    pinocchio::getJointJacobian(model, data, static_cast<pinocchio::JointIndex>(n),
                                pinocchio::LOCAL_WORLD_ALIGNED, jac);
    const Eigen::MatrixXd reg = pinocchio::computeJointTorqueRegressor(model, data, q, qd, qdd);
    out += std::string(c ? ", " : "") + "{\"mass_matrix\": " + json(m) +
           ", \"mass_matrix_world\": " + json(mw) + ", \"rnea\": " + json(tau) +
           ", \"gravity\": " + json(grav) + ", \"forward_dynamics\": " + json(acc) +
           ", \"forward_dynamics_world\": " + json(acc_world) +
           ", \"coriolis_matrix\": " + json(cor) + ", \"last_link_jacobian\": " + json(jac) +
           ", \"joint_torque_regressor\": " + json(reg) +
           derivative_values(model, data, q, qd, qdd, u) + "}";
  }
  if (checks < 1) {
    std::fprintf(stderr, "pinocchio_cpp: no check points\n");
    return 1;
  }
  q = q0;
  double sink = 0.0;
  const double t_rnea = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += pinocchio::rnea(model, data, q, qd0, qdd0)(0);
  });
  const double t_crba_local = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += pinocchio::crba(model, data, q)(0, 0);
  });
  const double t_crba_world = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += pinocchio::crba(model, data, q, pinocchio::Convention::WORLD)(0, 0);
  });
  const double t_aba_local = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += pinocchio::aba(model, data, q, qd0, u0)(0);
  });
  const double t_aba_world = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += pinocchio::aba(model, data, q, qd0, u0, pinocchio::Convention::WORLD)(0);
  });
  const double t_grav = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += pinocchio::computeGeneralizedGravity(model, data, q)(0);
  });
  const double t_cor = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += pinocchio::computeCoriolisMatrix(model, data, q, qd0)(0, 0);
  });
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(6, n);
  const double t_jac = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    pinocchio::computeJointJacobians(model, data, q);
    pinocchio::getJointJacobian(model, data, static_cast<pinocchio::JointIndex>(n),
                                pinocchio::LOCAL_WORLD_ALIGNED, jac);
    sink += jac(0, 0);
  });
  const double t_reg = min_batch_seconds_per_call([&] {
    q(0) += 1e-9;
    sink += pinocchio::computeJointTorqueRegressor(model, data, q, qd0, qdd0)(0, 0);
  });
  out += "], \"time_s\": {\"rnea\": " + num(t_rnea) + ", \"coriolis_matrix\": " + num(t_cor) +
         ", \"last_link_jacobian\": " + num(t_jac) + ", \"joint_torque_regressor\": " + num(t_reg) +
         ", \"mass_matrix\": " + num(std::min(t_crba_local, t_crba_world)) +
         ", \"mass_matrix_local\": " + num(t_crba_local) +
         ", \"mass_matrix_world\": " + num(t_crba_world) +
         ", \"forward_dynamics\": " + num(std::min(t_aba_local, t_aba_world)) +
         ", \"forward_dynamics_local\": " + num(t_aba_local) +
         ", \"forward_dynamics_world\": " + num(t_aba_world) + ", \"gravity\": " + num(t_grav) +
         derivative_times(model, data, q0, qd0, qdd0, u0, sink) + "}, \"sink\": " + num(sink) + "}";
  std::printf("%s\n", out.c_str());
  return 0;
}

}  // namespace

int main() {
  std::string first;
  if (!(std::cin >> first)) {
    std::fprintf(stderr, "pinocchio_cpp: bad input\n");
    return 1;
  }
  if (first == "model") return run_model_input();
  const int n = std::atoi(first.c_str());
  if (n < 1) {
    std::fprintf(stderr, "pinocchio_cpp: bad input\n");
    return 1;
  }
  pinocchio::Model model;
  pinocchio::JointIndex parent = 0;
  pinocchio::SE3 distal = pinocchio::SE3::Identity();
  for (int i = 0; i < n; ++i) {
    double a, alpha, d, offset, mass;
    Eigen::Vector3d com;
    Eigen::Matrix3d inertia;
    std::cin >> a >> alpha >> d >> offset >> mass >> com(0) >> com(1) >> com(2);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) std::cin >> inertia(r, c);
    // Standard DH: the joint turns about z_{i-1}; link i's frame is
    // Rot_z(q + offset) Trans_z(d) Trans_x(a) Rot_x(alpha) from frame i-1.
    const pinocchio::SE3 placement =
        distal * pinocchio::SE3(rot_z(offset), Eigen::Vector3d::Zero());
    const auto jid = model.addJoint(parent, pinocchio::JointModelRZ(), placement,
                                    "joint" + std::to_string(i + 1));
    const Eigen::Matrix3d rx = rot_x(alpha);
    const Eigen::Vector3d p(a, 0.0, d);
    model.appendBodyToJoint(jid,
                            pinocchio::Inertia(mass, p + rx * com, rx * inertia * rx.transpose()),
                            pinocchio::SE3::Identity());
    distal = pinocchio::SE3(rx, p);
    parent = jid;
  }
  Eigen::Vector3d g;
  std::cin >> g(0) >> g(1) >> g(2);
  model.gravity = pinocchio::Motion(g, Eigen::Vector3d::Zero());
  pinocchio::Data data(model);

  int checks = 0;
  std::cin >> checks;
  std::string out = "{\"checks\": [";
  for (int c = 0; c < checks; ++c) {
    Eigen::VectorXd q(n), qd(n), qdd(n), u(n);
    for (auto* v : {&q, &qd, &qdd, &u})
      for (int i = 0; i < n; ++i) std::cin >> (*v)(i);
    if (!std::cin) {
      std::fprintf(stderr, "pinocchio_cpp: bad input\n");
      return 1;
    }
    Eigen::MatrixXd m = pinocchio::crba(model, data, q);
    m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
    const Eigen::VectorXd tau = pinocchio::rnea(model, data, q, qd, qdd);
    const Eigen::VectorXd grav = pinocchio::computeGeneralizedGravity(model, data, q);
    const Eigen::VectorXd acc = pinocchio::aba(model, data, q, qd, u);
    out += std::string(c ? ", " : "") + "{\"mass_matrix\": " + json(m) +
           ", \"rnea\": " + json(tau) + ", \"gravity\": " + json(grav) +
           ", \"forward_dynamics\": " + json(acc) + derivative_values(model, data, q, qd, qdd, u) +
           "}";
  }

  Eigen::VectorXd q(n), qd(n), qdd(n), u(n);
  q << 0.1, 0.2, 0.3;
  qd << 0.4, -0.5, 0.6;
  qdd << 1.0, 2.0, -3.0;
  u << 10.0, 50.0, 20.0;
  double sink = 0.0;
  const long calls = 200000;
  const double t_rnea = best_seconds_per_call(calls, [&] {
    q(0) += 1e-9;
    sink += pinocchio::rnea(model, data, q, qd, qdd)(0);
  });
  const double t_crba = best_seconds_per_call(calls, [&] {
    q(0) += 1e-9;
    sink += pinocchio::crba(model, data, q)(0, 0);
  });
  const double t_aba = best_seconds_per_call(calls, [&] {
    q(0) += 1e-9;
    sink += pinocchio::aba(model, data, q, qd, u)(0);
  });
  out += "], \"time_s\": {\"rnea\": " + num(t_rnea) + ", \"mass_matrix\": " + num(t_crba) +
         ", \"forward_dynamics\": " + num(t_aba) +
         derivative_times(model, data, q, qd, qdd, u, sink) + "}, \"sink\": " + num(sink) + "}";
  std::printf("%s\n", out.c_str());
  return 0;
}
