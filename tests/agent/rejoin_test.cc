// A realtime agent restarted mid-mission: the step it rejoins at follows the mission's clock, and
// its lost state is re-estimated from its neighbours' formation errors; AgentCore then flies on
// from there with the samples it gets.
#include "agent/rejoin.h"

#include <gtest/gtest.h>

#include "agent/agent_core.h"
#include "skein/config/load.h"
#include "skein/dds/participant.h"

namespace skein::agent {
namespace {

constexpr std::int64_t kSigma = 50'000'000;  // 0.05 s
constexpr std::int64_t kRejoinStartNs = 1'000'000'000'000;

core::SwarmSpec Realtime() {
  return config::LoadSwarmSpec(std::string(SKEIN_TEST_DATA_DIR) + "/realtime_sigma005.yaml");
}

TEST(RejoinTest, TheStepFollowsTheMissionClock) {
  EXPECT_EQ(RejoinStep(kRejoinStartNs, kSigma, kRejoinStartNs - 1, 400),
            0);  // not started: from step 0
  EXPECT_EQ(RejoinStep(kRejoinStartNs, kSigma, kRejoinStartNs, 400),
            1);  // step 0 is due now: too late
  EXPECT_EQ(RejoinStep(kRejoinStartNs, kSigma, kRejoinStartNs + 10 * kSigma - 1, 400), 10);
  EXPECT_EQ(RejoinStep(kRejoinStartNs, kSigma, kRejoinStartNs + 10 * kSigma, 400), 11);
  EXPECT_EQ(RejoinStep(kRejoinStartNs, kSigma, kRejoinStartNs + 1000 * kSigma, 400), 400);  // over
  EXPECT_EQ(RejoinListenNs(kSigma, 100'000'000), 200'000'000);
}

TEST(RejoinTest, TheStateIsTheNeighboursMeanFormationErrorAroundOurSlot) {
  const core::SwarmSpec spec = Realtime();
  const core::ReferenceModel ref(spec);
  const core::AgentState fallback{{9, 9, 9}, {0, 0, 0}};
  EXPECT_EQ(EstimateRejoinState(ref, 2, 100, {}, fallback).pos, fallback.pos);

  // Neighbours 1 and 3 (0-based) off their slots by +0.1 and +0.3 m in x, -0.2 m/s in vy.
  std::vector<core::NeighbourSample> n;
  for (const auto& [j, dx] : {std::pair{1, 0.1}, std::pair{3, 0.3}}) {
    const core::Reference r = ref.At(j, 98);
    core::AgentState s{r.pos, r.vel};
    s.pos[0] += dx;
    s.vel[1] -= 0.2;
    n.push_back({j, 98, s});
  }
  const core::AgentState x = EstimateRejoinState(ref, 2, 100, n, fallback);
  const core::Reference mine = ref.At(2, 100);
  EXPECT_NEAR(x.pos[0], mine.pos[0] + 0.2, 1e-12);
  EXPECT_NEAR(x.pos[1], mine.pos[1], 1e-12);
  EXPECT_NEAR(x.vel[1], mine.vel[1] - 0.2, 1e-12);
}

TEST(RejoinTest, AnAgentCoreRejoinsAtTheStepWithItsNeighboursEstimate) {
  const core::SwarmSpec spec = Realtime();
  const core::ReferenceModel ref(spec);
  AgentCore core(spec, 3);  // neighbours 2 and 4 on the ring
  core.BeginRejoin(200);
  EXPECT_EQ(core.step(), 200);
  const std::int64_t due = kRejoinStartNs + 200 * kSigma;
  for (const int src : {2, 4}) {
    dds::RelayedSample s;
    s.src = src;
    s.dst = 3;
    s.state_id = src;
    s.for_step = 199;
    s.delay_steps = 0;
    s.state_step = 199;
    const core::Reference r = ref.At(src - 1, 199);
    s.state = {r.pos, r.vel};
    s.state.pos[2] += 0.5;
    s.source_time_ns = due - 2 * kSigma;
    core.OfferRelayed(dds::kNetemParticipantName, s);
  }
  EXPECT_EQ(core.counters().verdicts[core::SampleVerdict::kAccepted], 2u);
  EXPECT_EQ(core.FinishRejoin(due), 2);
  const dds::StateReport first = core.Report(nullptr, 1, 0);
  EXPECT_EQ(first.step, 200);
  EXPECT_TRUE(first.flags & dds::kStateInitial);  // no control step produced it: no input
  EXPECT_NEAR(first.state.pos[2], ref.At(2, 200).pos[2] + 0.5, 1e-12);
  // The samples of the estimate are forgotten: control uses only what netem relays from now on.
  const core::AgentStepResult r = core.TickRealtime(due);
  EXPECT_EQ(r.neighbours_used, 0);
  EXPECT_EQ(core.step(), 201);
}

}  // namespace
}  // namespace skein::agent
