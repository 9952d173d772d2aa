// LatencyHistogram against exact order statistics of the same values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "skein/cli/latency_histogram.h"

namespace skein::cli {
namespace {

// The smallest value with at least ceil(q n) values at or below it.
double ExactQuantile(std::vector<std::int64_t> v, double q) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return static_cast<double>(v[std::max<std::size_t>(rank, 1) - 1]);
}

TEST(LatencyHistogramTest, EmptyIsZero) {
  const LatencyHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.Percentile(0.5), 0.0);
  EXPECT_EQ(h.CountAbove(0), 0u);
}

TEST(LatencyHistogramTest, SmallValuesAreExact) {
  LatencyHistogram h;
  for (int v = 0; v < 100; ++v) h.Add(v);
  EXPECT_EQ(h.Percentile(0.5), 49.0);
  EXPECT_EQ(h.Percentile(0.99), 98.0);
  EXPECT_EQ(h.Percentile(1.0), 99.0);
  EXPECT_EQ(h.CountAbove(89), 10u);
}

TEST(LatencyHistogramTest, BucketsTileTheLine) {
  // Every value falls in the bucket whose range holds it, and buckets are at most 1/128 wide.
  for (std::int64_t v : {0LL, 1LL, 127LL, 128LL, 129LL, 255LL, 256LL, 1000LL, 123456789LL,
                         (1LL << 40) + 12345LL, (1LL << 62) + 1LL}) {
    const int b = LatencyHistogram::BucketOf(v);
    const std::int64_t low = LatencyHistogram::BucketLow(b);
    const std::int64_t next = LatencyHistogram::BucketLow(b + 1);
    EXPECT_LE(low, v) << v;
    EXPECT_LT(v, next) << v;
    if (v >= 128) {
      EXPECT_LE(static_cast<double>(next - low), static_cast<double>(low) / 128.0);
    }
  }
}

TEST(LatencyHistogramTest, PercentilesWithinHalfAPercentOfExact) {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> wake(std::log(200e3), 1.0);  // ~200 us, heavy tail
  std::vector<std::int64_t> values;
  LatencyHistogram h;
  for (int k = 0; k < 20000; ++k) {
    const auto v = static_cast<std::int64_t>(wake(rng));
    values.push_back(v);
    h.Add(v);
  }
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const double exact = ExactQuantile(values, q);
    EXPECT_NEAR(h.Percentile(q), exact, 0.004 * exact) << "q = " << q;
  }
  EXPECT_EQ(h.max(), static_cast<double>(*std::max_element(values.begin(), values.end())));
  const std::int64_t period = 1'000'000;
  const auto above = static_cast<std::uint64_t>(
      std::count_if(values.begin(), values.end(), [&](std::int64_t v) { return v > period; }));
  // Counted by bucket: values in the period's own bucket are not above it.
  EXPECT_LE(h.CountAbove(period), above);
  EXPECT_GE(h.CountAbove(period) + 200, above);
}

TEST(LatencyHistogramTest, NegativeValuesCountAsZero) {
  LatencyHistogram h;
  h.Add(-5);
  EXPECT_EQ(h.count(), 1u);
  EXPECT_EQ(h.max(), 0.0);
}

}  // namespace
}  // namespace skein::cli
