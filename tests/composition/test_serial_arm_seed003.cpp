// The seed 003 arm on the general serial-arm model through the registries: each Table 3 case
// (config/near_min_time/case_{a,b,c}.yaml) run by the dh_arm entry (DhArm<3>) and by the
// serial_arm entry from the same arm as DH rows (SerialArmPlant<3>, the rows of
// serial_arm_spec_from_dh_arm), each with its own near-minimum-time design, at the three
// sample times. Both designs linearize exactly (rest_linearization, dual numbers), so the
// rise times agree to 1e-9 ms (by central differences they differed by up to 6e-8 ms).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "runner/registry.hpp"
#include "runner/units.hpp"
#include "rtmanip/models/serial_arm_dh.hpp"
#include "rtmanip/io/format.hpp"

namespace rtmanip::cli {
DhArmParams<3, double> read_dh_arm_params(const io::Params& m);  // src/entries/models/dh_arm.cpp
}

namespace {

using namespace rtmanip;

std::string num(double v) { return rtmanip::io::format_number(v, 17); }
template <class V>
std::string list(const V& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i));
  return s + "]";
}

/// The case's scenario with the arm given as serial_arm DH rows.
std::string as_serial_arm(const io::Scenario& sc) {
  const DhArmParams<3> p = cli::read_dh_arm_params(sc.model);
  const auto rows = dh_rows_from_dh_arm(p);
  std::string s = "name: " + sc.name +
                  "_serial\nsample_time_s: 0.010\nduration_s: 2.0\nintegrator: rk4\n"
                  "substeps: 10\nmodel:\n  type: serial_arm\n  gravity_m_s2: " +
                  list(p.gravity) + "\n  dh:\n";
  for (const auto& r : rows) {
    const auto& I = r.link.inertia;
    s += "    - {a_m: " + num(r.a) + ", alpha_rad: " + num(r.alpha) + ", d_m: " + num(r.d) +
         ", theta_rad: " + num(r.theta) + ", mass_kg: " + num(r.link.mass) +
         ", com_m: " + list(r.link.com) + ", inertia_kg_m2: [" + num(I(0, 0)) + ", " +
         num(I(1, 1)) + ", " + num(I(2, 2)) + ", " + num(I(0, 1)) + ", " + num(I(0, 2)) + ", " +
         num(I(1, 2)) + "]}\n";
  }
  const auto q0 = sc.model.numbers("initial_q_deg", 3),
             qd0 = sc.model.numbers("initial_qdot_deg_s", 3);
  Eigen::Vector3d q, qd;
  for (int i = 0; i < 3; ++i) {
    q(i) = q0[static_cast<std::size_t>(i)] * cli::kRadPerDeg;  // as the dh_arm entry reads them
    qd(i) = qd0[static_cast<std::size_t>(i)] * cli::kRadPerDeg;
  }
  s += "  initial_q: " + list(q) + "\n  initial_qdot: " + list(qd) + "\n";
  const io::Params& c = sc.controller;
  s += "controller:\n  type: near_min_time\n  u_max: " +
       list(Eigen::Vector3d(c.numbers("u_max", 3).data())) + "\n";
  const auto target = sc.root.child("reference").numbers("value", 3);
  s += "reference: {type: constant, value: " + list(Eigen::Vector3d(target.data())) + "}\n";
  return s;
}

double rise_time_ms(const io::Scenario& sc) {
  const auto job = cli::prepare("run", sc, cli::Options{});
  io::OutputSet discard{std::filesystem::path()};
  return job->execute(discard).metrics.at("rise_time_ms").get<double>();
}

TEST(SerialArmSeed003, Table3RiseTimesAgreeWithTheDhArmEntry) {
  for (const char* c : {"case_a", "case_b", "case_c"}) {
    const std::string file =
        std::string(RTMANIP_SOURCE_DIR) + "/config/near_min_time/" + c + ".yaml";
    const std::string serial = as_serial_arm(io::load_scenario(file));
    for (const char* T : {"0.010", "0.015", "0.020"}) {
      SCOPED_TRACE(std::string(c) + " at T = " + T);
      const std::vector<io::Override> at{io::parse_override(std::string("sample_time_s=") + T)};
      const double dh = rise_time_ms(io::load_scenario(file, at));
      const double sa = rise_time_ms(io::load_scenario_text(serial, "serial.yaml", at));
      std::printf("%s T = %s s: dh_arm %.12f ms, serial_arm %.12f ms, difference %.3g ms\n", c, T,
                  dh, sa, sa - dh);
      EXPECT_NEAR(sa, dh, 1e-9);
      EXPECT_GT(dh, 100.0);  // a move, not a degenerate run
    }
  }
}

}  // namespace
