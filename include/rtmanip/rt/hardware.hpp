#pragma once
// The hardware interface of the periodic loop, after ros2_control's split of a hardware
// component (read the sensors, write the actuators) from the controller that runs between
// the two. A driver for a real robot implements it; two ship with rtmanip:
//   - SimulatedPlant (this file): any rtmanip::Plant advanced between deadlines by an
//     advancer such as FixedStep<Rk4>{substeps}, as the simulation loop does;
//   - UdpHardware (rtmanip/rt/udp.hpp): a plant played by another process over UDP.
//
// A hardware type H declares Scalar, Measurement and Command and provides
//     Measurement read(const Tick<Scalar>&) noexcept;       // the measurement for this sample
//     void write(const Tick<Scalar>&, const Command&) noexcept;  // the command of this sample
// both called on the real-time thread: they must not allocate, lock, block or throw. When
// no new measurement arrived for a sample, read() returns the previous one again, so the
// controller's sample checks (SampleMonitor) see the dropout. Optionally H provides
//     bool fresh() const noexcept;             // the last read() delivered a new measurement
//     HardwareStats stats() const noexcept;    // counters for the report
#include <concepts>
#include <cstdint>
#include <utility>

#include "rtmanip/core/plant.hpp"
#include "rtmanip/core/simulate.hpp"
#include "rtmanip/rt/clock.hpp"

namespace rtmanip::rt {

/// One sample of the periodic loop, as the hardware sees it.
template <class Scalar>
struct Tick {
  long k = 0;                   ///< sample index
  Scalar t = Scalar(0);         ///< its nominal instant t0 + k h (computed, not accumulated)
  Scalar h = Scalar(0);         ///< the nominal period
  Nanoseconds deadline_ns = 0;  ///< its absolute deadline on the loop clock
};

template <class H>
concept HardwareInterface = requires(H& hw, const Tick<typename H::Scalar>& tick,
                                     const typename H::Command& u) {
  typename H::Scalar;
  typename H::Measurement;
  typename H::Command;
  { hw.read(tick) }
  noexcept->std::convertible_to<typename H::Measurement>;
  { hw.write(tick, u) }
  noexcept;
};

/// Counters a hardware interface may report (all zero when it has none).
struct HardwareStats {
  std::uint64_t received = 0;      ///< datagrams (or frames) received
  std::uint64_t fresh = 0;         ///< samples that got a new measurement
  std::uint64_t dropouts = 0;      ///< samples that got the previous measurement again
  std::uint64_t late = 0;          ///< valid measurements that arrived after their sample
  std::uint64_t duplicates = 0;    ///< second copies of a measurement already used
  std::uint64_t malformed = 0;     ///< packets rejected unread (format, size, sender, sequence)
  std::uint64_t sent = 0;          ///< commands sent
  std::uint64_t send_errors = 0;   ///< commands the OS did not take (never retried)
  std::uint64_t held_periods = 0;  ///< periods a simulated plant ran on a held command
};

template <class H>
concept HasFreshFlag = requires(const H& hw) {
  { hw.fresh() }
  noexcept->std::convertible_to<bool>;
};
template <class H>
concept HasHardwareStats = requires(const H& hw) {
  { hw.stats() }
  noexcept->std::convertible_to<HardwareStats>;
};

/// A simulated plant behind the hardware interface, stepped in the loop's own thread:
/// read(tick) returns y_k = output(t_k, x_k); write(tick, u_k) advances the state from t_k
/// to t_k + h holding u_k (zero-order hold), so the plant integrates in the slack of the
/// period, after the command went out, and its cost shows in the loop's cycle time, not
/// in its step time. A sample skipped after an overrun is a period with no new command:
/// the next read() first advances over it holding the last command, as an actuator holds
/// its last set point. With no skipped sample the calls are exactly those of ClosedLoop
/// (rtmanip/core/simulate.hpp), so the controller sees the samples rtmanip::simulate gives.
///
/// Why in the loop's thread rather than in a second thread behind an SPSC exchange: the
/// plant then runs in lock step with the controller by construction, so a run is
/// reproducible bit for bit (given no deadline miss) and comparable with the simulation;
/// a plant thread would need a handshake per period (a wait, i.e. the blocking the loop
/// must not do) to be as deterministic, and without it its timing would decide which
/// samples the controller gets. A plant that must not share the loop's budget belongs in
/// another process: UdpHardware. The advancer must not throw (FixedStep does; the CVODE
/// advancer allocates and throws, and is for rtmanip::simulate only).
template <Plant P, class Advancer>
requires AdvancerFor<Advancer, P>
class SimulatedPlant {
 public:
  using Scalar = typename P::Scalar;
  using State = typename P::State;
  using Measurement = typename P::Output;
  using Command = typename P::Input;
  static constexpr bool kNoexcept = noexcept(
      std::declval<Advancer&>().advance(std::declval<const P&>(), Scalar(0), std::declval<State&>(),
                                        std::declval<const Command&>(), Scalar(0)));

  /// The plant is held by reference (it must outlive this object), as ClosedLoop does.
  SimulatedPlant(const P& plant, Advancer advancer, const State& x0, Scalar sample_time,
                 Scalar t0 = Scalar(0))
      : plant_(plant), advancer_(std::move(advancer)), h_(sample_time), t0_(t0), x_(x0) {
    u_.setZero();
  }

  [[nodiscard]] Measurement read(const Tick<Scalar>& tick) noexcept(kNoexcept) {
    while (k_ < tick.k) {  // periods skipped by the loop: the last command is held
      advancer_.advance(plant_, time(k_), x_, u_, h_);
      ++k_;
      ++held_periods_;
    }
    return plant_.output(tick.t, x_);
  }

  void write(const Tick<Scalar>& tick, const Command& u) noexcept(kNoexcept) {
    u_ = u;
    advancer_.advance(plant_, tick.t, x_, u_, h_);
    k_ = tick.k + 1;
  }

  [[nodiscard]] bool fresh() const noexcept { return true; }
  [[nodiscard]] HardwareStats stats() const noexcept {
    HardwareStats s;
    s.held_periods = held_periods_;
    return s;
  }

  /// Moves the plant to state x at sample index k (e.g. to repeat a manoeuvre); call it
  /// between samples, from the loop's thread.
  void set_state(const State& x, long k) noexcept {
    x_ = x;
    k_ = k;
  }
  [[nodiscard]] const State& state() const noexcept { return x_; }
  /// The sample index the state belongs to: x(t0 + k h).
  [[nodiscard]] long sample_index() const noexcept { return k_; }
  [[nodiscard]] const Command& command() const noexcept { return u_; }
  [[nodiscard]] std::uint64_t held_periods() const noexcept { return held_periods_; }

 private:
  [[nodiscard]] Scalar time(long k) const noexcept { return t0_ + static_cast<Scalar>(k) * h_; }

  const P& plant_;
  Advancer advancer_;
  Scalar h_;
  Scalar t0_;
  long k_ = 0;
  State x_;
  Command u_;
  std::uint64_t held_periods_ = 0;
};

}  // namespace rtmanip::rt
