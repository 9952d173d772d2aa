// Delay-free stability: the mode radius against the roots of Eq. 10 computed here, the Jury
// boundary, Theorem 1 printed vs corrected for the paper's gains, and the gain suggestion.

#include "skein/core/stability.h"

#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "paper_spec.h"
#include "skein/core/error_system.h"

namespace skein::core {
namespace {

constexpr double kSigma = 0.2;

// The roots of z^2 + a1 z + a0 by the quadratic formula, written independently of the library.
double QuadraticRootRadius(double a1, double a0) {
  const double disc = a1 * a1 - 4.0 * a0;
  if (disc >= 0.0) {
    const double r1 = (-a1 + std::sqrt(disc)) / 2.0, r2 = (-a1 - std::sqrt(disc)) / 2.0;
    return std::max(std::abs(r1), std::abs(r2));
  }
  return std::sqrt(a0);  // complex pair: |z|^2 = product of the roots
}

double EigenRadius(const Eigen::Matrix2d& m) { return m.eigenvalues().cwiseAbs().maxCoeff(); }

TEST(StabilityTest, ModeRadiusMatchesEq10RootsInBothRegimes) {
  struct Case {
    Gains g;
    double lambda;
    bool complex_roots;
  };
  const std::vector<Case> cases = {
      {{0.08, 0.13}, 1.0, true}, {{0.08, 0.13}, 3.0, true}, {{0.08, 0.13}, 5.0, true},
      {{0.01, 0.5}, 5.0, false}, {{0.02, 0.9}, 2.0, false}, {{0.5, 0.2}, 4.0, true},
      {{0.05, 1.9}, 5.0, false}, {{0.3, 3.0}, 4.0, false},  {{0.08, 0.4}, 3.0, false}};
  for (const Case& c : cases) {
    const double l = c.lambda;
    // Eq. 10: z^2 - (2 - s l k2) z + (1 - s l k2 + s^2 l k1).
    const double a1 = -(2.0 - kSigma * l * c.g.k2);
    const double a0 = 1.0 - kSigma * l * c.g.k2 + kSigma * kSigma * l * c.g.k1;
    EXPECT_EQ(a1 * a1 - 4.0 * a0 < 0.0, c.complex_roots);
    EXPECT_EQ(c.g.k2 * c.g.k2 < 4.0 * c.g.k1 / l, c.complex_roots);  // the discriminant's sign
    const double want = QuadraticRootRadius(a1, a0);
    EXPECT_NEAR(CalcModeSpectralRadius(c.g, kSigma, l), want, 1e-12);
    EXPECT_NEAR(EigenRadius(CalcModeMatrix(c.g, kSigma, l)), want, 1e-9);
    const auto z = CalcModeEigenvalues(c.g, kSigma, l);
    EXPECT_NEAR(std::abs(z[0] + z[1] + a1), 0.0, 1e-12);  // Vieta
    EXPECT_NEAR(std::abs(z[0] * z[1] - a0), 0.0, 1e-12);
    if (c.complex_roots) {
      EXPECT_NEAR(std::norm(z[0]), 1.0 - kSigma * l * (c.g.k2 - kSigma * c.g.k1), 1e-12);
    }
  }
}

TEST(StabilityTest, JuryLowerBoundaryHasRadiusOne) {
  // k2 = sigma k1: a0 = 1, so the product of the roots is 1.
  for (const double k1 : {0.05, 0.08, 0.3}) {
    for (const double l : {1.0, 2.5, 5.0}) {
      const Gains g{k1, kSigma * k1};
      EXPECT_NEAR(CalcModeSpectralRadius(g, kSigma, l), 1.0, 1e-7);
      EXPECT_LT(CalcModeSpectralRadius({k1, kSigma * k1 * 1.01}, kSigma, l), 1.0);
      EXPECT_GT(CalcModeSpectralRadius({k1, kSigma * k1 * 0.99}, kSigma, l), 1.0);
    }
  }
}

TEST(StabilityTest, JuryUpperBoundaryHasRootMinusOne) {
  for (const double k1 : {0.05, 0.08, 0.3}) {
    for (const double l : {1.0, 3.0, 5.0}) {
      const double k2 = 2.0 / (kSigma * l) + kSigma * k1 / 2.0;
      const Eigen::Matrix2d m = CalcModeMatrix({k1, k2}, kSigma, l);
      // p(-1) = det(-I - M) = 0.
      EXPECT_NEAR((-Eigen::Matrix2d::Identity() - m).determinant(), 0.0, 1e-12);
      const auto z = CalcModeEigenvalues({k1, k2}, kSigma, l);
      EXPECT_NEAR(std::min(std::abs(z[0] + 1.0), std::abs(z[1] + 1.0)), 0.0, 1e-9);
      // Just inside is stable, just outside is not, and CheckJury (at lambda_top = l) agrees.
      EXPECT_LT(CalcModeSpectralRadius({k1, k2 * (1 - 1e-6)}, kSigma, l), 1.0);
      EXPECT_GT(CalcModeSpectralRadius({k1, k2 * (1 + 1e-6)}, kSigma, l), 1.0);
      EXPECT_TRUE(CheckJury({k1, k2 * (1 - 1e-6)}, kSigma, l));
      EXPECT_FALSE(CheckJury({k1, k2 * (1 + 1e-6)}, kSigma, l));
    }
  }
  EXPECT_FALSE(CheckJury({0.0, 0.1}, kSigma, 3.0));  // k1 = 0: 1 + a1 + a0 = 0
  EXPECT_FALSE(CheckJury({-0.1, 0.1}, kSigma, 3.0));
  EXPECT_TRUE(CalcJuryK2Interval(-0.1, kSigma, 3.0).empty());
}

TEST(StabilityTest, JuryAgreesWithRadiusOnAGrid) {
  for (double k1 = 0.02; k1 < 3.0; k1 *= 1.7) {
    for (double k2 = 0.005; k2 < 3.0; k2 *= 1.3) {
      double worst = 0.0;
      for (double l = 1.0; l <= 5.0 + 1e-12; l += 0.25) {
        worst =
            std::max(worst, QuadraticRootRadius(-(2.0 - kSigma * l * k2),
                                                1.0 - kSigma * l * k2 + kSigma * kSigma * l * k1));
      }
      if (std::abs(worst - 1.0) < 1e-9) continue;  // on the boundary
      EXPECT_EQ(CheckJury({k1, k2}, kSigma, 5.0), worst < 1.0) << k1 << " " << k2;
    }
  }
}

TEST(StabilityTest, PaperGainsPrintedTheoremFailsCorrectedAndJuryHold) {
  const SwarmSpec spec = testing::PaperSpec(0.7);
  const Topology topo(spec.num_agents, spec.edges);
  // Lemma 1 on the 4-ring: d_i + m_i = 2 + 2 = 4; 4 k1 / 5 = 0.064 < k2 = 0.13.
  EXPECT_DOUBLE_EQ(topo.CalcLemma1Bound(), 4.0);
  EXPECT_FALSE(CheckTheorem1Printed(spec.gains, spec.sigma_s, 4.0));
  // k2^2 = 0.0169 < 4 k1 / 5 = 0.064 and sigma k1 = 0.016 < 0.13.
  EXPECT_TRUE(CheckTheorem1Corrected(spec.gains, spec.sigma_s, 5.0));
  EXPECT_TRUE(CheckJury(spec.gains, spec.sigma_s, 5.0));
  const DelayFreeReport r = AnalyzeDelayFree(spec, topo);
  EXPECT_FALSE(r.theorem1_printed_holds);
  EXPECT_TRUE(r.theorem1_corrected_holds);
  EXPECT_TRUE(r.jury_stable);
  EXPECT_DOUBLE_EQ(r.lemma1_bound, 4.0);
  EXPECT_NEAR(r.lambda_max_laplacian, 4.0, 1e-12);
  EXPECT_EQ(r.modes.method, ModeSet::Method::kExhaustiveSubgraphs);
  // The slowest mode is lambda = 1 (consensus, every subgraph): |z|^2 = 1 - 0.2 (0.13 - 0.016).
  EXPECT_NEAR(r.mode_radius.lambda_at_max, 1.0, 1e-12);
  EXPECT_NEAR(r.mode_radius.rho_max, std::sqrt(1.0 - 0.2 * (0.13 - 0.2 * 0.08)), 1e-12);
  EXPECT_FALSE(r.suggestion.has_value());
  // Jury interval (sigma k1, 2 / (sigma * 5) + sigma k1 / 2) = (0.016, 2.008).
  EXPECT_NEAR(r.jury_k2_interval.lo, 0.016, 1e-15);
  EXPECT_NEAR(r.jury_k2_interval.hi, 2.008, 1e-12);
  // The printed condition does hold for gains inside its (conservative) region.
  EXPECT_TRUE(CheckTheorem1Printed({0.08, 0.05}, 0.2, 4.0));
}

TEST(StabilityTest, OccurringModesOfTheRing) {
  const Topology ring(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
  LinkModelSpec lossy;
  lossy.p = 0.7;
  const ModeSet all = CalcOccurringModes(ring, lossy);
  EXPECT_EQ(all.method, ModeSet::Method::kExhaustiveSubgraphs);
  // Subgraphs of the 4-ring: ring {0,2,2,4}, path P4 {0, 2-sqrt2, 2, 2+sqrt2}, P3 + K1
  // {0,0,1,3}, two K2 {0,0,2,2}, K2 + 2K1 {0,0,0,2}, empty; all shifted by 1.
  const std::vector<double> want = {1.0, 2.0, 3.0 - std::sqrt(2.0), 3.0, 3.0 + std::sqrt(2.0),
                                    4.0, 5.0};
  ASSERT_EQ(all.lambdas.size(), want.size());
  std::vector<double> sorted_want = want;
  std::sort(sorted_want.begin(), sorted_want.end());
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(all.lambdas[k], sorted_want[k], 1e-10);
  LinkModelSpec perfect;
  perfect.p = 1.0;
  const ModeSet base = CalcOccurringModes(ring, perfect);
  EXPECT_EQ(base.method, ModeSet::Method::kBaseGraphOnly);
  EXPECT_EQ(base.lambdas.size(), 3u);  // {1, 3, 5}
  const ModeSet bound = CalcOccurringModes(ring, lossy, /*max_exhaustive_edges=*/2, 101);
  EXPECT_EQ(bound.method, ModeSet::Method::kIntervalBound);
  EXPECT_DOUBLE_EQ(bound.lambdas.front(), 1.0);
  EXPECT_NEAR(bound.lambdas.back(), 5.0, 1e-12);
  EXPECT_EQ(ModeSetMethodName(bound.method), "interval_bound");
}

// Every occurring mode of `g` has rho(M) < 1, checked by eigenvalues of M directly.
void ExpectAllModesStable(const Gains& g, const ModeSet& modes) {
  for (const double l : modes.lambdas)
    EXPECT_LT(EigenRadius(CalcModeMatrix(g, kSigma, l)), 1.0) << l;
}

TEST(StabilityTest, UnstableGainsGetAJuryStableSuggestion) {
  const Topology ring(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
  LinkModelSpec lossy;
  lossy.p = 0.7;
  const ModeSet modes = CalcOccurringModes(ring, lossy);
  // k2 above the Jury interval (the lambda = 5 mode has a root below -1): keep k1.
  {
    const Gains bad{0.08, 2.5};
    EXPECT_FALSE(CheckJury(bad, kSigma, modes.lambda_top));
    EXPECT_GT(CalcMaxModeRadius(bad, kSigma, modes).rho_max, 1.0);
    const auto s = SuggestStableGains(bad, kSigma, modes);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->method, "k2_line_search");
    EXPECT_DOUBLE_EQ(s->gains.k1, 0.08);
    EXPECT_TRUE(CheckJury(s->gains, kSigma, modes.lambda_top));
    ExpectAllModesStable(s->gains, modes);
    // It is no worse than the paper's k2 for this k1.
    EXPECT_LE(s->rho_max, CalcMaxModeRadius({0.08, 0.13}, kSigma, modes).rho_max + 1e-12);
  }
  // k2 below sigma k1 (a0 > 1).
  {
    const auto s = SuggestStableGains({0.08, 0.01}, kSigma, modes);
    ASSERT_TRUE(s.has_value());
    EXPECT_TRUE(CheckJury(s->gains, kSigma, modes.lambda_top));
  }
  // k1 <= 0: no k2 works, so a 2-D search.
  {
    const auto s = SuggestStableGains({-0.1, 0.13}, kSigma, modes);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->method, "k1_k2_grid_search");
    EXPECT_GT(s->gains.k1, 0.0);
    EXPECT_TRUE(CheckJury(s->gains, kSigma, modes.lambda_top));
    ExpectAllModesStable(s->gains, modes);
  }
  // Through AnalyzeDelayFree.
  SwarmSpec spec = testing::PaperSpec(0.7);
  spec.gains = {0.08, 2.5};
  const DelayFreeReport r = AnalyzeDelayFree(spec, ring);
  EXPECT_FALSE(r.jury_stable);
  ASSERT_TRUE(r.suggestion.has_value());
  EXPECT_TRUE(CheckJury(r.suggestion->gains, spec.sigma_s, r.modes.lambda_top));
}

}  // namespace
}  // namespace skein::core
