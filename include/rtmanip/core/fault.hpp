#pragma once
// Fault flags reported by controllers. A controller never throws or prints on its
// real-time path: it raises a flag, holds (or limits) its command, and goes on.
#include <cstdint>

namespace rtmanip {

enum class Fault : std::uint8_t {
  none = 0,
  bad_sample_time = 1u << 0,     ///< dt <= 0, NaN or Inf: the last command was held.
  non_finite_input = 1u << 1,    ///< NaN/Inf in the measurement or reference: held.
  saturated = 1u << 2,           ///< the command was clipped to its limits.
  solver = 1u << 3,              ///< an internal solve failed (e.g. singular matrix): held.
  stale_measurement = 1u << 4,   ///< the measurement repeated (sensor dropout): held.
  sample_time_jitter = 1u << 5,  ///< dt is off the nominal period by more than allowed:
                                 ///< reported only, the step uses the measured dt.
  invalid_parameters = 1u << 6,  ///< the controller was built from parameters that failed
                                 ///< validate(): every step holds its command.
};

[[nodiscard]] constexpr Fault operator|(Fault a, Fault b) noexcept {
  return static_cast<Fault>(static_cast<std::uint8_t>(a) | static_cast<std::uint8_t>(b));
}
[[nodiscard]] constexpr Fault operator&(Fault a, Fault b) noexcept {
  return static_cast<Fault>(static_cast<std::uint8_t>(a) & static_cast<std::uint8_t>(b));
}
constexpr Fault& operator|=(Fault& a, Fault b) noexcept { return a = a | b; }
[[nodiscard]] constexpr bool any(Fault f) noexcept { return f != Fault::none; }
[[nodiscard]] constexpr bool has(Fault set, Fault flag) noexcept { return any(set & flag); }

/// Faults seen at the last step and latched since the last clear.
struct FaultStatus {
  Fault last = Fault::none;     ///< faults raised by the most recent step() only
  Fault latched = Fault::none;  ///< every fault since construction or clear()
  std::uint32_t count = 0;      ///< number of steps that raised a hold-type fault
  constexpr void raise(Fault f) noexcept {
    last |= f;
    latched |= f;
  }
  /// A fault that makes the step hold its last command: raised and counted.
  constexpr void hold(Fault f) noexcept {
    raise(f);
    ++count;
  }
  constexpr void begin_step() noexcept { last = Fault::none; }
  constexpr void clear() noexcept { *this = FaultStatus{}; }
};

}  // namespace rtmanip
