// The recorder keeps only the states of the mission it records, from the agent's own process:
// forgeries under another name and states of another mission revision are counted, never stored.
#include <gtest/gtest.h>

#include <filesystem>

#include "ground_station/live_view.h"
#include "ground_station/recorder.h"
#include "ground_station/recording_session.h"

namespace skein::ground {
namespace {

core::SwarmSpec TwoAgentMission() {
  core::SwarmSpec s;
  s.num_agents = 2;
  s.edges = {{0, 1}};
  s.steps = 10;
  return s;
}

dds::StateReport Report(int id, std::int64_t step, double x, std::uint32_t revision) {
  dds::StateReport r;
  r.agent_id = id;
  r.step = step;
  r.state.pos = {x, 0, 0};
  r.revision = revision;
  return r;
}

TEST(ForgedStateTest, OnlyTheAgentsOwnStatesOfThisMissionAreRecorded) {
  const std::string db = ::testing::TempDir() + "/forged_state_test.sqlite";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
  const core::SwarmSpec spec = TwoAgentMission();
  Recorder rec(db, Recorder::OpenMode::kCreate);
  LiveView live(spec, 2.0, 0.0);
  RecordingSession session(spec, &rec, &live);
  session.set_mission_revision(7);
  session.OnState("skein_agent_1", Report(1, 3, 1.0, 7), 1, 0.0);    // honest
  session.OnState("skein_agent_2", Report(1, 3, 666.0, 7), 1, 0.0);  // agent 2 posing as 1
  session.OnState("skein_netem", Report(1, 4, 666.0, 7), 1, 0.0);    // netem posing as 1
  session.OnState("skein_agent_1", Report(1, 5, 666.0, 6), 1, 0.0);  // an earlier mission's
  rec.Commit();
  int rows = 0;
  rec.ForEachState([&](const StoredState& s) {
    if (!s.state) return;  // row 2 holds the honest state's input u(2) only
    ++rows;
    EXPECT_EQ(s.step, 3);
    EXPECT_EQ(s.state->pos[0], 1.0);
  });
  EXPECT_EQ(rows, 1) << "no forged or foreign state was recorded";
  EXPECT_EQ(live.counters()[core::SampleVerdict::kSpoofed], 2u);
  EXPECT_EQ(live.counters()[core::SampleVerdict::kStale], 1u);
  int rejected_events = 0;
  rec.ForEachEvent([&](const StoredEvent& e) { rejected_events += e.kind == "rejected"; });
  EXPECT_EQ(rejected_events, 3);
}

}  // namespace
}  // namespace skein::ground
