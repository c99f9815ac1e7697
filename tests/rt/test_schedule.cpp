// The schedule of the periodic loop on a manual clock: absolute deadlines that do not
// drift, the overrun policies (skip, catch_up), a command held across skipped samples, the
// dt given to the controller, stopping, and the loop's building blocks (SPSC ring,
// histogram, wire format). Time is simulated: nothing here depends on the host's timing.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <thread>
#include <vector>

#include "rtmanip/control/pd.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/rt/periodic_loop.hpp"
#include "rtmanip/rt/wire.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::rt;
using V1 = Vector<double, 1>;

constexpr Nanoseconds kMs = 1'000'000;
constexpr Nanoseconds kUs = 1'000;

/// Measurement = the sample index; each read() costs cost_ns of manual time (overrun_ns
/// at sample overrun_k); write() records the sample index, the command and the time.
struct ScriptedHardware {
  using Scalar = double;
  using Measurement = V1;
  using Command = V1;
  ManualTime* time = nullptr;
  Nanoseconds cost_ns = 100 * kUs;
  long overrun_k = -1;
  Nanoseconds overrun_ns = 0;
  std::vector<long> written_k{};
  std::vector<Nanoseconds> written_at{};
  std::vector<double> written_u{};

  Measurement read(const Tick<double>& tick) noexcept {
    time->advance(tick.k == overrun_k ? overrun_ns : cost_ns);
    return V1(static_cast<double>(tick.k));
  }
  void write(const Tick<double>& tick, const Command& u) noexcept {
    if (written_k.size() < written_k.capacity()) {
      written_k.push_back(tick.k);
      written_at.push_back(time->now_ns);
      written_u.push_back(u(0));
    }
  }
};

/// u = y + r; records the dt of each step(y, r, dt) call.
struct EchoController {
  using Reference = V1;
  std::vector<double> dts;
  V1 step(const V1& y, const V1& r) noexcept { return step(y, r, -1.0); }
  V1 step(const V1& y, const V1& r, double dt) noexcept {
    if (dts.size() < dts.capacity()) dts.push_back(dt);
    return y + r;
  }
};

struct ZeroReference {
  V1 operator()(double) const noexcept { return V1::Zero(); }
};

/// Wake-up latency in [0, 300 us) from a fixed-seed generator; checks every requested
/// deadline against first + n h_ns (h an integer number of ns).
struct CheckingSleeper {
  ManualTime* time = nullptr;
  Nanoseconds first = 0;
  Nanoseconds h_ns = 0;
  long calls = 0;
  long wrong = 0;
  std::uint64_t state = 12345;
  void sleep_until(Nanoseconds deadline) noexcept {
    if (deadline != first + calls * h_ns) ++wrong;
    ++calls;
    if (deadline > time->now_ns) time->now_ns = deadline;
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    time->now_ns += static_cast<Nanoseconds>((state >> 33) % (300 * kUs));
  }
};

TEST(RtSchedule, AbsoluteDeadlinesDoNotDriftOverAMillionPeriods) {
  ManualTime time{5 * kMs};
  ScriptedHardware hw{&time};
  EchoController ctl;
  LoopOptions o;
  o.telemetry_capacity = 0;
  const Nanoseconds first = time.now_ns + kMs;  // start(): one period from now
  PeriodicLoop loop(hw, ctl, ZeroReference{}, 1e-3, o, ManualClock{&time},
                    CheckingSleeper{&time, first, kMs});
  const long n = 1'000'001;
  loop.run(n);
  EXPECT_EQ(loop.sleeper().calls, n);
  EXPECT_EQ(loop.sleeper().wrong, 0);
  EXPECT_EQ(loop.counters().samples, n);
  EXPECT_EQ(loop.counters().deadline_misses, 0);
  EXPECT_EQ(loop.deadline_at(1'000'000), first + 1'000'000 * kMs);
  // The last wake-up is within the latency bound of its own deadline: 1e6 latencies of up
  // to 300 us did not accumulate.
  EXPECT_LT(time.now_ns, loop.deadline_at(n - 1) + 300 * kUs + 100 * kUs);
  EXPECT_LT(loop.latency_histogram().max(), 300 * kUs);
  EXPECT_LE(loop.latency_histogram().percentile(0.5), loop.latency_histogram().percentile(0.99));
}

TEST(RtSchedule, APeriodThatIsNotAWholeNumberOfNanosecondsDoesNotDriftEither) {
  ManualTime time{0};
  ScriptedHardware hw{&time, 10 * kUs};
  EchoController ctl;
  LoopOptions o;
  o.telemetry_capacity = 0;
  PeriodicLoop loop(hw, ctl, ZeroReference{}, 1.0 / 3000.0, o, ManualClock{&time},
                    ManualSleeper<>{&time});
  loop.start_at(3'000'001, 0);
  while (loop.cycle()) {
  }
  EXPECT_EQ(loop.deadline_at(3), 1'000'000);  // 1 ms after the first deadline
  EXPECT_EQ(loop.deadline_at(3'000), 1'000'000'000);
  EXPECT_EQ(loop.deadline_at(3'000'000), 1'000'000'000'000);  // 1000 s, to the nanosecond
  EXPECT_EQ(loop.counters().deadline_misses, 0);
}

struct OverrunRun {
  std::vector<long> k;
  std::vector<Nanoseconds> latency;
  LoopCounters counters;
  std::vector<long> written_k{};
  std::vector<Nanoseconds> written_at{};
  std::vector<double> dts;
  Nanoseconds first = 0;
};

// Sample 5 costs 2.5 periods; every other sample 0.1 period.
OverrunRun run_with_overrun(OverrunPolicy policy, DtSource dt) {
  ManualTime time{0};
  ScriptedHardware hw{&time};
  hw.overrun_k = 5;
  hw.overrun_ns = 2500 * kUs;
  hw.written_k.reserve(64);
  hw.written_at.reserve(64);
  hw.written_u.reserve(64);
  EchoController ctl;
  ctl.dts.reserve(64);
  LoopOptions o;
  o.overrun = policy;
  o.dt = dt;
  o.telemetry_capacity = 64;
  PeriodicLoop loop(hw, ctl, ZeroReference{}, 1e-3, o, ManualClock{&time}, ManualSleeper<>{&time});
  loop.start_at(12, 10 * kMs);
  while (loop.cycle()) {
  }
  OverrunRun r;
  typename decltype(loop)::Telemetry s;
  while (loop.telemetry().try_pop(s)) {
    r.k.push_back(s.k);
    r.latency.push_back(s.latency_ns);
  }
  r.counters = loop.counters();
  r.written_k = hw.written_k;
  r.written_at = hw.written_at;
  r.dts = ctl.dts;
  r.first = 10 * kMs;
  return r;
}

TEST(RtSchedule, SkipPolicyCountsTheOverrunAndResumesAtTheNextPeriodBoundary) {
  const OverrunRun r = run_with_overrun(OverrunPolicy::skip, DtSource::nominal);
  // Sample 5 ends at d5 + 2.5 h: d6 and d7 have passed, d8 is the first one ahead.
  EXPECT_EQ(r.k, (std::vector<long>{0, 1, 2, 3, 4, 5, 8, 9, 10, 11}));
  EXPECT_EQ(r.counters.deadline_misses, 1);
  EXPECT_EQ(r.counters.skipped, 2);
  EXPECT_EQ(r.counters.samples, 10);
  EXPECT_EQ(r.latency[6], 0);  // sample 8 wakes on its own deadline
  // The command after the overrun goes out at its own deadline, not later: the overrun
  // did not block it.
  ASSERT_EQ(r.written_k[6], 8);
  EXPECT_EQ(r.written_at[6], r.first + 8 * kMs + 100 * kUs);
}

TEST(RtSchedule, SkipPastTheLastSampleCountsOnlyTheRunsInstants) {
  // 12 instants (k = 0 .. 11); sample 10 costs 2.5 periods and ends after d11 and d12: the
  // next deadline ahead is d13, past the run's end. The run skipped instant 11 only; d12
  // and later are not part of it. Every instant is run or skipped, once.
  ManualTime time{0};
  ScriptedHardware hw{&time};
  hw.overrun_k = 10;
  hw.overrun_ns = 2500 * kUs;
  EchoController ctl;
  LoopOptions o;
  o.overrun = OverrunPolicy::skip;
  o.telemetry_capacity = 0;
  PeriodicLoop loop(hw, ctl, ZeroReference{}, 1e-3, o, ManualClock{&time}, ManualSleeper<>{&time});
  loop.start_at(12, 10 * kMs);
  while (loop.cycle()) {
  }
  EXPECT_EQ(loop.counters().samples, 11);
  EXPECT_EQ(loop.counters().deadline_misses, 1);
  EXPECT_EQ(loop.counters().skipped, 1);
  EXPECT_EQ(loop.counters().samples + loop.counters().skipped, loop.counters().requested);
}

TEST(RtSchedule, CatchUpPolicyRunsTheLateSamplesBackToBack) {
  const OverrunRun r = run_with_overrun(OverrunPolicy::catch_up, DtSource::nominal);
  EXPECT_EQ(r.k, (std::vector<long>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}));
  // Sample 5 ends at d5 + 2.5 h (after d6): sample 6 starts at once, 1.5 h late, and ends
  // at d5 + 2.6 h (after d7): a second miss; sample 7 starts 0.6 h late and ends in time.
  EXPECT_EQ(r.counters.deadline_misses, 2);
  EXPECT_EQ(r.counters.skipped, 0);
  EXPECT_EQ(r.latency[6], 1500 * kUs);
  EXPECT_EQ(r.latency[7], 600 * kUs);
  EXPECT_EQ(r.latency[8], 0);
}

TEST(RtSchedule, DtSourceSetsWhatTheControllerIsSteppedWith) {
  const OverrunRun nominal = run_with_overrun(OverrunPolicy::skip, DtSource::nominal);
  for (double dt : nominal.dts) EXPECT_EQ(dt, -1.0);  // step(y, r): the nominal h
  const OverrunRun scheduled = run_with_overrun(OverrunPolicy::skip, DtSource::scheduled);
  ASSERT_EQ(scheduled.dts.size(), 10u);
  EXPECT_EQ(scheduled.dts[0], -1.0);  // the first sample has no interval: step(y, r)
  EXPECT_EQ(scheduled.dts[5], 1e-3);  // sample 5
  EXPECT_EQ(scheduled.dts[6], 3e-3);  // sample 8, after skipping 6 and 7
  const OverrunRun measured = run_with_overrun(OverrunPolicy::catch_up, DtSource::measured);
  ASSERT_EQ(measured.dts.size(), 12u);
  EXPECT_NEAR(measured.dts[5], 1e-3, 1e-15);    // wake 5 - wake 4
  EXPECT_NEAR(measured.dts[6], 2.5e-3, 1e-15);  // wake 6 (late) - wake 5
  EXPECT_NEAR(measured.dts[7], 0.1e-3, 1e-15);  // wake 7 - wake 6 (back to back)
}

/// A simulated plant whose read() at one sample costs 2.5 periods of manual time.
template <class Inner>
struct SlowRead {
  using Scalar = typename Inner::Scalar;
  using Measurement = typename Inner::Measurement;
  using Command = typename Inner::Command;
  Inner* inner;
  ManualTime* time;
  long slow_k;
  Measurement read(const Tick<Scalar>& tick) noexcept {
    const Measurement y = inner->read(tick);
    time->advance(tick.k == slow_k ? 2500 * kUs : 50 * kUs);
    return y;
  }
  void write(const Tick<Scalar>& tick, const Command& u) noexcept { inner->write(tick, u); }
};

TEST(RtSchedule, TheCommandIsHeldAcrossSkippedSamples) {
  const Pendulum<double> plant(PendulumParams<double>{1.0, 0.5, 0.05, 9.81});
  PdGains<double, 1> g;
  g.kp << 20.0;
  g.kd << 3.0;
  PdController<double, 1> pd(g, 1e-3);
  const Vector<double, 2> x0(0.3, 0.0);
  SimulatedPlant sim(plant, FixedStep<Rk4>{2}, x0, 1e-3);
  ManualTime time{0};
  SlowRead<decltype(sim)> hw{&sim, &time, 5};
  const auto r = [](double) { return Vector<double, 2>(1.0, 0.0); };  // set-point [q_d, 0]
  LoopOptions o;
  o.telemetry_capacity = 64;
  PeriodicLoop loop(hw, pd, r, 1e-3, o, ManualClock{&time}, ManualSleeper<>{&time});
  loop.start_at(10, kMs);
  while (loop.cycle()) {
  }
  EXPECT_EQ(loop.counters().skipped, 2);
  EXPECT_EQ(sim.held_periods(), 2u);
  std::vector<decltype(loop)::Telemetry> s;
  decltype(loop)::Telemetry one;
  while (loop.telemetry().try_pop(one)) s.push_back(one);
  ASSERT_EQ(s.size(), 8u);
  ASSERT_EQ(s[5].k, 5);
  ASSERT_EQ(s[6].k, 8);
  // From sample 5 to sample 8 the plant ran three periods on u_5 (the zero-order hold
  // over the two skipped samples), bit for bit.
  Vector<double, 2> x = s[5].y;
  for (long k = 5; k < 8; ++k) {
    FixedStep<Rk4>{2}.advance(plant, static_cast<double>(k) * 1e-3, x, s[5].u, 1e-3);
  }
  EXPECT_EQ(s[6].y, x);
}

struct StoppingHardware {
  using Scalar = double;
  using Measurement = V1;
  using Command = V1;
  ManualTime* time = nullptr;
  std::function<void()>* stop = nullptr;
  Measurement read(const Tick<double>& tick) noexcept {
    if (tick.k == 10 && stop != nullptr) (*stop)();
    return V1(0.0);
  }
  void write(const Tick<double>&, const Command&) noexcept {}
};

TEST(RtSchedule, RequestStopEndsTheRunBeforeTheNextCycle) {
  ManualTime time{0};
  std::function<void()> stop;
  StoppingHardware hw{&time, &stop};
  EchoController ctl;
  PeriodicLoop loop(hw, ctl, ZeroReference{}, 1e-3, LoopOptions{}, ManualClock{&time},
                    ManualSleeper<>{&time});
  stop = [&loop] { loop.request_stop(); };
  loop.run(1000);
  EXPECT_EQ(loop.counters().samples, 11);
  EXPECT_TRUE(loop.counters().stopped);
}

TEST(RtSchedule, AFullTelemetryRingDropsAndCountsInsteadOfWaiting) {
  ManualTime time{0};
  ScriptedHardware hw{&time};
  EchoController ctl;
  LoopOptions o;
  o.telemetry_capacity = 8;
  PeriodicLoop loop(hw, ctl, ZeroReference{}, 1e-3, o, ManualClock{&time}, ManualSleeper<>{&time});
  loop.run(20);
  EXPECT_EQ(loop.counters().samples, 20);
  EXPECT_EQ(loop.counters().telemetry_dropped, 12);
  EXPECT_EQ(loop.telemetry().size(), 8u);
}

TEST(RtSpscRing, KeepsOrderAcrossTwoThreads) {
  SpscRing<long> ring(1000);
  EXPECT_EQ(ring.capacity(), 1024u);
  constexpr long kCount = 200000;
  long mismatches = 0;
  std::thread consumer([&] {
    long expected = 0;
    long v = 0;
    while (expected < kCount) {
      if (ring.try_pop(v)) {
        if (v != expected) ++mismatches;
        ++expected;
      }
    }
  });
  for (long i = 0; i < kCount;) {
    if (ring.try_push(i)) ++i;
  }
  consumer.join();
  EXPECT_EQ(mismatches, 0);
  long v = 0;
  EXPECT_FALSE(ring.try_pop(v));
  SpscRing<long> none(0);
  EXPECT_FALSE(none.try_push(1));
}

TEST(RtHistogram, PercentilesAreUpperBinEdgesCappedAtTheMaximum) {
  Histogram h(1000, 2000);  // 1 us bins up to 2 ms
  EXPECT_EQ(h.percentile(0.5), 0);
  for (Nanoseconds v = 1; v <= 1000; ++v) h.record(v * 1000 + 500);  // 1.5 .. 1000.5 us
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_EQ(h.min(), 1500);
  EXPECT_EQ(h.max(), 1'000'500);
  // rank 500 is 500.5 us, in the bin [500, 501) us.
  EXPECT_EQ(h.percentile(0.5), 501'000);
  EXPECT_EQ(h.percentile(0.99), 991'000);
  EXPECT_EQ(h.percentile(1.0), 1'000'500);  // capped at the exact maximum
  h.record(5'000'000);                      // beyond the range: overflow bin
  h.record(-20);                            // before the deadline: bin 0, min exact
  EXPECT_EQ(h.overflow(), 1u);
  EXPECT_EQ(h.min(), -20);
  EXPECT_EQ(h.percentile(1.0), 5'000'000);
  EXPECT_LE(h.percentile(0.5), h.percentile(0.99));
  EXPECT_LE(h.percentile(0.99), h.percentile(0.999));
  EXPECT_LE(h.percentile(0.999), h.max());
}

TEST(RtWire, RoundTripAndEveryMalformationIsRejected) {
  std::array<std::byte, wire::kMaxPacketBytes> buf{};
  const std::array<double, 3> v{1.5, -2.25, std::numeric_limits<double>::quiet_NaN()};
  const std::size_t n =
      wire::encode<double>(buf, wire::Kind::measurement, 42, 0.042, std::span<const double>(v));
  ASSERT_EQ(n, 32u + 24u);
  // Little-endian magic "RTMP", version 1, kind 2, sequence 42.
  EXPECT_EQ(static_cast<char>(buf[0]), 'R');
  EXPECT_EQ(static_cast<char>(buf[3]), 'P');
  EXPECT_EQ(std::to_integer<int>(buf[4]), 1);
  EXPECT_EQ(std::to_integer<int>(buf[6]), 2);
  EXPECT_EQ(std::to_integer<int>(buf[8]), 42);
  const std::span<const std::byte> p(buf.data(), n);
  const wire::Decoded d = wire::decode(p, wire::Kind::measurement, 3);
  ASSERT_EQ(d.error, wire::Error::none);
  EXPECT_EQ(d.header.sequence, 42u);
  EXPECT_EQ(d.header.timestamp, 0.042);
  EXPECT_EQ(wire::value(p, 0), 1.5);
  EXPECT_EQ(wire::value(p, 1), -2.25);
  EXPECT_TRUE(std::isnan(wire::value(p, 2)));  // values are data

  EXPECT_EQ(wire::decode(p.first(31), wire::Kind::measurement, 3).error, wire::Error::too_short);
  EXPECT_EQ(wire::decode(p.first(n - 1), wire::Kind::measurement, 3).error, wire::Error::bad_size);
  EXPECT_EQ(wire::decode(p, wire::Kind::command, 3).error, wire::Error::bad_kind);
  EXPECT_EQ(wire::decode(p, wire::Kind::measurement, 2).error, wire::Error::bad_count);
  auto corrupt = [&](std::size_t at, std::byte b, wire::Error e) {
    auto c = buf;
    c[at] = b;
    EXPECT_EQ(
        wire::decode(std::span<const std::byte>(c.data(), n), wire::Kind::measurement, 3).error, e)
        << "byte " << at;
  };
  corrupt(0, std::byte{'X'}, wire::Error::bad_magic);
  corrupt(4, std::byte{2}, wire::Error::bad_version);
  corrupt(29, std::byte{1}, wire::Error::bad_reserved);
  corrupt(23, std::byte{0x7F}, wire::Error::none);  // a finite timestamp (large) is fine
  auto nan_t = buf;
  nan_t[22] = std::byte{0xF8};
  nan_t[23] = std::byte{0x7F};
  EXPECT_EQ(
      wire::decode(std::span<const std::byte>(nan_t.data(), n), wire::Kind::measurement, 3).error,
      wire::Error::bad_timestamp);
  const std::array<double, 65> too_many{};
  EXPECT_EQ(
      wire::encode<double>(buf, wire::Kind::command, 0, 0.0, std::span<const double>(too_many)),
      0u);
}

}  // namespace
