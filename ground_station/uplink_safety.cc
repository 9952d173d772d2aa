#include "ground_station/uplink_safety.h"

#include <fmt/format.h>

namespace skein::ground {

const char* LandReasonName(LandReason reason) {
  switch (reason) {
    case LandReason::kNone:
      return "none";
    case LandReason::kInterrupted:
      return "interrupted";
    case LandReason::kMissionEnd:
      return "mission_end";
    case LandReason::kDataLost:
      return "data_lost";
    case LandReason::kTrackingError:
      return "tracking_error";
    case LandReason::kGeofence:
      return "geofence";
    case LandReason::kUavLost:
      return "uav_lost";
  }
  return "?";
}

namespace {

// All UAVs failing `bad`, and the message of the first.
template <typename Bad, typename Describe>
SafetyDecision Collect(const std::vector<UavHealth>& fleet, LandReason reason, Bad bad,
                       Describe describe) {
  SafetyDecision d;
  for (const UavHealth& u : fleet) {
    if (!bad(u)) continue;
    if (d.uavs.empty()) d.message = describe(u);
    d.uavs.push_back(u.agent_id);
  }
  if (!d.uavs.empty()) d.reason = reason;
  return d;
}

}  // namespace

SafetyDecision Supervise(const std::vector<UavHealth>& fleet, const config::UplinkSettings& uplink,
                         double t_m_s, bool stop_requested, bool mission_finished) {
  if (stop_requested) return {LandReason::kInterrupted, {}, "stop requested"};
  if (mission_finished) return {LandReason::kMissionEnd, {}, "every agent finished the mission"};
  // Data is lost once the newest state is older than t_m: the agents themselves drop samples
  // older than that, so the swarm's state it describes is no longer trusted.
  SafetyDecision d = Collect(
      fleet, LandReason::kDataLost,
      [&](const UavHealth& u) { return u.data_age_s && *u.data_age_s > t_m_s; },
      [&](const UavHealth& u) {
        return fmt::format("agent {}'s newest state is {:.3f} s old (t_m = {} s)", u.agent_id,
                           *u.data_age_s, t_m_s);
      });
  if (d.land()) return d;
  d = Collect(
      fleet, LandReason::kTrackingError,
      [&](const UavHealth& u) {
        return u.tracking_error_m && *u.tracking_error_m > uplink.tracking_bound_m;
      },
      [&](const UavHealth& u) {
        return fmt::format("UAV {} is {:.3f} m from its setpoint (bound {} m)", u.agent_id,
                           *u.tracking_error_m, uplink.tracking_bound_m);
      });
  if (d.land()) return d;
  d = Collect(
      fleet, LandReason::kGeofence, [](const UavHealth& u) { return !u.setpoint_in_geofence; },
      [](const UavHealth& u) {
        return fmt::format("UAV {}'s setpoint leaves the geofence", u.agent_id);
      });
  if (d.land()) return d;
  return Collect(
      fleet, LandReason::kUavLost,
      [&](const UavHealth& u) { return u.link_silent_s > uplink.link_timeout_s; },
      [&](const UavHealth& u) {
        return fmt::format("UAV {} has not answered for {:.2f} s (timeout {} s)", u.agent_id,
                           u.link_silent_s, uplink.link_timeout_s);
      });
}

}  // namespace skein::ground
