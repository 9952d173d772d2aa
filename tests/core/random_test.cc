#include "skein/core/random.h"

#include <array>
#include <cmath>

#include <gtest/gtest.h>

namespace skein::core {
namespace {

// Given the published SplitMix64 generator seeded with 0 (state += golden gamma, then mix),
// its first outputs are 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, 0x06c45d188009454f.
// Our SplitMix64(x) is that mix applied to x + gamma, so SplitMix64(k * gamma) is output k+1.
TEST(RandomTest, SplitMix64MatchesThePublishedSequence) {
  constexpr std::uint64_t kGamma = 0x9e3779b97f4a7c15ULL;
  EXPECT_EQ(SplitMix64(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(SplitMix64(kGamma), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(SplitMix64(2 * kGamma), 0x06c45d188009454fULL);
}

TEST(RandomTest, DrawIsAPureFunctionOfItsCounter) {
  const StepKey a = MakeStepKey(42, 7);
  const std::uint64_t first = Draw(a, DrawStream::kChannelDelay, ChannelEntity(1, 2));
  // Interleave unrelated draws: the value must not change.
  for (int k = 0; k < 10; ++k)
    Draw(MakeStepKey(42, k), DrawStream::kLinkSurvival, LinkEntity(0, 1));
  EXPECT_EQ(Draw(MakeStepKey(42, 7), DrawStream::kChannelDelay, ChannelEntity(1, 2)), first);
  EXPECT_NE(Draw(a, DrawStream::kChannelDelay, ChannelEntity(2, 1)), first);
  EXPECT_NE(Draw(MakeStepKey(43, 7), DrawStream::kChannelDelay, ChannelEntity(1, 2)), first);
  EXPECT_EQ(LinkEntity(3, 1), LinkEntity(1, 3));
}

TEST(RandomTest, IndicesAndUnitsAreUniform) {
  // Given 120000 draws over 3 bins, when counted, then a chi-square test with 2 dof passes at
  // the 1e-4 level (critical value 18.4) and the unit mean is 1/2 within 5 sigma.
  constexpr int kDraws = 120000;
  std::array<int, 3> bins{};
  double sum = 0.0;
  for (int k = 0; k < kDraws; ++k) {
    const std::uint64_t d = Draw(MakeStepKey(1, k), DrawStream::kInternalDelay, 5);
    ++bins[ToIndex(d, 3)];
    sum += ToUnit(d);
  }
  double chi2 = 0.0;
  for (int b : bins) chi2 += std::pow(b - kDraws / 3.0, 2) / (kDraws / 3.0);
  EXPECT_LT(chi2, 18.4);
  EXPECT_NEAR(sum / kDraws, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / kDraws));
  EXPECT_LT(ToUnit(~0ULL), 1.0);
  EXPECT_EQ(ToIndex(~0ULL, 3), 2);
  EXPECT_EQ(ToIndex(0, 3), 0);
}

}  // namespace
}  // namespace skein::core
