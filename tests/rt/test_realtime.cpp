// The loop on the host's clock, on RtRunner's real-time thread: a short run (0.2 s) whose
// counts are consistent, privileges reported as the kernel granted them (SCHED_FIFO,
// mlockall and affinity may or may not be allowed here: the test passes either way but
// checks the report against sched_getscheduler, capabilities and getrlimit), a run with
// every privilege taken away that still completes, and no allocation on the loop's thread
// in its steady state (operator new and, through the linker's --wrap, malloc).
// Nothing here asserts a duration: only counts and orderings that hold on any host.
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "alloc_counter.hpp"
#include "rtmanip/control/pd.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/rt/rt.hpp"
#include "malloc_counter.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::rt;

constexpr double kH = 1e-3;

/// What the loop's own thread looks like, seen from inside read()/write().
struct ThreadProbe {
  std::atomic<int> policy{-1};
  std::atomic<int> priority{-1};
  std::atomic<int> cpus{-1};  ///< CPUs in the thread's affinity mask
  std::atomic<int> first_cpu{-1};
  long start_k = 50;  ///< allocations counted from this sample's read() ...
  long end_k = -1;    ///< ... to this sample's write()
  std::size_t new_start = 0, malloc_start = 0;
  std::atomic<long> new_count{-1}, malloc_count{-1};
  std::atomic<long> fresh_in_window{
      0};  ///< samples start_k .. end_k read fresh (hardware with fresh())
};

template <class Inner>
struct Probed {
  using Scalar = typename Inner::Scalar;
  using Measurement = typename Inner::Measurement;
  using Command = typename Inner::Command;
  Inner* inner;
  ThreadProbe* probe;
  Measurement read(const Tick<Scalar>& tick) noexcept {
    if (tick.k == 0) {
      sched_param sp{};
      int pol = 0;
      pthread_getschedparam(pthread_self(), &pol, &sp);
      probe->policy = sched_getscheduler(0);
      probe->priority = sp.sched_priority;
      cpu_set_t set;
      CPU_ZERO(&set);
      if (sched_getaffinity(0, sizeof(set), &set) == 0) {
        probe->cpus = CPU_COUNT(&set);
        for (int c = 0; c < CPU_SETSIZE; ++c) {
          if (CPU_ISSET(static_cast<std::size_t>(c), &set)) {
            probe->first_cpu = c;
            break;
          }
        }
      }
    }
    if (tick.k == probe->start_k) {
      probe->new_start = test::allocation_count();
      probe->malloc_start = test::c_allocation_count();
    }
    Measurement y = inner->read(tick);
    if constexpr (requires { inner->fresh(); }) {
      if (tick.k >= probe->start_k && tick.k <= probe->end_k && inner->fresh())
        ++probe->fresh_in_window;
    }
    return y;
  }
  void write(const Tick<Scalar>& tick, const Command& u) noexcept {
    inner->write(tick, u);
    if (tick.k == probe->end_k) {
      probe->new_count = static_cast<long>(test::allocation_count() - probe->new_start);
      probe->malloc_count = static_cast<long>(test::c_allocation_count() - probe->malloc_start);
    }
  }
  [[nodiscard]] HardwareStats stats() const noexcept { return inner->stats(); }
};

struct Caps {
  bool sys_nice = false;
  bool ipc_lock = false;
};
Caps effective_caps() {
  __user_cap_header_struct hdr{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  Caps c;
  if (syscall(SYS_capget, &hdr, data) == 0) {
    c.sys_nice = (data[CAP_SYS_NICE / 32].effective >> (CAP_SYS_NICE % 32)) & 1u;
    c.ipc_lock = (data[CAP_IPC_LOCK / 32].effective >> (CAP_IPC_LOCK % 32)) & 1u;
  }
  return c;
}
bool drop_caps() {
  __user_cap_header_struct hdr{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &hdr, data) != 0) return false;
  for (int cap : {CAP_SYS_NICE, CAP_IPC_LOCK}) {
    const unsigned bit = 1u << (cap % 32);
    data[cap / 32].effective &= ~bit;
    data[cap / 32].permitted &= ~bit;
    data[cap / 32].inheritable &= ~bit;
  }
  return syscall(SYS_capset, &hdr, data) == 0;
}
rlim_t soft_limit(int resource) {
  rlimit r{};
  getrlimit(resource, &r);
  return r.rlim_cur;
}
long locked_kib() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("VmLck:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  }
  return -1;
}

struct PendulumPlant {
  Pendulum<double> plant{PendulumParams<double>{1.0, 0.5, 0.1, 9.81}};
  PdController<double, 1> pd{gains(), kH};
  static PdGains<double, 1> gains() {
    PdGains<double, 1> g;
    g.kp << 20.0;
    g.kd << 2.0;
    return g;
  }
};

void expect_consistent_counts(const RtReport& r) {
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.samples + r.skipped, r.requested);
  EXPECT_GE(r.samples, 1);
  EXPECT_LE(r.deadline_misses, r.samples);
  EXPECT_EQ(r.wakeup_latency.count, static_cast<std::uint64_t>(r.samples));
  EXPECT_EQ(r.step_time.count, static_cast<std::uint64_t>(r.samples));
  // The last deadline lies (requested - 1) periods after the first, and the loop never
  // wakes before a deadline (clock_nanosleep on an absolute time).
  EXPECT_GE(r.wall_time_s, static_cast<double>(r.requested - 1) * r.sample_time_s - 1e-9);
  EXPECT_GE(r.wakeup_latency.min_us, 0.0);
  EXPECT_LE(r.wakeup_latency.p50_us, r.wakeup_latency.p99_us);
  EXPECT_LE(r.wakeup_latency.p99_us, r.wakeup_latency.p999_us);
  EXPECT_LE(r.wakeup_latency.p999_us, r.wakeup_latency.max_us);
  EXPECT_LE(r.step_time.p50_us, r.step_time.p99_us);
  EXPECT_LE(r.step_time.p99_us, r.step_time.max_us);
  EXPECT_LE(r.cycle_time.p50_us, r.cycle_time.p99_us);
  EXPECT_LE(r.cycle_time.p99_us, r.cycle_time.max_us);
  EXPECT_LE(r.step_time.max_us, r.cycle_time.max_us);
}

TEST(RtRealtime, AShortRealRunIsConsistentAndReportsThePrivilegesItGot) {
  PendulumPlant rig;
  const Vector<double, 2> x0(0.2, 0.0);
  SimulatedPlant sim(rig.plant, FixedStep<Rk4>{4}, x0, kH);
  ThreadProbe probe;
  Probed<decltype(sim)> hw{&sim, &probe};
  const auto r = [](double) { return Vector<double, 2>(1.0, 0.0); };  // set-point [q_d, 0]
  PeriodicLoop loop(hw, rig.pd, r, kH);
  RtThreadOptions t;  // SCHED_FIFO 80 and mlockall requested
  t.cpu = 0;
  long drained = 0;
  std::ostringstream csv;
  TelemetryCsv writer(csv);
  testing::internal::CaptureStderr();
  const RtReport rep =
      run_realtime(loop, samples_for_duration(0.2, kH), t, [&](const decltype(loop)::Telemetry& s) {
        ++drained;
        writer(s);
      });
  const std::string err = testing::internal::GetCapturedStderr();

  EXPECT_EQ(rep.requested, 201);
  expect_consistent_counts(rep);
  EXPECT_EQ(drained + rep.telemetry_dropped, rep.samples);
  EXPECT_EQ(rep.hardware.held_periods, static_cast<std::uint64_t>(rep.skipped));
  // One line on stderr, the same as the report's.
  const Privileges& p = rep.privileges;
  EXPECT_TRUE(rep.realtime_thread);
  EXPECT_EQ(err, "rtmanip rt: " + describe(p) + "\n");

  // SCHED_FIFO: what the loop's thread runs under is what the report says.
  const Caps caps = effective_caps();
  const bool may_fifo = caps.sys_nice || soft_limit(RLIMIT_RTPRIO) >= 80;
  EXPECT_TRUE(p.sched_fifo_requested);
  EXPECT_EQ(p.sched_fifo, probe.policy.load() == SCHED_FIFO);
  if (p.sched_fifo) {
    EXPECT_TRUE(may_fifo);
    EXPECT_EQ(p.priority, 80);
    EXPECT_EQ(probe.priority.load(), 80);
  } else {
    EXPECT_NE(p.sched_fifo_error, 0);
    if (!may_fifo) {
      EXPECT_EQ(p.sched_fifo_error, EPERM);
    }
  }
  // mlockall: locked memory shows in /proc/self/status.
  EXPECT_TRUE(p.mlockall_requested);
  if (p.mlockall) {
    EXPECT_GT(locked_kib(), 0);
  } else if (p.mlockall_error == ENOTSUP) {
    // mlockall returned 0 but nothing is locked (AddressSanitizer intercepts it): reported.
    EXPECT_EQ(locked_kib(), 0);
  } else {
    EXPECT_NE(p.mlockall_error, 0);
    EXPECT_FALSE(caps.ipc_lock);
  }
  // Affinity to CPU 0, which every host has (unless a cpuset leaves it out).
  EXPECT_EQ(p.affinity, probe.cpus.load() == 1 && probe.first_cpu.load() == 0);
  EXPECT_GT(p.stack_prefaulted_bytes, 0u);
  // 1 ns as asked, or 0: the kernel keeps no slack for a SCHED_FIFO thread.
  EXPECT_GE(p.timer_slack_ns, 0);
  EXPECT_LE(p.timer_slack_ns, 1);
  // The CSV has a header and one row per drained sample.
  const std::string text = csv.str();
  EXPECT_EQ(text.rfind("k,t_s,y0,y1,r0,r1,u0,faults,fresh,latency_us,step_us,cycle_us\n", 0), 0u);
  EXPECT_EQ(static_cast<long>(std::count(text.begin(), text.end(), '\n')), drained + 1);
}

/// Runs without CAP_SYS_NICE and CAP_IPC_LOCK, RLIMIT_RTPRIO and RLIMIT_MEMLOCK at 0, and
/// an affinity to a CPU that does not exist; exits 0 when the run completed and the report
/// says what was refused.
[[noreturn]] void run_unprivileged() {
  rlimit zero{0, 0};
  const bool dropped =
      drop_caps() && setrlimit(RLIMIT_RTPRIO, &zero) == 0 && setrlimit(RLIMIT_MEMLOCK, &zero) == 0;
  PendulumPlant rig;
  const Vector<double, 2> x0(0.2, 0.0);
  SimulatedPlant sim(rig.plant, FixedStep<Rk4>{4}, x0, kH);
  const auto r = [](double) { return Vector<double, 2>(1.0, 0.0); };  // set-point [q_d, 0]
  PeriodicLoop loop(sim, rig.pd, r, kH);
  RtThreadOptions t;
  t.cpu = CPU_SETSIZE - 1;
  const RtReport rep = run_realtime(loop, samples_for_duration(0.1, kH), t);
  const Privileges& p = rep.privileges;
  int bad = 0;
  if (!dropped) bad |= 1;
  if (p.sched_fifo || p.sched_fifo_error != EPERM || p.policy == SCHED_FIFO) bad |= 2;
  if (p.mlockall || p.mlockall_error == 0) bad |= 4;
  if (p.affinity || p.affinity_error == 0) bad |= 8;
  if (rep.samples + rep.skipped != rep.requested || rep.requested != 101 || rep.samples < 1)
    bad |= 16;
  std::fprintf(stderr, "unprivileged run: samples %ld skipped %ld, verdict %d\n", rep.samples,
               rep.skipped, bad);
  std::fflush(stderr);
  std::_Exit(bad);
}

TEST(RtRealtimeDeathTest, WithoutPrivilegesTheLoopRunsAndSaysWhatWasRefused) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(run_unprivileged(), testing::ExitedWithCode(0),
              "rtmanip rt: sched_fifo=denied\\(EPERM\\) mlockall=denied\\((EPERM|ENOTSUP)\\) "
              "affinity=denied\\(EINVAL\\)\\(cpu=1023\\)");
}

TEST(RtRealtime, TheLoopThreadDoesNotAllocateInItsSteadyState) {
  PendulumPlant rig;
  const Vector<double, 2> x0(0.2, 0.0);
  SimulatedPlant sim(rig.plant, FixedStep<Rk4>{4}, x0, kH);
  ThreadProbe probe;
  const long n = samples_for_duration(0.3, kH);
  probe.end_k = n - 1;
  Probed<decltype(sim)> hw{&sim, &probe};
  const auto r = [](double t) { return Vector<double, 2>(t < 0.1 ? 1.0 : 0.0, 0.0); };
  LoopOptions o;
  o.overrun = OverrunPolicy::catch_up;  // every sample runs, the probes at 50 and n-1 too
  PeriodicLoop loop(hw, rig.pd, r, kH, o);
  RtThreadOptions t;
  t.log = nullptr;
  long drained = 0;
  const RtReport rep = run_realtime(loop, n, t, [&](const auto&) { ++drained; });
  EXPECT_EQ(rep.samples, n);
  EXPECT_EQ(probe.new_count.load(), 0);
  EXPECT_EQ(probe.malloc_count.load(), 0);
}

/// Answers every command k with measurement k + 1 (sample index and zero).
void echo_plant(UdpSocket* s, const std::atomic<bool>* stop) {
  std::array<std::byte, wire::kMaxPacketBytes + 1> in{};
  std::array<std::byte, wire::kMaxPacketBytes> out{};
  while (!stop->load()) {
    if (!s->wait_readable(20)) continue;
    const UdpSocket::Datagram d = s->receive(in);
    if (d.size < 0) continue;
    const wire::Decoded dec =
        wire::decode(std::span<const std::byte>(in.data(), static_cast<std::size_t>(d.size)),
                     wire::Kind::command, 1);
    if (dec.error != wire::Error::none) continue;
    const std::array<double, 2> y{static_cast<double>(dec.header.sequence + 1), 0.0};
    const std::size_t n =
        wire::encode<double>(out, wire::Kind::measurement, dec.header.sequence + 1,
                             dec.header.timestamp + kH, std::span<const double>(y));
    (void)s->send(std::span<const std::byte>(out.data(), n));
  }
}

TEST(RtRealtime, TheUdpLoopThreadDoesNotAllocateInItsSteadyState) {
  UdpHardware<double, 2, 1> udp(UdpOptions{});
  ASSERT_TRUE(udp.ok()) << udp.error();
  UdpSocket plant;
  ASSERT_TRUE(plant.open(0, udp.local_port())) << plant.error();
  ASSERT_TRUE(udp.socket().set_peer(plant.local_port()));
  std::atomic<bool> stop{false};
  std::thread peer(echo_plant, &plant, &stop);

  PendulumPlant rig;
  ThreadProbe probe;
  const long n = samples_for_duration(0.3, kH);
  probe.end_k = n - 1;
  Probed<decltype(udp)> hw{&udp, &probe};
  const auto r = [](double) { return Vector<double, 2>(0.0, 0.0); };
  LoopOptions o;
  o.overrun = OverrunPolicy::catch_up;
  PeriodicLoop loop(hw, rig.pd, r, kH, o);
  RtThreadOptions t;
  t.log = nullptr;
  const RtReport rep = run_realtime(loop, n, t);
  stop = true;
  peer.join();
  expect_consistent_counts(rep);
  EXPECT_EQ(probe.new_count.load(), 0);
  EXPECT_EQ(probe.malloc_count.load(), 0);
  // The window counted received packets (not only dropouts): the receive path ran in it.
  EXPECT_GT(probe.fresh_in_window.load(), 0);
  // The counts add up whatever the timing was: each sample is fresh or a dropout, each
  // command sent or refused.
  EXPECT_EQ(rep.hardware.fresh + rep.hardware.dropouts, static_cast<std::uint64_t>(rep.samples));
  EXPECT_EQ(rep.hardware.sent + rep.hardware.send_errors, static_cast<std::uint64_t>(rep.samples));
  EXPECT_EQ(rep.hardware.malformed, 0u);
}

}  // namespace
