// netem's realtime relay: due times, for-steps and drops of ScheduleDeliveries on a hand-made
// draw; the queue's order; the source-time ring.
#include "netem/relay_schedule.h"

#include <gtest/gtest.h>

#include <random>

#include "skein/core/random.h"

namespace skein::netem {
namespace {

constexpr std::int64_t kSource = 7'000'000'000;

class ScheduleTest : public ::testing::Test {
 protected:
  // The ring 1-2-3-4-1 (0-based edges 0-1, 1-2, 2-3, 3-0); agent 0's neighbours are 1 (edge 0)
  // and 3 (edge 3).
  ScheduleTest() : topology_(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}) {
    r_.step = 10;
    r_.link_alive = {1, 1, 1, 1};
    r_.internal_delay = {0, 0, 0, 0};
    r_.channel_delay.assign(8, 0);
    r_.channel_delay[core::Topology::ChannelId(0, 0, 1)] = 2;  // 0 -> 1: 2 steps
    r_.channel_delay[core::Topology::ChannelId(3, 0, 3)] = 0;  // 0 -> 3: none
  }
  std::vector<ScheduledSample> Drain() {
    std::vector<ScheduledSample> out;
    ScheduledSample s;
    while (queue_.PopDue(INT64_MAX, &s)) out.push_back(s);
    return out;
  }
  core::Topology topology_;
  core::NetworkRealization r_;
  ScheduleParams params_{0.2, 0.4, false, 99, 2};
  RelayQueue queue_;
  const core::AgentState state_{{1, 2, 3}, {4, 5, 6}};
};

TEST_F(ScheduleTest, DueAtSourceTimePlusTheChannelDelay) {
  EXPECT_EQ(ScheduleDeliveries(topology_, r_, 0, 10, state_, kSource, params_, &queue_), 0);
  const auto out = Drain();
  ASSERT_EQ(out.size(), 2u);
  // Earliest first: to agent 3 with no delay, then to agent 1 two steps (0.4 s) later.
  EXPECT_EQ(out[0].delivery.dst, 3);
  EXPECT_EQ(out[0].due_rt_ns, kSource);
  EXPECT_EQ(out[0].for_step, 10);
  EXPECT_EQ(out[1].delivery.dst, 1);
  EXPECT_EQ(out[1].due_rt_ns, kSource + 400'000'000);
  EXPECT_EQ(out[1].for_step, 12);
  EXPECT_DOUBLE_EQ(out[1].delay_s, 0.4);
  EXPECT_EQ(out[1].delivery.src, 0);
  EXPECT_EQ(out[1].delivery.sample_step, 10);
  EXPECT_EQ(out[1].delivery.state.vel[2], 6);
  EXPECT_EQ(out[1].source_time_ns, kSource);
}

TEST_F(ScheduleTest, DeadLinksAndDelaysBeyondTmAreNotScheduled) {
  r_.link_alive[3] = 0;        // 0 - 3 down
  params_.drop_above_s = 0.3;  // the 0.4 s hold to agent 1 is beyond it
  EXPECT_EQ(ScheduleDeliveries(topology_, r_, 0, 10, state_, kSource, params_, &queue_), 1);
  EXPECT_TRUE(queue_.empty());
}

TEST_F(ScheduleTest, ContinuousDelaysComeFromTheChannelDelayStream) {
  params_.continuous_delay = true;
  ScheduleDeliveries(topology_, r_, 0, 10, state_, kSource, params_, &queue_);
  for (const ScheduledSample& s : Drain()) {
    const double u =
        core::ToUnit(core::Draw(core::MakeStepKey(99, 10), core::DrawStream::kChannelDelay,
                                core::ChannelEntity(0, s.delivery.dst)));
    EXPECT_DOUBLE_EQ(s.delay_s, u * 2 * 0.2);
    EXPECT_EQ(s.due_rt_ns, kSource + std::llround(s.delay_s * 1e9));
  }
}

TEST(DropBoundTest, ADelayOfExactlyTmIsKept) {
  EXPECT_FALSE(BeyondDropBound(2 * 0.2, 0.4));  // 0.4 and 2 * 0.2 differ by rounding only
  EXPECT_FALSE(BeyondDropBound(0.4 + 5e-10, 0.4));
  EXPECT_TRUE(BeyondDropBound(0.4 + 2e-9, 0.4));
  EXPECT_TRUE(BeyondDropBound(3 * 0.1, 0.2));
}

TEST(RelayQueueTest, PopsInDueOrderAndOnlyWhenDue) {
  RelayQueue q(8);
  std::mt19937 rng(3);
  std::vector<std::int64_t> dues;
  for (int k = 0; k < 200; ++k) {
    ScheduledSample s;
    s.due_rt_ns = std::uniform_int_distribution<std::int64_t>(0, 1000)(rng);
    dues.push_back(s.due_rt_ns);
    q.Push(s);
  }
  std::sort(dues.begin(), dues.end());
  ScheduledSample s;
  std::size_t n = 0;
  while (q.PopDue(500, &s)) {
    EXPECT_EQ(s.due_rt_ns, dues[n]);
    ++n;
  }
  EXPECT_EQ(
      n, static_cast<std::size_t>(std::upper_bound(dues.begin(), dues.end(), 500) - dues.begin()));
  EXPECT_GT(q.next_due_ns(), 500);
  EXPECT_EQ(q.size(), dues.size() - n);
}

TEST(SourceTimesTest, KeepsTheLastStepsPerAgent) {
  SourceTimes t(3, 4);  // 4 steps of history (+2)
  for (std::int64_t s = 0; s < 20; ++s) t.Put(1, s, 100 + s);
  EXPECT_EQ(t.Get(1, 19), 119);
  EXPECT_EQ(t.Get(1, 14), 114);
  EXPECT_EQ(t.Get(1, 13), 0);  // overwritten
  EXPECT_EQ(t.Get(0, 19), 0);  // another agent
  EXPECT_EQ(t.Get(1, -1), 0);
}

}  // namespace
}  // namespace skein::netem
