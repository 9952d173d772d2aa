#pragma once
/// @file
/// One CRTP packet (Crazy RealTime Protocol): the header byte and up to 30 payload bytes, as the
/// Crazyflie firmware and Bitcraze's cflib put them on a radio or UDP link. Pure data, no I/O.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace skein::crtp {

/// A packet that cannot be encoded or decoded (too long, bad channel, wrong layout).
class MalformedPacket : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// CRTP ports (cflib cflib/crtp/crtpstack.py, class CRTPPort; firmware
/// src/modules/interface/crtp.h).
enum class Port : std::uint8_t {
  kConsole = 0x00,
  kParam = 0x02,
  kCommander = 0x03,
  kMem = 0x04,
  kLog = 0x05,
  kLocalization = 0x06,
  kCommanderGeneric = 0x07,
  kSetpointHighLevel = 0x08,
  kSupervisor = 0x09,
  kPlatform = 0x0D,
  kLinkCtrl = 0x0F,
};

/// Payload bytes after the header (firmware crtp.h CRTP_MAX_DATA_SIZE = 30).
inline constexpr std::size_t kMaxPayloadBytes = 30;
/// Header plus payload.
inline constexpr std::size_t kMaxPacketBytes = kMaxPayloadBytes + 1;
/// The link bits (3..2) cflib sets in every header it sends (crtpstack.py: `0x3 << 2`).
inline constexpr std::uint8_t kLinkBits = 0x0C;

/// Header byte: (port << 4) | link bits | channel (crtpstack.py CRTPPacket._update_header).
/// Bits 3..2 are link bits (cflib sets 0b11; safelink uses them as counters) and are not part of
/// the packet's identity.
class Packet {
 public:
  /// An empty packet on port 0, channel 0.
  Packet() = default;
  /// @throws MalformedPacket if channel > 3 or the payload exceeds kMaxPayloadBytes.
  Packet(Port port, std::uint8_t channel, std::span<const std::uint8_t> payload = {});

  /// Parses `[header][payload]` as one datagram or radio packet carries it.
  /// @throws MalformedPacket if empty or longer than kMaxPacketBytes.
  static Packet FromWire(std::span<const std::uint8_t> wire);

  Port port() const { return static_cast<Port>(header_ >> 4); }
  std::uint8_t channel() const { return header_ & 0x03; }
  /// The header byte as sent: port, link bits, channel.
  std::uint8_t header() const { return header_; }
  std::span<const std::uint8_t> payload() const { return {payload_.data(), size_}; }
  std::size_t payload_size() const { return size_; }

  /// A null packet: port 15, channel 3, i.e. (header & 0xF3) == 0xF3 (crtpstack.py; a lone 0xFF
  /// polls a radio link for downlink data).
  bool is_null() const { return (header_ & 0xF3) == 0xF3; }

  /// `[header][payload]`.
  std::vector<std::uint8_t> ToWire() const;
  /// Writes `[header][payload]` into `out` (at least 1 + payload_size() bytes); returns the size.
  std::size_t WriteTo(std::span<std::uint8_t> out) const;

  /// The same port/channel/payload (link bits ignored).
  friend bool operator==(const Packet& a, const Packet& b);

 private:
  std::uint8_t header_ = kLinkBits;
  std::array<std::uint8_t, kMaxPayloadBytes> payload_{};
  std::size_t size_ = 0;
};

/// Upper-case hex with no separators, header byte first ("3C0107...").
std::string ToHex(std::span<const std::uint8_t> bytes);
/// Parses hex digits; spaces, colons and a leading "0x" are allowed between bytes.
/// @throws MalformedPacket on an odd number of digits or a non-hex character.
std::vector<std::uint8_t> FromHex(const std::string& text);

}  // namespace skein::crtp
