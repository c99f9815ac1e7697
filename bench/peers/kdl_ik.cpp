// Inverse kinematics against KDL (Debian's liborocos-kdl-dev) in one run
// (bench/peers/run.sh): rtmanip's Levenberg-Marquardt (models/serial_arm_inverse_kinematics.hpp)
// and KDL's ChainIkSolverPos_LMA on the same chains, poses and tolerance. Prints one JSON
// object on stdout.
//
// The chains: the UR5 and the Panda of config/serial_arm/ through rtmanip's URDF reader; the
// KDL chain is built from the same model (each joint at its placement in the parent link,
// about its axis, then the tool), and its forward kinematics is checked against rtmanip's at
// the test points (the largest difference is printed; the run fails above 1e-12).
// The poses: 1000 per arm, the tool's pose at joint vectors drawn within the limits (fixed
// seed), so every one is reachable.
//   - cold: each solved from the same start (the limits' midpoint);
//   - warm: the joint vectors follow a path (each 0.02 rad per joint from the last, at most),
//     and each pose is solved from the previous solution, as a 1 ms loop would.
// Both solvers are asked for |dx| <= 1e-7 (position in m and rotation in rad; rtmanip's
// tolerance on sqrt(e^T e), KDL's eps on E = |L dx|^2 = 1e-14) with unit weights, at most 500
// iterations and no joint limits (KDL's LMA has none). KDL also stops where its gradient or
// its joint increment falls below eps_joints (1e-15), which it does short of 1e-10: so the
// success of a solve is the tool within 1e-6 of the pose, checked here with rtmanip's pose
// error on each solver's answer. Time: the CPU time of this thread per solve, the mean over
// the poses, best of the repetitions.
// Usage: kdl_ik [--repetitions N]
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>

#include "rtmanip/io/urdf.hpp"
#include "rtmanip/models/serial_arm_description.hpp"
#include "rtmanip/models/serial_arm_inverse_kinematics.hpp"

namespace {

using namespace rtmanip;

double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

KDL::Frame to_kdl(const Placement<double>& p) {
  return KDL::Frame(KDL::Rotation(p.R(0, 0), p.R(0, 1), p.R(0, 2), p.R(1, 0), p.R(1, 1), p.R(1, 2),
                                  p.R(2, 0), p.R(2, 1), p.R(2, 2)),
                    KDL::Vector(p.p(0), p.p(1), p.p(2)));
}

Placement<double> from_kdl(const KDL::Frame& f) {
  Placement<double> p;
  for (int i = 0; i < 3; ++i) {
    p.p(i) = f.p(i);
    for (int j = 0; j < 3; ++j) p.R(i, j) = f.M(i, j);
  }
  return p;
}

/// The KDL chain of the model: joint i at its placement in link i-1, about its axis (in
/// link i's frame, which at q = 0 is the placement's), then the tool.
template <int N>
KDL::Chain kdl_chain(const SerialArmModel<N>& m) {
  KDL::Chain chain;
  for (int i = 0; i < N; ++i) {
    const auto& j = m.spec().joints[static_cast<std::size_t>(i)];
    const Eigen::Vector3d axis = j.placement.R * j.axis;
    const KDL::Joint::JointType type =
        j.type == JointType::revolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis;
    const KDL::Joint joint("j" + std::to_string(i),
                           KDL::Vector(j.placement.p(0), j.placement.p(1), j.placement.p(2)),
                           KDL::Vector(axis(0), axis(1), axis(2)), type);
    chain.addSegment(KDL::Segment("l" + std::to_string(i), joint, to_kdl(j.placement)));
  }
  chain.addSegment(KDL::Segment("tool", KDL::Joint(KDL::Joint::None), to_kdl(m.spec().tip)));
  return chain;
}

struct Row {
  double us_per_solve = 1e300;
  int successes = 0;
  double mean_iterations = 0.0;
  double worst_error = 0.0;  ///< of the successful solves
};

template <int N>
std::string run_arm(const char* name, const SerialArmModel<N>& model, int repetitions) {
  using Vec = Vector<double, N>;
  SerialArmData<N> d;
  std::mt19937 gen(20241224);
  const int n = 1000;
  const Vec lo = model.position_lower(), hi = model.position_upper();
  auto within = [&](double a, double b, double l, double h) {
    return std::clamp(std::uniform_real_distribution<double>(a, b)(gen), l, h);
  };
  std::vector<Vec> cold_q(n), path_q(n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < N; ++j) cold_q[k](j) = within(lo(j), hi(j), lo(j), hi(j));
  path_q[0] = 0.5 * (lo + hi);
  for (int k = 1; k < n; ++k)
    for (int j = 0; j < N; ++j)
      path_q[k](j) = within(path_q[k - 1](j) - 0.02, path_q[k - 1](j) + 0.02, lo(j), hi(j));
  auto poses = [&](const std::vector<Vec>& qs) {
    std::vector<Placement<double>> out;
    for (const Vec& q : qs) {
      forward_kinematics(model, d, q);
      out.push_back(d.tip_frame);
    }
    return out;
  };
  const std::vector<Placement<double>> cold = poses(cold_q), warm = poses(path_q);
  const Vec mid = 0.5 * (lo + hi);

  // KDL on the same chain; its FK against rtmanip's.
  const KDL::Chain chain = kdl_chain(model);
  KDL::ChainFkSolverPos_recursive kdl_fk(chain);
  double fk_diff = 0.0;
  for (int k = 0; k < n; ++k) {
    KDL::JntArray q(N);
    for (int j = 0; j < N; ++j) q(j) = cold_q[k](j);
    KDL::Frame f;
    kdl_fk.JntToCart(q, f);
    fk_diff = std::max(fk_diff, pose_error(from_kdl(f), cold[k]).norm());
  }
  if (!(fk_diff <= 1e-12)) {
    std::fprintf(stderr, "kdl_ik: %s: the KDL chain's FK differs from rtmanip's by %g\n", name,
                 fk_diff);
    std::exit(1);
  }
  Eigen::Matrix<double, 6, 1> L = Eigen::Matrix<double, 6, 1>::Ones();
  // KDL's eps bounds E = |L dx|^2 (its documentation): 1e-14 is |dx| <= 1e-7.
  KDL::ChainIkSolverPos_LMA kdl(chain, L, 1e-14, 500, 1e-15);

  InverseKinematicsOptions<N> opt;
  opt.max_iterations = 500;
  opt.tolerance = 1e-7;
  opt.joint_limits = false;

  auto error_of = [&](const Vec& q, const Placement<double>& target) {
    forward_kinematics(model, d, q);
    return pose_error(d.tip_frame, target).norm();
  };
  auto solve_all = [&](const std::vector<Placement<double>>& targets, bool warm_start,
                       bool use_kdl) {
    Row row;
    for (int rep = 0; rep < repetitions; ++rep) {
      std::vector<Vec> answers(static_cast<std::size_t>(n));
      long iterations = 0;
      Vec seed = warm_start ? path_q[0] : mid;
      KDL::JntArray kq(N), kout(N);
      const double t0 = thread_seconds();
      for (int k = 0; k < n; ++k) {
        if (use_kdl) {
          for (int j = 0; j < N; ++j) kq(j) = seed(j);
          (void)kdl.CartToJnt(kq, to_kdl(targets[static_cast<std::size_t>(k)]), kout);
          for (int j = 0; j < N; ++j) answers[static_cast<std::size_t>(k)](j) = kout(j);
          iterations += kdl.lastNrOfIter;
        } else {
          const auto r =
              inverse_kinematics(model, d, targets[static_cast<std::size_t>(k)], seed, opt);
          answers[static_cast<std::size_t>(k)] = r.q;
          iterations += r.iterations;
        }
        if (warm_start) seed = answers[static_cast<std::size_t>(k)];
      }
      const double us = 1e6 * (thread_seconds() - t0) / n;
      row.us_per_solve = std::min(row.us_per_solve, us);
      row.successes = 0;
      row.worst_error = 0.0;
      for (int k = 0; k < n; ++k) {
        const double e =
            error_of(answers[static_cast<std::size_t>(k)], targets[static_cast<std::size_t>(k)]);
        if (e <= 1e-6) {
          ++row.successes;
          row.worst_error = std::max(row.worst_error, e);
        }
      }
      row.mean_iterations = static_cast<double>(iterations) / n;
    }
    return row;
  };
  auto json = [](const Row& r) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "{\"us_per_solve\": %.4g, \"successes\": %d, \"mean_iterations\": %.4g, "
                  "\"worst_error\": %.3g}",
                  r.us_per_solve, r.successes, r.mean_iterations, r.worst_error);
    return std::string(buf);
  };
  std::string s = std::string("\"") + name + "\": {\"poses\": " + std::to_string(n) +
                  ", \"kdl_fk_difference\": ";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", fk_diff);
  s += buf;
  s += ", \"cold\": {\"rtmanip\": " + json(solve_all(cold, false, false)) +
       ", \"kdl\": " + json(solve_all(cold, false, true)) + "}";
  s += ", \"warm\": {\"rtmanip\": " + json(solve_all(warm, true, false)) +
       ", \"kdl\": " + json(solve_all(warm, true, true)) + "}}";
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int repetitions = 3;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--repetitions") == 0)
      repetitions = std::max(1, std::atoi(argv[i + 1]));
  const std::string dir = std::string(RTMANIP_SOURCE_DIR) + "/config/serial_arm/";
  const SerialArmModel<6> ur5 = make_serial_arm_model<6>(io::load_urdf(dir + "ur5.urdf")).model;
  const SerialArmModel<7> panda = make_serial_arm_model<7>(io::load_urdf(dir + "panda.urdf")).model;
  std::printf("{%s,\n %s}\n", run_arm("ur5", ur5, repetitions).c_str(),
              run_arm("panda", panda, repetitions).c_str());
  return 0;
}
