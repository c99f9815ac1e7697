// The real-time thread: memory locking, SCHED_FIFO, affinity and stack prefaulting, each
// tried and reported, none fatal.
#include "rtmanip/rt/realtime_thread.hpp"

#include <alloca.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace rtmanip::rt {
namespace {

/// VmLck of /proc/self/status in KiB (-1 if unreadable).
long locked_kib() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return -1;
  char line[256];
  long kib = -1;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, "VmLck:", 6) == 0) {
      kib = std::strtol(line + 6, nullptr, 10);
      break;
    }
  }
  std::fclose(f);
  return kib;
}

}  // namespace

namespace {

const char* errno_name(int e) {
  switch (e) {
    case 0: return "0";
    case EPERM: return "EPERM";
    case EINVAL: return "EINVAL";
    case ENOMEM: return "ENOMEM";
    case EAGAIN: return "EAGAIN";
    case ESRCH: return "ESRCH";
    case EFAULT: return "EFAULT";
    case ENOTSUP: return "ENOTSUP";
    default: return nullptr;
  }
}

std::string verdict(bool requested, bool granted, int error) {
  if (!requested) return "not_requested";
  if (granted) return "granted";
  const char* n = errno_name(error);
  return std::string("denied(") + (n != nullptr ? n : std::to_string(error).c_str()) + ")";
}

constexpr std::size_t kStackGuard = std::size_t{64} << 10;  // left untouched by the prefault

}  // namespace

std::string describe(const Privileges& p) {
  std::string s = "sched_fifo=" + verdict(p.sched_fifo_requested, p.sched_fifo, p.sched_fifo_error);
  if (p.sched_fifo) s += "(priority=" + std::to_string(p.priority) + ")";
  s += " mlockall=" + verdict(p.mlockall_requested, p.mlockall, p.mlockall_error);
  s += " affinity=" + verdict(p.affinity_requested, p.affinity, p.affinity_error);
  if (p.affinity_requested) s += "(cpu=" + std::to_string(p.cpu) + ")";
  s += " stack_prefaulted=" + std::to_string(p.stack_prefaulted_bytes >> 10) + "KiB";
  s += " timer_slack=" + std::to_string(p.timer_slack_ns) + "ns";
  return s;
}

void prefault_stack(std::size_t bytes) noexcept {
  if (bytes == 0) return;
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 0;
  p[bytes - 1] = 0;
}

RealtimeThread::~RealtimeThread() { join(); }

bool RealtimeThread::start(const RtThreadOptions& options, Body body, void* context) {
  if (started_) {
    error_ = "rt: the thread is already running";
    return false;
  }
  options_ = options;
  body_ = body;
  context_ = context;
  privileges_ = Privileges{};
  error_.clear();
  ready_.store(false, std::memory_order_relaxed);

  if (options_.lock_memory) {
    privileges_.mlockall_requested = true;
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      // Granted only if memory is locked now: AddressSanitizer, for one, intercepts
      // mlockall and returns 0 without locking anything (its shadow is terabytes).
      if (locked_kib() > 0) {
        privileges_.mlockall = true;
      } else {
        privileges_.mlockall_error = ENOTSUP;
      }
    } else {
      privileges_.mlockall_error = errno;
    }
  }

  pthread_attr_t attr;
  if (pthread_attr_init(&attr) != 0) {
    error_ = "rt: pthread_attr_init failed";
    return false;
  }
  const std::size_t stack = std::max<std::size_t>(
      options_.stack_bytes, static_cast<std::size_t>(PTHREAD_STACK_MIN) + kStackGuard);
  pthread_attr_setstacksize(&attr, stack);
  options_.stack_bytes = stack;
  const int rc = pthread_create(&handle_, &attr, &RealtimeThread::entry, this);
  pthread_attr_destroy(&attr);
  if (rc != 0) {
    error_ = std::string("rt: pthread_create failed: ") + std::strerror(rc);
    return false;
  }
  started_ = true;
  ready_.wait(false, std::memory_order_acquire);
  return true;
}

void* RealtimeThread::entry(void* self) noexcept {
  auto* t = static_cast<RealtimeThread*>(self);
  const RtThreadOptions& o = t->options_;
  Privileges& p = t->privileges_;
  if (o.sched_fifo) {
    p.sched_fifo_requested = true;
    sched_param sp{};
    sp.sched_priority = std::clamp(o.priority, sched_get_priority_min(SCHED_FIFO),
                                   sched_get_priority_max(SCHED_FIFO));
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      p.sched_fifo = true;
    } else {
      p.sched_fifo_error = rc;
    }
  }
  if (o.cpu >= 0) {
    p.affinity_requested = true;
    p.cpu = o.cpu;
    if (o.cpu >= CPU_SETSIZE) {
      p.affinity_error = EINVAL;
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(static_cast<std::size_t>(o.cpu), &set);
      const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
      if (rc == 0) {
        p.affinity = true;
      } else {
        p.affinity_error = rc;
      }
    }
  }
  // A SCHED_OTHER thread's sleeps end up to its timer slack late (50 us by default); a
  // real-time policy has none (the kernel reports 0). Ask for the least (1 ns) in case
  // SCHED_FIFO was refused.
  (void)prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  const int slack = prctl(PR_GET_TIMERSLACK, 0UL, 0UL, 0UL, 0UL);
  p.timer_slack_ns = slack < 0 ? -1 : static_cast<long>(slack);
  const std::size_t room = o.stack_bytes > kStackGuard ? o.stack_bytes - kStackGuard : 0;
  const std::size_t prefault = std::min(o.prefault_stack_bytes, room);
  prefault_stack(prefault);
  p.stack_prefaulted_bytes = prefault;
  sched_param now{};
  int policy = 0;
  if (pthread_getschedparam(pthread_self(), &policy, &now) == 0) {
    p.policy = policy;
    p.priority = policy == SCHED_FIFO || policy == SCHED_RR ? now.sched_priority : 0;
  }
  t->ready_.store(true, std::memory_order_release);
  t->ready_.notify_all();
  t->body_(t->context_);
  return nullptr;
}

void RealtimeThread::join() noexcept {
  if (!started_) return;
  pthread_join(handle_, nullptr);
  started_ = false;
}

}  // namespace rtmanip::rt
