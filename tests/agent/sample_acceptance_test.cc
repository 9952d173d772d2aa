// Which neighbour samples an agent accepts: every rule of CheckRelayedSample and CheckPeerState,
// one case each, on the paper's ring (agent 2's neighbours are 1 and 3).
#include "agent/sample_acceptance.h"

#include <gtest/gtest.h>

#include <limits>

#include "skein/core/topology.h"
#include "skein/dds/participant.h"

namespace skein::agent {
namespace {

using core::SampleVerdict;

class SampleAcceptanceTest : public ::testing::Test {
 protected:
  SampleAcceptanceTest() : topology_(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}) {
    ctx_.self_id = 2;
    ctx_.topology = &topology_;
    ctx_.limits.num_agents = 4;
    ctx_.limits.tau_m = 2;
  }

  // Agent 1's state of step for_step - delay, relayed to agent 2 for step for_step.
  static dds::RelayedSample Honest(std::int64_t for_step, int delay) {
    dds::RelayedSample s;
    s.src = 1;
    s.dst = 2;
    s.for_step = for_step;
    s.delay_steps = delay;
    s.state_id = 1;
    s.state_step = std::max<std::int64_t>(0, for_step - delay);
    s.state = {{1, 2, 3}, {0.1, 0.2, 0.3}};
    return s;
  }
  SampleVerdict Relayed(const dds::RelayedSample& s, std::int64_t now = 10, int lookahead = 0,
                        std::string_view writer = dds::kNetemParticipantName) const {
    return CheckRelayedSample(ctx_, writer, s, now, lookahead);
  }

  core::Topology topology_;
  AcceptanceContext ctx_;
};

TEST_F(SampleAcceptanceTest, HonestRelayIsAccepted) {
  EXPECT_EQ(Relayed(Honest(10, 2)), SampleVerdict::kAccepted);
  EXPECT_EQ(Relayed(Honest(10, 0)), SampleVerdict::kAccepted);
  // Before step 0 netem relays the initial state, as step 0.
  EXPECT_EQ(Relayed(Honest(1, 2), 1), SampleVerdict::kAccepted);
}

TEST_F(SampleAcceptanceTest, OnlyNetemRelaysAndOnlyToUs) {
  EXPECT_EQ(Relayed(Honest(10, 1), 10, 0, "skein_agent_1"), SampleVerdict::kSpoofed);
  EXPECT_EQ(Relayed(Honest(10, 1), 10, 0, ""), SampleVerdict::kSpoofed);  // undiscovered writer
  dds::RelayedSample s = Honest(10, 1);
  s.dst = 3;
  EXPECT_EQ(Relayed(s), SampleVerdict::kSpoofed);
  s = Honest(10, 1);
  s.state_id = 3;  // agent 3's state passed off as agent 1's
  EXPECT_EQ(Relayed(s), SampleVerdict::kSpoofed);
  s = Honest(10, 1);
  s.state_step = 8;  // not the step its delay says
  EXPECT_EQ(Relayed(s), SampleVerdict::kSpoofed);
}

TEST_F(SampleAcceptanceTest, UnknownAndNonNeighbourSources) {
  dds::RelayedSample s = Honest(10, 1);
  s.src = s.state_id = 5;
  EXPECT_EQ(Relayed(s), SampleVerdict::kUnknownId);
  s.src = s.state_id = 0;
  EXPECT_EQ(Relayed(s), SampleVerdict::kUnknownId);
  s.src = s.state_id = 4;  // 4 is not adjacent to 2 on the ring
  EXPECT_EQ(Relayed(s), SampleVerdict::kNotNeighbour);
}

TEST_F(SampleAcceptanceTest, TimeChecks) {
  dds::RelayedSample s = Honest(10, -1);
  s.state_step = 11;
  EXPECT_EQ(Relayed(s), SampleVerdict::kFuture);
  EXPECT_EQ(Relayed(Honest(10, 3)), SampleVerdict::kStale);  // tau_m = 2
  // Realtime: a state one step ahead of our tick is held, two steps ahead is from the future.
  EXPECT_EQ(Relayed(Honest(11, 0), 10, 1), SampleVerdict::kAccepted);
  EXPECT_EQ(Relayed(Honest(11, 0), 10, 0), SampleVerdict::kFuture);
  EXPECT_EQ(Relayed(Honest(12, 0), 10, 1), SampleVerdict::kFuture);
}

TEST_F(SampleAcceptanceTest, StateContent) {
  dds::RelayedSample s = Honest(10, 1);
  s.state.vel[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Relayed(s), SampleVerdict::kNonFinite);
  s = Honest(10, 1);
  s.state.pos[0] = 2 * ctx_.limits.max_abs_position_m;
  EXPECT_EQ(Relayed(s), SampleVerdict::kOutOfRange);
}

TEST_F(SampleAcceptanceTest, PeerStatesInDirectMode) {
  dds::StateReport r;
  r.agent_id = 1;
  r.step = 10;
  r.state = {{1, 2, 3}, {0, 0, 0}};
  EXPECT_EQ(CheckPeerState(ctx_, "skein_agent_1", r, 10, 1), SampleVerdict::kAccepted);
  EXPECT_EQ(CheckPeerState(ctx_, "skein_agent_3", r, 10, 1), SampleVerdict::kSpoofed);
  EXPECT_EQ(CheckPeerState(ctx_, "skein_agent_01", r, 10, 1), SampleVerdict::kSpoofed);
  EXPECT_EQ(CheckPeerState(ctx_, "skein_netem", r, 10, 1), SampleVerdict::kSpoofed);
  r.step = 12;
  EXPECT_EQ(CheckPeerState(ctx_, "skein_agent_1", r, 10, 1), SampleVerdict::kFuture);
  r.step = 7;
  EXPECT_EQ(CheckPeerState(ctx_, "skein_agent_1", r, 10, 1), SampleVerdict::kStale);
  // Not ours to use, and no attack: our own state, and a non-neighbour's honest state.
  r.step = 10;
  r.agent_id = 2;
  EXPECT_EQ(CheckPeerState(ctx_, "skein_agent_2", r, 10, 1), std::nullopt);
  r.agent_id = 4;
  EXPECT_EQ(CheckPeerState(ctx_, "skein_agent_4", r, 10, 1), std::nullopt);
  // Someone else claiming to be us is an attack.
  r.agent_id = 2;
  EXPECT_EQ(CheckPeerState(ctx_, "skein_agent_4", r, 10, 1), SampleVerdict::kSpoofed);
  r.agent_id = 9;
  EXPECT_EQ(CheckPeerState(ctx_, "skein_agent_9", r, 10, 1), SampleVerdict::kUnknownId);
}

}  // namespace
}  // namespace skein::agent
