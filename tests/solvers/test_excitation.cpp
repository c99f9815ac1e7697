// Excitation trajectories (rtmanip/solvers/excitation.hpp) on the seed 001 arm and a planar
// two-link arm:
//   - the design stays within every limit at every instant of a 1 kHz sampling of its
//     period (through the fourier reference a run evaluates), and starts and ends at rest;
//   - its condition number is lower than its random start's and than every one of 20
//     random trajectories of the same form held to the same limits (each scaled until its
//     tightest limit is just met), and it is the condition excitation_condition gives;
//   - identification along it (noise-free, solvers/identification.hpp) recovers the base
//     parameters to 1e-8;
//   - bad options are refused naming the option: a start outside the limits less the
//     margin, a missing or non-positive limit, too few harmonics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "../serial_arm/arms.hpp"
#include "sum_of_sines.hpp"
#include "rtmanip/core/reference.hpp"
#include "rtmanip/models/serial_arm_seeds.hpp"
#include "rtmanip/solvers/excitation.hpp"
#include "rtmanip/solvers/identification.hpp"

namespace {

using namespace rtmanip;
using namespace rtmanip::test;
using solvers::ExcitationDesign;
using solvers::ExcitationOptions;

ExcitationOptions options(int joints) {
  ExcitationOptions o;
  o.base_frequency_hz = 0.2;
  o.harmonics = 4;
  o.samples = 100;
  o.limit_samples = 2000;
  o.position_range = 1.0;
  o.velocity_limit = Eigen::VectorXd::Constant(joints, 1.5);
  o.acceleration_limit = Eigen::VectorXd::Constant(joints, 6.0);
  o.max_evaluations = 400;
  return o;
}

/// The design as the run's fourier reference.
template <int N>
struct Evaluated {
  std::vector<double> a, b;
  ReferenceSignal<double, N> signal;
  explicit Evaluated(const ExcitationDesign& d) {
    const auto L = static_cast<int>(d.a.cols());
    for (int i = 0; i < N; ++i)
      for (int l = 0; l < L; ++l) {
        a.push_back(d.a(i, l));
        b.push_back(d.b(i, l));
      }
    ReferenceSpec<double, N> s;
    s.shape = ReferenceShape::fourier;
    s.from = d.from;
    s.to = d.from;
    s.base_frequency_hz = d.base_frequency_hz;
    s.harmonics = L;
    s.fourier_a = a;
    s.fourier_b = b;
    signal = ReferenceSignal<double, N>(s);
  }
};

template <int N>
void check_design(const SerialArmModel<N>& arm, const Eigen::VectorXd& from) {
  const ExcitationOptions o = options(N);
  const ExcitationDesign d = solvers::design_excitation(arm, from, o);
  const Evaluated<N> e(d);
  const double T = 1.0 / o.base_frequency_hz;
  // Within every limit at 1 kHz (not the design's own instants).
  for (int k = 0; k <= static_cast<int>(T * 1000); ++k) {
    const auto v = e.signal.at(1e-3 * k);
    for (int i = 0; i < N; ++i) {
      ASSERT_GE(v.value(i), d.lower(i)) << k;
      ASSERT_LE(v.value(i), d.upper(i)) << k;
      ASSERT_LE(std::abs(v.rate(i)), o.velocity_limit(i)) << k;
      ASSERT_LE(std::abs(v.acceleration(i)), o.acceleration_limit(i)) << k;
    }
  }
  // At rest at both ends.
  for (double t : {1e-12, T}) {
    const auto v = e.signal.at(t);
    EXPECT_LT(v.rate.norm() + v.acceleration.norm(), 1e-10) << t;
    EXPECT_LT((v.value - d.from).norm(), 1e-10) << t;
  }
  // Better conditioned than its start and than random trajectories of the same limits.
  const solvers::BaseParameterSet base = solvers::base_parameters(arm, o.base);
  EXPECT_NEAR(
      solvers::excitation_condition<N>(arm, base, d.from, d.a, d.b, d.base_frequency_hz, o.samples),
      d.condition, 1e-9 * d.condition);
  EXPECT_LT(d.condition, d.initial_condition);
  std::mt19937 gen(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double best_random = std::numeric_limits<double>::infinity();
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::MatrixXd A(N, o.harmonics), B(N, o.harmonics);
    for (int i = 0; i < N; ++i) {
      double sa = 0, sb = 0;
      for (int l = 1; l < o.harmonics; ++l) {
        A(i, l) = u(gen);
        B(i, l) = u(gen);
        sa += A(i, l);
        sb += (l + 1) * B(i, l);
      }
      A(i, 0) = -sa;
      B(i, 0) = -sb;
    }
    // Scale to the tightest limit: velocity and acceleration scale with the coefficients,
    // the excursion from `from` too.
    ExcitationDesign r = d;
    r.a = A;
    r.b = B;
    const Evaluated<N> er(r);
    double ratio = 0;
    for (int k = 0; k < 2000; ++k) {
      const auto v = er.signal.at(T * (k + 0.5) / 2000);
      for (int i = 0; i < N; ++i) {
        ratio = std::max(ratio, std::abs(v.rate(i)) / o.velocity_limit(i));
        ratio = std::max(ratio, std::abs(v.acceleration(i)) / o.acceleration_limit(i));
        const double dq = v.value(i) - d.from(i);
        ratio = std::max(ratio,
                         dq > 0 ? dq / (d.upper(i) - d.from(i)) : -dq / (d.from(i) - d.lower(i)));
      }
    }
    const double c = solvers::excitation_condition<N>(arm, base, d.from, A / ratio, B / ratio,
                                                      d.base_frequency_hz, o.samples);
    best_random = std::min(best_random, c);
  }
  std::printf(
      "condition: designed %.4g, its start %.4g, best of 20 random %.4g (%d evaluations, "
      "%s)\n",
      d.condition, d.initial_condition, best_random, d.evaluations, d.status.c_str());
  EXPECT_LT(d.condition, best_random);

  // Identification along it, noise-free, recovers the base parameters.
  const solvers::JointRecord rec = test::record_along(
      arm, static_cast<int>(T * 200) + 1, 5e-3,
      [&](double t, Vector<double, N>& q, Vector<double, N>& qd, Vector<double, N>& qdd) {
        const auto v = e.signal.at(t);
        q = v.value;
        qd = v.rate;
        qdd = v.acceleration;
      });
  solvers::IdentificationOptions io;
  io.cutoff_hz = 0;
  io.margin = 0;
  const solvers::Identification id = solvers::identify(arm, rec, io);
  EXPECT_LT((id.fit.estimate - id.model_value).cwiseAbs().maxCoeff(),
            1e-8 * id.model_value.cwiseAbs().maxCoeff());
}

TEST(Excitation, Seed001ArmWithinLimitsAtRestBetterThanRandom) {
  const SerialArmModel<3> arm(seed001_arm_spec(ArmatureArmParams<double>{}));
  check_design(arm, Eigen::Vector3d(0.2, 0.4, -0.3));
}

TEST(Excitation, PlanarArmWithinLimitsAtRestBetterThanRandom) {
  check_design(planar_two_link(9.81, 0.01, 0.2), Eigen::Vector2d(0.1, 0.5));
}

TEST(Excitation, RefusesOptionsItCannotMeet) {
  const SerialArmModel<2> arm = planar_two_link(9.81, 0.01, 0.2);
  const auto refusal = [&](const ExcitationOptions& o, const Eigen::VectorXd& from) {
    try {
      (void)solvers::design_excitation(arm, from, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ExcitationOptions o = options(2);
  o.position_range = 0.0;
  EXPECT_EQ(refusal(o, Eigen::Vector2d(0, 0)).rfind("position_range:", 0), 0u);
  o = options(2);
  o.acceleration_limit.resize(0);
  EXPECT_EQ(refusal(o, Eigen::Vector2d(0, 0)).rfind("acceleration_limit:", 0), 0u);
  o = options(2);
  o.velocity_limit(1) = -1.0;
  EXPECT_NE(refusal(o, Eigen::Vector2d(0, 0)).find("velocity_limit: joint 2"), std::string::npos);
  o = options(2);
  o.harmonics = 1;
  EXPECT_EQ(refusal(o, Eigen::Vector2d(0, 0)).rfind("harmonics:", 0), 0u);
  // The Panda's joint 4 lies in [-3.0718, -0.0698]: 0 is outside it.
  const SerialArmModel<7> panda = panda_from_urdf();
  o = options(7);
  try {
    (void)solvers::design_excitation(panda, Eigen::VectorXd::Zero(7), o);
    ADD_FAILURE() << "a start outside the limits was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("from: joint 4 at 0 is not inside"), std::string::npos)
        << e.what();
  }
}

}  // namespace
