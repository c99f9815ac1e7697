/* Cortex-M4 object, compiled as C11: the C API of include/rtmanip/c/rtmanip.h in a loop, the
 * storage static and the controllers float. */
#include "rtmanip/c/rtmanip.h"

static rtmanip_modified_pid_f_storage pid_storage;
static rtmanip_bilateral_pd_f_storage pd_storage;

float rtmanip_mcu_c_api_demo(int steps) {
  rtmanip_modified_pid_params_f pp;
  rtmanip_bilateral_pd_params_f bp;
  rtmanip_status status = RTMANIP_OK;
  rtmanip_modified_pid_f* pid;
  rtmanip_bilateral_pd_f* pd;
  float y = 0.0f, acc = 0.0f, u[2] = {0.0f, 0.0f};
  int k;

  rtmanip_modified_pid_f_default_params(&pp);
  pp.kp = 2.0f;
  pp.ki = 1.0f;
  pp.kd = 0.1f;
  pid = rtmanip_modified_pid_f_create(&pid_storage, sizeof pid_storage, &pp, 1e-3f, &status);
  rtmanip_bilateral_pd_f_default_params(&bp);
  bp.kp = 1.3f;
  bp.kd = 0.17f;
  bp.alpha = 0.1f;
  pd = rtmanip_bilateral_pd_f_create(&pd_storage, sizeof pd_storage, &bp, 1e-3f, &status);
  if (pid == 0 || pd == 0) return -1.0f;
  for (k = 0; k < steps; ++k) {
    const float m[4] = {0.0f, y, 0.0f, 0.0f};
    const float v = rtmanip_modified_pid_f_step(pid, y, 1.0f);
    y += 1e-3f * v; /* an integrator plant */
    rtmanip_bilateral_pd_f_step(pd, m, u);
    acc += u[1];
  }
  return y + acc + (float)rtmanip_modified_pid_f_faults(pid).count;
}
