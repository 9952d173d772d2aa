#include "ground_station/live_view.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skein/config/load.h"
#include "skein/core/simulator.h"

namespace skein::ground {
namespace {

constexpr double kTimeoutS = 0.5;
constexpr double kStepPeriodS = 0.01;  // fake time between steps

core::SwarmSpec LoadSpec(const std::string& file, std::int64_t steps) {
  core::SwarmSpec spec =
      config::LoadSwarmSpec((std::filesystem::path(SKEIN_CONFIG_DIR) / file).string());
  spec.steps = steps;
  return spec;
}

int CountAlive(const core::NetworkRealization& r) {
  return static_cast<int>(std::count(r.link_alive.begin(), r.link_alive.end(), std::uint8_t{1}));
}

void ExpectSameSummary(const core::SimulationSummary& a, const core::SimulationSummary& b) {
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.num_agents, b.num_agents);
  EXPECT_EQ(a.tail_start_step, b.tail_start_step);
  EXPECT_EQ(a.rms_error_tail_m, b.rms_error_tail_m);
  EXPECT_EQ(a.max_error_tail_m, b.max_error_tail_m);
  EXPECT_EQ(a.max_error_m, b.max_error_m);
  EXPECT_EQ(a.final_rms_error_m, b.final_rms_error_m);
  EXPECT_EQ(a.tail_growth_per_step, b.tail_growth_per_step);
  EXPECT_EQ(a.diverged, b.diverged);
  EXPECT_EQ(a.divergence_step, b.divergence_step);
  EXPECT_EQ(a.links_alive_fraction, b.links_alive_fraction);
}

// Feeds `dut` a simulator run as the ground station would receive it: xi(t) of every agent and
// the link status of t, then (like the final AgentState) xi(steps) flagged finished.
// `reverse_agents` delivers agents in reverse order and each link status one step late.
void FeedRun(const core::SwarmSpec& spec, LiveView* dut, bool reverse_agents, int stop_agent_id = 0,
             std::int64_t stop_after_step = -1) {
  core::Simulator sim(spec);
  double now = 0.0;
  std::optional<std::pair<std::int64_t, int>> late_links;
  const int links_total = sim.topology().num_edges();
  auto feed_states = [&](std::int64_t step, const std::vector<core::AgentState>& xi) {
    for (int k = 0; k < spec.num_agents; ++k) {
      const int i = reverse_agents ? spec.num_agents - 1 - k : k;
      if (i + 1 == stop_agent_id && step > stop_after_step) continue;
      dut->AddState(i + 1, step, xi[i], step == spec.steps, now);
    }
  };
  for (std::int64_t t = 0; t < spec.steps; ++t) {
    feed_states(t, sim.states());
    const core::StepView& v = sim.Step();
    if (reverse_agents) {
      if (late_links) dut->AddLinkStatus(late_links->first, late_links->second, links_total, now);
      late_links = std::make_pair(t, CountAlive(*v.network));
    } else {
      dut->AddLinkStatus(t, CountAlive(*v.network), links_total, now);
    }
    dut->Poll(now);
    now += kStepPeriodS;
  }
  if (late_links) dut->AddLinkStatus(late_links->first, late_links->second, links_total, now);
  feed_states(spec.steps, sim.states());
  dut->Poll(now);
}

class LiveViewSummaryTest : public ::testing::TestWithParam<const char*> {};

TEST_P(LiveViewSummaryTest, SummaryEqualsRunSimulation) {
  // Given the states of an in-process simulator run, fed to the tracker as they would arrive,
  const core::SwarmSpec spec = LoadSpec(GetParam(), 2000);
  LiveView dut(spec, kTimeoutS, 0.0);
  FeedRun(spec, &dut, /*reverse_agents=*/false);

  // then every step closed as soon as it was complete and the summary equals skein-sim's.
  EXPECT_EQ(dut.steps_closed(), spec.steps);
  EXPECT_TRUE(dut.all_finished());
  EXPECT_EQ(dut.drops(), 0u);
  ExpectSameSummary(dut.Finish(), core::RunSimulation(spec));
}

TEST_P(LiveViewSummaryTest, OutOfOrderArrivalGivesTheSameSummary) {
  const core::SwarmSpec spec = LoadSpec(GetParam(), 300);
  LiveView dut(spec, kTimeoutS, 0.0);
  FeedRun(spec, &dut, /*reverse_agents=*/true);
  EXPECT_EQ(dut.drops(), 0u);
  ExpectSameSummary(dut.Finish(), core::RunSimulation(spec));
}

INSTANTIATE_TEST_SUITE_P(Scenarios, LiveViewSummaryTest,
                         ::testing::Values("paper_fixed.yaml", "paper_switching_tau2.yaml",
                                           "paper_switching_tau3.yaml",
                                           "paper_deployment_case2.yaml"));

TEST(LiveViewTest, SilentAgentStopsBeingAwaitedAndCountsAsDrops) {
  // Given agent 2 that goes silent after step 10 of 100,
  const core::SwarmSpec spec = LoadSpec("paper_switching_tau2.yaml", 100);
  LiveView dut(spec, kTimeoutS, 0.0);
  FeedRun(spec, &dut, false, /*stop_agent_id=*/2, /*stop_after_step=*/10);

  // then the steps after it went silent still close (once it has been silent for the timeout)
  // and its missing states count as drops; it is reported as unfinished at its last step.
  const std::int64_t awaited_steps = static_cast<std::int64_t>(kTimeoutS / kStepPeriodS);
  EXPECT_GE(dut.steps_closed(), spec.steps - awaited_steps - 2);
  EXPECT_FALSE(dut.all_finished());
  const auto unfinished = dut.unfinished_agents();
  ASSERT_EQ(unfinished.size(), 1u);
  EXPECT_EQ(unfinished[0].first, 2);
  EXPECT_EQ(unfinished[0].second, 10);
  // The others finished and agent 2 has been silent for longer than the timeout: it is lost and
  // the mission is over.
  const double end_s = static_cast<double>(spec.steps) * kStepPeriodS;
  EXPECT_TRUE(dut.mission_over(end_s));
  const auto lost = dut.lost_agents(end_s);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].first, 2);
  const core::SimulationSummary s = dut.Finish();
  EXPECT_EQ(dut.steps_closed(), spec.steps);
  EXPECT_EQ(dut.drops(), static_cast<std::uint64_t>(spec.steps - 11));
  EXPECT_EQ(s.steps, spec.steps);
}

TEST(LiveViewTest, MissionIsNotOverWhileAnAgentIsActiveOrNeverReported) {
  const core::SwarmSpec spec = LoadSpec("paper_fixed.yaml", 10);
  LiveView dut(spec, kTimeoutS, 0.0);
  const auto xi = core::MakeInitialStates(spec);
  for (int i = 0; i < 3; ++i) dut.AddState(i + 1, spec.steps, xi[i], true, 1.0);
  // Agent 4 never reported: it keeps the mission open however long it stays silent.
  EXPECT_FALSE(dut.mission_over(100.0));
  // Once it reports, it keeps the mission open while it is active...
  dut.AddState(4, 3, xi[3], false, 100.0);
  EXPECT_FALSE(dut.mission_over(100.0 + 0.5 * kTimeoutS));
  // ...and the mission is over once it is lost.
  EXPECT_TRUE(dut.mission_over(100.0 + 1.5 * kTimeoutS));
  // Nobody finished: not over, even if everybody is lost.
  LiveView none(spec, kTimeoutS, 0.0);
  for (int i = 0; i < 4; ++i) none.AddState(i + 1, 2, xi[i], false, 1.0);
  EXPECT_FALSE(none.mission_over(50.0));
  EXPECT_EQ(none.lost_agents(50.0).size(), 4u);
}

TEST(LiveViewTest, NothingClosesBeforeAnyDataEvenAfterTheTimeout) {
  const core::SwarmSpec spec = LoadSpec("paper_fixed.yaml", 10);
  LiveView dut(spec, kTimeoutS, 0.0);
  EXPECT_EQ(dut.Poll(100.0), 0);
  EXPECT_EQ(dut.steps_closed(), 0);
  const auto unfinished = dut.unfinished_agents();
  ASSERT_EQ(unfinished.size(), 4u);
  EXPECT_EQ(unfinished[3].first, 4);
  EXPECT_EQ(unfinished[3].second, -1);
}

TEST(LiveViewTest, IncompleteStepClosesOnceTheMissingAgentIsSilentForTheTimeout) {
  // Given step 0 complete at t = 1 s, and step 1 without agent 4's state,
  const core::SwarmSpec spec = LoadSpec("paper_fixed.yaml", 10);
  LiveView dut(spec, kTimeoutS, 0.0);
  const auto xi = core::MakeInitialStates(spec);
  for (int i = 0; i < 4; ++i) dut.AddState(i + 1, 0, xi[i], false, 1.0);
  dut.AddLinkStatus(0, 4, 4, 1.0);
  for (int i = 0; i < 3; ++i) dut.AddState(i + 1, 1, xi[i], false, 1.0);
  dut.AddLinkStatus(1, 4, 4, 1.0);
  // then step 1 waits for agent 4 while it was heard within the timeout, and closes after it.
  EXPECT_EQ(dut.Poll(1.0 + 0.5 * kTimeoutS), 1);
  EXPECT_EQ(dut.steps_closed(), 1);
  EXPECT_EQ(dut.Poll(1.0 + 1.01 * kTimeoutS), 1);
  EXPECT_EQ(dut.steps_closed(), 2);
  EXPECT_EQ(dut.drops(), 1u);
  // and step 2, of which nothing arrived, stays open.
  EXPECT_EQ(dut.Poll(10.0), 0);
}

TEST(LiveViewTest, StatusLineFormat) {
  const core::SwarmSpec spec = LoadSpec("paper_switching_tau2.yaml", 2000);
  LiveView dut(spec, kTimeoutS, 0.0);
  EXPECT_EQ(dut.StatusLine(), "step 0/2000  rms - m  links -  drops 0  rejected 0");

  const auto xi = core::MakeInitialStates(spec);
  for (int i = 0; i < spec.num_agents; ++i) dut.AddState(i + 1, 0, xi[i], false, 0.0);
  dut.AddLinkStatus(0, 3, 4, 0.0);
  dut.AddVerdict(core::SampleVerdict::kAccepted);
  dut.AddVerdict(core::SampleVerdict::kSpoofed);
  dut.AddVerdict(core::SampleVerdict::kNonFinite);
  EXPECT_EQ(dut.Poll(0.0), 1);
  ASSERT_TRUE(dut.last_rms_error_m().has_value());
  const std::string line = dut.StatusLine();
  EXPECT_TRUE(std::regex_match(
      line, std::regex(R"(step 1/2000  rms [0-9.e+-]+ m  links 3/4  drops 0  rejected 2)")))
      << line;
  char rms[32];
  std::snprintf(rms, sizeof rms, "%.3g", *dut.last_rms_error_m());
  EXPECT_NE(line.find(std::string("rms ") + rms + " m"), std::string::npos) << line;
}

}  // namespace
}  // namespace skein::ground
