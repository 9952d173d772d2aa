#pragma once
/// @file
/// A fixed-size histogram of latencies (loop wake-up lateness, hold lateness) that a realtime loop
/// can feed every tick without allocating: log-linear buckets, percentiles within 1 %.

#include <cstdint>
#include <vector>

namespace skein::cli {

/// Values are nanoseconds >= 0 (negative ones count as 0). Below 128 ns a bucket is 1 ns wide;
/// above, each power of two is split into 128 buckets, so a bucket is at most 1/128 of its value
/// wide and a percentile is off by at most 0.4 % (the bucket's midpoint is reported; the exact max
/// is kept).
class LatencyHistogram {
 public:
  LatencyHistogram();  ///< allocates the buckets once
  void Add(std::int64_t ns);
  std::uint64_t count() const { return count_; }
  /// Count of values strictly above `ns`, exact when `ns` is a bucket boundary (e.g. a period of
  /// 1e6 ns is not: it is counted by bucket, within 1 %).
  std::uint64_t CountAbove(std::int64_t ns) const;
  /// The q-quantile (0 < q <= 1: the smallest value with at least ceil(q n) values at or below
  /// it), as its bucket's midpoint clamped to [min, max]; 0 when empty.
  double Percentile(double q) const;
  double max() const { return static_cast<double>(max_); }

  /// The bucket of a value (exposed for tests).
  static int BucketOf(std::int64_t ns);
  /// The smallest value of bucket `b`.
  static std::int64_t BucketLow(int b);

 private:
  std::vector<std::uint64_t> buckets_;
  std::uint64_t count_ = 0;
  std::int64_t min_ = 0;
  std::int64_t max_ = 0;
};

}  // namespace skein::cli
