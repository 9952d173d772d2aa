#pragma once
/// @file
/// skein-crtp: encodes a Crazyflie command to the hex of its CRTP packet, and decodes hex back
/// to port, channel, command and fields with units. Options and their defaults are stated here.

#include <cstdint>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>

#include "skein/crtp/packet.h"

namespace skein::tools {

/// Which `skein-crtp encode <command>` was given.
enum class EncodeKind {
  kNone,
  kTakeoff2,          ///< high-level TAKEOFF_2
  kLand2,             ///< high-level LAND_2
  kGoTo2,             ///< high-level GO_TO_2
  kStartTrajectory2,  ///< high-level START_TRAJECTORY_2
  kDefineTrajectory,  ///< high-level DEFINE_TRAJECTORY
  kStop,              ///< high-level STOP
  kPositionSetpoint,  ///< generic commander type 7
  kStopSetpoint,      ///< generic commander type 0 (motors off)
  kNotifyStop,        ///< generic commander meta command notifySetpointsStop
  kExtPos,            ///< localization external position
};

/// The fields of every encode command; each command reads the ones it has. The defaults here are
/// the only ones (--help prints them).
struct EncodeOptions {
  unsigned group_mask = 0;  ///< 0 = all groups
  float height_m = 0.5f;
  float duration_s = 2.0f;
  float yaw_rad = 0.0f;
  bool use_current_yaw = false;
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float yaw_deg = 0.0f;  ///< position setpoint only: the firmware takes degrees there
  bool relative = false;
  bool linear = false;
  unsigned trajectory_id = 0;
  float time_scale = 1.0f;
  bool relative_position = false;
  bool relative_yaw = false;
  bool reversed = false;
  std::uint32_t offset_bytes = 0;
  unsigned num_pieces = 1;
  bool compressed = false;
  std::uint32_t remain_valid_ms = 0;
};

struct CrtpOptions {
  EncodeKind kind = EncodeKind::kNone;
  EncodeOptions encode;
  bool decode = false;          ///< `decode` given
  std::string hex;              ///< the packet to decode, header byte first
  bool from_crazyflie = false;  ///< decode as a reply from the Crazyflie (ports 4 and 8)
};

void AddCrtpOptions(CLI::App& app, CrtpOptions* options);

/// The packet of an encode command. @throws crtp::MalformedPacket if a field does not fit.
crtp::Packet BuildPacket(EncodeKind kind, const EncodeOptions& options);

/// One line: "port 8 (high-level commander), channel 0: TAKEOFF_2 group_mask=0x00 ...", or
/// "port P, channel C: payload <hex>" for a port the codec does not know (nor for this direction).
/// @throws crtp::MalformedPacket if a known port's packet does not decode.
std::string DescribePacket(const crtp::Packet& packet, bool from_crazyflie);

/// Prints the hex (encode) or the description (decode) on `out`. @returns 0.
/// @throws crtp::MalformedPacket for bad hex or a malformed packet.
int RunCrtp(const CrtpOptions& options, std::ostream& out);

/// skein-crtp's main. @returns the exit code (1 for a malformed packet, 2 for a bad command line).
int CrtpMain(int argc, const char* const* argv) noexcept;

}  // namespace skein::tools
