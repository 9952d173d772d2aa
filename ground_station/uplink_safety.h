#pragma once
/// @file
/// The uplink's safety supervisor (pure): decides, once per uplink tick, whether the fleet keeps
/// flying or lands, and which UAVs are lost. The uplink carries the decision out (notify
/// setpoints stop, then land).

#include <optional>
#include <string>
#include <vector>

#include "skein/config/crazyflies.h"

namespace skein::ground {

/// What the supervisor sees of one UAV at a tick.
struct UavHealth {
  int agent_id = 0;
  std::optional<double> data_age_s;        ///< newest agent state's age; nullopt: none yet
  std::optional<double> tracking_error_m;  ///< |pose - setpoint|; nullopt: no pose yet
  double link_silent_s = 0;                ///< time since the UAV last answered
  bool setpoint_in_geofence = true;
};

enum class LandReason {
  kNone,
  kInterrupted,    ///< SIGINT/SIGTERM/SIGHUP to the ground station
  kMissionEnd,     ///< every agent finished
  kDataLost,       ///< an agent's newest state is older than t_m
  kTrackingError,  ///< a UAV is further than tracking_bound from its setpoint
  kGeofence,       ///< a setpoint left the geofence
  kUavLost,        ///< a UAV stopped answering; the others land
};
const char* LandReasonName(LandReason reason);

struct SafetyDecision {
  LandReason reason = LandReason::kNone;
  std::vector<int> uavs;  ///< the UAVs (agent ids) that caused it
  std::string message;    ///< e.g. "agent 3's data is 0.62 s old (t_m = 0.4 s)"
  bool land() const { return reason != LandReason::kNone; }
};

/// The first reason found, in the order of LandReason. `t_m_s` is the scenario's delay bound; the
/// bounds come from the fleet file. A UAV with no agent data (nullopt) is not a loss; the uplink
/// gives an agent that has sent nothing since the mission started the age of step 0's instant.
SafetyDecision Supervise(const std::vector<UavHealth>& fleet, const config::UplinkSettings& uplink,
                         double t_m_s, bool stop_requested, bool mission_finished);

}  // namespace skein::ground
