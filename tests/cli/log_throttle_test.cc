// LogThrottle: at most `burst` messages per window, the rest counted and reported with the next
// message let through.
#include <gtest/gtest.h>

#include "skein/cli/log.h"

namespace skein::cli {
namespace {

constexpr std::int64_t kWindow = 1000;

TEST(LogThrottleTest, LetsBurstThroughThenSuppressesUntilTheWindowEnds) {
  LogThrottle t(3, kWindow);
  std::uint64_t suppressed = 99;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(t.Allow(10 + k, &suppressed)) << k;
    EXPECT_EQ(suppressed, 0u);
  }
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(t.Allow(20 + k, &suppressed)) << k;
  // The window that started at t = 10 ends at 1010: the next message says 5 were dropped.
  EXPECT_FALSE(t.Allow(1009, &suppressed));
  ASSERT_TRUE(t.Allow(1010, &suppressed));
  EXPECT_EQ(suppressed, 6u);
  EXPECT_EQ(t.total_suppressed(), 6u);
  ASSERT_TRUE(t.Allow(1011, &suppressed));
  EXPECT_EQ(suppressed, 0u);
}

TEST(LogThrottleTest, AFloodIsBoundedByTheRate) {
  // 1e6 messages over 100 windows: 3 per window get through.
  LogThrottle t(3, kWindow);
  std::uint64_t suppressed = 0, allowed = 0, reported = 0;
  for (std::int64_t now = 0; now < 100 * kWindow; now += 100) {
    for (int k = 0; k < 1000; ++k) {
      if (t.Allow(now, &suppressed)) {
        ++allowed;
        reported += suppressed;
      }
    }
  }
  EXPECT_EQ(allowed, 300u);
  EXPECT_EQ(t.total_suppressed(), 1'000'000u - 300u);
  // Everything suppressed before the last window was reported by a later message.
  EXPECT_EQ(reported + (10 * 1000 - 3), t.total_suppressed());
}

TEST(LogThrottleTest, BurstBelowOneMeansOne) {
  LogThrottle t(0, kWindow);
  std::uint64_t suppressed = 0;
  EXPECT_TRUE(t.Allow(0, &suppressed));
  EXPECT_FALSE(t.Allow(1, &suppressed));
}

}  // namespace
}  // namespace skein::cli
