#pragma once
/// @file
/// Which samples the ground station records: states only from the agent's own process with a step
/// of the mission (0..num_steps), link status only from netem, between known agents.

#include <cstdint>
#include <string_view>

#include "skein/core/sample_check.h"
#include "skein/dds/reports.h"

namespace skein::ground {

/// The recorder keeps every step, so only negative and future steps are out of time.
/// `limits`: the scenario's (core::SampleLimitsFor); their tau_m is replaced by num_steps.
core::SampleVerdict CheckRecordedState(core::SampleLimits limits, std::int64_t num_steps,
                                       std::string_view writer, const dds::StateReport& s);

core::SampleVerdict CheckRecordedLinks(int num_agents, std::int64_t num_steps,
                                       std::string_view writer, const dds::LinkStatusReport& r);

}  // namespace skein::ground
