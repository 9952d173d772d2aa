#include "ground_station/sample_validation.h"

#include <algorithm>
#include <limits>

#include "skein/dds/participant.h"
#include "skein/dds/state_check.h"

namespace skein::ground {

core::SampleVerdict CheckRecordedState(core::SampleLimits limits, std::int64_t num_steps,
                                       std::string_view writer, const dds::StateReport& s) {
  // "stale" then means a step below 0: every step of the mission may be recorded.
  limits.tau_m =
      static_cast<int>(std::min<std::int64_t>(num_steps, std::numeric_limits<int>::max()));
  return dds::CheckAgentState(limits, writer, s, num_steps);
}

core::SampleVerdict CheckRecordedLinks(int num_agents, std::int64_t num_steps,
                                       std::string_view writer, const dds::LinkStatusReport& r) {
  for (const dds::LinkReport& l : r.links) {
    if (l.i < 1 || l.j < 1 || l.i > num_agents || l.j > num_agents) {
      return core::SampleVerdict::kUnknownId;
    }
  }
  if (writer != dds::kNetemParticipantName) return core::SampleVerdict::kSpoofed;
  if (r.step > num_steps) return core::SampleVerdict::kFuture;
  if (r.step < 0) return core::SampleVerdict::kStale;
  return core::SampleVerdict::kAccepted;
}

}  // namespace skein::ground
