#pragma once
// A thread for the real-time loop, set up the way a Linux real-time process must be:
//   - mlockall(MCL_CURRENT | MCL_FUTURE), before the thread is created, so that its stack
//     and everything mapped later stay in RAM (no page fault on the real-time path);
//   - SCHED_FIFO at the requested priority (pthread_setschedparam on the new thread);
//   - optional CPU affinity (one CPU; pair it with isolcpus, see docs/realtime.md);
//   - a prefaulted stack: prefault_stack_bytes of it touched before the body runs;
//   - a timer slack of 1 ns (PR_SET_TIMERSLACK): without SCHED_FIFO, each absolute sleep
//     would otherwise end up to 50 us late (the default slack of SCHED_OTHER threads).
// A privilege the process is not allowed (no CAP_SYS_NICE and RLIMIT_RTPRIO below the
// priority, no CAP_IPC_LOCK and RLIMIT_MEMLOCK too small, a CPU outside the allowed set)
// is not fatal: the thread runs without it and Privileges says what was granted and, for
// what was refused, the errno. mlockall is process-wide and stays in force after the
// thread ends (munlockall is the caller's business).
#include <pthread.h>

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <string>

namespace rtmanip::rt {

struct RtThreadOptions {
  bool sched_fifo = true;                          ///< ask for SCHED_FIFO
  int priority = 80;                               ///< SCHED_FIFO priority, 1..99
  bool lock_memory = true;                         ///< ask for mlockall(MCL_CURRENT | MCL_FUTURE)
  int cpu = -1;                                    ///< pin the thread to this CPU; -1 = no affinity
  std::size_t stack_bytes = std::size_t{1} << 20;  ///< the thread's stack size
  std::size_t prefault_stack_bytes = std::size_t{256} << 10;  ///< touched before the body
  /// Where start() prints the one line about privileges (rtmanip::rt::describe); nullptr
  /// for none. It is printed from the calling (non-real-time) thread.
  std::FILE* log = stderr;
};

/// What the process was granted. *_error is the errno of a refused request (0 otherwise).
struct Privileges {
  bool sched_fifo_requested = false;
  bool sched_fifo = false;
  int priority = 0;  ///< the priority in force (0 under SCHED_OTHER)
  int sched_fifo_error = 0;
  bool mlockall_requested = false;
  bool mlockall = false;
  int mlockall_error = 0;
  bool affinity_requested = false;
  bool affinity = false;
  int cpu = -1;  ///< the CPU asked for
  int affinity_error = 0;
  std::size_t stack_prefaulted_bytes = 0;
  long timer_slack_ns = 0;  ///< the thread's timer slack after set-up (PR_GET_TIMERSLACK)
  int policy = 0;           ///< sched_getscheduler(0) on the thread after set-up
};

/// One line: "sched_fifo=granted(priority=80) mlockall=denied(EPERM) affinity=not_requested".
[[nodiscard]] std::string describe(const Privileges& p);

/// Touches `bytes` of the calling thread's stack (below the caller's frame).
void prefault_stack(std::size_t bytes) noexcept;

class RealtimeThread {
 public:
  using Body = void (*)(void* context);

  RealtimeThread() = default;
  ~RealtimeThread();
  RealtimeThread(const RealtimeThread&) = delete;
  RealtimeThread& operator=(const RealtimeThread&) = delete;

  /// Locks memory (if asked), starts a thread that applies the options and then runs
  /// body(context), and returns once the options are applied: privileges() is then valid.
  /// False (error() says why) only when no thread could be created at all.
  bool start(const RtThreadOptions& options, Body body, void* context);
  /// Waits for the body to return.
  void join() noexcept;
  [[nodiscard]] bool joinable() const noexcept { return started_; }
  [[nodiscard]] const Privileges& privileges() const noexcept { return privileges_; }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }

 private:
  static void* entry(void* self) noexcept;

  RtThreadOptions options_{};
  Body body_ = nullptr;
  void* context_ = nullptr;
  Privileges privileges_{};
  std::atomic<bool> ready_{false};
  bool started_ = false;
  pthread_t handle_{};
  std::string error_;
};

}  // namespace rtmanip::rt
