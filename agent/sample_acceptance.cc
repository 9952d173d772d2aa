#include "agent/sample_acceptance.h"

#include <algorithm>

#include "skein/dds/participant.h"

namespace skein::agent {
namespace {

bool IsNeighbour(const AcceptanceContext& ctx, int id) {
  const int self = ctx.self_id - 1;
  return std::binary_search(ctx.topology->neighbours_begin(self),
                            ctx.topology->neighbours_end(self), id - 1);
}

// core::CheckSample at now_step, where a state up to lookahead_steps ahead counts as one of now.
core::SampleVerdict CheckAt(const AcceptanceContext& ctx, int id, std::int64_t step,
                            const core::AgentState& state, std::int64_t now_step,
                            int lookahead_steps) {
  const core::SampleVerdict v =
      core::CheckSample(ctx.limits, id, 0, std::min(step, now_step), now_step, state);
  if (v == core::SampleVerdict::kAccepted && step > now_step + lookahead_steps) {
    return core::SampleVerdict::kFuture;
  }
  return v;
}

}  // namespace

core::SampleVerdict CheckRelayedSample(const AcceptanceContext& ctx, std::string_view writer,
                                       const dds::RelayedSample& s, std::int64_t now_step,
                                       int lookahead_steps) {
  if (writer != dds::kNetemParticipantName || s.dst != ctx.self_id || s.state_id != s.src) {
    return core::SampleVerdict::kSpoofed;
  }
  if (s.src < 1 || s.src > ctx.limits.num_agents) return core::SampleVerdict::kUnknownId;
  if (!IsNeighbour(ctx, s.src)) return core::SampleVerdict::kNotNeighbour;
  if (s.delay_steps < 0) return core::SampleVerdict::kFuture;
  // netem relays xi_src(for_step - delay) (the initial state before step 0).
  if (s.state_step != std::max<std::int64_t>(0, s.for_step - s.delay_steps)) {
    return core::SampleVerdict::kSpoofed;
  }
  return CheckAt(ctx, s.src, s.state_step, s.state, now_step, lookahead_steps);
}

std::optional<core::SampleVerdict> CheckPeerState(const AcceptanceContext& ctx,
                                                  std::string_view writer,
                                                  const dds::StateReport& s, std::int64_t now_step,
                                                  int lookahead_steps) {
  const std::optional<int> writer_id = dds::ParseAgentParticipantName(writer);
  if (s.agent_id == ctx.self_id && writer_id == ctx.self_id) return std::nullopt;  // our own
  if (s.agent_id < 1 || s.agent_id > ctx.limits.num_agents) return core::SampleVerdict::kUnknownId;
  if (writer_id != s.agent_id) return core::SampleVerdict::kSpoofed;
  if (!IsNeighbour(ctx, s.agent_id)) return std::nullopt;
  return CheckAt(ctx, s.agent_id, s.step, s.state, now_step, lookahead_steps);
}

}  // namespace skein::agent
