#pragma once
// The UDP wire format between the loop (UdpHardware) and a process that plays the plant.
// One datagram is one packet; every field is little-endian, whatever the host:
//
//   offset  size  field
//        0     4  magic      0x504D5452 (the bytes "RTMP")
//        4     2  version    1
//        6     2  kind       1 = command (loop -> plant), 2 = measurement (plant -> loop)
//        8     8  sequence   sample index k (unsigned)
//       16     8  timestamp  t_k in seconds, IEEE 754 binary64 (the nominal sample instant)
//       24     4  count      n, the number of values
//       28     4  reserved   0
//       32    8n  values     n IEEE 754 binary64
//
// A packet is exactly 32 + 8 n bytes, n <= kMaxValues. Anything else (short, long or
// truncated datagram, wrong magic, version or kind, a count other than the receiver's
// dimension, a reserved field other than 0, a non-finite timestamp) is malformed: it is
// counted and ignored, never read. Values are data: a NaN in a value is passed on (the
// controller's own check holds its command on a non-finite measurement).
// See docs/realtime.md for the exchange (command k is answered by measurement k + 1).
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace rtmanip::rt::wire {

inline constexpr std::uint32_t kMagic = 0x504D5452u;
inline constexpr std::uint16_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 32;
inline constexpr std::uint32_t kMaxValues = 64;
inline constexpr std::size_t kMaxPacketBytes = kHeaderBytes + 8 * std::size_t{kMaxValues};

enum class Kind : std::uint16_t { command = 1, measurement = 2 };

[[nodiscard]] constexpr std::size_t packet_bytes(std::uint32_t count) noexcept {
  return kHeaderBytes + 8 * static_cast<std::size_t>(count);
}

struct Header {
  Kind kind = Kind::command;
  std::uint64_t sequence = 0;
  double timestamp = 0.0;
  std::uint32_t count = 0;
};

enum class Error : std::uint8_t {
  none,
  too_short,  ///< fewer than 32 bytes
  bad_magic,
  bad_version,
  bad_kind,   ///< not the kind the receiver expects
  bad_count,  ///< not the receiver's dimension, or more than kMaxValues
  bad_size,   ///< size != 32 + 8 count
  bad_reserved,
  bad_timestamp,  ///< NaN or infinite
};

[[nodiscard]] constexpr const char* to_string(Error e) noexcept {
  switch (e) {
    case Error::none: return "none";
    case Error::too_short: return "too_short";
    case Error::bad_magic: return "bad_magic";
    case Error::bad_version: return "bad_version";
    case Error::bad_kind: return "bad_kind";
    case Error::bad_count: return "bad_count";
    case Error::bad_size: return "bad_size";
    case Error::bad_reserved: return "bad_reserved";
    case Error::bad_timestamp: return "bad_timestamp";
  }
  return "unknown";
}

namespace detail {
template <class U>
void put(std::byte* p, U v) noexcept {
  for (std::size_t i = 0; i < sizeof(U); ++i) {
    p[i] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
  }
}
template <class U>
[[nodiscard]] U get(const std::byte* p) noexcept {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) {
    v = static_cast<U>(v | (static_cast<U>(std::to_integer<unsigned>(p[i])) << (8 * i)));
  }
  return v;
}
}  // namespace detail

/// Writes one packet into out. Returns its size, or 0 (nothing written) when there are
/// more than kMaxValues values or out is too small.
template <class Value>
[[nodiscard]] std::size_t encode(std::span<std::byte> out, Kind kind, std::uint64_t sequence,
                                 double timestamp, std::span<const Value> values) noexcept {
  const auto n = values.size();
  if (n > kMaxValues || out.size() < packet_bytes(static_cast<std::uint32_t>(n))) return 0;
  std::byte* p = out.data();
  detail::put<std::uint32_t>(p + 0, kMagic);
  detail::put<std::uint16_t>(p + 4, kVersion);
  detail::put<std::uint16_t>(p + 6, static_cast<std::uint16_t>(kind));
  detail::put<std::uint64_t>(p + 8, sequence);
  detail::put<std::uint64_t>(p + 16, std::bit_cast<std::uint64_t>(timestamp));
  detail::put<std::uint32_t>(p + 24, static_cast<std::uint32_t>(n));
  detail::put<std::uint32_t>(p + 28, 0u);
  for (std::size_t i = 0; i < n; ++i) {
    detail::put<std::uint64_t>(p + kHeaderBytes + 8 * i,
                               std::bit_cast<std::uint64_t>(static_cast<double>(values[i])));
  }
  return packet_bytes(static_cast<std::uint32_t>(n));
}

struct Decoded {
  Error error = Error::too_short;
  Header header{};
};

/// Checks a received datagram against the format, the expected kind and dimension. Only a
/// packet with error == Error::none may be read with value().
[[nodiscard]] inline Decoded decode(std::span<const std::byte> in, Kind expected_kind,
                                    std::uint32_t expected_count) noexcept {
  Decoded d;
  if (in.size() < kHeaderBytes) return d;
  const std::byte* p = in.data();
  if (detail::get<std::uint32_t>(p + 0) != kMagic) {
    d.error = Error::bad_magic;
    return d;
  }
  if (detail::get<std::uint16_t>(p + 4) != kVersion) {
    d.error = Error::bad_version;
    return d;
  }
  if (detail::get<std::uint16_t>(p + 6) != static_cast<std::uint16_t>(expected_kind)) {
    d.error = Error::bad_kind;
    return d;
  }
  const auto count = detail::get<std::uint32_t>(p + 24);
  if (count != expected_count || count > kMaxValues) {
    d.error = Error::bad_count;
    return d;
  }
  if (in.size() != packet_bytes(count)) {
    d.error = Error::bad_size;
    return d;
  }
  if (detail::get<std::uint32_t>(p + 28) != 0u) {
    d.error = Error::bad_reserved;
    return d;
  }
  const double t = std::bit_cast<double>(detail::get<std::uint64_t>(p + 16));
  if (!std::isfinite(t)) {
    d.error = Error::bad_timestamp;
    return d;
  }
  d.header.kind = expected_kind;
  d.header.sequence = detail::get<std::uint64_t>(p + 8);
  d.header.timestamp = t;
  d.header.count = count;
  d.error = Error::none;
  return d;
}

/// Value i of a packet that decode() accepted.
[[nodiscard]] inline double value(std::span<const std::byte> in, std::uint32_t i) noexcept {
  return std::bit_cast<double>(
      detail::get<std::uint64_t>(in.data() + kHeaderBytes + 8 * std::size_t{i}));
}

}  // namespace rtmanip::rt::wire
