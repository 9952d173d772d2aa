#pragma once
/// @file
/// The link service (port 15: echo, source, sink) and the platform port's version commands
/// (port 13), the first exchange of a cflib connection. Layouts: firmware
/// src/modules/src/crtpservice.c and platformservice.c; cflib cflib/crazyflie/platformservice.py.

#include <cstdint>
#include <optional>
#include <string_view>

#include "skein/crtp/packet.h"

namespace skein::crtp {

/// Link-control channels (crtpservice.c LinkNbr). Port 15 channel 3 is the null packet.
inline constexpr std::uint8_t kLinkEchoChannel = 0;
inline constexpr std::uint8_t kLinkSourceChannel = 1;
inline constexpr std::uint8_t kLinkSinkChannel = 2;
/// The source reply's text: 30 bytes, this string then zeros (crtpservice.c). cflib compares the
/// first 18 bytes to decide whether to ask for the protocol version.
inline constexpr std::string_view kLinkSourceText = "Bitcraze Crazyflie";

/// Platform port channels and version commands (platformservice.c; platformservice.py).
inline constexpr std::uint8_t kPlatformCommandChannel = 0;
inline constexpr std::uint8_t kPlatformVersionChannel = 1;
enum class VersionCommand : std::uint8_t {
  kGetProtocol = 0,  ///< reply `[0][i32 version]`
  kGetFirmware = 1,  ///< reply `[1][tag text]`
  kGetDeviceTypeName = 2,
};
/// CRTP_PROTOCOL_VERSION of current firmware (src/modules/interface/crtp.h: 12). cflib then uses
/// the v2 TOC, log and param commands (>= 4), the new high-level commands (>= 8/10) and the v2
/// param misc commands (>= 11).
inline constexpr std::int32_t kCrtpProtocolVersion = 12;

// --- client -> Crazyflie --------------------------------------------------------------------
/// LINKCTRL channel 1 with data (0,), as cflib sends it first (platformservice.py).
Packet EncodeLinkSourceRequest();
Packet EncodeVersionRequest(VersionCommand command);
/// The version command, or nullopt if the packet is not on the version channel or is empty.
std::optional<VersionCommand> DecodeVersionRequest(const Packet& packet);

// --- Crazyflie -> client --------------------------------------------------------------------
/// LINKCTRL channel 1: "Bitcraze Crazyflie" padded with zeros to 30 bytes.
Packet EncodeLinkSourceReply();
/// True if the first 18 bytes are kLinkSourceText (cflib's check).
bool IsCrazyflieSourceReply(const Packet& packet);
/// `[0][i32 version, little-endian]`, 5 bytes (platformservice.c versionCommandProcess; cflib reads
/// data[1]).
Packet EncodeProtocolVersionReply(std::int32_t version = kCrtpProtocolVersion);
/// `[1][text]` (at most 29 characters, no NUL, as the firmware's strncpy leaves it).
Packet EncodeFirmwareVersionReply(std::string_view tag);
/// @throws MalformedPacket unless a protocol-version reply of 5 bytes.
std::int32_t DecodeProtocolVersionReply(const Packet& packet);

}  // namespace skein::crtp
