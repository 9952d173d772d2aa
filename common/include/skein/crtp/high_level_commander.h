#pragma once
/// @file
/// High-level commander packets (CRTP port 8, channel 0): take-off, landing, go-to, trajectories,
/// and the firmware's 4-byte reply to each of them.

#include <array>
#include <cstdint>
#include <variant>

#include "skein/crtp/packet.h"

namespace skein::crtp {

/// All high-level commands and replies use channel 0 (cflib high_level_commander.py leaves the
/// channel at 0; the firmware task reads the whole port and answers on the request's header).
inline constexpr std::uint8_t kHighLevelChannel = 0;
/// Group mask 0 addresses every Crazyflie (firmware crtp_commander_high_level.c: ALL_GROUPS).
inline constexpr std::uint8_t kAllGroups = 0;

/// First payload byte (firmware crtp_commander_high_level.c, enum TrajectoryCommand_e). Only the
/// non-deprecated commands skein sends are listed.
enum class HighLevelCommandId : std::uint8_t {
  kStop = 3,
  kDefineTrajectory = 6,
  kTakeoff2 = 7,
  kLand2 = 8,
  kGoTo2 = 12,
  kStartTrajectory2 = 13,
};

/// Vertical take-off or landing to an absolute height. Firmware structs data_takeoff_2 and
/// data_land_2 (identical layouts); cflib packs both '<BBff?f'.
template <HighLevelCommandId kId>
struct VerticalCommand {
  static constexpr HighLevelCommandId kCommandId = kId;
  std::uint8_t group_mask = kAllGroups;
  float height_m = 0.0f;  ///< absolute target height
  float yaw_rad = 0.0f;   ///< target yaw, ignored if use_current_yaw
  bool use_current_yaw = false;
  float duration_s = 0.0f;  ///< time to reach the height
  friend bool operator==(const VerticalCommand&, const VerticalCommand&) = default;
};
using Takeoff2 = VerticalCommand<HighLevelCommandId::kTakeoff2>;
using Land2 = VerticalCommand<HighLevelCommandId::kLand2>;

/// Stops the trajectory and requests motors off (data_stop; cflib '<BB').
struct Stop {
  std::uint8_t group_mask = kAllGroups;
  friend bool operator==(const Stop&, const Stop&) = default;
};

/// "Take duration_s to go here, then hover" (data_go_to_2; cflib '<BBBBfffff').
struct GoTo2 {
  std::uint8_t group_mask = kAllGroups;
  bool relative = false;  ///< x, y, z, yaw relative to the current setpoint
  bool linear = false;    ///< linear interpolation instead of the smooth 7th-order polynomial
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float yaw_rad = 0.0f;
  float duration_s = 0.0f;
  friend bool operator==(const GoTo2&, const GoTo2&) = default;
};

/// Starts a trajectory defined earlier (data_start_trajectory_2; cflib '<BBBBBBf').
struct StartTrajectory2 {
  std::uint8_t group_mask = kAllGroups;
  bool relative_position = false;  ///< shift the trajectory to the current position
  bool relative_yaw = false;       ///< rotate the trajectory to the current yaw
  bool reversed = false;
  std::uint8_t trajectory_id = 0;
  float time_scale = 1.0f;  ///< 1 = as defined, > 1 slower, < 1 faster
  friend bool operator==(const StartTrajectory2&, const StartTrajectory2&) = default;
};

/// Where a trajectory lives (firmware TrajectoryLocation_e); only memory exists.
enum class TrajectoryLocation : std::uint8_t { kInvalid = 0, kMemory = 1 };
/// crtpCommanderTrajectoryType_t (firmware crtp_commander_high_level.h).
enum class TrajectoryType : std::uint8_t { kPoly4d = 0, kPoly4dCompressed = 1 };
/// Trajectory ids 0..30 (firmware NUM_TRAJECTORY_DEFINITIONS = 31): defining a larger id gets
/// ENOEXEC; starting one is ignored with result 0 (crtp_commander_high_level.c).
inline constexpr std::uint8_t kNumTrajectoryDefinitions = 31;

/// Names pieces already in trajectory memory as trajectory `trajectory_id`. No group mask: the
/// firmware's data_define_trajectory has none (cflib '<BBBBIB').
struct DefineTrajectory {
  std::uint8_t trajectory_id = 0;
  TrajectoryLocation location = TrajectoryLocation::kMemory;
  TrajectoryType type = TrajectoryType::kPoly4d;
  std::uint32_t offset_bytes = 0;  ///< start of the first piece in trajectory memory
  std::uint8_t num_pieces = 0;
  friend bool operator==(const DefineTrajectory&, const DefineTrajectory&) = default;
};

using HighLevelCommand =
    std::variant<Takeoff2, Land2, Stop, GoTo2, StartTrajectory2, DefineTrajectory>;

/// `[id][fields]` on port 8, channel 0.
/// @throws MalformedPacket for an out-of-range location/type value (never for a valid struct).
Packet EncodeHighLevelCommand(const HighLevelCommand& command);
/// The firmware casts whatever bytes follow the id to the struct without a length check (stale
/// bytes fill a short packet); this decoder is strict instead.
/// @throws MalformedPacket on another port or channel, an unknown or deprecated id, or a payload
/// that is not exactly the struct's size.
HighLevelCommand DecodeHighLevelCommand(const Packet& packet);

/// Result codes the firmware puts in a reply (newlib errno values).
inline constexpr std::uint8_t kHighLevelOk = 0;
/// plan_takeoff while not idle, or plan_land while already landing (planner.c returns 1).
inline constexpr std::uint8_t kHighLevelPlannerRefused = 1;
inline constexpr std::uint8_t kHighLevelENOEXEC = 8;  ///< unknown id, bad trajectory id
inline constexpr std::uint8_t kHighLevelEBUSY = 16;   ///< blocked by the supervisor

/// The firmware answers every packet on port 8 (crtpCommanderHighLevelTask): it keeps the header
/// and the first three payload bytes of the request, overwrites byte 3 with the result and sends
/// 4 bytes. So bytes 1..2 echo the request (stale buffer bytes if the request was shorter).
struct HighLevelReply {
  std::uint8_t command_id = 0;  ///< raw: unknown ids are answered too (with ENOEXEC)
  std::array<std::uint8_t, 2> echo{};
  std::uint8_t result = kHighLevelOk;  ///< the handler's int return value, truncated to a byte
  friend bool operator==(const HighLevelReply&, const HighLevelReply&) = default;
};

/// The reply the firmware would send to `request` with `result` (missing echo bytes are zero).
HighLevelReply MakeHighLevelReply(const Packet& request, std::uint8_t result);
Packet EncodeHighLevelReply(const HighLevelReply& reply);
/// @throws MalformedPacket unless port 8, channel 0, exactly 4 payload bytes.
HighLevelReply DecodeHighLevelReply(const Packet& packet);

}  // namespace skein::crtp
