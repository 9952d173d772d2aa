#pragma once
/// @file
/// Conversions between core types and the generated wire types, at the DDS boundary only
/// (generated types never appear in skein/core).

#include <cstdint>

#include "skein.h"
#include "skein/core/controller.h"
#include "skein/core/network_process.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::dds {

msg::Vec3 ToMsg(const core::Vec3& v);
core::Vec3 FromMsg(const msg::Vec3& v);

/// Agent id on the wire is 1-based; `agent` is the 0-based core index.
msg::AgentState ToMsg(int agent, std::int64_t step, const core::AgentState& s);
core::AgentState FromMsg(const msg::AgentState& m);

/// The mission part of a spec: formation, trajectories, compensation, steps.
msg::Mission MakeMission(const core::SwarmSpec& spec, std::uint32_t revision,
                         std::int64_t start_time_ns);
/// Replaces spec's formation, deployment, compensation and step count with the mission's.
/// @throws std::invalid_argument if the mission does not fit the spec (agent count, sizes).
void ApplyMission(const msg::Mission& mission, core::SwarmSpec* spec);

/// Link status of one step from the network draws.
msg::LinkStatus MakeLinkStatus(const core::Topology& topology, const core::NetworkRealization& r);

}  // namespace skein::dds
