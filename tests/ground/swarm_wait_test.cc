// The wait for the swarm: what is expected, when it is ready, and a real in-process swarm of
// participants (two agents and netem) matching the ground station's endpoints.
#include "ground_station/swarm_wait.h"

#include <gtest/gtest.h>

#include <chrono>

#include "../dds/unit/dds_test_support.h"
#include "ground_station/recording_session.h"
#include "skein/dds/mission_wait.h"
#include "skein/dds/topics.h"

namespace skein::ground {
namespace {

TEST(SwarmWaitTest, ExpectedMatches) {
  const MatchCounts with_netem = ExpectedMatches(5, 4);
  EXPECT_EQ(with_netem.mission_readers, 5);
  EXPECT_EQ(with_netem.state_writers, 4);
  EXPECT_EQ(with_netem.link_writers, 1);
  EXPECT_EQ(ExpectedMatches(4, 4).link_writers, 0);  // --no-netem: no link status to wait for
  EXPECT_TRUE(SwarmReady({5, 4, 1}, with_netem));
  EXPECT_FALSE(SwarmReady({5, 4, 0}, with_netem));
  EXPECT_FALSE(SwarmReady({4, 4, 1}, with_netem));
  EXPECT_FALSE(SwarmReady({5, 3, 1}, with_netem));
  EXPECT_EQ(DescribeMatches({3, 4, 0}, with_netem),
            "mission readers 3/5, state writers 4/4, link-status writers 0/1");
}

TEST(SwarmWaitTest, ReturnsWhenReadyOrAfterTheTimeout) {
  int calls = 0;
  EXPECT_TRUE(WaitForSwarm(
      {2, 2, 0},
      [&] {
        return MatchCounts{++calls, 2, 0};
      },
      10.0));
  EXPECT_EQ(calls, 2);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(WaitForSwarm(
      {2, 2, 0},
      [] {
        return MatchCounts{1, 2, 0};
      },
      0.2));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(190));
}

TEST(SwarmWaitTest, ARealSwarmMatches) {
  namespace sdds = skein::dds;
  const config::DdsSettings s = sdds::testing::TestSettings(130);
  const sdds::QosTiming timing{0.2, 0.4, false, 2, 2};
  using MissionWriter = sdds::Writer<msg::MissionPubSubType, msg::Mission>;
  using StateWriter = sdds::Writer<msg::AgentStatePubSubType, msg::AgentState>;
  using LinkWriter = sdds::Writer<msg::LinkStatusPubSubType, msg::LinkStatus>;
  sdds::Participant ground(s, sdds::kGroundParticipantName);
  MissionWriter mission(ground, sdds::kMissionTopic,
                        sdds::MakeWriterQos(s, sdds::TopicKind::kMission, timing));
  StateReader states(ground, sdds::AllAgentIds(2),
                     sdds::MakeRecorderQos(s, sdds::TopicKind::kState, timing));
  LinkReader links(ground, sdds::kLinkStatusTopic,
                   sdds::MakeRecorderQos(s, sdds::TopicKind::kLinkStatus, timing));
  const auto have = [&] {
    return MatchCounts{mission.matched(), states.matched(), links.matched()};
  };
  const MatchCounts want = ExpectedMatches(3, 2);
  EXPECT_FALSE(WaitForSwarm(want, have, 0.3));  // nobody there yet

  std::vector<std::unique_ptr<sdds::Participant>> peers;
  std::vector<std::unique_ptr<sdds::MissionReader>> mission_in;
  std::vector<std::unique_ptr<StateWriter>> states_out;
  for (int id = 1; id <= 2; ++id) {
    peers.push_back(std::make_unique<sdds::Participant>(s, sdds::AgentParticipantName(id)));
    mission_in.push_back(std::make_unique<sdds::MissionReader>(
        *peers.back(), sdds::kMissionTopic,
        sdds::MakeReaderQos(s, sdds::TopicKind::kMission, timing)));
    states_out.push_back(
        std::make_unique<StateWriter>(*peers.back(), sdds::StateTopic(id),
                                      sdds::MakeWriterQos(s, sdds::TopicKind::kState, timing)));
  }
  EXPECT_FALSE(WaitForSwarm(want, have, 0.5));  // netem missing
  sdds::Participant netem(s, sdds::kNetemParticipantName);
  sdds::MissionReader netem_mission(netem, sdds::kMissionTopic,
                                    sdds::MakeReaderQos(s, sdds::TopicKind::kMission, timing));
  LinkWriter netem_links(netem, sdds::kLinkStatusTopic,
                         sdds::MakeWriterQos(s, sdds::TopicKind::kLinkStatus, timing));
  EXPECT_TRUE(WaitForSwarm(want, have, 20.0));
}

}  // namespace
}  // namespace skein::ground
