#pragma once
/// @file
/// The ground station's wait for the swarm before it publishes the mission: a sample written before
/// its reader matched is lost for good (volatile topics), and in realtime the start time is fixed
/// at publication, so publishing before discovery ends would spend the start delay on it.

#include <functional>
#include <string>

namespace skein::ground {

/// Endpoints matched with the ground station's mission writer, state reader and link reader.
struct MatchCounts {
  int mission_readers = 0;
  int state_writers = 0;
  int link_writers = 0;
};

/// What to wait for: the mission readers (the agents, plus netem), every agent's state writer,
/// and netem's link-status writer when netem is among the readers.
MatchCounts ExpectedMatches(int expect_readers, int num_agents);
bool SwarmReady(const MatchCounts& have, const MatchCounts& want);
/// "mission readers 3/5, state writers 4/4, link-status writers 0/1".
std::string DescribeMatches(const MatchCounts& have, const MatchCounts& want);

/// Polls `have()` until SwarmReady, `timeout_s` passes or a stop is requested, logging progress
/// every 2 s. @returns true when ready (false: publish anyway; the mission is durable, so late
/// agents still get it).
bool WaitForSwarm(const MatchCounts& want, const std::function<MatchCounts()>& have,
                  double timeout_s);

}  // namespace skein::ground
