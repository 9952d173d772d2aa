#pragma once
/// @file
/// The identity and sanity check of an agent state read from its topic skein/state/<i>, shared by
/// netem and the ground station: core::CheckSample, with the writer taken from its participant name
/// (a state is accepted only from the process of the agent it claims to be).

#include <cstdint>
#include <string_view>

#include "skein/core/sample_check.h"
#include "skein/dds/reports.h"

namespace skein::dds {

/// core::CheckSample of `s` used at `now_step`, with the writer's agent id parsed from `writer`
/// ("skein_agent_<id>"; any other writer is spoofed).
core::SampleVerdict CheckAgentState(const core::SampleLimits& limits, std::string_view writer,
                                    const StateReport& s, std::int64_t now_step);

}  // namespace skein::dds
