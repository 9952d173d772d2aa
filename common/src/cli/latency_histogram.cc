#include "skein/cli/latency_histogram.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace skein::cli {
namespace {

constexpr int kSubBits = 7;
constexpr std::int64_t kSub = std::int64_t{1} << kSubBits;  // 128
// Exponents kSubBits..62 each get kSub buckets, after the kSub exact ones.
constexpr int kNumBuckets = static_cast<int>(kSub) * (1 + 63 - kSubBits);

}  // namespace

LatencyHistogram::LatencyHistogram() : buckets_(kNumBuckets, 0) {}

int LatencyHistogram::BucketOf(std::int64_t ns) {
  if (ns < kSub) return static_cast<int>(std::max<std::int64_t>(ns, 0));
  const int e = static_cast<int>(std::bit_width(static_cast<std::uint64_t>(ns))) - 1;  // 2^e <= ns
  const std::int64_t mantissa = (ns >> (e - kSubBits)) - kSub;                         // 0..kSub-1
  return static_cast<int>(kSub * (1 + e - kSubBits) + mantissa);
}

std::int64_t LatencyHistogram::BucketLow(int b) {
  if (b < kSub) return b;
  const int e = static_cast<int>(b / kSub) - 1 + kSubBits;
  const std::int64_t mantissa = b % kSub;
  return (kSub + mantissa) << (e - kSubBits);
}

void LatencyHistogram::Add(std::int64_t ns) {
  ns = std::max<std::int64_t>(ns, 0);
  ++buckets_[static_cast<std::size_t>(BucketOf(ns))];
  min_ = count_ == 0 ? ns : std::min(min_, ns);
  max_ = count_ == 0 ? ns : std::max(max_, ns);
  ++count_;
}

std::uint64_t LatencyHistogram::CountAbove(std::int64_t ns) const {
  if (count_ == 0 || ns >= max_) return 0;
  std::uint64_t n = 0;
  for (int b = BucketOf(std::max<std::int64_t>(ns, 0)) + 1; b < kNumBuckets; ++b) n += buckets_[b];
  return n;
}

double LatencyHistogram::Percentile(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (int b = 0; b < kNumBuckets; ++b) {
    seen += buckets_[b];
    if (seen >= rank) {
      const double low = static_cast<double>(BucketLow(b));
      const double high = b + 1 < kNumBuckets ? static_cast<double>(BucketLow(b + 1)) : low;
      const double mid = b < kSub ? low : 0.5 * (low + high);
      return std::clamp(mid, static_cast<double>(min_), static_cast<double>(max_));
    }
  }
  return static_cast<double>(max_);
}

}  // namespace skein::cli
