#pragma once
/// @file
/// Generic commander packets (CRTP port 7): streaming setpoints on channel 0, the
/// notify-setpoints-stop meta command on channel 1, and the 32-bit compressed quaternion.

#include <array>
#include <cstdint>
#include <variant>

#include "skein/crtp/packet.h"

namespace skein::crtp {

/// Channels (firmware src/modules/src/crtp_commander.c, enum crtpSetpointGenericChannel).
inline constexpr std::uint8_t kGenericSetpointChannel = 0;
inline constexpr std::uint8_t kGenericMetaChannel = 1;

/// Setpoint types, first byte on channel 0 (firmware crtp_commander_generic.c enum packet_type).
enum class SetpointType : std::uint8_t { kStop = 0, kFullState = 6, kPosition = 7 };
/// Meta commands, first byte on channel 1 (crtp_commander.c enum metaCommand_e).
inline constexpr std::uint8_t kMetaNotifySetpointsStop = 0;

/// A unit quaternion (x, y, z, w): the component order of the firmware's quaternion_t (q0 = x)
/// and of cflib's compress_quaternion.
struct Quaternion {
  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;
  float w = 1.0f;
  friend bool operator==(const Quaternion&, const Quaternion&) = default;
};

/// Compresses to 32 bits (firmware src/modules/interface/quatcompress.h, cflib
/// cflib/utils/encoding.py): bits 31..30 hold the index of the largest |component|; the other
/// three follow in index order, 10 bits each, from bit 29 down: a sign bit (flipped if the largest
/// is negative, since -q is the same rotation) and 9 bits of round(511 |q_i| sqrt 2). Each of them
/// is at most 1/sqrt 2 in magnitude, so the 9 bits cover it. `q` is normalised first (as cflib
/// does). After decompression the three small components are within half a step,
/// (1/sqrt 2)/511/2 = 6.9e-4, and the largest within about 2e-3.
/// @throws std::invalid_argument if `q` is zero or not finite.
std::uint32_t CompressQuaternion(const Quaternion& q);
/// The inverse (quatdecompress): the largest component is sqrt(1 - sum of the others' squares).
Quaternion DecompressQuaternion(std::uint32_t packed);

/// Type 0: all zero setpoint, i.e. motors off (stopDecoder; cflib send_stop_setpoint '<B').
struct StopSetpoint {
  friend bool operator==(const StopSetpoint&, const StopSetpoint&) = default;
};

/// Type 7: absolute position and yaw (positionPacket_s; cflib send_position_setpoint '<Bffff').
/// The yaw is in degrees here, unlike the high-level commander.
struct PositionSetpoint {
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float yaw_deg = 0.0f;
  friend bool operator==(const PositionSetpoint&, const PositionSetpoint&) = default;
};

/// Type 6: full state (fullStatePacket_s; cflib send_full_state_setpoint '<BhhhhhhhhhIhhh').
/// On the wire: int16 mm, mm/s, mm/s^2, the compressed quaternion, and int16 body rates that the
/// firmware reads as milliradians/s (cflib's docstring says deg/s and sends 1000 x its argument:
/// a known mismatch; skein follows the firmware). Encoding rounds to the nearest integer (cflib
/// truncates), so a decoded value is within 0.5 mm (mrad/s) of the original.
struct FullStateSetpoint {
  std::array<float, 3> p_m{};
  std::array<float, 3> v_m_s{};
  std::array<float, 3> a_m_s2{};
  Quaternion attitude;
  std::array<float, 3> rate_rad_s{};  ///< roll, pitch, yaw rates
  friend bool operator==(const FullStateSetpoint&, const FullStateSetpoint&) = default;
};

/// Channel 1, meta command 0: lowers the streaming setpoints' priority so the high-level
/// commander takes over again (notifySetpointsStopPacket; cflib '<BI'). The firmware ignores
/// the value ("an artifact of the old pull-based high-level commander").
struct NotifySetpointsStop {
  std::uint32_t remain_valid_ms = 0;
  friend bool operator==(const NotifySetpointsStop&, const NotifySetpointsStop&) = default;
};

using GenericCommand =
    std::variant<StopSetpoint, PositionSetpoint, FullStateSetpoint, NotifySetpointsStop>;

/// @throws MalformedPacket if a full-state value does not fit in int16 after scaling, or is not
/// finite.
Packet EncodeGenericCommand(const GenericCommand& command);
/// @throws MalformedPacket on another port, channel 2/3, an unknown type, or a payload that is
/// not exactly the struct's size (the firmware ASSERTs the size for fullState and the meta
/// command, and ignores it for position).
GenericCommand DecodeGenericCommand(const Packet& packet);

}  // namespace skein::crtp
