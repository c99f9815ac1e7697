#pragma once
// A plant played by another process (or a test's thread) over UDP on the loopback
// address, in the packet format of rtmanip/rt/wire.hpp.
//
// The exchange: at sample k the loop's read() takes the measurement with sequence k, and
// its write() sends the command with sequence k; the plant answers command k with the
// measurement k + 1 (the state one period later). The plant may send measurement 0
// unasked, before the loop starts; until a first measurement arrives the controller gets
// `initial_measurement` (NaN by default, so it holds its initial command and raises
// Fault::non_finite_input).
//
// read() drains every datagram waiting (at most max_datagrams_per_read) without blocking:
//   - sequence k, from the peer, well formed: the measurement of this sample (fresh);
//   - sequence < k: late (its sample has passed), counted and dropped;
//   - a second copy of sequence k: counted as a duplicate and dropped;
//   - anything else (another sender, wrong format or dimension, a sequence ahead of the
//     loop, a datagram too long for the buffer): malformed, counted and never read.
// Without a fresh measurement the sample is a dropout: read() returns the previous
// measurement again, so that the controller's SampleMonitor (stale_limit) sees a repeated
// sample, raises Fault::stale_measurement and holds its command. A command the socket does
// not take (full buffer, peer not bound) is counted in send_errors and never retried.
// Sockets are non-blocking; the packet buffers are members, so nothing allocates.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>

#include "rtmanip/core/types.hpp"
#include "rtmanip/rt/hardware.hpp"
#include "rtmanip/rt/wire.hpp"

namespace rtmanip::rt {

/// A non-blocking IPv4 UDP socket bound to a local address that talks to one peer.
class UdpSocket {
 public:
  UdpSocket() = default;
  ~UdpSocket();
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  /// Binds address:local_port (0 = a free port, see local_port()) and sets the peer to
  /// address:peer_port. False, with error() saying why, when it cannot.
  bool open(std::uint16_t local_port, std::uint16_t peer_port, const char* address = "127.0.0.1");
  void close() noexcept;
  /// The peer may be set (or changed) after open(), e.g. once its port is known.
  bool set_peer(std::uint16_t peer_port, const char* address = "127.0.0.1");

  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] std::uint16_t local_port() const noexcept { return local_port_; }
  [[nodiscard]] std::uint16_t peer_port() const noexcept { return peer_port_; }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }

  struct Datagram {
    long size = -1;          ///< bytes in the datagram; -1 when none was waiting
    bool from_peer = false;  ///< sent from the peer's address and port
    bool truncated = false;  ///< longer than the buffer (size is its real length)
  };
  /// Takes one waiting datagram, if any; never blocks.
  Datagram receive(std::span<std::byte> buffer) noexcept;
  /// Sends one datagram to the peer; never blocks. False when the OS did not take it.
  bool send(std::span<const std::byte> packet) noexcept;
  /// Waits up to timeout_ms for a datagram to be waiting (for tests and peers, never for
  /// the loop). True when one is.
  bool wait_readable(int timeout_ms) const noexcept;

 private:
  int fd_ = -1;
  std::uint16_t local_port_ = 0;
  std::uint16_t peer_port_ = 0;
  std::uint32_t peer_addr_ = 0;  ///< network byte order
  std::string error_;
};

struct UdpOptions {
  std::uint16_t local_port = 0;       ///< where the loop receives measurements; 0 = any free
  std::uint16_t peer_port = 0;        ///< where the plant receives commands
  const char* address = "127.0.0.1";  ///< both ends (loopback by default)
  int max_datagrams_per_read = 64;    ///< bounds the time one read() may take
};

template <class ScalarT, int NMeasurement, int NCommand>
class UdpHardware {
  static_assert(NMeasurement >= 0 && NMeasurement <= static_cast<int>(wire::kMaxValues));
  static_assert(NCommand >= 0 && NCommand <= static_cast<int>(wire::kMaxValues));

 public:
  using Scalar = ScalarT;
  using Measurement = Vector<Scalar, NMeasurement>;
  using Command = Vector<Scalar, NCommand>;

  explicit UdpHardware(const UdpOptions& options,
                       const Measurement& initial_measurement =
                           Measurement::Constant(std::numeric_limits<Scalar>::quiet_NaN()))
      : options_(options), y_(initial_measurement) {
    ok_ = socket_.open(options.local_port, options.peer_port, options.address);
  }

  /// False when the socket could not be opened (error() says why); the loop may still run,
  /// every sample then being a dropout.
  [[nodiscard]] bool ok() const noexcept { return ok_; }
  [[nodiscard]] const std::string& error() const noexcept { return socket_.error(); }
  [[nodiscard]] std::uint16_t local_port() const noexcept { return socket_.local_port(); }
  [[nodiscard]] UdpSocket& socket() noexcept { return socket_; }

  [[nodiscard]] Measurement read(const Tick<Scalar>& tick) noexcept {
    fresh_ = false;
    const auto k = static_cast<std::uint64_t>(tick.k < 0 ? 0 : tick.k);
    for (int i = 0; i < options_.max_datagrams_per_read && socket_.is_open(); ++i) {
      const UdpSocket::Datagram d = socket_.receive(rx_);
      if (d.size < 0) break;
      ++stats_.received;
      if (!d.from_peer || d.truncated) {
        ++stats_.malformed;
        continue;
      }
      const std::span<const std::byte> packet(rx_.data(), static_cast<std::size_t>(d.size));
      const wire::Decoded dec =
          wire::decode(packet, wire::Kind::measurement, static_cast<std::uint32_t>(NMeasurement));
      if (dec.error != wire::Error::none || dec.header.sequence > k) {
        ++stats_.malformed;
        continue;
      }
      if (dec.header.sequence < k) {
        ++stats_.late;
        continue;
      }
      if (fresh_) {
        ++stats_.duplicates;
        continue;
      }
      for (int j = 0; j < NMeasurement; ++j) {
        y_(j) = static_cast<Scalar>(wire::value(packet, static_cast<std::uint32_t>(j)));
      }
      fresh_ = true;
    }
    if (fresh_) {
      ++stats_.fresh;
    } else {
      ++stats_.dropouts;
    }
    return y_;
  }

  void write(const Tick<Scalar>& tick, const Command& u) noexcept {
    std::array<double, static_cast<std::size_t>(NCommand)> values{};
    for (int j = 0; j < NCommand; ++j)
      values[static_cast<std::size_t>(j)] = static_cast<double>(u(j));
    const std::size_t n = wire::encode<double>(
        tx_, wire::Kind::command, static_cast<std::uint64_t>(tick.k < 0 ? 0 : tick.k),
        static_cast<double>(tick.t), std::span<const double>(values.data(), values.size()));
    if (n > 0 && socket_.is_open() && socket_.send(std::span<const std::byte>(tx_.data(), n))) {
      ++stats_.sent;
    } else {
      ++stats_.send_errors;
    }
  }

  [[nodiscard]] bool fresh() const noexcept { return fresh_; }
  [[nodiscard]] HardwareStats stats() const noexcept { return stats_; }

 private:
  UdpOptions options_;
  UdpSocket socket_;
  bool ok_ = false;
  bool fresh_ = false;
  Measurement y_;
  HardwareStats stats_{};
  // One byte more than the largest valid packet, so that a longer datagram shows as such.
  std::array<std::byte, wire::kMaxPacketBytes + 1> rx_{};
  std::array<std::byte, wire::packet_bytes(static_cast<std::uint32_t>(NCommand))> tx_{};
};

}  // namespace rtmanip::rt
