// What the ground station records: states only from the agent's own process, within the mission;
// link status only from netem, between known agents.
#include "ground_station/sample_validation.h"

#include <gtest/gtest.h>

#include <limits>

namespace skein::ground {
namespace {

using core::SampleVerdict;

core::SampleLimits Four() {
  core::SampleLimits l;
  l.num_agents = 4;
  return l;
}

dds::StateReport State(int id, std::int64_t step) {
  dds::StateReport s;
  s.agent_id = id;
  s.step = step;
  s.state = {{1, 2, 3}, {0, 0, 0}};
  return s;
}

TEST(CheckRecordedStateTest, IdentityAndSteps) {
  EXPECT_EQ(CheckRecordedState(Four(), 100, "skein_agent_2", State(2, 0)),
            SampleVerdict::kAccepted);
  // Every step of the mission, the final state (step = num_steps) included, however old.
  EXPECT_EQ(CheckRecordedState(Four(), 100, "skein_agent_2", State(2, 100)),
            SampleVerdict::kAccepted);
  EXPECT_EQ(CheckRecordedState(Four(), 100, "skein_agent_2", State(2, 101)),
            SampleVerdict::kFuture);
  EXPECT_EQ(CheckRecordedState(Four(), 100, "skein_agent_2", State(2, -1)), SampleVerdict::kStale);
  EXPECT_EQ(CheckRecordedState(Four(), 100, "skein_agent_3", State(2, 5)), SampleVerdict::kSpoofed);
  EXPECT_EQ(CheckRecordedState(Four(), 100, "skein_inject", State(2, 5)), SampleVerdict::kSpoofed);
  EXPECT_EQ(CheckRecordedState(Four(), 100, "", State(2, 5)), SampleVerdict::kSpoofed);
  EXPECT_EQ(CheckRecordedState(Four(), 100, "skein_agent_5", State(5, 5)),
            SampleVerdict::kUnknownId);
  dds::StateReport nan = State(2, 5);
  nan.state.pos[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(CheckRecordedState(Four(), 100, "skein_agent_2", nan), SampleVerdict::kNonFinite);
}

TEST(CheckRecordedStateTest, HugeStepCountsDoNotOverflow) {
  const std::int64_t steps = std::numeric_limits<std::int64_t>::max() / 2;
  EXPECT_EQ(CheckRecordedState(Four(), steps, "skein_agent_1", State(1, steps)),
            SampleVerdict::kAccepted);
}

TEST(CheckRecordedLinksTest, OnlyNetemAndKnownAgents) {
  dds::LinkStatusReport r;
  r.step = 3;
  r.links = {{1, 2, true, 0, 1}, {2, 3, false, -1, -1}};
  EXPECT_EQ(CheckRecordedLinks(4, 10, "skein_netem", r), SampleVerdict::kAccepted);
  EXPECT_EQ(CheckRecordedLinks(4, 10, "skein_agent_1", r), SampleVerdict::kSpoofed);
  r.step = 11;
  EXPECT_EQ(CheckRecordedLinks(4, 10, "skein_netem", r), SampleVerdict::kFuture);
  r.step = -2;
  EXPECT_EQ(CheckRecordedLinks(4, 10, "skein_netem", r), SampleVerdict::kStale);
  r.step = 3;
  r.links.push_back({4, 9, true, 0, 0});
  EXPECT_EQ(CheckRecordedLinks(4, 10, "skein_netem", r), SampleVerdict::kUnknownId);
}

}  // namespace
}  // namespace skein::ground
