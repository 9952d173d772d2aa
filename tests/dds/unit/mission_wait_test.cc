// How agents and netem take their mission: AcceptMission's rules, and WaitForMission over real
// in-process participants, where a forged mission comes first.
#include "skein/dds/mission_wait.h"

#include <gtest/gtest.h>

#include "dds_test_support.h"
#include "skein/cli/stop.h"
#include "skein/dds/convert.h"
#include "skein/dds/topics.h"

namespace skein::dds {
namespace {

using testing::TestSettings;
using MissionWriter = Writer<msg::MissionPubSubType, msg::Mission>;

core::SwarmSpec TwoAgents(std::int64_t steps) {
  core::SwarmSpec s;
  s.num_agents = 2;
  s.edges = {{0, 1}};
  s.steps = steps;
  return s;
}

TEST(AcceptMissionTest, OnlyFromTheGroundStationAndOnlyIfItFits) {
  core::SwarmSpec spec = TwoAgents(10);
  core::SwarmSpec mission_spec = TwoAgents(500);
  mission_spec.formation.kind = core::FormationSpec::Kind::kLine;
  const msg::Mission m = MakeMission(mission_spec, 3, 0);

  MissionVerdict v = AcceptMission("skein_agent_1", m, &spec);
  EXPECT_FALSE(v.info);
  EXPECT_NE(v.refusal.find("skein_agent_1"), std::string::npos);
  EXPECT_EQ(spec.steps, 10);

  core::SwarmSpec three = TwoAgents(10);
  three.num_agents = 3;
  v = AcceptMission(kGroundParticipantName, m, &three);
  EXPECT_FALSE(v.info);
  EXPECT_EQ(three.steps, 10);  // unchanged

  v = AcceptMission(kGroundParticipantName, m, &spec);
  ASSERT_TRUE(v.info);
  EXPECT_EQ(v.info->revision, 3u);
  EXPECT_EQ(v.info->num_steps, 500);
  EXPECT_EQ(spec.steps, 500);
  EXPECT_EQ(spec.formation.kind, core::FormationSpec::Kind::kLine);
}

TEST(WaitForMissionTest, TakesTheGroundStationsMissionAndIgnoresAForgedOne) {
  const config::DdsSettings s = TestSettings(126);
  const QosTiming timing{};
  Participant agent(s, AgentParticipantName(1));
  MissionReader in(agent, kMissionTopic, MakeReaderQos(s, TopicKind::kMission, timing));
  Participant forger(s, "skein_agent_2");
  MissionWriter forged(forger, kMissionTopic, MakeWriterQos(s, TopicKind::kMission, timing));
  ASSERT_TRUE(forged.Write(MakeMission(TwoAgents(99), 1, 0)));
  Participant ground(s, kGroundParticipantName);
  MissionWriter real(ground, kMissionTopic, MakeWriterQos(s, TopicKind::kMission, timing));
  ASSERT_TRUE(real.Write(MakeMission(TwoAgents(42), 2, 0)));  // durable: no need to match first
  core::SwarmSpec spec = TwoAgents(10);
  const std::optional<MissionInfo> info = WaitForMission(in, &spec, 10.0);
  ASSERT_TRUE(info);
  EXPECT_EQ(info->revision, 2u);
  EXPECT_EQ(spec.steps, 42);
}

TEST(WaitForMissionTest, GivesUpAfterTheTimeout) {
  const config::DdsSettings s = TestSettings(127);
  Participant agent(s, AgentParticipantName(1));
  MissionReader in(agent, kMissionTopic, MakeReaderQos(s, TopicKind::kMission, {}));
  core::SwarmSpec spec = TwoAgents(10);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(WaitForMission(in, &spec, 0.3));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  EXPECT_EQ(spec.steps, 10);
}

}  // namespace
}  // namespace skein::dds
