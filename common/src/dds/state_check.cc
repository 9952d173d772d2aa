#include "skein/dds/state_check.h"

#include "skein/dds/participant.h"

namespace skein::dds {

core::SampleVerdict CheckAgentState(const core::SampleLimits& limits, std::string_view writer,
                                    const StateReport& s, std::int64_t now_step) {
  // -1: a writer that is no agent process never matches the claimed id.
  const int writer_id = ParseAgentParticipantName(writer).value_or(-1);
  return core::CheckSample(limits, s.agent_id, writer_id, s.step, now_step, s.state);
}

}  // namespace skein::dds
