// UdpHardware on 127.0.0.1 against a plant played by a thread of the test (a pendulum
// integrated with RK4, answering command k with measurement k + 1). The loop runs on a
// manual clock whose sleeper waits until the plant has answered, so every outcome is
// deterministic: the commands arrive in sequence with their timestamps, a dropped
// measurement is a dropout that raises Fault::stale_measurement and holds the command,
// malformed, foreign, late and duplicate packets are counted and never used.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "rtmanip/control/pd.hpp"
#include "rtmanip/core/integrators.hpp"
#include "rtmanip/models/pendulum.hpp"
#include "rtmanip/rt/periodic_loop.hpp"
#include "rtmanip/rt/udp.hpp"
#include "rtmanip/rt/wire.hpp"

namespace {
using namespace rtmanip;
using namespace rtmanip::rt;
using Hw = UdpHardware<double, 2, 1>;

constexpr long kSamples = 100;
constexpr double kH = 1e-3;
constexpr long kDropCommand = 20;       // measurement 21 is never sent
constexpr long kMalformedCommand = 40;  // measurement 41 comes with six bad packets
constexpr long kLateCommand = 60;       // measurement 61, then measurement 30 again
constexpr long kDuplicateCommand = 70;  // measurement 71 twice

/// The plant: a pendulum that answers each command with the next measurement.
class FakePlant {
 public:
  explicit FakePlant(std::uint16_t loop_port) {
    ok_ = socket_.open(0, loop_port) && foreign_.open(0, loop_port);
    sent_.fill(false);
  }
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] std::uint16_t port() const { return socket_.local_port(); }

  void run() {
    x_ = Vector<double, 2>(0.3, 0.0);
    send_measurement(socket_, 0, x_);  // measurement 0, unasked
    mark(0, true);
    std::array<std::byte, wire::kMaxPacketBytes + 1> buf{};
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (commands_.size() < static_cast<std::size_t>(kSamples) &&
           std::chrono::steady_clock::now() < give_up) {
      if (!socket_.wait_readable(50)) continue;
      const UdpSocket::Datagram d = socket_.receive(buf);
      if (d.size < 0) continue;
      const std::span<const std::byte> p(buf.data(), static_cast<std::size_t>(d.size));
      const wire::Decoded dec = wire::decode(p, wire::Kind::command, 1);
      if (dec.error != wire::Error::none || !d.from_peer) {
        ++bad_commands_;
        continue;
      }
      const auto k = static_cast<long>(dec.header.sequence);
      commands_.push_back(k);
      timestamps_.push_back(dec.header.timestamp);
      const Vector<double, 1> u(wire::value(p, 0));
      commands_u_.push_back(u(0));
      FixedStep<Rk4>{1}.advance(plant_, dec.header.timestamp, x_, u, kH);
      const long m = k + 1;
      bool sent = true;
      if (k == kDropCommand) {
        sent = false;
      } else {
        send_measurement(socket_, m, x_);
      }
      if (k == kMalformedCommand) send_junk(m);
      if (k == kLateCommand) send_measurement(socket_, 30, y_[30]);
      if (k == kDuplicateCommand) send_measurement(socket_, m, x_);
      mark(m, sent);
    }
  }

  /// Waits (up to 10 s) until the plant has dealt with measurement n; true if it sent it.
  bool wait_for(long n) const {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (published_.load(std::memory_order_acquire) < n) {
      if (std::chrono::steady_clock::now() > give_up) return false;
      std::this_thread::yield();
    }
    return sent_[static_cast<std::size_t>(n)];
  }

  std::vector<long> commands_;
  std::vector<double> timestamps_;
  std::vector<double> commands_u_;
  std::array<Vector<double, 2>, kSamples + 2> y_{};  ///< measurement sent for each sequence
  long bad_commands_ = 0;

 private:
  void mark(long m, bool sent) {
    if (m < static_cast<long>(sent_.size())) {
      sent_[static_cast<std::size_t>(m)] = sent;
      if (sent) y_[static_cast<std::size_t>(m)] = x_;
    }
    published_.store(m, std::memory_order_release);
  }
  static void send_measurement(UdpSocket& s, long seq, const Vector<double, 2>& y) {
    std::array<std::byte, wire::kMaxPacketBytes> b{};
    const std::array<double, 2> v{y(0), y(1)};
    const std::size_t n =
        wire::encode<double>(b, wire::Kind::measurement, static_cast<std::uint64_t>(seq),
                             static_cast<double>(seq) * kH, std::span<const double>(v));
    (void)s.send(std::span<const std::byte>(b.data(), n));
  }
  /// Six packets that must all be rejected, each carrying values that differ from x_.
  void send_junk(long m) {
    std::array<std::byte, 2048> b{};
    const std::array<double, 3> v{99.0, 99.0, 99.0};
    const std::span<const double> two(v.data(), 2);
    const auto seq = static_cast<std::uint64_t>(m);
    std::size_t n = wire::encode<double>(b, wire::Kind::measurement, seq, 0.0, two);
    b[0] = std::byte{'X'};  // bad magic
    (void)socket_.send(std::span<const std::byte>(b.data(), n));
    n = wire::encode<double>(b, wire::Kind::measurement, seq, 0.0, std::span<const double>(v));
    (void)socket_.send(std::span<const std::byte>(b.data(), n));  // 3 values, not 2
    n = wire::encode<double>(b, wire::Kind::measurement, 1000, 0.0, two);
    (void)socket_.send(std::span<const std::byte>(b.data(), n));  // a sequence from the future
    n = wire::encode<double>(b, wire::Kind::command, seq, 0.0, two);
    (void)socket_.send(std::span<const std::byte>(b.data(), n));         // the wrong kind
    (void)socket_.send(std::span<const std::byte>(b.data(), b.size()));  // 2048 bytes
    n = wire::encode<double>(b, wire::Kind::measurement, seq, 0.0, two);
    (void)foreign_.send(std::span<const std::byte>(b.data(), n));  // well formed, wrong sender
  }

  UdpSocket socket_;
  UdpSocket foreign_;
  bool ok_ = false;
  Pendulum<double> plant_{PendulumParams<double>{1.0, 0.5, 0.1, 9.81}};
  Vector<double, 2> x_ = Vector<double, 2>::Zero();
  std::array<bool, kSamples + 2> sent_{};
  std::atomic<long> published_{-1};
};

/// Sleeps on manual time, after the plant has answered and its answer is readable.
struct PlantSyncSleeper {
  ManualTime* time = nullptr;
  const FakePlant* plant = nullptr;
  Hw* hw = nullptr;
  long calls = 0;
  void sleep_until(Nanoseconds deadline) noexcept {
    if (plant->wait_for(calls)) (void)hw->socket().wait_readable(2000);
    ++calls;
    if (deadline > time->now_ns) time->now_ns = deadline;
  }
};

TEST(RtUdp, RoundTripWithDropoutMalformedLateAndDuplicatePackets) {
  UdpOptions uo;
  Hw hw(uo);
  ASSERT_TRUE(hw.ok()) << hw.error();
  FakePlant plant(hw.local_port());
  ASSERT_TRUE(plant.ok());
  ASSERT_TRUE(hw.socket().set_peer(plant.port()));

  PdGains<double, 1> g;
  g.kp << 20.0;
  g.kd << 2.0;
  PdController<double, 1> pd(g, kH);
  SampleChecks<double> checks;
  checks.stale_limit = 1;  // one repeated sample is a dropout
  pd.set_sample_checks(checks);

  ManualTime time{0};
  LoopOptions o;
  o.telemetry_capacity = kSamples;
  const auto r = [](double) { return Vector<double, 2>(1.0, 0.0); };  // set-point [q_d, 0]
  PeriodicLoop loop(hw, pd, r, kH, o, ManualClock{&time}, PlantSyncSleeper{&time, &plant, &hw});
  std::thread plant_thread([&plant] { plant.run(); });
  loop.run(kSamples);
  plant_thread.join();

  // Commands 0..99 arrived in order, stamped t_k = k h, from the loop's address.
  ASSERT_EQ(plant.commands_.size(), static_cast<std::size_t>(kSamples));
  for (long k = 0; k < kSamples; ++k) {
    EXPECT_EQ(plant.commands_[static_cast<std::size_t>(k)], k);
    EXPECT_EQ(plant.timestamps_[static_cast<std::size_t>(k)], static_cast<double>(k) * kH);
  }
  EXPECT_EQ(plant.bad_commands_, 0);

  std::vector<decltype(loop)::Telemetry> s;
  decltype(loop)::Telemetry one;
  while (loop.telemetry().try_pop(one)) s.push_back(one);
  ASSERT_EQ(s.size(), static_cast<std::size_t>(kSamples));
  for (long k = 0; k < kSamples; ++k) {
    const auto& e = s[static_cast<std::size_t>(k)];
    // What the plant sent went on the wire as doubles and arrived unchanged; the command
    // the loop wrote is what the plant received.
    EXPECT_EQ(plant.commands_u_[static_cast<std::size_t>(k)], e.u(0)) << k;
    if (k == kDropCommand + 1) continue;
    EXPECT_TRUE(e.fresh) << k;
    EXPECT_EQ(e.y, plant.y_[static_cast<std::size_t>(k)]) << k;
    EXPECT_FALSE(has(e.faults, Fault::stale_measurement)) << k;
  }
  // The dropout: the previous measurement again, the stale fault, the command held.
  const auto& before = s[kDropCommand];
  const auto& drop = s[kDropCommand + 1];
  EXPECT_FALSE(drop.fresh);
  EXPECT_EQ(drop.y, before.y);
  EXPECT_TRUE(has(drop.faults, Fault::stale_measurement));
  EXPECT_EQ(drop.u, before.u);
  EXPECT_NE(s[kDropCommand + 2].u, drop.u);  // and the loop goes on

  const HardwareStats st = hw.stats();
  EXPECT_EQ(st.fresh, static_cast<std::uint64_t>(kSamples - 1));
  EXPECT_EQ(st.dropouts, 1u);
  EXPECT_EQ(st.malformed, 6u);
  EXPECT_EQ(st.late, 1u);
  EXPECT_EQ(st.duplicates, 1u);
  EXPECT_EQ(st.sent, static_cast<std::uint64_t>(kSamples));
  EXPECT_EQ(st.send_errors, 0u);
  EXPECT_EQ(st.received, static_cast<std::uint64_t>(kSamples - 1 + 6 + 1 + 1));
  EXPECT_EQ(pd.faults().count, 1u);  // the one held step
}

TEST(RtUdp, WithoutAPeerEverySampleIsADropoutAndTheLoopGoesOn) {
  UdpOptions uo;
  uo.peer_port = 9;  // nobody listens (discard port, unbound here)
  Hw hw(uo);
  ASSERT_TRUE(hw.ok()) << hw.error();
  PdGains<double, 1> g;
  g.kp << 1.0;
  PdController<double, 1> pd(g, kH);
  ManualTime time{0};
  LoopOptions o;
  o.telemetry_capacity = 0;
  const auto r = [](double) { return Vector<double, 2>(1.0, 0.0); };  // set-point [q_d, 0]
  PeriodicLoop loop(hw, pd, r, kH, o, ManualClock{&time}, ManualSleeper<>{&time});
  loop.run(50);
  EXPECT_EQ(loop.counters().samples, 50);
  EXPECT_EQ(hw.stats().dropouts, 50u);
  EXPECT_EQ(hw.stats().fresh, 0u);
  // No measurement ever: the initial NaN measurement makes the controller hold zero.
  EXPECT_TRUE(has(pd.faults().latched, Fault::non_finite_input));
  EXPECT_EQ(pd.last_command()(0), 0.0);
  EXPECT_EQ(hw.stats().sent + hw.stats().send_errors, 50u);
}

}  // namespace
