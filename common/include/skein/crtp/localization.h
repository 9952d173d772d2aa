#pragma once
/// @file
/// Localization packets (CRTP port 6) that feed a motion-capture estimate to the Crazyflie:
/// external position, external pose, and the packed forms that carry several Crazyflies at once.

#include <array>
#include <cstddef>
#include <cstdint>
#include <variant>
#include <vector>

#include "skein/crtp/generic_commander.h"
#include "skein/crtp/packet.h"

namespace skein::crtp {

/// Channels (firmware src/modules/src/crtp_localization_service.c, locsrvChannels_t).
inline constexpr std::uint8_t kLocExtPositionChannel = 0;
inline constexpr std::uint8_t kLocGenericChannel = 1;
inline constexpr std::uint8_t kLocExtPositionPackedChannel = 2;
/// Generic-channel types (firmware crtp_localization_service.h locsrv_t; cflib localization.py).
inline constexpr std::uint8_t kLocTypeExtPose = 8;
inline constexpr std::uint8_t kLocTypeExtPosePacked = 9;

/// Channel 0: f32 x, y, z (struct CrtpExtPosition; cflib send_extpos '<fff').
struct ExternalPosition {
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  friend bool operator==(const ExternalPosition&, const ExternalPosition&) = default;
};

/// Channel 1, type 8: f32 x, y, z, qx, qy, qz, qw (struct CrtpExtPose; cflib send_extpose
/// '<Bfffffff').
struct ExternalPose {
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  Quaternion attitude;
  friend bool operator==(const ExternalPose&, const ExternalPose&) = default;
};

/// One Crazyflie in a packed position: u8 id (last byte of its radio address), int16 mm each
/// (extPositionPackedItem). Encoding rounds to the nearest millimetre.
struct PackedPosition {
  std::uint8_t id = 0;
  std::array<float, 3> p_m{};
  friend bool operator==(const PackedPosition&, const PackedPosition&) = default;
};
/// Channel 2: 1..4 items of 7 bytes, no type byte (extPositionPackedHandler).
struct ExternalPositionPacked {
  static constexpr std::size_t kMaxItems = 4;
  std::vector<PackedPosition> items;
  friend bool operator==(const ExternalPositionPacked&, const ExternalPositionPacked&) = default;
};

/// One Crazyflie in a packed pose: a packed position plus the compressed quaternion
/// (extPosePackedItem, 11 bytes).
struct PackedPose {
  std::uint8_t id = 0;
  std::array<float, 3> p_m{};
  Quaternion attitude;
  friend bool operator==(const PackedPose&, const PackedPose&) = default;
};
/// Channel 1, type 9: 1..2 items (extPosePackedHandler).
struct ExternalPosePacked {
  static constexpr std::size_t kMaxItems = 2;
  std::vector<PackedPose> items;
  friend bool operator==(const ExternalPosePacked&, const ExternalPosePacked&) = default;
};

using LocalizationMessage =
    std::variant<ExternalPosition, ExternalPose, ExternalPositionPacked, ExternalPosePacked>;

/// @throws MalformedPacket for 0 or too many packed items, or a packed coordinate outside int16 mm.
Packet EncodeLocalization(const LocalizationMessage& message);
/// The firmware does not check lengths (it reads what the struct says, or size / item size
/// items); this decoder wants exact sizes.
/// @throws MalformedPacket on another port, channel 3, an unsupported generic type, or a length
/// that is not exactly the struct's (or a whole number of 1..max items).
LocalizationMessage DecodeLocalization(const Packet& packet);

}  // namespace skein::crtp
