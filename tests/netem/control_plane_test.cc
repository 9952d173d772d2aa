// netem's control plane and faults, the pure parts: who may change netem, admission of wire
// requests, the scenario's sample limits, the newest step allowed before the start, realtime
// liveness and a dead agent's links.
#include "netem/control_plane.h"

#include <gtest/gtest.h>

#include "skein/config/load.h"
#include "skein/core/sample_check.h"
#include "skein/dds/convert.h"

namespace skein::netem {
namespace {

msg::NetemChange Request(std::uint32_t revision, double p) {
  dds::NetemChangeReport r;
  r.revision = revision;
  r.change.p = p;
  return dds::ToMsg(r);
}

TEST(ChangeAdmissionTest, OnlyTheGroundStationAndTheControlToolMayChangeNetem) {
  ChangeAdmission admit(4);
  EXPECT_TRUE(admit.Admit("skein_netem_ctl", Request(1, 0.5)).change);
  EXPECT_TRUE(admit.Admit("skein_ground", Request(2, 0.5)).change);
  for (const char* writer : {"skein_agent_1", "skein_netem", "", "mallory"}) {
    const Admission a = admit.Admit(writer, Request(3, 0.0));
    EXPECT_FALSE(a.change) << writer;
    EXPECT_EQ(a.rejection, ChangeRejection::kUnauthorised) << writer;
  }
}

TEST(ChangeAdmissionTest, MalformedInvalidAndDuplicateRequests) {
  ChangeAdmission admit(4);
  msg::NetemChange odd = Request(1, 0.5);
  odd.links({1, 2, 3});
  EXPECT_EQ(admit.Admit("skein_netem_ctl", odd).rejection, ChangeRejection::kMalformed);
  const Admission p2 = admit.Admit("skein_netem_ctl", Request(2, 2.0));
  EXPECT_FALSE(p2.change);
  EXPECT_EQ(p2.rejection, ChangeRejection::kInvalid);
  EXPECT_NE(p2.reason.find("p: 2 is not a probability"), std::string::npos) << p2.reason;
  msg::NetemChange far = Request(3, 0.5);
  far.links({1, 999});
  EXPECT_EQ(admit.Admit("skein_netem_ctl", far).rejection, ChangeRejection::kInvalid);
  ASSERT_TRUE(admit.Admit("skein_netem_ctl", Request(4, 0.5)).change);
  EXPECT_EQ(admit.Admit("skein_netem_ctl", Request(4, 0.5)).rejection, ChangeRejection::kDuplicate);
  EXPECT_TRUE(admit.Admit("skein_ground", Request(4, 0.5)).change);  // another writer's revision
}

// netem checked states against fixed bounds, not the scenario's: with position_range 2e6 (now
// refused by the loader) every state was out of range. It now uses core::SampleLimitsFor (its
// tests: tests/config/limits_test.cc); a state at the loader's widest extent, at the speed its
// gains give, is accepted.
TEST(StateLimitsTest, TheScenariosOwnStatesAreInRange) {
  core::SwarmSpec spec =
      config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/paper_switching_tau2.yaml");
  const core::SampleLimits limits = core::SampleLimitsFor(spec);
  core::AgentState far{};
  far.pos = {core::kMaxCoordinateM, -core::kMaxCoordinateM, 9 * core::kMaxCoordinateM};
  far.vel = {2 * core::kMaxCoordinateM / spec.sigma_s, 0, 0};
  EXPECT_EQ(core::CheckSample(limits, 1, 1, 5, 5, far), core::SampleVerdict::kAccepted);
  core::SampleLimits fixed;  // the fixed bounds netem used before
  fixed.num_agents = 4;
  EXPECT_EQ(core::CheckSample(fixed, 1, 1, 5, 5, far), core::SampleVerdict::kOutOfRange);
  far.pos[0] = 1e300;
  EXPECT_EQ(core::CheckSample(limits, 1, 1, 5, 5, far), core::SampleVerdict::kOutOfRange);
}

// The four step-0 states, published before the realtime mission starts, were "future".
TEST(NewestAllowedStepTest, StepZeroIsNeverInTheFuture) {
  const std::int64_t period = 50'000'000, start = 1'000'000'000'000;
  for (const std::int64_t before :
       {std::int64_t{0}, std::int64_t{1}, period, 3 * period, 100 * period}) {
    EXPECT_GE(NewestAllowedStep(start - before, start, period), 0) << before;
  }
  EXPECT_EQ(NewestAllowedStep(start + 10 * period + 1, start, period), 12);
}

TEST(LivenessTest, DeadAfterSilenceAndBackOnTheNextState) {
  Liveness l(3, 100, 0);
  std::vector<int> died;
  l.Update(100, &died);
  EXPECT_TRUE(died.empty());
  EXPECT_FALSE(l.Heard(0, 150));
  EXPECT_FALSE(l.Heard(1, 150));
  l.Update(201, &died);
  EXPECT_EQ(died, std::vector<int>{2});
  EXPECT_FALSE(l.all_live());
  l.Update(202, &died);
  EXPECT_TRUE(died.empty());     // declared once
  EXPECT_TRUE(l.Heard(2, 300));  // restarted: back
  EXPECT_TRUE(l.all_live());
}

TEST(MaskDeadAgentsTest, EveryLinkOfADeadAgentIsDown) {
  const core::Topology ring(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
  core::NetworkRealization r;
  r.link_alive = {1, 1, 1, 1};
  MaskDeadAgents(ring, {1, 1, 0, 1}, &r);
  EXPECT_EQ(r.link_alive, (std::vector<std::uint8_t>{1, 0, 0, 1}));
}

TEST(LockstepAbortTest, TheReasonNamesTheSilentAgents) {
  const std::string why = LockstepAbortReason({3}, 5.0, 500);
  EXPECT_NE(why.find("agent 3"), std::string::npos) << why;
  EXPECT_NE(why.find("step 500"), std::string::npos) << why;
}

}  // namespace
}  // namespace skein::netem
