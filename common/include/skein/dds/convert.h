#pragma once
/// @file
/// Every conversion between the generated wire types (idl/skein.idl) and skein's own types
/// (skein/dds/reports.h, core). The only place that reads or fills a generated type's fields.

#include <cstdint>

#include "skein.h"
#include "skein/core/link_relay.h"
#include "skein/core/network_process.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"
#include "skein/dds/reports.h"

namespace skein::dds {

msg::Vec3 ToMsg(const core::Vec3& v);
core::Vec3 FromMsg(const msg::Vec3& v);

msg::AgentState ToMsg(const StateReport& r);
StateReport FromMsg(const msg::AgentState& m);

/// netem's relay of `d` for use at `for_step`, held `delay_s`; the state's source time is given.
msg::LinkSample MakeLinkSample(const core::Delivery& d, std::int64_t for_step, double delay_s,
                               std::int64_t source_time_ns);
RelayedSample FromMsg(const msg::LinkSample& m);

/// Link status of one step from the network draws, into `*out` (reusing its storage).
void MakeLinkStatus(const core::Topology& topology, const core::NetworkRealization& r,
                    msg::LinkStatus* out);
LinkStatusReport FromMsg(const msg::LinkStatus& m);
/// The same into `*out`, reusing its storage (nothing allocated once it has held as many links).
void FromMsg(const msg::LinkStatus& m, LinkStatusReport* out);

msg::ClockTick ToMsg(const ClockTickReport& t);
ClockTickReport FromMsg(const msg::ClockTick& m);

msg::NetemChange ToMsg(const NetemChangeReport& c);
/// Absent values are exactly -1 (p, t_m, tau_max) or an empty link list; anything else is kept as
/// sent, for config::ValidateNetemChange to judge. @throws std::invalid_argument if the flattened
/// link list has an odd length or an id outside 1..INT_MAX.
NetemChangeReport FromMsg(const msg::NetemChange& m);

msg::NetemConfig ToMsg(const NetemConfigReport& c);
/// @throws std::invalid_argument as FromMsg(msg::NetemChange) for the link list.
NetemConfigReport FromMsg(const msg::NetemConfig& m);

/// The mission part of a spec: formation, trajectories, compensation, steps.
msg::Mission MakeMission(const core::SwarmSpec& spec, std::uint32_t revision,
                         std::int64_t start_time_ns);
/// Replaces spec's formation, deployment, compensation and step count with the mission's.
/// @throws std::invalid_argument if the mission does not fit the spec (agent count, sizes).
MissionInfo ApplyMission(const msg::Mission& mission, core::SwarmSpec* spec);

}  // namespace skein::dds
