// The ring Fourier path of the mean-square radius against the general dense path (reduced operator
// on the automorphism-invariant matrices), a closed form, and the convergence reporting.

#include "skein/core/mean_square_ring.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "graphs.h"
#include "paper_spec.h"
#include "skein/core/mean_square.h"
#include "skein/core/stability.h"
#include "skein/core/topology_generator.h"

namespace skein::core {
namespace {

SwarmSpec RingSpec(int n, double p, const Gains& gains) {
  SwarmSpec s = testing::PaperSpec(p, 0.2);
  s.num_agents = n;
  s.edges = testing::RingEdges(n);
  s.gains = gains;
  return s;
}

MeanSquareRadius General(const SwarmSpec& s, const Topology& t) {
  MeanSquareOptions o;
  o.use_structure = false;
  o.dense_limit = 5000;
  return CalcMeanSquareRadius(s, t, o);
}

TEST(MeanSquareRingTest, MatchesGeneralDensePathOnSmallRings) {
  for (int n = 3; n <= 12; ++n) {
    for (const double p : {0.7, 0.35, 1.0}) {
      for (const Gains g : {Gains{0.08, 0.13}, Gains{0.3, 0.5}}) {
        const int max_tau = n <= 6 ? 3 : (n <= 9 ? 2 : 1);
        for (int tau = 0; tau <= max_tau; ++tau) {
          const SwarmSpec s = MakeDelayScanSpec(RingSpec(n, p, g), tau, ScanDelayLaws::kAllUniform);
          // Edge order and orientation must not matter.
          std::vector<Edge> edges = s.edges;
          std::reverse(edges.begin(), edges.end());
          std::swap(edges[0].i, edges[0].j);
          const Topology t(n, edges);
          const MeanSquareRadius fast = CalcMeanSquareRadius(s, t);
          ASSERT_EQ(fast.method, "ring_fourier");
          EXPECT_TRUE(fast.converged);
          EXPECT_LE(fast.error_bound, 1e-11);
          const MeanSquareRadius ref = General(s, t);
          ASSERT_EQ(ref.method, "dense");
          EXPECT_NEAR(fast.radius, ref.radius, 1e-9)
              << "N=" << n << " p=" << p << " k=" << g.k1 << "," << g.k2 << " tau=" << tau;
        }
      }
    }
  }
}

TEST(MeanSquareRingTest, PaperScanMatchesGeneralDensePathToTheCap) {
  // The paper's 4-ring, p = 0.7: every tau_m of skein-analyze's scan (0..12), ring_fourier against
  // the dense reduced operator, and the same margin (the first rho >= 1 is at tau_m = 12).
  const SwarmSpec base = testing::PaperSpec(0.7);
  const Topology ring(base.num_agents, base.edges);
  for (int tau = 0; tau <= 12; ++tau) {
    const SwarmSpec s = MakeDelayScanSpec(base, tau, ScanDelayLaws::kAllUniform);
    const MeanSquareRadius fast = CalcMeanSquareRadius(s, ring);
    ASSERT_EQ(fast.method, "ring_fourier");
    EXPECT_NEAR(fast.radius, General(s, ring).radius, 1e-10) << tau;
  }
  MeanSquareOptions general;
  general.use_structure = false;
  EXPECT_EQ(ScanMeanSquare(base, ring).margin, ScanMeanSquare(base, ring, general).margin);
}

TEST(MeanSquareRingTest, MatchesGeneralPathWithKeptFixedDelays) {
  // Fixed internal delay 1, uniform channels (kKeepFixed): the laws differ between the two kinds.
  SwarmSpec base = RingSpec(5, 0.6, {0.08, 0.13});
  base.delays.internal_default = DelaySpec{DelaySpec::Kind::kFixed, 1};
  for (int tau = 1; tau <= 3; ++tau) {
    const SwarmSpec s = MakeDelayScanSpec(base, tau, ScanDelayLaws::kKeepFixed);
    const Topology t(s.num_agents, s.edges);
    const MeanSquareRadius fast = CalcMeanSquareRadius(s, t);
    ASSERT_EQ(fast.method, "ring_fourier");
    EXPECT_NEAR(fast.radius, General(s, t).radius, 1e-9) << tau;
  }
}

TEST(MeanSquareRingTest, PerfectLinksNoDelayIsSquaredModeRadius) {
  // p = 1, tau_m = 0: T = Phi (x) Phi, rho = max_s rho(M(lambda_s))^2 with lambda_s the
  // eigenvalues 3 - 2 cos(2 pi s / N) of I + L (closed form, Eq. 10).
  for (const int n : {7, 64, 255}) {
    const Gains g{0.08, 0.13};
    const SwarmSpec s = RingSpec(n, 1.0, g);
    const SwarmSpec s0 = MakeDelayScanSpec(s, 0, ScanDelayLaws::kAllUniform);
    double want = 0.0;
    for (int k = 0; k < n; ++k) {
      const double lambda = 3.0 - 2.0 * std::cos(2.0 * std::numbers::pi * k / n);
      want = std::max(want, std::pow(CalcModeSpectralRadius(g, s.sigma_s, lambda), 2));
    }
    const MeanSquareRadius r = CalcMeanSquareRadius(s0, Topology(n, s0.edges));
    EXPECT_EQ(r.method, "ring_fourier");
    EXPECT_NEAR(r.radius, want, 1e-11) << n;
  }
}

TEST(MeanSquareRingTest, NonRingGraphsUseTheGeneralPath) {
  const SwarmSpec path = [] {
    SwarmSpec s = RingSpec(5, 0.7, {0.08, 0.13});
    s.edges.pop_back();  // a path
    return s;
  }();
  const Topology t(path.num_agents, path.edges);
  const DelayModel d(path.delays, t, path.tau_m());
  EXPECT_FALSE(IsSymmetricRing(t, d));
  EXPECT_EQ(CalcMeanSquareRadius(path, t).method, "dense");
  // A ring with one agent's delay law fixed is not symmetric either.
  SwarmSpec odd = RingSpec(5, 0.7, {0.08, 0.13});
  odd.delays.internal_per_agent = {DelaySpec{DelaySpec::Kind::kFixed, 1}, std::nullopt,
                                   std::nullopt, std::nullopt, std::nullopt};
  const Topology ring(odd.num_agents, odd.edges);
  EXPECT_FALSE(IsSymmetricRing(ring, DelayModel(odd.delays, ring, odd.tau_m())));
  EXPECT_EQ(CalcMeanSquareRadius(odd, ring).method, "dense");
  // A 6-cycle with a chord is not a ring; a 6-regular random graph neither.
  TopologyGeneratorSpec rr;
  rr.kind = TopologyGeneratorSpec::Kind::kRandomRegular;
  rr.degree = 2;
  rr.seed = 3;
  const std::vector<Edge> e = GenerateEdges(8, rr);
  const Topology rt(8, e);
  SwarmSpec rs = RingSpec(8, 0.7, {0.08, 0.13});
  rs.edges = e;
  const bool is_cycle = IsSymmetricRing(rt, DelayModel(rs.delays, rt, rs.tau_m()));
  // Whatever the generator gave, the answer must agree with the general path.
  EXPECT_NEAR(CalcMeanSquareRadius(rs, rt).radius, General(rs, rt).radius, 1e-9) << is_cycle;
}

TEST(MeanSquareRingTest, ArnoldiCapReportsUnconvergedAndUnprovenMargin) {
  // Forced not to converge: a 3-vector Krylov space, no restarts, no dense solve, no structure.
  const SwarmSpec s = RingSpec(6, 0.7, {0.08, 0.13});
  const Topology t(s.num_agents, s.edges);
  MeanSquareOptions o;
  o.use_structure = false;
  o.dense_limit = 0;
  o.max_krylov = 3;
  o.max_restarts = 0;
  o.tau_cap = 2;
  const MeanSquareRadius r =
      CalcMeanSquareRadius(MakeDelayScanSpec(s, 1, ScanDelayLaws::kAllUniform), t, o);
  EXPECT_EQ(r.method, "arnoldi");
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.bound, "residual");
  const MeanSquareScan scan = ScanMeanSquare(s, t, o);
  EXPECT_FALSE(scan.margin_proven);
  EXPECT_FALSE(scan.unproven_tau.empty());
  // The same scan on the exact paths is proven.
  MeanSquareOptions exact;
  exact.tau_cap = 2;
  const MeanSquareScan good = ScanMeanSquare(s, t, exact);
  EXPECT_TRUE(good.margin_proven);
  EXPECT_TRUE(good.unproven_tau.empty());
  exact.use_structure = false;
  EXPECT_TRUE(ScanMeanSquare(s, t, exact).margin_proven);
}

}  // namespace
}  // namespace skein::core
