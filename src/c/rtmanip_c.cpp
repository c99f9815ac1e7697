// The C API of include/rtmanip/c/rtmanip.h over the header-only controllers. Built with
// -fno-exceptions -fno-rtti; nothing here allocates: each controller is constructed with
// placement new in the caller's storage and is trivially destructible.
#include "rtmanip/c/rtmanip.h"

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>

#include "rtmanip/control/bilateral_pd.hpp"
#include "rtmanip/control/modified_pid.hpp"
#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/types.hpp"

struct rtmanip_modified_pid {
  rtmanip::ModifiedPid<double> impl;
};
struct rtmanip_modified_pid_f {
  rtmanip::ModifiedPid<float> impl;
};
struct rtmanip_bilateral_pd {
  rtmanip::BilateralPd<double> impl;
};
struct rtmanip_bilateral_pd_f {
  rtmanip::BilateralPd<float> impl;
};

namespace {

// The storage unions of the header must hold the objects on every target this file is
// built for, and dropping a controller without a destructor call must be correct.
template <class Handle, class Storage>
constexpr bool fits =
    sizeof(Handle) <= sizeof(Storage) &&
    alignof(Handle) <= alignof(Storage) && std::is_trivially_destructible_v<Handle>;
static_assert(fits<rtmanip_modified_pid, rtmanip_modified_pid_storage>,
              "raise RTMANIP_MODIFIED_PID_STORAGE_SIZE");
static_assert(fits<rtmanip_modified_pid_f, rtmanip_modified_pid_f_storage>,
              "raise RTMANIP_MODIFIED_PID_F_STORAGE_SIZE");
static_assert(fits<rtmanip_bilateral_pd, rtmanip_bilateral_pd_storage>,
              "raise RTMANIP_BILATERAL_PD_STORAGE_SIZE");
static_assert(fits<rtmanip_bilateral_pd_f, rtmanip_bilateral_pd_f_storage>,
              "raise RTMANIP_BILATERAL_PD_F_STORAGE_SIZE");
static_assert(
    static_cast<unsigned>(rtmanip::Fault::bad_sample_time) == RTMANIP_FAULT_BAD_SAMPLE_TIME &&
    static_cast<unsigned>(rtmanip::Fault::non_finite_input) == RTMANIP_FAULT_NON_FINITE_INPUT &&
    static_cast<unsigned>(rtmanip::Fault::saturated) == RTMANIP_FAULT_SATURATED &&
    static_cast<unsigned>(rtmanip::Fault::solver) == RTMANIP_FAULT_SOLVER &&
    static_cast<unsigned>(rtmanip::Fault::stale_measurement) == RTMANIP_FAULT_STALE_MEASUREMENT &&
    static_cast<unsigned>(rtmanip::Fault::sample_time_jitter) == RTMANIP_FAULT_SAMPLE_TIME_JITTER);

rtmanip_faults to_c(const rtmanip::FaultStatus& f) noexcept {
  rtmanip_faults out;
  out.last = static_cast<std::uint8_t>(f.last);
  out.latched = static_cast<std::uint8_t>(f.latched);
  out.count = f.count;
  return out;
}

rtmanip_faults no_faults() noexcept {
  rtmanip_faults out;
  out.last = 0;
  out.latched = 0;
  out.count = 0;
  return out;
}

// ---- modified PID ----------------------------------------------------------------------

template <class CParams>
void pid_defaults(CParams* c) noexcept {
  if (c == nullptr) return;
  using S = decltype(c->kp);
  const rtmanip::ModifiedPidParams<S> d;
  c->kp = d.kp;
  c->ki = d.ki;
  c->kd = d.kd;
  c->b = d.b;
  c->n = d.n;
  c->derivative = RTMANIP_PID_DERIVATIVE_TUSTIN;
  c->u_min = d.u_min;
  c->u_max = d.u_max;
  c->anti_windup = RTMANIP_ANTI_WINDUP_NONE;
  c->tracking_time = d.tracking_time;
  c->bumpless = d.bumpless ? 1 : 0;
  c->initial_output = d.initial_output;
}

/// The C++ parameters, or the reason they cannot be formed (an unknown enum value).
template <class S, class CParams>
const char* pid_from_c(const CParams& c, rtmanip::ModifiedPidParams<S>& p) noexcept {
  p.kp = c.kp;
  p.ki = c.ki;
  p.kd = c.kd;
  p.b = c.b;
  p.n = c.n;
  switch (c.derivative) {
    case RTMANIP_PID_DERIVATIVE_TUSTIN: p.derivative = rtmanip::PidDerivative::tustin; break;
    case RTMANIP_PID_DERIVATIVE_BACKWARD: p.derivative = rtmanip::PidDerivative::backward; break;
    default: return "modified_pid: derivative must be RTMANIP_PID_DERIVATIVE_TUSTIN or _BACKWARD";
  }
  p.u_min = c.u_min;
  p.u_max = c.u_max;
  switch (c.anti_windup) {
    case RTMANIP_ANTI_WINDUP_NONE: p.anti_windup = rtmanip::AntiWindup::none; break;
    case RTMANIP_ANTI_WINDUP_CONDITIONAL: p.anti_windup = rtmanip::AntiWindup::conditional; break;
    case RTMANIP_ANTI_WINDUP_BACK_CALCULATION:
      p.anti_windup = rtmanip::AntiWindup::back_calculation;
      break;
    default: return "modified_pid: anti_windup must be one of RTMANIP_ANTI_WINDUP_*";
  }
  p.tracking_time = c.tracking_time;
  p.bumpless = c.bumpless != 0;
  p.initial_output = c.initial_output;
  return nullptr;
}

template <class S, class CParams>
const char* pid_error(const CParams* c) noexcept {
  if (c == nullptr) return "modified_pid: params is NULL";
  rtmanip::ModifiedPidParams<S> p;
  if (const char* e = pid_from_c(*c, p)) return e;
  const rtmanip::Validation check = p.validate();
  return check.ok ? nullptr : check.message;
}

// ---- bilateral PD ----------------------------------------------------------------------

template <class CParams>
void bpd_defaults(CParams* c) noexcept {
  if (c == nullptr) return;
  using S = decltype(c->kp);
  const rtmanip::BilateralPdParams<S> d;
  c->kp = d.kp;
  c->kd = d.kd;
  c->alpha = d.alpha;
  c->master_torque_limit = d.master_torque_limit;
  c->slave_torque_limit = d.slave_torque_limit;
  c->rates = RTMANIP_RATES_MEASURED;
}

template <class S, class CParams>
const char* bpd_from_c(const CParams& c, rtmanip::BilateralPdParams<S>& p) noexcept {
  p.kp = c.kp;
  p.kd = c.kd;
  p.alpha = c.alpha;
  p.master_torque_limit = c.master_torque_limit;
  p.slave_torque_limit = c.slave_torque_limit;
  switch (c.rates) {
    case RTMANIP_RATES_MEASURED: p.rates = rtmanip::RateSource::measured; break;
    case RTMANIP_RATES_DIFFERENCED: p.rates = rtmanip::RateSource::differenced; break;
    default: return "bilateral_pd: rates must be RTMANIP_RATES_MEASURED or _DIFFERENCED";
  }
  return nullptr;
}

template <class S, class CParams>
const char* bpd_error(const CParams* c) noexcept {
  if (c == nullptr) return "bilateral_pd: params is NULL";
  rtmanip::BilateralPdParams<S> p;
  if (const char* e = bpd_from_c(*c, p)) return e;
  const rtmanip::Validation check = p.validate();
  return check.ok ? nullptr : check.message;
}

// ---- creation --------------------------------------------------------------------------

/// Checks storage, parameters (via Error) and sample time, then constructs Handle{Impl}.
template <class Handle, class Impl, class CppParams, class CParams, class FromC, class Error>
Handle* create(void* storage, std::size_t size, const CParams* params,
               typename Impl::Scalar sample_time, rtmanip_status* status, FromC from_c,
               Error error) noexcept {
  const auto fail = [status](rtmanip_status s) -> Handle* {
    if (status != nullptr) *status = s;
    return nullptr;
  };
  if (storage == nullptr || params == nullptr) return fail(RTMANIP_ERROR_NULL);
  if (size < sizeof(Handle)) return fail(RTMANIP_ERROR_STORAGE_SIZE);
  if (reinterpret_cast<std::uintptr_t>(storage) % alignof(Handle) != 0)
    return fail(RTMANIP_ERROR_STORAGE_ALIGNMENT);
  if (error(params) != nullptr) return fail(RTMANIP_ERROR_PARAMS);
  if (!rtmanip::valid_sample_time(sample_time)) return fail(RTMANIP_ERROR_SAMPLE_TIME);
  CppParams p;
  (void)from_c(*params, p);
  Handle* h = ::new (storage) Handle{Impl(p, sample_time)};
  if (status != nullptr) *status = RTMANIP_OK;
  return h;
}

template <class S, class Handle>
void bpd_step(Handle* pd, const S* measurement, S dt, bool use_dt, S* command) noexcept {
  if (command == nullptr) return;
  if (pd == nullptr || measurement == nullptr) {
    command[0] = S(0);
    command[1] = S(0);
    return;
  }
  using Impl = decltype(pd->impl);
  const typename Impl::Measurement y(measurement[0], measurement[1], measurement[2],
                                     measurement[3]);
  const typename Impl::Reference none;
  const typename Impl::Command u = use_dt ? pd->impl.step(y, none, dt) : pd->impl.step(y, none);
  command[0] = u(0);
  command[1] = u(1);
}

}  // namespace

extern "C" {

const char* rtmanip_status_string(rtmanip_status status) {
  switch (status) {
    case RTMANIP_OK: return "ok";
    case RTMANIP_ERROR_NULL: return "storage or params is NULL";
    case RTMANIP_ERROR_STORAGE_SIZE: return "storage is smaller than the controller";
    case RTMANIP_ERROR_STORAGE_ALIGNMENT: return "storage is not aligned for the controller";
    case RTMANIP_ERROR_PARAMS: return "the parameters are invalid";
    case RTMANIP_ERROR_SAMPLE_TIME: return "the sample time must be finite and > 0";
  }
  return "unknown status";
}

// ---- modified PID, double --------------------------------------------------------------

void rtmanip_modified_pid_default_params(rtmanip_modified_pid_params* params) {
  pid_defaults(params);
}
const char* rtmanip_modified_pid_params_error(const rtmanip_modified_pid_params* params) {
  return pid_error<double>(params);
}
size_t rtmanip_modified_pid_storage_size(void) { return sizeof(rtmanip_modified_pid); }
size_t rtmanip_modified_pid_storage_align(void) { return alignof(rtmanip_modified_pid); }

rtmanip_modified_pid* rtmanip_modified_pid_create(void* storage, size_t storage_size,
                                                  const rtmanip_modified_pid_params* params,
                                                  double sample_time, rtmanip_status* status) {
  return create<rtmanip_modified_pid, rtmanip::ModifiedPid<double>,
                rtmanip::ModifiedPidParams<double>>(storage, storage_size, params, sample_time,
                                                    status,
                                                    pid_from_c<double, rtmanip_modified_pid_params>,
                                                    pid_error<double, rtmanip_modified_pid_params>);
}
void rtmanip_modified_pid_reset(rtmanip_modified_pid* pid) {
  if (pid != nullptr) pid->impl.reset();
}
double rtmanip_modified_pid_step(rtmanip_modified_pid* pid, double measurement, double reference) {
  if (pid == nullptr) return 0.0;
  using V = rtmanip::Vector<double, 1>;
  return pid->impl.step(V::Constant(measurement), V::Constant(reference))(0);
}
double rtmanip_modified_pid_step_dt(rtmanip_modified_pid* pid, double measurement, double reference,
                                    double dt) {
  if (pid == nullptr) return 0.0;
  using V = rtmanip::Vector<double, 1>;
  return pid->impl.step(V::Constant(measurement), V::Constant(reference), dt)(0);
}
void rtmanip_modified_pid_terms(const rtmanip_modified_pid* pid, double* p, double* i, double* d) {
  const auto terms = pid != nullptr ? pid->impl.terms() : rtmanip::ModifiedPid<double>::Terms{};
  if (p != nullptr) *p = terms.p;
  if (i != nullptr) *i = terms.i;
  if (d != nullptr) *d = terms.d;
}
rtmanip_faults rtmanip_modified_pid_faults(const rtmanip_modified_pid* pid) {
  return pid != nullptr ? to_c(pid->impl.faults()) : no_faults();
}

// ---- modified PID, float ---------------------------------------------------------------

void rtmanip_modified_pid_f_default_params(rtmanip_modified_pid_params_f* params) {
  pid_defaults(params);
}
const char* rtmanip_modified_pid_f_params_error(const rtmanip_modified_pid_params_f* params) {
  return pid_error<float>(params);
}
size_t rtmanip_modified_pid_f_storage_size(void) { return sizeof(rtmanip_modified_pid_f); }
size_t rtmanip_modified_pid_f_storage_align(void) { return alignof(rtmanip_modified_pid_f); }

rtmanip_modified_pid_f* rtmanip_modified_pid_f_create(void* storage, size_t storage_size,
                                                      const rtmanip_modified_pid_params_f* params,
                                                      float sample_time, rtmanip_status* status) {
  return create<rtmanip_modified_pid_f, rtmanip::ModifiedPid<float>,
                rtmanip::ModifiedPidParams<float>>(storage, storage_size, params, sample_time,
                                                   status,
                                                   pid_from_c<float, rtmanip_modified_pid_params_f>,
                                                   pid_error<float, rtmanip_modified_pid_params_f>);
}
void rtmanip_modified_pid_f_reset(rtmanip_modified_pid_f* pid) {
  if (pid != nullptr) pid->impl.reset();
}
float rtmanip_modified_pid_f_step(rtmanip_modified_pid_f* pid, float measurement, float reference) {
  if (pid == nullptr) return 0.0f;
  using V = rtmanip::Vector<float, 1>;
  return pid->impl.step(V::Constant(measurement), V::Constant(reference))(0);
}
float rtmanip_modified_pid_f_step_dt(rtmanip_modified_pid_f* pid, float measurement,
                                     float reference, float dt) {
  if (pid == nullptr) return 0.0f;
  using V = rtmanip::Vector<float, 1>;
  return pid->impl.step(V::Constant(measurement), V::Constant(reference), dt)(0);
}
void rtmanip_modified_pid_f_terms(const rtmanip_modified_pid_f* pid, float* p, float* i, float* d) {
  const auto terms = pid != nullptr ? pid->impl.terms() : rtmanip::ModifiedPid<float>::Terms{};
  if (p != nullptr) *p = terms.p;
  if (i != nullptr) *i = terms.i;
  if (d != nullptr) *d = terms.d;
}
rtmanip_faults rtmanip_modified_pid_f_faults(const rtmanip_modified_pid_f* pid) {
  return pid != nullptr ? to_c(pid->impl.faults()) : no_faults();
}

// ---- bilateral PD, double --------------------------------------------------------------

void rtmanip_bilateral_pd_default_params(rtmanip_bilateral_pd_params* params) {
  bpd_defaults(params);
}
const char* rtmanip_bilateral_pd_params_error(const rtmanip_bilateral_pd_params* params) {
  return bpd_error<double>(params);
}
size_t rtmanip_bilateral_pd_storage_size(void) { return sizeof(rtmanip_bilateral_pd); }
size_t rtmanip_bilateral_pd_storage_align(void) { return alignof(rtmanip_bilateral_pd); }

rtmanip_bilateral_pd* rtmanip_bilateral_pd_create(void* storage, size_t storage_size,
                                                  const rtmanip_bilateral_pd_params* params,
                                                  double sample_time, rtmanip_status* status) {
  return create<rtmanip_bilateral_pd, rtmanip::BilateralPd<double>,
                rtmanip::BilateralPdParams<double>>(storage, storage_size, params, sample_time,
                                                    status,
                                                    bpd_from_c<double, rtmanip_bilateral_pd_params>,
                                                    bpd_error<double, rtmanip_bilateral_pd_params>);
}
void rtmanip_bilateral_pd_reset(rtmanip_bilateral_pd* pd) {
  if (pd != nullptr) pd->impl.reset();
}
void rtmanip_bilateral_pd_step(rtmanip_bilateral_pd* pd, const double measurement[4],
                               double command[2]) {
  bpd_step(pd, measurement, 0.0, false, command);
}
void rtmanip_bilateral_pd_step_dt(rtmanip_bilateral_pd* pd, const double measurement[4], double dt,
                                  double command[2]) {
  bpd_step(pd, measurement, dt, true, command);
}
rtmanip_faults rtmanip_bilateral_pd_faults(const rtmanip_bilateral_pd* pd) {
  return pd != nullptr ? to_c(pd->impl.faults()) : no_faults();
}

// ---- bilateral PD, float ---------------------------------------------------------------

void rtmanip_bilateral_pd_f_default_params(rtmanip_bilateral_pd_params_f* params) {
  bpd_defaults(params);
}
const char* rtmanip_bilateral_pd_f_params_error(const rtmanip_bilateral_pd_params_f* params) {
  return bpd_error<float>(params);
}
size_t rtmanip_bilateral_pd_f_storage_size(void) { return sizeof(rtmanip_bilateral_pd_f); }
size_t rtmanip_bilateral_pd_f_storage_align(void) { return alignof(rtmanip_bilateral_pd_f); }

rtmanip_bilateral_pd_f* rtmanip_bilateral_pd_f_create(void* storage, size_t storage_size,
                                                      const rtmanip_bilateral_pd_params_f* params,
                                                      float sample_time, rtmanip_status* status) {
  return create<rtmanip_bilateral_pd_f, rtmanip::BilateralPd<float>,
                rtmanip::BilateralPdParams<float>>(storage, storage_size, params, sample_time,
                                                   status,
                                                   bpd_from_c<float, rtmanip_bilateral_pd_params_f>,
                                                   bpd_error<float, rtmanip_bilateral_pd_params_f>);
}
void rtmanip_bilateral_pd_f_reset(rtmanip_bilateral_pd_f* pd) {
  if (pd != nullptr) pd->impl.reset();
}
void rtmanip_bilateral_pd_f_step(rtmanip_bilateral_pd_f* pd, const float measurement[4],
                                 float command[2]) {
  bpd_step(pd, measurement, 0.0f, false, command);
}
void rtmanip_bilateral_pd_f_step_dt(rtmanip_bilateral_pd_f* pd, const float measurement[4],
                                    float dt, float command[2]) {
  bpd_step(pd, measurement, dt, true, command);
}
rtmanip_faults rtmanip_bilateral_pd_f_faults(const rtmanip_bilateral_pd_f* pd) {
  return pd != nullptr ? to_c(pd->impl.faults()) : no_faults();
}

}  // extern "C"
