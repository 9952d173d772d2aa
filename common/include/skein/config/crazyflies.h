#pragma once
/// @file
/// The fleet file: which Crazyflie flies which agent (a crazyswarm2-style `crazyflies.yaml`,
/// robots with name, uri, initial_position, enabled) and skein's uplink settings for the room.

#include <array>
#include <string>
#include <vector>

namespace skein::config {

using Vec3m = std::array<double, 3>;

/// One enabled Crazyflie and the agent it flies.
struct CrazyflieRobot {
  std::string name;                   ///< the key under `robots:` (e.g. "cf1")
  std::string uri;                    ///< radio://…, udp://host:port or sim://name
  Vec3m initial_position_m{0, 0, 0};  ///< on the floor of the room, room frame R [m]
  int agent_id = 0;                   ///< 1..N: `skein_agent`, else the robot's order among enabled
};

/// An axis-aligned box in the room frame R [m].
struct RoomBox {
  Vec3m min_m{-1.0, -1.0, 0.0};
  Vec3m max_m{1.0, 1.0, 2.0};
};

/// How the swarm's world frame W maps into the room, and the limits checked before sending.
/// p_R = offset_m + scale * p_W (the paper flew 1/20 scale in a 2 m x 2 m room).
struct UplinkSettings {
  double scale = 0.05;
  Vec3m offset_m{0.0, 0.0, 1.0};
  double rate_hz =
      20.0;          ///< setpoints per UAV per second, and one more as each agent state arrives
  RoomBox geofence;  ///< no planned or streamed setpoint leaves it
  double v_max_mps = 1.0;          ///< room frame
  double a_max_mps2 = 2.0;         ///< room frame
  double min_separation_m = 0.25;  ///< between every pair of UAVs along the plan
  double tracking_bound_m = 0.3;   ///< |pose - setpoint| beyond this lands the swarm
  double takeoff_height_m = 0.5;   ///< above the initial position, before the mission
  double takeoff_duration_s = 2.0;
  double land_duration_s = 2.0;
  double link_timeout_s = 1.0;  ///< a UAV silent this long (no log data) is lost
};

struct Fleet {
  std::vector<CrazyflieRobot> robots;  ///< enabled robots, sorted by agent id
  UplinkSettings uplink;
};

/// Reads a fleet file. Keys of crazyswarm2's format that skein does not use (type,
/// robot_types, all, fileversion, firmware_params, firmware_logging, reference_frame) are accepted
/// and ignored; skein's own settings live under `skein:`.
/// @throws ConfigError (skein/config/load.h) with file:line:col and key path.
Fleet LoadFleet(const std::string& path);
/// As LoadFleet, from text; `source_name` names it in messages.
Fleet ParseFleet(const std::string& yaml_text, const std::string& source_name);

}  // namespace skein::config
