// The realtime ageing rule and the neighbour table. Timing: step k is due at start + k sigma and
// the state of step s is published at tick s - 1, so at step k that state is (k - s + 1) sigma old
// and its delay is (k - s) sigma: exactly k - s steps.
#include "agent/neighbour_table.h"

#include <gtest/gtest.h>

namespace skein::agent {
namespace {

constexpr std::int64_t kStart = 1'000'000'000'000;
constexpr std::int64_t kSigmaNs = 100'000'000;      // 0.1 s
const AgeingRule kRule{kSigmaNs, 2 * kSigmaNs, 2};  // t_m = 2 sigma, tau_m = 2

std::int64_t Due(std::int64_t k) { return kStart + k * kSigmaNs; }
// When the state of step s is produced (at tick s - 1), plus `late` ns of transport.
std::int64_t Produced(std::int64_t s, std::int64_t late = 0) {
  return kStart + (s - 1) * kSigmaNs + late;
}

TEST(AgeingRuleTest, DelayIsTheStepDifference) {
  for (std::int64_t d = 0; d < 5; ++d) {
    EXPECT_EQ(SampleDelayNs(kRule, Due(10), Produced(10 - d)), d * kSigmaNs);
  }
  EXPECT_FALSE(IsAgedOut(kRule, 10, Due(10), 8, Produced(8)));  // delay t_m: still usable
  EXPECT_TRUE(IsAgedOut(kRule, 10, Due(10), 7, Produced(7)));   // 3 steps
  // Produced in time but stamped late on a slow host: older than t_m in seconds.
  EXPECT_TRUE(IsAgedOut(kRule, 10, Due(10), 8, Produced(8) - 1'000'000));
  // A fresh timestamp does not hide a step count beyond tau_m.
  EXPECT_TRUE(IsAgedOut(kRule, 10, Due(10), 7, Produced(10)));
}

class NeighbourTableTest : public ::testing::Test {
 protected:
  NeighbourTableTest()
      : topology_(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}), table_(topology_, 1, kRule) {}
  static core::AgentState State(double x) { return {{x, 0, 0}, {0, 0, 0}}; }

  core::Topology topology_;
  NeighbourTable table_;  // agent index 1 (id 2): neighbours 0 and 2
  std::uint64_t dropped_ = 0;
};

TEST_F(NeighbourTableTest, KeepsTheNewestPerNeighbourInAscendingOrder) {
  table_.Offer(2, 9, Produced(9), State(29));
  table_.Offer(0, 8, Produced(8), State(18));
  table_.Offer(0, 9, Produced(9), State(19));
  table_.Offer(0, 7, Produced(7), State(17));  // older than held: ignored
  table_.Offer(3, 9, Produced(9), State(39));  // not a neighbour: ignored
  const auto used = table_.Collect(10, Due(10), &dropped_);
  ASSERT_EQ(used.size(), 2u);
  EXPECT_EQ(used[0].j, 0);
  EXPECT_EQ(used[0].sample_step, 9);
  EXPECT_EQ(used[0].state.pos[0], 19);
  EXPECT_EQ(used[1].j, 2);
  EXPECT_EQ(used[1].state.pos[0], 29);
  EXPECT_EQ(dropped_, 0u);
}

TEST_F(NeighbourTableTest, AStateOfTheNextStepWaitsForItsTick) {
  table_.Offer(0, 11, Produced(11), State(1));
  EXPECT_TRUE(table_.Collect(10, Due(10), &dropped_).empty());
  const auto used = table_.Collect(11, Due(11), &dropped_);
  ASSERT_EQ(used.size(), 1u);
  EXPECT_EQ(used[0].sample_step, 11);
}

TEST_F(NeighbourTableTest, AgedSamplesAreDroppedAndTheLinkIsDownUntilAFreshOne) {
  table_.Offer(0, 8, Produced(8), State(8));
  EXPECT_EQ(table_.Collect(10, Due(10), &dropped_).size(), 1u);  // delay 2 = t_m
  EXPECT_TRUE(table_.Collect(11, Due(11), &dropped_).empty());   // delay 3
  EXPECT_EQ(dropped_, 1u);
  EXPECT_TRUE(table_.Collect(12, Due(12), &dropped_).empty());  // dropped once, not again
  EXPECT_EQ(dropped_, 1u);
  table_.Offer(0, 11, Produced(11), State(11));
  EXPECT_EQ(table_.Collect(12, Due(12), &dropped_).size(), 1u);
}

}  // namespace
}  // namespace skein::agent
