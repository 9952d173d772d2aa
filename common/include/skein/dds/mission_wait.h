#pragma once
/// @file
/// How an agent or netem takes its mission: only from the ground station, only if it fits the
/// process's scenario, the first acceptable one within a timeout.

#include <optional>
#include <string>
#include <string_view>

#include "skein/core/swarm_spec.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/reports.h"
#include "skeinPubSubTypes.h"

namespace skein::dds {

class Participant;

using MissionReader = Reader<msg::MissionPubSubType, msg::Mission>;

/// The verdict on one mission sample: accepted (info set, `spec` updated) or why not.
struct MissionVerdict {
  std::optional<MissionInfo> info;
  std::string refusal;
};
/// Accepts a mission written by the ground station's participant that fits `*spec` (agent count,
/// sizes: ApplyMission); then applies it to `*spec`. A refused mission leaves `*spec` unchanged.
MissionVerdict AcceptMission(std::string_view writer, const msg::Mission& mission,
                             core::SwarmSpec* spec);

/// How often WaitForMission says what it has discovered while it waits.
inline constexpr double kMissionWaitStatusPeriodS = 10.0;

/// Takes missions from `reader` until one is accepted (returned, `*spec` updated), `timeout_s`
/// passes or a stop is requested (nullopt). Every refusal is logged (throttled), and what has
/// been discovered every kMissionWaitStatusPeriodS. With
/// `stall_check`, throws DiscoveryStalled if that participant's discovery stalls meanwhile
/// (discovery_stall.h).
std::optional<MissionInfo> WaitForMission(MissionReader& reader, core::SwarmSpec* spec,
                                          double timeout_s,
                                          const Participant* stall_check = nullptr);

}  // namespace skein::dds
