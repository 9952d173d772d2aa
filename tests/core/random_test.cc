#include "skein/core/random.h"

#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "skein/core/link_model.h"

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

// The link model decides survival as (draw >> 11) < ceil(p 2^53) instead of ToUnit(draw) < p:
// equal for every draw, including at the threshold and for p outside [0, 1].
TEST(RandomTest, BernoulliSurvivalIsTheToUnitCompare) {
  const Topology topo(64, [] {
    std::vector<Edge> e;
    for (int i = 0; i < 64; ++i) e.push_back({i, (i + 1) % 64});
    return e;
  }());
  for (const double p :
       {0.0, 1e-300, 0x1.0p-53, 0.3, 0.7, 0.5, std::nextafter(0.5, 1.0), 1.0, 1.5, -0.25}) {
    LinkModelSpec spec;
    spec.p = p;
    LinkModel links(spec, topo, 99);
    std::vector<std::uint8_t> alive;
    for (std::int64_t t = 0; t < 200; ++t) {
      links.Step(t, &alive);
      const StepKey key = MakeStepKey(99, t);
      for (int e = 0; e < topo.num_edges(); ++e) {
        const Edge& ed = topo.edges()[e];
        const bool want = ToUnit(Draw(key, DrawStream::kLinkSurvival, LinkEntity(ed.i, ed.j))) < p;
        ASSERT_EQ(alive[e] != 0, want) << "p " << p << " t " << t << " e " << e;
      }
    }
  }
  // At the threshold: the largest draw below p = 0.5 survives, the one at it does not.
  const std::uint64_t half = std::uint64_t{1} << 63;
  EXPECT_TRUE(ToUnit(half - 1) < 0.5);
  EXPECT_FALSE(ToUnit(half) < 0.5);
}

}  // namespace
}  // namespace skein::core
