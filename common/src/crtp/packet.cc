#include "skein/crtp/packet.h"

#include <algorithm>
#include <cctype>

namespace skein::crtp {

Packet::Packet(Port port, std::uint8_t channel, std::span<const std::uint8_t> payload) {
  if (channel > 3) {
    throw MalformedPacket("CRTP channel " + std::to_string(channel) + " is out of range 0..3");
  }
  const auto port_number = static_cast<std::uint8_t>(port);
  if (port_number > 0x0F) {
    throw MalformedPacket("CRTP port " + std::to_string(port_number) + " is out of range 0..15");
  }
  if (payload.size() > kMaxPayloadBytes) {
    throw MalformedPacket("CRTP payload of " + std::to_string(payload.size()) +
                          " bytes exceeds the maximum of " + std::to_string(kMaxPayloadBytes));
  }
  header_ = static_cast<std::uint8_t>((port_number << 4) | kLinkBits | channel);
  std::copy(payload.begin(), payload.end(), payload_.begin());
  size_ = payload.size();
}

Packet Packet::FromWire(std::span<const std::uint8_t> wire) {
  if (wire.empty()) throw MalformedPacket("empty CRTP packet (no header byte)");
  if (wire.size() > kMaxPacketBytes) {
    throw MalformedPacket("CRTP packet of " + std::to_string(wire.size()) +
                          " bytes exceeds the maximum of " + std::to_string(kMaxPacketBytes));
  }
  Packet packet(static_cast<Port>(wire[0] >> 4), wire[0] & 0x03, wire.subspan(1));
  packet.header_ = wire[0];  // keep the link bits as received
  return packet;
}

std::vector<std::uint8_t> Packet::ToWire() const {
  std::vector<std::uint8_t> wire(1 + size_);
  WriteTo(wire);
  return wire;
}

std::size_t Packet::WriteTo(std::span<std::uint8_t> out) const {
  if (out.size() < 1 + size_) throw MalformedPacket("output buffer too small for CRTP packet");
  out[0] = header_;
  std::copy_n(payload_.begin(), size_, out.begin() + 1);
  return 1 + size_;
}

bool operator==(const Packet& a, const Packet& b) {
  return (a.header_ & 0xF3) == (b.header_ & 0xF3) &&
         std::equal(a.payload().begin(), a.payload().end(), b.payload().begin(), b.payload().end());
}

std::string ToHex(std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  std::string text;
  text.reserve(2 * bytes.size());
  for (const std::uint8_t b : bytes) {
    text.push_back(kDigits[b >> 4]);
    text.push_back(kDigits[b & 0x0F]);
  }
  return text;
}

std::vector<std::uint8_t> FromHex(const std::string& text) {
  std::string digits;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ' ' || c == ':' || c == '\t' || c == '\n') continue;
    if (c == '0' && i + 1 < text.size() && (text[i + 1] == 'x' || text[i + 1] == 'X') &&
        digits.size() % 2 == 0) {
      ++i;
      continue;
    }
    if (!std::isxdigit(static_cast<unsigned char>(c))) {
      throw MalformedPacket(std::string("not a hex digit: '") + c + "' at position " +
                            std::to_string(i));
    }
    digits.push_back(c);
  }
  if (digits.size() % 2 != 0) throw MalformedPacket("odd number of hex digits");
  std::vector<std::uint8_t> bytes(digits.size() / 2);
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    bytes[i] = static_cast<std::uint8_t>(std::stoi(digits.substr(2 * i, 2), nullptr, 16));
  }
  return bytes;
}

}  // namespace skein::crtp
