#pragma once
// The paper scenarios of config/ as plain numbers, for targets without rtmanip::solvers
// (the Cortex-M4 build) and for the host float-vs-double test. Every literal was printed with
// 17 significant digits from the double computation named next to it; the host test
// embedded_float_vs_double (PaperData.*) recomputes each one and fails if they drift apart.
// Header-only, no allocation: usable on the MCU with float or double.
#include <numbers>

#include "rtmanip/core/deadbeat.hpp"
#include "rtmanip/control/bilateral_pd.hpp"
#include "rtmanip/control/feedback_linearization.hpp"
#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/control/near_min_time.hpp"
#include "rtmanip/models/armature_arm.hpp"
#include "rtmanip/models/dh_arm.hpp"
#include "rtmanip/models/flexible_link.hpp"
#include "rtmanip/models/tendon_master_slave.hpp"

namespace rtmanip::embedded {

// ---- config/flexible_link/position_pid.yaml (seed 000, Section 7) ------------------------
inline constexpr double kFlexibleLinkSampleTime = 1e-3;              // s
inline constexpr double kFlexibleLinkSetpoint = 0.7853981633974483;  // rad (45 deg)
inline constexpr double kFlexibleLinkDuration = 10.0;                // s

/// Table 1 as read in the README: rho, E, I, A, length 1 m, hub inertia, end mass and inertia.
template <class S>
[[nodiscard]] FlexibleLinkParams<S> flexible_link_params() noexcept {
  FlexibleLinkParams<S> p;
  p.rho = S(7.9e3);
  p.E = S(1.93e11);
  p.I = S(6.6133e-12);
  p.A = S(0.3723e-4);
  p.length = S(1.0);
  p.hub_inertia = S(6.5081e-4);
  p.end_mass = S(3.21640e-3);
  p.end_inertia = S(2.80346e-9);
  p.g = S(9.81);
  p.shortening = Shortening::paper;
  return p;
}

/// solvers::flexible_link_modal_data<2>(solvers::paper_table1(1, 1, Shortening::paper))
/// (default FlexibleModesOptions), the two assumed modes of the scenario.
template <class S>
[[nodiscard]] FlexibleLinkModalData<2, S> flexible_link_modal_data() noexcept {
  FlexibleLinkModalData<2, S> d;
  d.alpha << S(1.855116000172552), S(4.6458229488831693);
  d.coefficients << S(1), S(1),                          //
      S(-1.3620397068215149), S(-0.98191076271478639),   //
      S(-0.99999999999999978), S(-0.99999999999996914),  //
      S(1.3620397068215151), S(0.98191076271481825);
  d.mass << S(0.52825622106239056), S(0.016098761217457184),  //
      S(0.016098761217457184), S(0.27518244704395617);
  d.first_moment << S(0.22417566352617793), S(0.032759096658287336);
  d.mass_integral << S(0.30845520360367013), S(0.13261408296094268);
  d.stiffness << S(28.341647679734972), S(-1.9018886332901157e-12),  //
      S(-1.908938556272749e-12), S(578.93875947081733);
  d.tip_deflection << S(2.6838220823803463), S(-1.8649452222315328);
  d.tip_slope << S(3.708857182032097), S(-9.2812213070991181);
  d.slope_tension << S(0.83018934394252586), S(-0.13633562258392184),  //
      S(-0.13633562258392176), S(2.3577548157800701);
  d.slope_squared << S(8.3801483283229476), S(-9.3964571525391403),  //
      S(-9.3964571525391403), S(30.003614527182457);
  d.chord_shortening << S(0.69070799397547966), S(0.56831873374881081);
  return d;
}

/// The paper's modified PID gains (Kp 0.996, Ki 2.0462, Kd 0.7207, b 0.3, N 5000, Tustin).
template <class S>
[[nodiscard]] ModifiedPidParams<S> flexible_link_pid() noexcept {
  ModifiedPidParams<S> g;
  g.kp = S(0.9960);
  g.ki = S(2.0462);
  g.kd = S(0.7207);
  g.b = S(0.3);
  g.n = S(5000);
  g.derivative = PidDerivative::tustin;
  return g;
}

// ---- config/master_slave/sim2.yaml (seed 002, simulation 2) ------------------------------
inline constexpr double kMasterSlaveSampleTime = 1e-3;  // s
inline constexpr int kMasterSlaveSubsteps = 4;          // RK4 plant steps per sample
inline constexpr double kMasterSlaveDuration = 2.0;     // s
inline constexpr double kMasterSlaveTheta1Deg = 10.0;   // initial master link offset

template <class S>
[[nodiscard]] MasterSlaveParams<S> master_slave_params() noexcept {
  MasterSlaveParams<S> p;
  p.j1 = S(318.5e-6);
  p.jm = S(1152e-6);
  p.js = S(1152e-6);
  p.j2 = S(318.5e-6);
  p.km = S(70.6);
  p.ks = S(158.4);
  return p;
}

/// alpha 0.1 and eq. (18) with eq. (17)'s modal gain, zeta_d = 2, omega_d = 2 pi 5 rad/s:
/// master_slave::design_gains(master_slave_params<double>(), 0.1, 2.0, 2 pi 5).
template <class S>
[[nodiscard]] BilateralPdParams<S> master_slave_gains() noexcept {
  BilateralPdParams<S> g;
  g.kp = S(1.3193866610729004);
  g.kd = S(0.16798952716741061);
  g.alpha = S(0.1);
  return g;
}

// ---- config/armature_arm/sampled_1ms_exact.yaml (seed 001, sampled law at 1 ms) -----------
inline constexpr double kArmSampleTime = 1e-3;  // s
inline constexpr double kArmDuration = 2.0;     // s (= the trajectory's T)

template <class S>
[[nodiscard]] ArmatureArmParams<S> armature_arm_params() noexcept {
  using V = Vector<S, 3>;
  ArmatureArmParams<S> p;
  p.link2_length = S(0.5);
  p.link3_length = S(0.5);
  p.mass2 = S(10.0);
  p.mass3 = S(8.0);
  p.payload = S(0.0);
  p.gravity = S(9.81);
  p.resistance = V::Constant(S(1.6));
  p.inductance = V::Constant(S(0.0048));
  p.back_emf = V::Constant(S(0.19));
  p.torque_constant = V::Constant(S(0.19));
  p.rotor_inertia = V::Constant(S(2.0e-4));
  p.gear_ratio = V(S(62.55), S(107.81), S(53.65));
  p.joint_damping = V::Zero();
  return p;
}

/// k1 = 1000, k2 = 300, k3 = 10 on every joint, no voltage limit.
template <class S>
[[nodiscard]] FeedbackLinearizationGains<S, 3> armature_arm_gains() noexcept {
  FeedbackLinearizationGains<S, 3> g;
  g.k1 = Vector<S, 3>::Constant(S(1000));
  g.k2 = Vector<S, 3>::Constant(S(300));
  g.k3 = Vector<S, 3>::Constant(S(10));
  g.voltage_limit = Vector<S, 3>::Zero();
  return g;
}

/// q_i = (0, 1, 0.1) rad to q_f = (1.2, -0.5, 1.6) rad in T = 2 s.
template <class S>
[[nodiscard]] BlendedRampTrajectory<S, 3> armature_arm_trajectory() noexcept {
  return BlendedRampTrajectory<S, 3>{Vector<S, 3>(S(0), S(1), S(0.1)),
                                     Vector<S, 3>(S(1.2), S(-0.5), S(1.6)), S(2)};
}

// ---- config/near_min_time/case_a.yaml (seed 003, case A at T = 10 ms) ---------------------
inline constexpr double kNmtSampleTime = 0.010;  // s
inline constexpr int kNmtSubsteps = 10;          // RK4 plant steps per sample
inline constexpr double kNmtDuration = 2.0;      // s
inline constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Table 1, X_0: q = (-7.7, -24.8, 73.55) deg, q_dot = (2.03, 314.55, 1.41) deg/s.
template <class S>
[[nodiscard]] Vector<S, 6> nmt_initial_state() noexcept {
  Vector<S, 6> x;
  x << S(-7.7 * kDegToRad), S(-24.8 * kDegToRad), S(73.55 * kDegToRad), S(2.03 * kDegToRad),
      S(314.55 * kDegToRad), S(1.41 * kDegToRad);
  return x;
}

template <class S>
[[nodiscard]] NearMinTimeParams<S, 3> nmt_params() noexcept {
  NearMinTimeParams<S, 3> p;
  p.u_max = Vector<S, 3>(S(225.96), S(225.96), S(112.98));
  p.eta_max = S(0.999);
  p.scan_points = 200;
  p.bisection_iterations = 30;
  p.max_candidates = 4;
  p.selection = EtaSelection::torque_reversal;
  return p;
}

/// design_near_min_time(DhArm<3>(paper_three_link_params()), q_f = (0, 0, 90 deg), T = 10 ms,
/// rel_step 1e-6) in double: what the controller's step() reads (x_f, u_f, T and the
/// shifted-deadbeat polynomial K(eta) = K0 + eta K1 + eta^2 K2). A, B, Phi and Gamma are
/// design-time only and left zero.
template <class S>
[[nodiscard]] NearMinTimeDesign<S, 3> nmt_design() noexcept {
  NearMinTimeDesign<S, 3> d;
  d.x_f << S(0), S(0), S(1.5707963267948966), S(0), S(0), S(0);
  d.u_f << S(1.5777218104420236e-30), S(73.878919782979494), S(17.176943130921);
  d.sample_time = S(kNmtSampleTime);
  auto& db = d.deadbeat;
  db.indices.mu = {2, 2, 2};
  db.indices.rank = 6;
  db.indices.max_index = 2;
  db.indices.controllable = true;
  db.degree = 2;
  for (auto& c : db.coeff) c.setZero();
  db.coeff[0] << S(74174.097296549968), S(3.4056493256633045e-12), S(9.6800909007232603e-13),
      S(1112.6114594482499), S(5.1084739884945155e-14), S(1.452013635108487e-14),  //
      S(3.4056493256629438e-12), S(43805.862825809949), S(13062.340905719986),
      S(5.1084739884944189e-14), S(657.08794238714961), S(195.93511358579991),  //
      S(9.6800909007232401e-13), S(13062.340905719986), S(5280.1565378999958),
      S(1.452013635108487e-14), S(195.93511358579994), S(79.202348068499987);
  db.coeff[1] << S(-148348.19459309994), S(-6.811298651325819e-12), S(-1.9360181801446472e-12),
      S(-741.74097296549996), S(-3.4056493256628818e-14), S(-9.6800909007232455e-15),  //
      S(-6.8112986513258876e-12), S(-87611.725651619898), S(-26124.681811439972),
      S(-3.4056493256629487e-14), S(-438.05862825810004), S(-130.62340905720004),  //
      S(-1.936018180144648e-12), S(-26124.681811439972), S(-10560.313075799992),
      S(-9.6800909007232534e-15), S(-130.62340905720004), S(-52.801565379000017);
  db.coeff[2] << S(74174.097296549968), S(3.4056493256629095e-12), S(9.6800909007232361e-13),
      S(-370.87048648274987), S(-1.7028246628314368e-14), S(-4.8400454503616133e-15),  //
      S(3.4056493256629438e-12), S(43805.862825809949), S(13062.340905719986),
      S(-1.7028246628314699e-14), S(-219.02931412904957), S(-65.311704528599876),  //
      S(9.6800909007232401e-13), S(13062.340905719986), S(5280.1565378999958),
      S(-4.8400454503616141e-15), S(-65.311704528599876), S(-26.400782689499966);
  db.ok = true;
  d.ok = true;
  return d;
}

}  // namespace rtmanip::embedded
