#pragma once
/// @file
/// A realtime agent that starts after its mission has started (restarted after a crash, as
/// systemd's Restart=on-failure does, or just late) rejoins the running mission rather than flying
/// it from step 0: its step follows from the mission's clock (start_time_ns + k sigma), and its
/// state, which died with the previous process, is re-estimated from its neighbours' samples.
///
/// Why from the neighbours: the protocol drives every agent's formation error xi_i - r_i towards
/// its neighbours' (consensus) and to zero, so the neighbours' mean error is the best estimate of
/// the error the agent had before it died; starting there puts it back near its formation slot, as
/// a real UAV whose control process restarts is still near its slot (its position survives the
/// process). The mission's initial state, the other choice, is where the agent took off, possibly
/// far from where the swarm is now; it is the fallback when no neighbour sample arrives.

#include <cstdint>
#include <span>

#include "skein/core/agent_controller.h"
#include "skein/core/reference.h"

namespace skein::agent {

/// The first step whose nominal instant (start + k sigma) is after `ready_rt_ns`: the step a
/// process ready then can take on time. 0 before the start; `num_steps` when the mission is over.
std::int64_t RejoinStep(std::int64_t start_time_ns, std::int64_t sigma_ns, std::int64_t ready_rt_ns,
                        std::int64_t num_steps);

/// How long a rejoining agent listens to its neighbours before its first step [ns]: each publishes
/// every sigma and netem holds a sample up to t_m, so t_m + 2 sigma brings one of each live link.
std::int64_t RejoinListenNs(std::int64_t sigma_ns, std::int64_t t_m_ns);

/// xi_i(k) estimated as r_i(k) plus the mean formation error xi_j(s) - r_j(s) of the neighbour
/// samples (position and velocity); `fallback` if there are none.
core::AgentState EstimateRejoinState(const core::ReferenceModel& reference, int self,
                                     std::int64_t k,
                                     std::span<const core::NeighbourSample> neighbours,
                                     const core::AgentState& fallback);

}  // namespace skein::agent
