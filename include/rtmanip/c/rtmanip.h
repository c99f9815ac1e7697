/*
 * rtmanip C API: the modified PID (seed 000, eqs. 16-22) and the bilateral PD with force
 * reflection (seed 002, eq. 4) for C99/C11 callers, e.g. an MCU control loop.
 *
 * Each controller comes in double (rtmanip_modified_pid_*, rtmanip_bilateral_pd_*) and in
 * float (the same names with _f: rtmanip_modified_pid_f_*, ...), wrapping the C++ types
 * rtmanip::ModifiedPid<S> and rtmanip::BilateralPd<S> of include/rtmanip/control/.
 *
 * Memory: nothing is allocated. The caller provides the storage for a controller, either a
 * static rtmanip_*_storage object (big and aligned enough on every target the library is
 * built for; the constants leave room for the controllers to grow) or any buffer of at least
 * rtmanip_*_storage_size() bytes aligned to rtmanip_*_storage_align(). The controller is
 * trivially destructible: to drop it, stop using the storage. A controller is not
 * thread-safe; one caller at a time.
 *
 * Real-time path: *_step() and *_reset() never allocate, never block, do no I/O and never
 * fail. A sample time dt <= 0, NaN or Inf, or a NaN/Inf measurement or reference, holds the
 * last command and raises a fault flag (see rtmanip_faults), leaving the state untouched.
 * A NULL controller makes *_step() return 0 (PID) or write zeros (bilateral PD).
 *
 * Creation (set-up time, not real-time): *_create() checks the storage, the parameters
 * (the C++ params' validate()) and the sample time, and returns NULL on any failure with
 * the reason in *status (status may be NULL).
 */
#ifndef RTMANIP_C_RTMANIP_H
#define RTMANIP_C_RTMANIP_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- common --------------------------------------------------------------------------- */

typedef enum rtmanip_status {
  RTMANIP_OK = 0,
  RTMANIP_ERROR_NULL = 1,              /* storage or params is NULL */
  RTMANIP_ERROR_STORAGE_SIZE = 2,      /* size < rtmanip_*_storage_size() */
  RTMANIP_ERROR_STORAGE_ALIGNMENT = 3, /* storage not aligned to rtmanip_*_storage_align() */
  RTMANIP_ERROR_PARAMS = 4,            /* the parameters fail validate() */
  RTMANIP_ERROR_SAMPLE_TIME = 5        /* sample time not finite and > 0 */
} rtmanip_status;

/* A one-line description of a status (static string, never NULL). */
const char* rtmanip_status_string(rtmanip_status status);

/* Fault bits, the values of rtmanip::Fault (core/fault.hpp). The sample checks that raise
 * the last two are off by default and not configurable through this API. */
#define RTMANIP_FAULT_NONE 0x00u
#define RTMANIP_FAULT_BAD_SAMPLE_TIME 0x01u    /* dt <= 0, NaN or Inf: the last command was held */
#define RTMANIP_FAULT_NON_FINITE_INPUT 0x02u   /* NaN/Inf measurement or reference: held */
#define RTMANIP_FAULT_SATURATED 0x04u          /* the command was clipped to its limits */
#define RTMANIP_FAULT_SOLVER 0x08u             /* an internal computation was not finite: held */
#define RTMANIP_FAULT_STALE_MEASUREMENT 0x10u  /* the measurement repeated (dropout): held */
#define RTMANIP_FAULT_SAMPLE_TIME_JITTER 0x20u /* dt off the nominal period: reported only */

typedef struct rtmanip_faults {
  uint8_t last;    /* RTMANIP_FAULT_* bits raised by the most recent step only */
  uint8_t latched; /* every bit raised since create or the last reset */
  uint32_t count;  /* steps that held their command because of a fault */
} rtmanip_faults;

/* Alignment of the storage unions below: 16 bytes, what Eigen gives a fixed-size
 * 2-vector of double on x86-64 and on Arm (the static_asserts of the implementation check
 * it on every target the library is built for). C11 and C++ use _Alignas/alignas, C99 the
 * GCC/Clang attribute; other C99 compilers get the strictest scalar alignment only and
 * *_create() then refuses a misaligned buffer. */
#define RTMANIP_STORAGE_ALIGNMENT 16
#if defined(__cplusplus)
#define RTMANIP_STORAGE_ALIGNAS alignas(RTMANIP_STORAGE_ALIGNMENT)
#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L
#define RTMANIP_STORAGE_ALIGNAS _Alignas(RTMANIP_STORAGE_ALIGNMENT)
#elif defined(__GNUC__)
#define RTMANIP_STORAGE_ALIGNAS __attribute__((aligned(RTMANIP_STORAGE_ALIGNMENT)))
#else
#define RTMANIP_STORAGE_ALIGNAS
#endif
#define RTMANIP_STORAGE_ALIGN_MEMBERS                     \
  RTMANIP_STORAGE_ALIGNAS long double align_long_double_; \
  double align_double_;                                   \
  long long align_long_long_;                             \
  void* align_pointer_

/* ---- modified PID (rtmanip::ModifiedPid) ---------------------------------------------- */

typedef enum rtmanip_pid_derivative {
  RTMANIP_PID_DERIVATIVE_TUSTIN = 0, /* eq. (22) */
  RTMANIP_PID_DERIVATIVE_BACKWARD = 1
} rtmanip_pid_derivative;

typedef enum rtmanip_anti_windup {
  RTMANIP_ANTI_WINDUP_NONE = 0,
  RTMANIP_ANTI_WINDUP_CONDITIONAL = 1,
  RTMANIP_ANTI_WINDUP_BACK_CALCULATION = 2
} rtmanip_anti_windup;

/* The fields of rtmanip::ModifiedPidParams; see control/modified_pid.hpp. */
typedef struct rtmanip_modified_pid_params {
  double kp;             /* proportional gain, > 0 */
  double ki;             /* integral gain, >= 0 */
  double kd;             /* derivative gain, >= 0 (Td = kd / kp) */
  double b;              /* setpoint weight of the proportional term, 0..1 */
  double n;              /* derivative filter constant N, > 0 */
  int derivative;        /* rtmanip_pid_derivative */
  double u_min, u_max;   /* output limits (-HUGE_VAL, HUGE_VAL for none), u_min < u_max */
  int anti_windup;       /* rtmanip_anti_windup */
  double tracking_time;  /* Tt (s) of back-calculation, > 0 when used */
  int bumpless;          /* nonzero: reset() starts bumpless from initial_output */
  double initial_output; /* first command of a bumpless start */
} rtmanip_modified_pid_params;

typedef struct rtmanip_modified_pid_params_f {
  float kp, ki, kd, b, n;
  int derivative;
  float u_min, u_max;
  int anti_windup;
  float tracking_time;
  int bumpless;
  float initial_output;
} rtmanip_modified_pid_params_f;

typedef struct rtmanip_modified_pid rtmanip_modified_pid;     /* opaque */
typedef struct rtmanip_modified_pid_f rtmanip_modified_pid_f; /* opaque */

#define RTMANIP_MODIFIED_PID_STORAGE_SIZE 384
#define RTMANIP_MODIFIED_PID_F_STORAGE_SIZE 256
typedef union rtmanip_modified_pid_storage {
  unsigned char bytes[RTMANIP_MODIFIED_PID_STORAGE_SIZE];
  RTMANIP_STORAGE_ALIGN_MEMBERS;
} rtmanip_modified_pid_storage;
typedef union rtmanip_modified_pid_f_storage {
  unsigned char bytes[RTMANIP_MODIFIED_PID_F_STORAGE_SIZE];
  RTMANIP_STORAGE_ALIGN_MEMBERS;
} rtmanip_modified_pid_f_storage;

/* The C++ defaults: kp 1, ki 0, kd 0, b 1, n 10, Tustin, no limits, no anti-windup. */
void rtmanip_modified_pid_default_params(rtmanip_modified_pid_params* params);
void rtmanip_modified_pid_f_default_params(rtmanip_modified_pid_params_f* params);
/* NULL when the parameters are valid, otherwise validate()'s message (static string). */
const char* rtmanip_modified_pid_params_error(const rtmanip_modified_pid_params* params);
const char* rtmanip_modified_pid_f_params_error(const rtmanip_modified_pid_params_f* params);

size_t rtmanip_modified_pid_storage_size(void);
size_t rtmanip_modified_pid_storage_align(void);
size_t rtmanip_modified_pid_f_storage_size(void);
size_t rtmanip_modified_pid_f_storage_align(void);

rtmanip_modified_pid* rtmanip_modified_pid_create(void* storage, size_t storage_size,
                                                  const rtmanip_modified_pid_params* params,
                                                  double sample_time, rtmanip_status* status);
rtmanip_modified_pid_f* rtmanip_modified_pid_f_create(void* storage, size_t storage_size,
                                                      const rtmanip_modified_pid_params_f* params,
                                                      float sample_time, rtmanip_status* status);

/* The paper's start (I = 0, D = 0, y_prev = 0, command 0), or bumpless if params say so. */
void rtmanip_modified_pid_reset(rtmanip_modified_pid* pid);
void rtmanip_modified_pid_f_reset(rtmanip_modified_pid_f* pid);

/* One sample at the sample time given to create(), or at a measured dt: returns u. */
double rtmanip_modified_pid_step(rtmanip_modified_pid* pid, double measurement, double reference);
double rtmanip_modified_pid_step_dt(rtmanip_modified_pid* pid, double measurement, double reference,
                                    double dt);
float rtmanip_modified_pid_f_step(rtmanip_modified_pid_f* pid, float measurement, float reference);
float rtmanip_modified_pid_f_step_dt(rtmanip_modified_pid_f* pid, float measurement,
                                     float reference, float dt);

/* The P, I (before its update) and D terms of the last good step. */
void rtmanip_modified_pid_terms(const rtmanip_modified_pid* pid, double* p, double* i, double* d);
void rtmanip_modified_pid_f_terms(const rtmanip_modified_pid_f* pid, float* p, float* i, float* d);

rtmanip_faults rtmanip_modified_pid_faults(const rtmanip_modified_pid* pid);
rtmanip_faults rtmanip_modified_pid_f_faults(const rtmanip_modified_pid_f* pid);

/* ---- bilateral PD (rtmanip::BilateralPd) ---------------------------------------------- */

typedef enum rtmanip_rate_source {
  RTMANIP_RATES_MEASURED = 0,   /* measurement[2], measurement[3] */
  RTMANIP_RATES_DIFFERENCED = 1 /* backward difference of th_s - th_m */
} rtmanip_rate_source;

/* The fields of rtmanip::BilateralPdParams; see control/bilateral_pd.hpp. */
typedef struct rtmanip_bilateral_pd_params {
  double kp;                  /* N m/rad, >= 0 */
  double kd;                  /* N m s/rad, >= 0 */
  double alpha;               /* force-reflection ratio, >= 0 */
  double master_torque_limit; /* |tau_mc| limit (N m), 0 = none */
  double slave_torque_limit;  /* |tau_sc| limit (N m), 0 = none */
  int rates;                  /* rtmanip_rate_source */
} rtmanip_bilateral_pd_params;

typedef struct rtmanip_bilateral_pd_params_f {
  float kp, kd, alpha, master_torque_limit, slave_torque_limit;
  int rates;
} rtmanip_bilateral_pd_params_f;

typedef struct rtmanip_bilateral_pd rtmanip_bilateral_pd;     /* opaque */
typedef struct rtmanip_bilateral_pd_f rtmanip_bilateral_pd_f; /* opaque */

#define RTMANIP_BILATERAL_PD_STORAGE_SIZE 320
#define RTMANIP_BILATERAL_PD_F_STORAGE_SIZE 192
typedef union rtmanip_bilateral_pd_storage {
  unsigned char bytes[RTMANIP_BILATERAL_PD_STORAGE_SIZE];
  RTMANIP_STORAGE_ALIGN_MEMBERS;
} rtmanip_bilateral_pd_storage;
typedef union rtmanip_bilateral_pd_f_storage {
  unsigned char bytes[RTMANIP_BILATERAL_PD_F_STORAGE_SIZE];
  RTMANIP_STORAGE_ALIGN_MEMBERS;
} rtmanip_bilateral_pd_f_storage;

/* All zero, measured rates. */
void rtmanip_bilateral_pd_default_params(rtmanip_bilateral_pd_params* params);
void rtmanip_bilateral_pd_f_default_params(rtmanip_bilateral_pd_params_f* params);
const char* rtmanip_bilateral_pd_params_error(const rtmanip_bilateral_pd_params* params);
const char* rtmanip_bilateral_pd_f_params_error(const rtmanip_bilateral_pd_params_f* params);

size_t rtmanip_bilateral_pd_storage_size(void);
size_t rtmanip_bilateral_pd_storage_align(void);
size_t rtmanip_bilateral_pd_f_storage_size(void);
size_t rtmanip_bilateral_pd_f_storage_align(void);

rtmanip_bilateral_pd* rtmanip_bilateral_pd_create(void* storage, size_t storage_size,
                                                  const rtmanip_bilateral_pd_params* params,
                                                  double sample_time, rtmanip_status* status);
rtmanip_bilateral_pd_f* rtmanip_bilateral_pd_f_create(void* storage, size_t storage_size,
                                                      const rtmanip_bilateral_pd_params_f* params,
                                                      float sample_time, rtmanip_status* status);

void rtmanip_bilateral_pd_reset(rtmanip_bilateral_pd* pd);
void rtmanip_bilateral_pd_f_reset(rtmanip_bilateral_pd_f* pd);

/* measurement = {th_m, th_s, th_m', th_s'} (rad, rad/s); command = {tau_mc, tau_sc} (N m).
 * There is no reference: the slave follows the master. */
void rtmanip_bilateral_pd_step(rtmanip_bilateral_pd* pd, const double measurement[4],
                               double command[2]);
void rtmanip_bilateral_pd_step_dt(rtmanip_bilateral_pd* pd, const double measurement[4], double dt,
                                  double command[2]);
void rtmanip_bilateral_pd_f_step(rtmanip_bilateral_pd_f* pd, const float measurement[4],
                                 float command[2]);
void rtmanip_bilateral_pd_f_step_dt(rtmanip_bilateral_pd_f* pd, const float measurement[4],
                                    float dt, float command[2]);

rtmanip_faults rtmanip_bilateral_pd_faults(const rtmanip_bilateral_pd* pd);
rtmanip_faults rtmanip_bilateral_pd_f_faults(const rtmanip_bilateral_pd_f* pd);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* RTMANIP_C_RTMANIP_H */
