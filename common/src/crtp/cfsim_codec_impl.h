#pragma once
// Little-endian helpers shared by the TOC, log, param and link-service codecs (private).

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "skein/crtp/packet.h"

namespace skein::crtp::internal {

/// value as the integer type T: truncated toward zero, clamped to T's range, NaN as 0 (the
/// firmware's casts are undefined outside the range; this picks the nearest end).
template <class T>
T Saturate(double value) {
  if (std::isnan(value)) return T{0};
  const double lo = static_cast<double>(std::numeric_limits<T>::lowest());
  const double hi = static_cast<double>(std::numeric_limits<T>::max());
  if (value <= lo) return std::numeric_limits<T>::lowest();
  if (value >= hi) return std::numeric_limits<T>::max();
  return static_cast<T>(std::trunc(value));
}

inline void PutU16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
inline void PutU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF));
}
inline std::uint16_t GetU16(std::span<const std::uint8_t> in, std::size_t at) {
  return static_cast<std::uint16_t>(in[at] | (in[at + 1] << 8));
}
inline std::uint32_t GetU32(std::span<const std::uint8_t> in, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(in[at + i]) << (8 * i);
  return v;
}
/// Throws MalformedPacket unless the payload has at least `n` bytes.
inline void Need(const Packet& packet, std::size_t n, const char* what) {
  if (packet.payload_size() < n) {
    throw MalformedPacket(std::string(what) + ": payload of " +
                          std::to_string(packet.payload_size()) + " bytes, need at least " +
                          std::to_string(n));
  }
}
/// Throws MalformedPacket unless the packet is on `port`/`channel`.
inline void Expect(const Packet& packet, Port port, std::uint8_t channel, const char* what) {
  if (packet.port() != port || packet.channel() != channel) {
    throw MalformedPacket(std::string(what) + ": wrong port/channel " +
                          std::to_string(static_cast<int>(packet.port())) + "/" +
                          std::to_string(packet.channel()));
  }
}

}  // namespace skein::crtp::internal
