#pragma once
/// @file
/// Which neighbour samples an agent may use: a relayed sample must come from netem, be addressed to
/// this agent, carry the claimed neighbour's state of the step its delay says, and pass
/// core::CheckSample; in direct mode a peer's state must come from that peer's own process.

#include <cstdint>
#include <optional>
#include <string_view>

#include "skein/core/sample_check.h"
#include "skein/core/topology.h"
#include "skein/dds/reports.h"

namespace skein::agent {

/// What the agent checks a sample against.
struct AcceptanceContext {
  int self_id = 1;                           ///< 1-based
  const core::Topology* topology = nullptr;  ///< the base graph (neighbours of self)
  core::SampleLimits limits;                 ///< N, tau_m, ranges
};

/// A sample netem relayed (skein/link_sample), for use at `now_step`. A state up to
/// `lookahead_steps` after now_step is not "future" (in realtime a neighbour's state of step k + 1
/// may arrive before our tick k; in lockstep the lookahead is 0).
core::SampleVerdict CheckRelayedSample(const AcceptanceContext& ctx, std::string_view writer,
                                       const dds::RelayedSample& s, std::int64_t now_step,
                                       int lookahead_steps);

/// Direct mode (no netem): a peer's state read from its state topic (skein/state/<j>). nullopt for
/// a sample that is not ours to use and is no attack (our own state, a state of an agent that is
/// not our neighbour).
std::optional<core::SampleVerdict> CheckPeerState(const AcceptanceContext& ctx,
                                                  std::string_view writer,
                                                  const dds::StateReport& s, std::int64_t now_step,
                                                  int lookahead_steps);

}  // namespace skein::agent
