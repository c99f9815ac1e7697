#pragma once
// The translation units of the Cortex-M4 build (see run_embedded.cmake): one object per
// controller, one per simulated plant, and main(). Everything is float, and every object
// lives in static storage constructed at run time (no static constructors, no heap).
#include <new>
#include <utility>

#include "rtmanip/core/fault.hpp"
#include "rtmanip/core/types.hpp"

namespace rtmanip::mcu {

/// Static storage for one T, constructed by emplace(). Constant-initialised (declare it
/// constinit): it lands in .bss and needs no static constructor.
template <class T>
class StaticSlot {
 public:
  constexpr StaticSlot() noexcept = default;
  template <class... Args>
  T& emplace(Args&&... args) noexcept {
    ptr_ = ::new (static_cast<void*>(bytes_)) T{std::forward<Args>(args)...};
    return *ptr_;
  }
  T& operator*() noexcept { return *ptr_; }
  T* operator->() noexcept { return ptr_; }

 private:
  alignas(T) unsigned char bytes_[sizeof(T)]{};
  T* ptr_ = nullptr;
};

// ---- controllers (mcu_<controller>.cpp) --------------------------------------------------
void modified_pid_init() noexcept;
[[nodiscard]] float modified_pid_step(float theta, float setpoint) noexcept;
[[nodiscard]] std::uint32_t modified_pid_fault_count() noexcept;

void bilateral_pd_init() noexcept;
[[nodiscard]] Vector<float, 2> bilateral_pd_step(const Vector<float, 4>& y) noexcept;
[[nodiscard]] std::uint32_t bilateral_pd_fault_count() noexcept;

void feedback_linearization_init() noexcept;
/// The law at time t along the paper's trajectory (the reference is generated here too).
[[nodiscard]] Vector<float, 3> feedback_linearization_step(float t,
                                                           const Vector<float, 12>& y) noexcept;
[[nodiscard]] std::uint32_t feedback_linearization_fault_count() noexcept;

void near_min_time_init() noexcept;
[[nodiscard]] Vector<float, 3> near_min_time_step(const Vector<float, 6>& x) noexcept;
[[nodiscard]] std::uint32_t near_min_time_fault_count() noexcept;

void pd_init() noexcept;
[[nodiscard]] float pd_step(float q, float q_dot, float setpoint) noexcept;

// ---- simulated plants (mcu_<model>.cpp), RK4 -------------------------------------------
void flexible_link_init() noexcept;
[[nodiscard]] float flexible_link_theta() noexcept;
void flexible_link_advance(float torque, float h) noexcept;

void master_slave_init() noexcept;
[[nodiscard]] Vector<float, 4> master_slave_output() noexcept;
void master_slave_advance(const Vector<float, 2>& u, float h, int substeps) noexcept;

void armature_arm_init() noexcept;
[[nodiscard]] Vector<float, 12> armature_arm_output() noexcept;
void armature_arm_advance(const Vector<float, 3>& u, float h, int substeps) noexcept;

void dh_arm_init() noexcept;
[[nodiscard]] Vector<float, 6> dh_arm_state() noexcept;
void dh_arm_advance(const Vector<float, 3>& u, float h, int substeps) noexcept;

}  // namespace rtmanip::mcu

// ---- the C API (rtmanip.h) from C: mcu_c_api.c ----------------------------------------
extern "C" float rtmanip_mcu_c_api_demo(int steps);
