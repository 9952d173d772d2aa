// The realization gate (--relay realization): a neighbour's own state of step s is released at
// its source time + delay_ji(s) sigma when link j-i is alive at s, and never when it is down;
// netem's hold (netem/relay_schedule.cc) is the definition. Statuses that lie are refused whole.
#include "agent/realization_gate.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>

#include "skein/dds/convert.h"
#include "skein/dds/participant.h"
#include "skeinPubSubTypes.h"

namespace skein::agent {
namespace {

constexpr std::int64_t kGateSigmaNs = 20'000'000;  // 50 Hz
constexpr std::int64_t kGateStartNs = 1'000'000'000'000;
constexpr const char* kNetem = dds::kNetemParticipantName;

core::AgentState State(double x) { return {{x, 0, 0}, {0, 0, 0}}; }
std::int64_t Source(std::int64_t s) { return kGateStartNs + s * kGateSigmaNs + 300'000; }

// A ring of 5: agent index 2 (id 3) has neighbours 1 and 3 (ids 2 and 4).
class RealizationGateTest : public ::testing::Test {
 protected:
  RealizationGateTest()
      : topology_(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}}),
        gate_(topology_, 2, 8, 4, kGateSigmaNs) {}
  // Every link up with delay `d` in both directions, except those listed as down.
  static dds::LinkStatusReport Status(std::int64_t step, int d, std::set<int> down = {}) {
    dds::LinkStatusReport r;
    r.step = step;
    const int ends[5][2] = {{1, 2}, {2, 3}, {3, 4}, {4, 5}, {1, 5}};
    for (int e = 0; e < 5; ++e) {
      const bool alive = down.count(e) == 0;
      r.links.push_back({ends[e][0], ends[e][1], alive, alive ? d : -1, alive ? d : -1});
    }
    return r;
  }
  std::vector<ReleasedState> Release(std::int64_t now) {
    std::vector<ReleasedState> out;
    gate_.ReleaseDue(now, &out);
    return out;
  }

  core::Topology topology_;
  RealizationGate gate_;
};

TEST_F(RealizationGateTest, HoldsEachStateForItsLinksDelay) {
  ASSERT_EQ(gate_.OfferStatus(kNetem, Status(10, 2)), StatusVerdict::kAccepted);
  gate_.OfferState(1, 10, Source(10), State(1.5));
  gate_.OfferState(3, 10, Source(10), State(3.5));
  EXPECT_TRUE(Release(Source(10) + 2 * kGateSigmaNs - 1).empty());  // 1 ns early
  const auto out = Release(Source(10) + 2 * kGateSigmaNs);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].j, 1);
  EXPECT_EQ(out[1].j, 3);
  EXPECT_EQ(out[0].step, 10);
  EXPECT_EQ(out[0].delay_steps, 2);
  EXPECT_EQ(out[0].source_time_ns, Source(10));
  EXPECT_EQ(out[1].state.pos[0], 3.5);
  EXPECT_TRUE(Release(Source(12)).empty());  // released once
  EXPECT_EQ(gate_.released(), 2u);
}

TEST_F(RealizationGateTest, ADownLinkDropsTheStateAndOnlyThatOne) {
  // Link 2-3 (edge 1) is down at step 4: agent 2's state of step 4 never reaches agent 3.
  ASSERT_EQ(gate_.OfferStatus(kNetem, Status(4, 0, {1})), StatusVerdict::kAccepted);
  gate_.OfferState(1, 4, Source(4), State(1));
  gate_.OfferState(3, 4, Source(4), State(3));
  const auto out = Release(Source(4));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].j, 3);
  EXPECT_EQ(gate_.link_down_drops(), 1u);
}

TEST_F(RealizationGateTest, EachDirectionHasItsOwnDelay) {
  dds::LinkStatusReport s = Status(7, 0);
  s.links[1].delay_ij = 3;  // 2 -> 3: what agent 3 waits for
  s.links[1].delay_ji = 0;  // 3 -> 2: not ours
  s.links[2].delay_ij = 0;  // 3 -> 4: not ours
  s.links[2].delay_ji = 1;  // 4 -> 3
  ASSERT_EQ(gate_.OfferStatus(kNetem, s), StatusVerdict::kAccepted);
  gate_.OfferState(1, 7, Source(7), State(1));
  gate_.OfferState(3, 7, Source(7), State(3));
  auto out = Release(Source(7) + kGateSigmaNs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].j, 3);
  EXPECT_EQ(out[0].delay_steps, 1);
  out = Release(Source(7) + 3 * kGateSigmaNs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].j, 1);
  EXPECT_EQ(out[0].delay_steps, 3);
}

TEST_F(RealizationGateTest, ALinkListedHighIdFirstReadsItsDelaysThatWay) {
  // As netem lists the scenario's link [4, 3]: delay_ij is the channel 4 -> 3.
  dds::LinkStatusReport s = Status(8, 0);
  s.links[2] = {4, 3, true, 2, 0};
  ASSERT_EQ(gate_.OfferStatus(kNetem, s), StatusVerdict::kAccepted);
  gate_.OfferState(3, 8, Source(8), State(3));
  EXPECT_TRUE(Release(Source(8) + kGateSigmaNs).empty());
  const auto out = Release(Source(8) + 2 * kGateSigmaNs);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].delay_steps, 2);
}

TEST_F(RealizationGateTest, AStateWaitsForItsStepsDraws) {
  gate_.OfferState(1, 5, Source(5), State(1));
  EXPECT_TRUE(Release(Source(9)).empty());  // no draw of step 5 yet
  ASSERT_EQ(gate_.OfferStatus(kNetem, Status(6, 0)), StatusVerdict::kAccepted);
  EXPECT_TRUE(Release(Source(9)).empty());  // another step's draw does not release it
  ASSERT_EQ(gate_.OfferStatus(kNetem, Status(5, 1)), StatusVerdict::kAccepted);
  EXPECT_EQ(Release(Source(9)).size(), 1u);
}

TEST_F(RealizationGateTest, ReleasesInAscendingStepsPerNeighbour) {
  for (std::int64_t s = 20; s < 23; ++s) {
    ASSERT_EQ(gate_.OfferStatus(kNetem, Status(s, 0)), StatusVerdict::kAccepted);
  }
  gate_.OfferState(3, 22, Source(22), State(22));
  gate_.OfferState(3, 20, Source(20), State(20));
  gate_.OfferState(3, 21, Source(21), State(21));
  gate_.OfferState(3, 21, Source(21), State(99));  // a re-publication: ignored
  const auto out = Release(Source(22));
  ASSERT_EQ(out.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(out[k].step, 20 + k);
  EXPECT_EQ(out[1].state.pos[0], 21);
}

TEST_F(RealizationGateTest, LinksOfOthersAndUnknownLinksAreIgnoredAndAMissingLinkIsDown) {
  dds::LinkStatusReport s;
  s.step = 3;
  s.links = {{1, 2, true, 0, 0}, {3, 4, true, 0, 0}, {1, 3, true, 0, 0}};  // 1-3: added at runtime
  ASSERT_EQ(gate_.OfferStatus(kNetem, s), StatusVerdict::kAccepted);
  gate_.OfferState(1, 3, Source(3), State(1));  // link 2-3 not listed: down
  gate_.OfferState(3, 3, Source(3), State(3));
  gate_.OfferState(0, 3, Source(3), State(0));  // not a neighbour in the base graph
  const auto out = Release(Source(3));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].j, 3);
  EXPECT_EQ(gate_.link_down_drops(), 1u);
}

TEST_F(RealizationGateTest, RefusesLyingStatusesWholeAndKeepsTheFirstOpinion) {
  const auto with = [](dds::LinkStatusReport s, int e, dds::LinkReport l) {
    s.links[static_cast<std::size_t>(e)] = l;
    return s;
  };
  const dds::LinkStatusReport good = Status(9, 1);
  EXPECT_EQ(gate_.OfferStatus("skein_agent_4", good), StatusVerdict::kNotNetem);
  EXPECT_EQ(gate_.OfferStatus(kNetem, Status(-1, 1)), StatusVerdict::kBadStep);
  EXPECT_EQ(gate_.OfferStatus(kNetem, with(good, 0, {2, 2, true, 1, 1})), StatusVerdict::kBadLink);
  EXPECT_EQ(gate_.OfferStatus(kNetem, with(good, 0, {2, 0, true, 1, 1})), StatusVerdict::kBadLink);
  EXPECT_EQ(gate_.OfferStatus(kNetem, with(good, 0, {0, 2, true, 1, 1})), StatusVerdict::kBadLink);
  EXPECT_EQ(gate_.OfferStatus(kNetem, with(good, 0, {4, 6, true, 1, 1})), StatusVerdict::kBadLink);
  EXPECT_EQ(gate_.OfferStatus(kNetem, with(good, 0, {2, 3, true, 1, 1})),  // 2-3 twice
            StatusVerdict::kBadLink);
  EXPECT_EQ(gate_.OfferStatus(kNetem, with(good, 1, {2, 3, true, -1, 1})),
            StatusVerdict::kBadDelay);
  EXPECT_EQ(gate_.OfferStatus(kNetem, with(good, 2, {3, 4, true, 1, 5})),  // max is 4
            StatusVerdict::kBadDelay);
  // A bad delay on a link that is not ours is not our business; the status is accepted.
  gate_.OfferState(1, 9, Source(9), State(1));
  EXPECT_TRUE(Release(Source(20)).empty());  // nothing refused above was kept
  ASSERT_EQ(gate_.OfferStatus(kNetem, with(good, 4, {1, 5, true, 99, 99})),
            StatusVerdict::kAccepted);
  EXPECT_EQ(gate_.OfferStatus(kNetem, Status(9, 0, {1})), StatusVerdict::kDuplicate);
  const auto out = Release(Source(9) + kGateSigmaNs);  // the first opinion: up, delay 1
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].delay_steps, 1);
}

// Against netem's own definition over random draws, through the wire conversion the processes
// use (MakeLinkStatus, FromMsg): by any time t, the gate has released exactly the (neighbour,
// step) pairs whose link was alive at the step and whose source time + delay sigma <= t.
TEST(RealizationGateRandomTest, ReleasesWhatNetemsHoldWouldHaveReleased) {
  const int n = 7;
  std::vector<core::Edge> edges;
  for (int i = 0; i < n; ++i) edges.push_back({std::min(i, (i + 1) % n), std::max(i, (i + 1) % n)});
  edges.push_back({0, 3});
  const core::Topology topology(n, edges);
  const int self = 0;  // neighbours 1, 3, 6
  const int tau = 3;
  RealizationGate gate(topology, self, 12, tau, kGateSigmaNs);
  std::mt19937_64 rng(7);
  core::NetworkRealization r;
  r.link_alive.resize(static_cast<std::size_t>(topology.num_edges()));
  r.internal_delay.resize(n);
  r.channel_delay.resize(2 * static_cast<std::size_t>(topology.num_edges()));
  std::set<std::tuple<int, std::int64_t>> expected, got;
  std::vector<std::tuple<std::int64_t, int, std::int64_t>> due;  // (due time, j, step)
  msg::LinkStatus wire;
  for (std::int64_t s = 0; s < 300; ++s) {
    r.step = s;
    for (auto& a : r.link_alive) a = rng() % 10 < 8;
    for (auto& d : r.channel_delay) d = static_cast<int>(rng() % (tau + 1));
    dds::MakeLinkStatus(topology, r, &wire);
    const std::int64_t source =
        kGateStartNs + s * kGateSigmaNs + static_cast<std::int64_t>(rng() % 5'000'000);
    // Sometimes the draw comes after the states, sometimes before.
    const bool draw_first = rng() % 2 == 0;
    if (draw_first) {
      ASSERT_EQ(gate.OfferStatus(kNetem, dds::FromMsg(wire)), StatusVerdict::kAccepted);
    }
    for (int k = 0; k < topology.degree(self); ++k) {
      const int j = topology.neighbours_begin(self)[k];
      const int e = topology.neighbour_edges_begin(self)[k];
      gate.OfferState(j, s, source, State(static_cast<double>(s)));
      if (r.link_alive[static_cast<std::size_t>(e)]) {
        due.emplace_back(
            source + r.channel_delay[core::Topology::ChannelId(e, j, self)] * kGateSigmaNs, j, s);
      }
    }
    if (!draw_first) {
      ASSERT_EQ(gate.OfferStatus(kNetem, dds::FromMsg(wire)), StatusVerdict::kAccepted);
    }
    const std::int64_t now =
        kGateStartNs + s * kGateSigmaNs + static_cast<std::int64_t>(rng() % kGateSigmaNs);
    std::vector<ReleasedState> out;
    gate.ReleaseDue(now, &out);
    for (const ReleasedState& x : out) {
      EXPECT_TRUE(got.emplace(x.j, x.step).second) << "released twice";
      EXPECT_EQ(x.state.pos[0], static_cast<double>(x.step));
    }
    for (const auto& [t, j, step] : due) {
      if (t <= now) expected.emplace(j, step);
    }
    ASSERT_EQ(got, expected) << "at step " << s;
  }
  EXPECT_GT(gate.link_down_drops(), 100u);
  EXPECT_GT(got.size(), 500u);
}

}  // namespace
}  // namespace skein::agent
