#pragma once
// Private to the CRTP codec: little-endian packed fields, as the firmware's __attribute__((packed))
// structs and cflib's struct.pack('<...') lay them out. Reading past the end or leaving bytes over
// throws MalformedPacket, so every decoder checks lengths the same way.

#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>

#include "skein/crtp/packet.h"

namespace skein::crtp::internal {

class PayloadWriter {
 public:
  template <class T>
  PayloadWriter& Put(T value) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    if constexpr (std::is_enum_v<T>) {
      return Put(static_cast<std::underlying_type_t<T>>(value));
    } else if constexpr (std::is_same_v<T, bool>) {
      return Put(static_cast<std::uint8_t>(value ? 1 : 0));
    } else if constexpr (std::is_same_v<T, float>) {
      return Put(std::bit_cast<std::uint32_t>(value));
    } else {
      using U = std::make_unsigned_t<T>;
      const auto bits = static_cast<U>(value);
      for (std::size_t i = 0; i < sizeof(T); ++i)
        PutByte(static_cast<std::uint8_t>(bits >> (8 * i)));
      return *this;
    }
  }
  PayloadWriter& PutBytes(std::span<const std::uint8_t> bytes) {
    for (const std::uint8_t b : bytes) PutByte(b);
    return *this;
  }
  std::span<const std::uint8_t> bytes() const { return {bytes_.data(), size_}; }
  Packet ToPacket(Port port, std::uint8_t channel) const { return Packet(port, channel, bytes()); }

 private:
  void PutByte(std::uint8_t b) {
    if (size_ == bytes_.size()) throw MalformedPacket("CRTP payload would exceed 30 bytes");
    bytes_[size_++] = b;
  }
  std::array<std::uint8_t, kMaxPayloadBytes> bytes_{};
  std::size_t size_ = 0;
};

class PayloadReader {
 public:
  /// `what` names the message in error texts ("TAKEOFF_2").
  PayloadReader(std::span<const std::uint8_t> bytes, std::string what)
      : bytes_(bytes), what_(std::move(what)) {}

  template <class T>
  T Get() {
    static_assert(std::is_arithmetic_v<T>);
    if constexpr (std::is_same_v<T, bool>) {
      return Get<std::uint8_t>() != 0;
    } else if constexpr (std::is_same_v<T, float>) {
      return std::bit_cast<float>(Get<std::uint32_t>());
    } else {
      Need(sizeof(T));
      using U = std::make_unsigned_t<T>;
      U bits = 0;
      for (std::size_t i = 0; i < sizeof(T); ++i)
        bits |= static_cast<U>(U{bytes_[pos_ + i]} << (8 * i));
      pos_ += sizeof(T);
      return static_cast<T>(bits);
    }
  }
  std::span<const std::uint8_t> GetBytes(std::size_t n) {
    Need(n);
    const auto out = bytes_.subspan(pos_, n);
    pos_ += n;
    return out;
  }
  std::span<const std::uint8_t> Rest() { return GetBytes(remaining()); }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  /// @throws MalformedPacket if bytes are left over (the firmware's structs have fixed sizes).
  void ExpectEnd() const {
    if (pos_ != bytes_.size()) {
      throw MalformedPacket(what_ + ": " + std::to_string(bytes_.size()) +
                            " payload bytes, expected " + std::to_string(pos_));
    }
  }

 private:
  void Need(std::size_t n) const {
    if (pos_ + n > bytes_.size()) {
      throw MalformedPacket(what_ + ": payload too short (" + std::to_string(bytes_.size()) +
                            " bytes)");
    }
  }
  std::span<const std::uint8_t> bytes_;
  std::string what_;
  std::size_t pos_ = 0;
};

/// @throws MalformedPacket unless the packet is on `port`/`channel`.
inline void ExpectPortChannel(const Packet& packet, Port port, std::uint8_t channel,
                              const char* what) {
  if (packet.port() != port || packet.channel() != channel) {
    throw MalformedPacket(std::string(what) + ": expected port " +
                          std::to_string(static_cast<int>(port)) + " channel " +
                          std::to_string(channel) + ", got port " +
                          std::to_string(static_cast<int>(packet.port())) + " channel " +
                          std::to_string(packet.channel()));
  }
}

/// round(1000 x value) as int16: metres to millimetres, radians to milliradians (the fixed-point
/// fields of fullState and the packed localization items). Rounds where cflib truncates.
/// @throws MalformedPacket if not finite or outside int16; `what` names the field.
inline std::int16_t ToThousandths(float value, const std::string& what) {
  const double scaled = std::round(static_cast<double>(value) * 1000.0);
  if (!std::isfinite(scaled) || scaled < std::numeric_limits<std::int16_t>::min() ||
      scaled > std::numeric_limits<std::int16_t>::max()) {
    throw MalformedPacket(what + " = " + std::to_string(value) +
                          " does not fit in int16 thousandths");
  }
  return static_cast<std::int16_t>(scaled);
}
/// The firmware's inverse: value / 1000.0f.
inline float FromThousandths(std::int16_t value) { return static_cast<float>(value) / 1000.0f; }

/// Three int16 thousandths (x, y, z of a position, velocity, ... ).
inline void PutThousandths3(PayloadWriter& w, const std::array<float, 3>& v,
                            const std::string& what) {
  for (const float x : v) w.Put(ToThousandths(x, what));
}
inline std::array<float, 3> GetThousandths3(PayloadReader& r) {
  std::array<float, 3> v{};
  for (float& x : v) x = FromThousandths(r.Get<std::int16_t>());
  return v;
}

}  // namespace skein::crtp::internal
