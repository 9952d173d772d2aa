// The constant-delay margin search on the ring path (RingDelayRadiusSolver: winding counts and
// Radius) against the dense path (eigenvalues, Schur–Cohn) on the same rings, delay classes and
// seeds: the same margins, per-tau verdicts and worst rho.

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "graphs.h"
#include "skein/core/delay_margin.h"

namespace skein::core {
namespace {

// The ring scenarios' gains and step (config/scale_ring_*.yaml, the paper's Figs. 4-6).
constexpr Gains kGains{0.08, 0.13};
constexpr double kSigmaS = 0.2;

// Small budgets that leave some taus exhaustive and sample the others with a fixed number of
// assignments (min = max), and no coordinate ascent (zero work budget): both paths then evaluate
// the same assignments, whatever their cost models.
DelayMarginOptions Options(bool ring) {
  DelayMarginOptions o;
  o.tau_cap = 5;
  o.exhaustive_budget = 400;
  o.min_samples = o.max_samples = 12;
  o.sample_work_budget = 0.0;
  o.seed = 7;
  o.ring_solver_min_agents = ring ? 3 : 1 << 30;
  o.ring_radius_by_cost = false;  // Radius wherever a rho is needed
  return o;
}

struct Used {
  std::int64_t winding = 0, fallbacks = 0, radii = 0;
};

Used ExpectSameAnswers(const DelayMarginResult& ring, const DelayMarginResult& dense) {
  Used used;
  EXPECT_EQ(ring.margin, dense.margin);
  EXPECT_EQ(ring.cap_hit, dense.cap_hit);
  // The winding count is no proof: the ring path may only claim less.
  EXPECT_TRUE(!ring.proven || dense.proven);
  EXPECT_NEAR(ring.worst_rho_at_next, dense.worst_rho_at_next, 1e-8);
  EXPECT_EQ(ring.per_tau.size(), dense.per_tau.size());
  for (std::size_t t = 0; t < std::min(ring.per_tau.size(), dense.per_tau.size()); ++t) {
    const TauVerdict& r = ring.per_tau[t];
    const TauVerdict& d = dense.per_tau[t];
    SCOPED_TRACE("tau " + std::to_string(r.tau));
    EXPECT_EQ(r.stable, d.stable);
    EXPECT_NEAR(r.worst_rho, d.worst_rho, 1e-8);
    EXPECT_NEAR(r.worst_structured_rho, d.worst_structured_rho, 1e-8);
    EXPECT_EQ(d.winding_verdicts, 0);
    if (r.method == "winding") {
      EXPECT_EQ(d.method, "exhaustive");
      EXPECT_FALSE(r.stable && ring.proven);
    } else {
      EXPECT_EQ(r.method, d.method);
    }
    used.winding += r.winding_verdicts;
    used.fallbacks += r.ring_fallbacks;
    used.radii += r.ring_radii;
  }
  return used;
}

class RingPathTest : public ::testing::TestWithParam<std::tuple<int, DelayClass>> {};

TEST_P(RingPathTest, SameMarginVerdictsAndWorstRhoAsDensePath) {
  const auto [n, cls] = GetParam();
  const Topology ring = testing::RingTopology(n);
  const DelayMarginResult fast = CalcConstantDelayMargin(ring, kGains, kSigmaS, cls, Options(true));
  const DelayMarginResult dense =
      CalcConstantDelayMargin(ring, kGains, kSigmaS, cls, Options(false));
  const Used used = ExpectSameAnswers(fast, dense);
  // Beyond the Schur–Cohn degrees (N (tau + 2) > 40) the ring path settles assignments by counts.
  if (n * (fast.per_tau.back().tau + 2) > 40) {
    EXPECT_GT(used.winding, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Rings, RingPathTest,
                         ::testing::Combine(::testing::Values(5, 6, 9, 12, 16),
                                            ::testing::Values(DelayClass::kInternal,
                                                              DelayClass::kChannel,
                                                              DelayClass::kBoth)));

// With the coordinate ascent on (a large work budget, so both paths run its four passes): its
// improvements need rho values, from Radius.
TEST(RingPath, SameAnswersWithCoordinateAscent) {
  const Topology ring = testing::RingTopology(9);
  DelayMarginOptions fast = Options(true), dense = Options(false);
  fast.sample_work_budget = dense.sample_work_budget = 1e15;
  fast.tau_cap = dense.tau_cap = 3;
  const Used used =
      ExpectSameAnswers(CalcConstantDelayMargin(ring, kGains, kSigmaS, DelayClass::kBoth, fast),
                        CalcConstantDelayMargin(ring, kGains, kSigmaS, DelayClass::kBoth, dense));
  EXPECT_GT(used.radii, 0);
}

// An exhaustive tau beyond the Schur–Cohn degrees (14 agents, tau = 1: degree 42): every
// canonical assignment is checked, some by winding counts, so it is "winding" and not proven,
// where the dense path proves it.
TEST(RingPath, WindingCountsAreNotAProof) {
  const Topology ring = testing::RingTopology(14);
  DelayMarginOptions fast = Options(true), dense = Options(false);
  fast.tau_cap = dense.tau_cap = 1;
  fast.exhaustive_budget = dense.exhaustive_budget = 1000;
  const DelayMarginResult f =
      CalcConstantDelayMargin(ring, kGains, kSigmaS, DelayClass::kInternal, fast);
  const DelayMarginResult d =
      CalcConstantDelayMargin(ring, kGains, kSigmaS, DelayClass::kInternal, dense);
  ExpectSameAnswers(f, d);
  ASSERT_EQ(f.per_tau.size(), 2u);
  EXPECT_EQ(d.per_tau[1].method, "exhaustive");
  EXPECT_TRUE(d.proven);
  EXPECT_EQ(f.per_tau[1].method, "winding");
  EXPECT_GT(f.per_tau[1].winding_verdicts, 0);
  EXPECT_FALSE(f.proven);
  EXPECT_TRUE(f.cap_hit && f.per_tau[1].stable);
}

// A tolerance no bracket can meet: every Radius reports "not converged" and the dense path
// supplies rho, so the answers stay the same. (A count of -1 needs a zero on the circle to
// rounding level, which no assignment here is known to give.)
TEST(RingPath, RadiusNotConvergedFallsBackToDense) {
  const Topology ring = testing::RingTopology(10);
  DelayMarginOptions fast = Options(true);
  fast.ring_rel_tol = -1.0;
  fast.tau_cap = 3;
  DelayMarginOptions dense = Options(false);
  dense.tau_cap = 3;
  const Used used = ExpectSameAnswers(
      CalcConstantDelayMargin(ring, kGains, kSigmaS, DelayClass::kInternal, fast),
      CalcConstantDelayMargin(ring, kGains, kSigmaS, DelayClass::kInternal, dense));
  EXPECT_GT(used.fallbacks, 0);
}

// The ring path is not taken on other graphs, below the threshold, or on the general path.
TEST(RingPath, OnlyOnRingsAtOrAboveTheThreshold) {
  const Topology path(6, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}});
  DelayMarginOptions o = Options(true);
  o.tau_cap = 3;
  for (const TauVerdict& v :
       CalcConstantDelayMargin(path, kGains, kSigmaS, DelayClass::kInternal, o).per_tau) {
    EXPECT_EQ(v.winding_verdicts + v.ring_fallbacks, 0);
  }
  o.ring_solver_min_agents = 11;
  for (const TauVerdict& v :
       CalcConstantDelayMargin(testing::RingTopology(10), kGains, kSigmaS, DelayClass::kInternal, o)
           .per_tau) {
    EXPECT_EQ(v.winding_verdicts + v.ring_fallbacks, 0);
  }
  o.ring_solver_min_agents = 3;
  o.use_structure = false;
  for (const TauVerdict& v :
       CalcConstantDelayMargin(testing::RingTopology(10), kGains, kSigmaS, DelayClass::kInternal, o)
           .per_tau) {
    EXPECT_EQ(v.winding_verdicts + v.ring_fallbacks, 0);
  }
}

}  // namespace
}  // namespace skein::core
