#include "skein/crtp/link_service.h"

#include <algorithm>
#include <array>
#include <vector>

#include "cfsim_codec_impl.h"

namespace skein::crtp {

Packet EncodeLinkSourceRequest() {
  const std::array<std::uint8_t, 1> data{0};
  return Packet(Port::kLinkCtrl, kLinkSourceChannel, data);
}

Packet EncodeVersionRequest(VersionCommand command) {
  const std::array<std::uint8_t, 1> data{static_cast<std::uint8_t>(command)};
  return Packet(Port::kPlatform, kPlatformVersionChannel, data);
}

std::optional<VersionCommand> DecodeVersionRequest(const Packet& packet) {
  if (packet.port() != Port::kPlatform || packet.channel() != kPlatformVersionChannel ||
      packet.payload_size() == 0) {
    return std::nullopt;
  }
  const std::uint8_t command = packet.payload()[0];
  if (command > static_cast<std::uint8_t>(VersionCommand::kGetDeviceTypeName)) return std::nullopt;
  return static_cast<VersionCommand>(command);
}

Packet EncodeLinkSourceReply() {
  std::array<std::uint8_t, kMaxPayloadBytes> data{};
  std::copy(kLinkSourceText.begin(), kLinkSourceText.end(), data.begin());
  return Packet(Port::kLinkCtrl, kLinkSourceChannel, data);
}

bool IsCrazyflieSourceReply(const Packet& packet) {
  if (packet.port() != Port::kLinkCtrl || packet.channel() != kLinkSourceChannel) return false;
  const auto p = packet.payload();
  return p.size() >= kLinkSourceText.size() &&
         std::equal(kLinkSourceText.begin(), kLinkSourceText.end(), p.begin());
}

Packet EncodeProtocolVersionReply(std::int32_t version) {
  std::vector<std::uint8_t> data{static_cast<std::uint8_t>(VersionCommand::kGetProtocol)};
  internal::PutU32(data, static_cast<std::uint32_t>(version));
  return Packet(Port::kPlatform, kPlatformVersionChannel, data);
}

Packet EncodeFirmwareVersionReply(std::string_view tag) {
  std::vector<std::uint8_t> data{static_cast<std::uint8_t>(VersionCommand::kGetFirmware)};
  const auto n = std::min(tag.size(), kMaxPayloadBytes - 1);
  data.insert(data.end(), tag.begin(), tag.begin() + static_cast<std::ptrdiff_t>(n));
  return Packet(Port::kPlatform, kPlatformVersionChannel, data);
}

std::int32_t DecodeProtocolVersionReply(const Packet& packet) {
  internal::Expect(packet, Port::kPlatform, kPlatformVersionChannel, "protocol version reply");
  internal::Need(packet, 5, "protocol version reply");
  const auto p = packet.payload();
  if (p[0] != static_cast<std::uint8_t>(VersionCommand::kGetProtocol)) {
    throw MalformedPacket("not a protocol version reply");
  }
  return static_cast<std::int32_t>(internal::GetU32(p, 1));
}

}  // namespace skein::crtp
