// The recording of a run over real in-process participants: two agents, netem and a forger
// publish; the receive loop records what it must, refuses the forgery, and ends when the mission
// is over.
#include "ground_station/recording_session.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <future>
#include <map>
#include <thread>

#include "../dds/unit/dds_test_support.h"
#include "skein/cli/clock.h"
#include "skein/dds/convert.h"
#include "skein/dds/lockstep_watch.h"
#include "skein/dds/topics.h"

namespace skein::ground {
namespace {

namespace sdds = skein::dds;
using StateWriter = sdds::Writer<msg::AgentStatePubSubType, msg::AgentState>;
using LinkWriter = sdds::Writer<msg::LinkStatusPubSubType, msg::LinkStatus>;
using ClockWriter = sdds::Writer<msg::ClockTickPubSubType, msg::ClockTick>;

core::SwarmSpec TwoAgents() {
  core::SwarmSpec s;
  s.num_agents = 2;
  s.edges = {{0, 1}};
  s.steps = 3;
  return s;
}

msg::AgentState State(int id, std::int64_t step, double x, bool last) {
  sdds::StateReport r;
  r.agent_id = id;
  r.step = step;
  r.state = {{x, 0, 0}, {0, 0, 0}};
  r.flags = sdds::kStateRunning | (last ? sdds::kStateFinished : 0u);
  return sdds::ToMsg(r);
}

// The one link of TwoAgents() at `step`, as netem reports it.
msg::LinkStatus OneLink(const core::Topology& topo, int step, bool alive, int delay_12) {
  core::NetworkRealization r;
  r.step = step;
  r.link_alive = {static_cast<std::uint8_t>(alive ? 1 : 0)};
  r.channel_delay = {delay_12, 0};
  msg::LinkStatus m;
  sdds::MakeLinkStatus(topo, r, &m);
  return m;
}

// The ground station's participant and its recorder readers of a TwoAgents() run.
struct GroundSide {
  GroundSide(const config::DdsSettings& s, const sdds::QosTiming& timing)
      : participant(s, sdds::kGroundParticipantName),
        states(participant, sdds::AllAgentIds(2),
               sdds::MakeRecorderQos(s, sdds::TopicKind::kState, timing)),
        links(participant, sdds::kLinkStatusTopic,
              sdds::MakeRecorderQos(s, sdds::TopicKind::kLinkStatus, timing)) {}
  sdds::Participant participant;
  StateReader states;
  LinkReader links;
};

TEST(RecordingSessionTest, RecordsTheSwarmAndRefusesAForgery) {
  const config::DdsSettings s = sdds::testing::TestSettings(131);
  const core::SwarmSpec spec = TwoAgents();
  const sdds::QosTiming timing = sdds::MakeQosTiming(spec, false);
  const std::string db = ::testing::TempDir() + "/recording_session_test.sqlite";
  std::filesystem::remove(db);

  GroundSide g(s, timing);
  StateReader& states = g.states;
  LinkReader& links = g.links;
  sdds::Participant a1(s, sdds::AgentParticipantName(1)), a2(s, sdds::AgentParticipantName(2));
  sdds::Participant netem(s, sdds::kNetemParticipantName), forger(s, "skein_inject");
  const auto state_qos = sdds::MakeWriterQos(s, sdds::TopicKind::kState, timing);
  StateWriter out1(a1, sdds::StateTopic(1), state_qos), out2(a2, sdds::StateTopic(2), state_qos);
  // Without security anyone may write on agent 1's topic: the recorder checks the writer's
  // identity.
  StateWriter forged(forger, sdds::StateTopic(1), state_qos);
  LinkWriter link_out(netem, sdds::kLinkStatusTopic,
                      sdds::MakeWriterQos(s, sdds::TopicKind::kLinkStatus, timing));
  // Both sides of every match: a sample written before its writer has matched the reader is lost.
  ASSERT_TRUE(sdds::testing::WaitUntil([&] {
    return states.matched() >= 3 && links.matched() >= 1 && out1.matched() >= 1 &&
           out2.matched() >= 1 && forged.matched() >= 1 && link_out.matched() >= 1;
  }));

  Recorder rec(db, Recorder::OpenMode::kCreate);
  LiveView live(spec, 2.0, cli::NowMonotonicS());
  RecordingSession session(spec, &rec, &live);
  const core::Topology topo(spec.num_agents, spec.edges);
  for (int t = 0; t <= spec.steps; ++t) {
    ASSERT_TRUE(out1.Write(State(1, t, 10.0 + t, t == spec.steps)));
    ASSERT_TRUE(out2.Write(State(2, t, 20.0 + t, t == spec.steps)));
    ASSERT_TRUE(forged.Write(State(1, t, 999.0, false)));
    if (t < spec.steps) {
      ASSERT_TRUE(link_out.Write(OneLink(topo, t, t % 2 == 1, 1)));
    }
  }
  EXPECT_EQ(Receive(20.0, &session, &live, &rec, &states, &links), End::kFinished);
  rec.Commit();

  std::map<std::pair<std::int64_t, int>, double> x;
  rec.ForEachState([&](const StoredState& st) {
    if (st.state) x[{st.step, st.agent_id}] = st.state->pos[0];
  });
  ASSERT_EQ(x.size(), 8u);  // steps 0..3 of both agents
  for (std::int64_t t = 0; t <= spec.steps; ++t) {
    EXPECT_EQ((x[{t, 1}]), 10.0 + static_cast<double>(t));  // never the forger's 999
    EXPECT_EQ((x[{t, 2}]), 20.0 + static_cast<double>(t));
  }
  int link_rows = 0, alive = 0;
  rec.ForEachLink([&](const StoredLink& l) {
    ++link_rows;
    alive += l.alive ? 1 : 0;
    if (l.alive) {
      EXPECT_EQ(l.delay_ij, 1);
    }
  });
  EXPECT_EQ(link_rows, 3);
  EXPECT_EQ(alive, 1);  // step 1 only
  EXPECT_EQ(live.counters()[core::SampleVerdict::kSpoofed], 4u);
  EXPECT_EQ(live.counters()[core::SampleVerdict::kAccepted], 8u + 3u);
  EXPECT_EQ(live.drops(), 0u);
  EXPECT_TRUE(live.all_finished());
}

// Lockstep: netem's "finished" tick may overtake an agent's final state (another writer, another
// path). The ground station used to end as soon as every step was closed and the tick was in, and
// reported the agent unfinished; it now waits (kDrainGraceS) for the final states too.
TEST(RecordingSessionTest, NetemsFinishedTickDoesNotCutOffAFinalStateStillOnItsWay) {
  const config::DdsSettings s = sdds::testing::TestSettings(132);
  const core::SwarmSpec spec = TwoAgents();
  const sdds::QosTiming timing = sdds::MakeQosTiming(spec, false);
  const std::string db = ::testing::TempDir() + "/recording_session_finish_test.sqlite";
  std::filesystem::remove(db);

  GroundSide g(s, timing);
  StateReader& states = g.states;
  LinkReader& links = g.links;
  ClockReader clock(g.participant, sdds::kClockTopic,
                    sdds::MakeReaderQos(s, sdds::TopicKind::kClock, timing));
  sdds::Participant a1(s, sdds::AgentParticipantName(1)), a2(s, sdds::AgentParticipantName(2));
  sdds::Participant netem(s, sdds::kNetemParticipantName);
  const auto state_qos = sdds::MakeWriterQos(s, sdds::TopicKind::kState, timing);
  StateWriter out1(a1, sdds::StateTopic(1), state_qos), out2(a2, sdds::StateTopic(2), state_qos);
  LinkWriter link_out(netem, sdds::kLinkStatusTopic,
                      sdds::MakeWriterQos(s, sdds::TopicKind::kLinkStatus, timing));
  ClockWriter clock_out(netem, sdds::kClockTopic,
                        sdds::MakeWriterQos(s, sdds::TopicKind::kClock, timing));
  ASSERT_TRUE(sdds::testing::WaitUntil([&] {
    return states.matched() >= 2 && links.matched() >= 1 && clock.matched() >= 1 &&
           out1.matched() >= 1 && out2.matched() >= 1 && link_out.matched() >= 1 &&
           clock_out.matched() >= 1;
  }));

  Recorder rec(db, Recorder::OpenMode::kCreate);
  LiveView live(spec, 2.0, cli::NowMonotonicS());
  RecordingSession session(spec, &rec, &live);
  const core::Topology topo(spec.num_agents, spec.edges);
  for (int t = 0; t <= spec.steps; ++t) {
    ASSERT_TRUE(out1.Write(State(1, t, 10.0 + t, t == spec.steps)));
    if (t < spec.steps) {
      ASSERT_TRUE(out2.Write(State(2, t, 20.0 + t, false)));
      ASSERT_TRUE(link_out.Write(OneLink(topo, t, true, 0)));
    }
  }
  sdds::ClockTickReport finished;
  finished.step = spec.steps;
  finished.finished = true;
  ASSERT_TRUE(clock_out.Write(sdds::ToMsg(finished)));

  sdds::LockstepWatch watch(cli::SecondsToNs(30.0), cli::NowMonotonicNs());
  auto receiving = std::async(std::launch::async, [&] {
    return Receive(20.0, &session, &live, &rec, &states, &links, {&clock, &watch});
  });
  // Agent 2's final state, well after the tick and every step's states and links.
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ASSERT_TRUE(out2.Write(State(2, spec.steps, 20.0 + static_cast<double>(spec.steps), true)));
  EXPECT_EQ(receiving.get(), End::kFinished);
  EXPECT_TRUE(watch.finished());
  EXPECT_TRUE(live.unfinished_agents().empty()) << "agent 2's final state was cut off";
  EXPECT_TRUE(live.all_finished());
}

}  // namespace
}  // namespace skein::ground
