#include "ground_station/swarm_wait.h"

#include <fmt/format.h>

#include "skein/cli/clock.h"
#include "skein/cli/log.h"
#include "skein/cli/stop.h"

namespace skein::ground {

MatchCounts ExpectedMatches(int expect_readers, int num_agents) {
  return {expect_readers, num_agents, expect_readers > num_agents ? 1 : 0};
}

bool SwarmReady(const MatchCounts& have, const MatchCounts& want) {
  return have.mission_readers >= want.mission_readers && have.state_writers >= want.state_writers &&
         have.link_writers >= want.link_writers;
}

std::string DescribeMatches(const MatchCounts& have, const MatchCounts& want) {
  return fmt::format("mission readers {}/{}, state writers {}/{}, link-status writers {}/{}",
                     have.mission_readers, want.mission_readers, have.state_writers,
                     want.state_writers, have.link_writers, want.link_writers);
}

bool WaitForSwarm(const MatchCounts& want, const std::function<MatchCounts()>& have,
                  double timeout_s) {
  constexpr double kReportPeriodS = 2.0;
  constexpr double kPollS = 0.02;
  const double t0 = cli::NowMonotonicS();
  double last_report = t0;
  MatchCounts now = have();
  while (!SwarmReady(now, want) && !cli::StopRequested()) {
    const double t = cli::NowMonotonicS();
    if (t - t0 >= timeout_s) {
      spdlog::warn("after {} s only {}; publishing anyway", timeout_s, DescribeMatches(now, want));
      return false;
    }
    if (t - last_report >= kReportPeriodS) {
      spdlog::info("waiting for the swarm: {}", DescribeMatches(now, want));
      last_report = t;
    }
    cli::SleepForSeconds(kPollS);
    now = have();
  }
  if (!SwarmReady(now, want)) return false;
  spdlog::info("{} matched after {:.2f} s", DescribeMatches(now, want), cli::NowMonotonicS() - t0);
  return true;
}

}  // namespace skein::ground
