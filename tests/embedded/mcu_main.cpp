// Cortex-M4 image: a few closed-loop samples of every controller on its simulated plant, all
// float, plus the C API from C. Linked with --gc-sections; run_embedded.cmake checks that no
// heap function (malloc, free, _sbrk, operator new/delete, ...) is referenced.
#include "mcu_units.hpp"
#include "paper_data.hpp"

namespace {
volatile float g_result = 0.0f;  // keeps every loop alive
volatile unsigned g_fault_count = 0;
}  // namespace

int main() {
  using namespace rtmanip;
  using namespace rtmanip::mcu;
  namespace e = rtmanip::embedded;
  constexpr int kSamples = 20;
  float acc = 0.0f;
  unsigned faults = 0;

  // Modified PID on the flexible link (seed 000).
  const float h_fl = float(e::kFlexibleLinkSampleTime);
  flexible_link_init();
  modified_pid_init();
  for (int k = 0; k < kSamples; ++k) {
    const float u = modified_pid_step(flexible_link_theta(), float(e::kFlexibleLinkSetpoint));
    flexible_link_advance(u, h_fl);
  }
  acc += flexible_link_theta();
  faults += modified_pid_fault_count();

  // Bilateral PD on the master-slave pair (seed 002).
  master_slave_init();
  bilateral_pd_init();
  for (int k = 0; k < kSamples; ++k) {
    const Vector<float, 2> u = bilateral_pd_step(master_slave_output());
    master_slave_advance(u, float(e::kMasterSlaveSampleTime), e::kMasterSlaveSubsteps);
  }
  acc += master_slave_output()(1);
  faults += bilateral_pd_fault_count();

  // Feedback linearisation on the armature-driven arm (seed 001).
  armature_arm_init();
  feedback_linearization_init();
  const float h_arm = float(e::kArmSampleTime);
  for (int k = 0; k < kSamples; ++k) {
    const Vector<float, 3> u = feedback_linearization_step(h_arm * float(k), armature_arm_output());
    armature_arm_advance(u, h_arm, 4);
  }
  acc += armature_arm_output()(0);
  faults += feedback_linearization_fault_count();

  // Near-minimum-time control of the DH arm (seed 003).
  dh_arm_init();
  near_min_time_init();
  for (int k = 0; k < kSamples; ++k) {
    const Vector<float, 3> u = near_min_time_step(dh_arm_state());
    dh_arm_advance(u, float(e::kNmtSampleTime), e::kNmtSubsteps);
  }
  acc += dh_arm_state()(2);
  faults += near_min_time_fault_count();

  // Plain PD (no plant: a constant measurement).
  pd_init();
  for (int k = 0; k < kSamples; ++k) acc += pd_step(0.1f, 0.0f, 0.2f);

  acc += rtmanip_mcu_c_api_demo(kSamples);

  g_result = acc;
  g_fault_count = faults;
  return 0;
}
