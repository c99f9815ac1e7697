/* The C API (include/rtmanip/c/rtmanip.h) from C11: the modified PID against values worked
 * out by hand from eqs. (20)-(22) for three samples, a bilateral PD step (eq. 4), bad storage
 * and parameters at creation, and the hold-and-fault behaviour for dt <= 0, NaN dt and a NaN
 * measurement. Exit status 0 when every check passes. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtmanip/c/rtmanip.h"

static int failures = 0;

#define CHECK(cond)                                             \
  do {                                                          \
    if (!(cond)) {                                              \
      ++failures;                                               \
      printf("%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
    }                                                           \
  } while (0)

#define CHECK_NEAR(a, b, tol)                                                         \
  do {                                                                                \
    const double a_ = (double)(a), b_ = (double)(b);                                  \
    if (!(fabs(a_ - b_) <= (tol))) {                                                  \
      ++failures;                                                                     \
      printf("%s:%d: %s = %.17g, expected %s = %.17g\n", __FILE__, __LINE__, #a, a_, #b, b_); \
    }                                                                                 \
  } while (0)

/* Round-off of a few operations on O(10) numbers in double. */
#define TOL 1e-12

static rtmanip_modified_pid_params hand_params(void) {
  rtmanip_modified_pid_params p;
  rtmanip_modified_pid_default_params(&p);
  p.kp = 2.0;
  p.ki = 4.0;
  p.kd = 0.5;
  p.b = 0.5;
  p.n = 10.0;
  p.derivative = RTMANIP_PID_DERIVATIVE_TUSTIN;
  return p;
}

static void test_pid_by_hand(void) {
  /* h = 0.01: Td = kd/kp = 0.25, N h = 0.1,
   *   a_d = (2 Td - N h)/(2 Td + N h) = 0.4/0.6 = 2/3,
   *   b_d = 2 Kp N Td/(2 Td + N h) = 10/0.6 = 50/3.
   * r = 1 throughout, y = 0, 0.2, 0.5; reset state I = D = y_prev = 0. */
  rtmanip_modified_pid_storage storage;
  rtmanip_status status = RTMANIP_ERROR_NULL;
  const rtmanip_modified_pid_params p = hand_params();
  rtmanip_modified_pid* pid =
      rtmanip_modified_pid_create(&storage, sizeof storage, &p, 0.01, &status);
  double P, I, D, u;
  rtmanip_faults f;
  CHECK(pid != NULL);
  CHECK(status == RTMANIP_OK);
  if (pid == NULL) return;

  /* k = 0: P = 2 (0.5 - 0) = 1, I = 0, D = 0 - (50/3)(0 - 0) = 0, u = 1; I <- 0 + 4 0.01 1. */
  u = rtmanip_modified_pid_step(pid, 0.0, 1.0);
  rtmanip_modified_pid_terms(pid, &P, &I, &D);
  CHECK_NEAR(P, 1.0, TOL);
  CHECK_NEAR(I, 0.0, TOL);
  CHECK_NEAR(D, 0.0, TOL);
  CHECK_NEAR(u, 1.0, TOL);

  /* A bad dt (0, then NaN) and a NaN measurement hold u = 1 and leave the state alone. */
  u = rtmanip_modified_pid_step_dt(pid, 0.2, 1.0, 0.0);
  CHECK_NEAR(u, 1.0, 0.0);
  f = rtmanip_modified_pid_faults(pid);
  CHECK(f.last == RTMANIP_FAULT_BAD_SAMPLE_TIME);
  CHECK(f.count == 1u);
  u = rtmanip_modified_pid_step_dt(pid, 0.2, 1.0, -0.01);
  CHECK_NEAR(u, 1.0, 0.0);
  u = rtmanip_modified_pid_step_dt(pid, 0.2, 1.0, (double)NAN);
  CHECK_NEAR(u, 1.0, 0.0);
  f = rtmanip_modified_pid_faults(pid);
  CHECK(f.last == RTMANIP_FAULT_BAD_SAMPLE_TIME);
  CHECK(f.count == 3u);
  u = rtmanip_modified_pid_step(pid, (double)NAN, 1.0);
  CHECK_NEAR(u, 1.0, 0.0);
  f = rtmanip_modified_pid_faults(pid);
  CHECK(f.last == RTMANIP_FAULT_NON_FINITE_INPUT);
  CHECK(f.latched == (RTMANIP_FAULT_BAD_SAMPLE_TIME | RTMANIP_FAULT_NON_FINITE_INPUT));
  CHECK(f.count == 4u);

  /* k = 1: P = 2 (0.5 - 0.2) = 0.6, I = 0.04, D = (2/3) 0 - (50/3)(0.2 - 0) = -10/3;
   * I <- 0.04 + 4 0.01 (1 - 0.2) = 0.072. */
  u = rtmanip_modified_pid_step(pid, 0.2, 1.0);
  rtmanip_modified_pid_terms(pid, &P, &I, &D);
  CHECK_NEAR(P, 0.6, TOL);
  CHECK_NEAR(I, 0.04, TOL);
  CHECK_NEAR(D, -10.0 / 3.0, TOL);
  CHECK_NEAR(u, 0.6 + 0.04 - 10.0 / 3.0, TOL);
  f = rtmanip_modified_pid_faults(pid);
  CHECK(f.last == RTMANIP_FAULT_NONE);

  /* k = 2: P = 2 (0.5 - 0.5) = 0, I = 0.072, D = (2/3)(-10/3) - (50/3)(0.3) = -65/9. */
  u = rtmanip_modified_pid_step(pid, 0.5, 1.0);
  rtmanip_modified_pid_terms(pid, &P, &I, &D);
  CHECK_NEAR(P, 0.0, TOL);
  CHECK_NEAR(I, 0.072, TOL);
  CHECK_NEAR(D, -65.0 / 9.0, TOL);
  CHECK_NEAR(u, 0.072 - 65.0 / 9.0, TOL);

  /* reset() is the paper's start again: the first sample repeats k = 0. */
  rtmanip_modified_pid_reset(pid);
  f = rtmanip_modified_pid_faults(pid);
  CHECK(f.latched == RTMANIP_FAULT_NONE && f.count == 0u);
  CHECK_NEAR(rtmanip_modified_pid_step(pid, 0.0, 1.0), 1.0, TOL);
}

static void test_pid_float(void) {
  /* The same k = 0 and k = 1 samples in float: relative round-off ~1e-7. */
  rtmanip_modified_pid_f_storage storage;
  rtmanip_modified_pid_params_f p;
  rtmanip_modified_pid_f* pid;
  rtmanip_modified_pid_f_default_params(&p);
  p.kp = 2.0f;
  p.ki = 4.0f;
  p.kd = 0.5f;
  p.b = 0.5f;
  p.n = 10.0f;
  pid = rtmanip_modified_pid_f_create(&storage, sizeof storage, &p, 0.01f, NULL);
  CHECK(pid != NULL);
  if (pid == NULL) return;
  CHECK_NEAR(rtmanip_modified_pid_f_step(pid, 0.0f, 1.0f), 1.0, 1e-6);
  CHECK_NEAR(rtmanip_modified_pid_f_step(pid, 0.2f, 1.0f), 0.6 + 0.04 - 10.0 / 3.0, 1e-5);
  CHECK_NEAR(rtmanip_modified_pid_f_step_dt(pid, 0.5f, 1.0f, 0.0f), 0.6 + 0.04 - 10.0 / 3.0,
             1e-5);
  CHECK(rtmanip_modified_pid_f_faults(pid).last == RTMANIP_FAULT_BAD_SAMPLE_TIME);
}

static void test_bilateral_pd(void) {
  /* eq. (4): effort = Kp (th_s - th_m) + Kd (th_s' - th_m') = 53.6 (-0.03) + 15.3 (-0.7)
   * = -12.318; tau_mc = a effort = -1.2318, tau_sc = -effort = 12.318. */
  rtmanip_bilateral_pd_storage storage;
  rtmanip_bilateral_pd_params p;
  rtmanip_status status = RTMANIP_ERROR_NULL;
  rtmanip_bilateral_pd* pd;
  const double y[4] = {0.10, 0.07, 0.5, -0.2};
  double u[2] = {0.0, 0.0};
  rtmanip_faults f;
  rtmanip_bilateral_pd_default_params(&p);
  p.kp = 53.6;
  p.kd = 15.3;
  p.alpha = 0.1;
  pd = rtmanip_bilateral_pd_create(&storage, sizeof storage, &p, 1e-3, &status);
  CHECK(pd != NULL && status == RTMANIP_OK);
  if (pd == NULL) return;
  rtmanip_bilateral_pd_step(pd, y, u);
  CHECK_NEAR(u[0], 0.1 * -12.318, TOL);
  CHECK_NEAR(u[1], 12.318, TOL);
  CHECK(rtmanip_bilateral_pd_faults(pd).latched == RTMANIP_FAULT_NONE);

  /* dt = 0 and NaN hold the command and raise the fault. */
  {
    const double y2[4] = {0.0, 1.0, 0.0, 0.0};
    double v[2] = {0.0, 0.0};
    rtmanip_bilateral_pd_step_dt(pd, y2, 0.0, v);
    CHECK(v[0] == u[0] && v[1] == u[1]);
    rtmanip_bilateral_pd_step_dt(pd, y2, (double)NAN, v);
    CHECK(v[0] == u[0] && v[1] == u[1]);
    f = rtmanip_bilateral_pd_faults(pd);
    CHECK(f.last == RTMANIP_FAULT_BAD_SAMPLE_TIME && f.count == 2u);
  }

  /* A slave torque limit of 5 N m clips tau_sc = 12.318 and raises saturated. */
  p.slave_torque_limit = 5.0;
  pd = rtmanip_bilateral_pd_create(&storage, sizeof storage, &p, 1e-3, &status);
  CHECK(pd != NULL);
  if (pd == NULL) return;
  rtmanip_bilateral_pd_step(pd, y, u);
  CHECK_NEAR(u[0], 0.1 * -12.318, TOL);
  CHECK_NEAR(u[1], 5.0, 0.0);
  f = rtmanip_bilateral_pd_faults(pd);
  CHECK(f.last == RTMANIP_FAULT_SATURATED && f.count == 0u);
}

static void test_bad_creation(void) {
  rtmanip_modified_pid_storage storage;
  rtmanip_bilateral_pd_storage pd_storage;
  unsigned char* bytes = storage.bytes;
  rtmanip_modified_pid_params p = hand_params();
  rtmanip_bilateral_pd_params bp;
  rtmanip_status status = RTMANIP_OK;
  const size_t need = rtmanip_modified_pid_storage_size();
  const size_t align = rtmanip_modified_pid_storage_align();

  CHECK(need > 0 && need <= sizeof storage);
  CHECK(align > 0 && align <= RTMANIP_STORAGE_ALIGNMENT && (align & (align - 1)) == 0);
  CHECK(rtmanip_bilateral_pd_storage_size() <= sizeof pd_storage);
  CHECK(rtmanip_bilateral_pd_f_storage_size() <= sizeof(rtmanip_bilateral_pd_f_storage));
  CHECK(rtmanip_modified_pid_f_storage_size() <= sizeof(rtmanip_modified_pid_f_storage));

  CHECK(rtmanip_modified_pid_create(NULL, sizeof storage, &p, 0.01, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_NULL);
  CHECK(rtmanip_modified_pid_create(&storage, sizeof storage, NULL, 0.01, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_NULL);
  CHECK(rtmanip_modified_pid_create(&storage, need - 1, &p, 0.01, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_STORAGE_SIZE);
  if (align > 1) {
    CHECK(rtmanip_modified_pid_create(bytes + 1, sizeof storage - 1, &p, 0.01, &status) == NULL);
    CHECK(status == RTMANIP_ERROR_STORAGE_ALIGNMENT);
  }
  CHECK(rtmanip_modified_pid_create(&storage, sizeof storage, &p, 0.0, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_SAMPLE_TIME);
  CHECK(rtmanip_modified_pid_create(&storage, sizeof storage, &p, (double)NAN, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_SAMPLE_TIME);
  CHECK(rtmanip_modified_pid_create(&storage, sizeof storage, &p, -1e-3, NULL) == NULL);

  /* The C++ validate() decides: kp must be > 0, b in [0, 1], u_min < u_max; enums known. */
  CHECK(rtmanip_modified_pid_params_error(&p) == NULL);
  p.kp = 0.0;
  CHECK(rtmanip_modified_pid_create(&storage, sizeof storage, &p, 0.01, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_PARAMS);
  CHECK(rtmanip_modified_pid_params_error(&p) != NULL &&
        strstr(rtmanip_modified_pid_params_error(&p), "kp") != NULL);
  p = hand_params();
  p.b = 1.5;
  CHECK(rtmanip_modified_pid_create(&storage, sizeof storage, &p, 0.01, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_PARAMS);
  p = hand_params();
  p.u_min = 1.0;
  p.u_max = -1.0;
  CHECK(rtmanip_modified_pid_create(&storage, sizeof storage, &p, 0.01, &status) == NULL);
  p = hand_params();
  p.derivative = 7;
  CHECK(rtmanip_modified_pid_create(&storage, sizeof storage, &p, 0.01, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_PARAMS);
  p = hand_params();
  p.anti_windup = RTMANIP_ANTI_WINDUP_BACK_CALCULATION; /* needs tracking_time > 0 */
  CHECK(rtmanip_modified_pid_create(&storage, sizeof storage, &p, 0.01, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_PARAMS);

  rtmanip_bilateral_pd_default_params(&bp);
  bp.kd = -1.0;
  CHECK(rtmanip_bilateral_pd_create(&pd_storage, sizeof pd_storage, &bp, 1e-3, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_PARAMS);
  CHECK(rtmanip_bilateral_pd_params_error(&bp) != NULL);
  bp.kd = 0.0;
  bp.rates = 3;
  CHECK(rtmanip_bilateral_pd_create(&pd_storage, sizeof pd_storage, &bp, 1e-3, &status) == NULL);
  bp.rates = RTMANIP_RATES_DIFFERENCED;
  CHECK(rtmanip_bilateral_pd_create(&pd_storage, 1, &bp, 1e-3, &status) == NULL);
  CHECK(status == RTMANIP_ERROR_STORAGE_SIZE);
  CHECK(rtmanip_bilateral_pd_create(&pd_storage, sizeof pd_storage, &bp, 1e-3, &status) != NULL);
  CHECK(status == RTMANIP_OK);

  /* A NULL controller is inert. */
  CHECK(rtmanip_modified_pid_step(NULL, 1.0, 2.0) == 0.0);
  CHECK(rtmanip_modified_pid_faults(NULL).count == 0u);
  CHECK(strcmp(rtmanip_status_string(RTMANIP_OK), "ok") == 0);
}

int main(void) {
  test_pid_by_hand();
  test_pid_float();
  test_bilateral_pd();
  test_bad_creation();
  if (failures != 0) {
    printf("%d check(s) failed\n", failures);
    return 1;
  }
  printf("all C API checks passed\n");
  return 0;
}
