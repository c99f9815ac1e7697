#pragma once
// Time for the periodic loop (rtmanip/rt/periodic_loop.hpp): a clock that says what time it
// is and a sleeper that waits until an absolute time, both in integer nanoseconds.
//
// The loop is a template on both, so that its schedule logic runs in tests on ManualTime,
// a clock that only moves when told (deterministic, as fast as the code runs), and on a
// real host on CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME): an absolute deadline
// cannot drift, whatever the wake-up latency of each period.
#include <cerrno>
#include <concepts>
#include <cstdint>
#include <ctime>

namespace rtmanip::rt {

/// Nanoseconds on the loop's clock (CLOCK_MONOTONIC on a host).
using Nanoseconds = std::int64_t;

inline constexpr Nanoseconds kNanosecondsPerSecond = 1'000'000'000;

template <class C>
concept LoopClock = requires(C& c) {
  { c.now() }
  noexcept->std::same_as<Nanoseconds>;
};

template <class S>
concept LoopSleeper = requires(S& s, Nanoseconds deadline) {
  { s.sleep_until(deadline) }
  noexcept;
};

/// CLOCK_MONOTONIC: never set, never steps; what clock_nanosleep below sleeps on.
struct MonotonicClock {
  [[nodiscard]] Nanoseconds now() const noexcept {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<Nanoseconds>(ts.tv_sec) * kNanosecondsPerSecond +
           static_cast<Nanoseconds>(ts.tv_nsec);
  }
};

/// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): sleeps until the absolute deadline
/// (returns at once when it has passed); a signal only restarts the same absolute sleep.
struct AbsoluteSleeper {
  void sleep_until(Nanoseconds deadline) const noexcept {
    timespec ts{};
    ts.tv_sec = static_cast<std::time_t>(deadline / kNanosecondsPerSecond);
    ts.tv_nsec = static_cast<long>(deadline % kNanosecondsPerSecond);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
};

/// A time line for tests and replays: it moves only by advance() or a ManualSleeper.
struct ManualTime {
  Nanoseconds now_ns = 0;
  constexpr void advance(Nanoseconds d) noexcept { now_ns += d; }
};

struct ManualClock {
  ManualTime* time = nullptr;
  [[nodiscard]] Nanoseconds now() const noexcept { return time->now_ns; }
};

/// No wake-up latency: the sleeper wakes exactly at the deadline.
struct NoWakeDelay {
  constexpr Nanoseconds operator()(Nanoseconds /*deadline*/) const noexcept { return 0; }
};

/// Jumps the manual time to the deadline (when it lies ahead), then adds the wake-up
/// latency the test chose for that deadline: a late wake-up, as an OS gives.
template <class WakeDelay = NoWakeDelay>
struct ManualSleeper {
  ManualTime* time = nullptr;
  WakeDelay wake_delay{};
  void sleep_until(Nanoseconds deadline) noexcept {
    if (deadline > time->now_ns) time->now_ns = deadline;
    time->now_ns += wake_delay(deadline);
  }
};

}  // namespace rtmanip::rt
