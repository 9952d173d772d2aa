// The sparse enclosure of lambda_top = lambda_max(I + L) against the dense eigenvalues of the
// Laplacian built here from the edge list (Eigen, independent of the adjacency lists), and closed
// forms; the fast Jury verdict against the dense one, on and around the Jury boundary.

#include "skein/core/spectral_bound.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "graphs.h"
#include "skein/core/gain_gate.h"
#include "skein/core/random.h"
#include "skein/core/stability.h"
#include "skein/core/topology_generator.h"

namespace skein::core {
namespace {

constexpr double kJurySigmaS = 0.2;

// Eigenvalues of I + L, ascending, from a dense matrix assembled from the edges.
Eigen::VectorXd DenseShifted(int n, const std::vector<Edge>& edges) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(n, n);
  for (const Edge& e : edges) {
    m(e.i, e.i) += 1.0;
    m(e.j, e.j) += 1.0;
    m(e.i, e.j) -= 1.0;
    m(e.j, e.i) -= 1.0;
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m, Eigen::EigenvaluesOnly).eigenvalues();
}

struct Graph {
  std::string name;
  int n;
  std::vector<Edge> edges;
};

// Erdős–Rényi G(n, p) from a counter-based hash (any fixed seed).
std::vector<Edge> Random(int n, double p, std::uint64_t seed) {
  std::vector<Edge> e;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const std::uint64_t key = seed * 1000003ULL + static_cast<std::uint64_t>(i) * 4099 + j;
      if (ToUnit(SplitMix64(key)) < p) e.push_back({i, j});
    }
  }
  return e;
}

std::vector<Edge> Generated(int n, TopologyGeneratorSpec::Kind kind, int degree = 0,
                            std::uint64_t seed = kDefaultRandomRegularSeed) {
  TopologyGeneratorSpec s;
  s.kind = kind;
  s.degree = degree;
  s.seed = seed;
  return GenerateEdges(n, s);
}

std::vector<Graph> ManyGraphs() {
  using K = TopologyGeneratorSpec::Kind;
  std::vector<Graph> g;
  for (const int n : {2, 3, 4, 5, 7, 8, 31, 64, 101})
    g.push_back({"ring", n, Generated(n, K::kRing)});
  for (const int n : {2, 3, 6, 17, 50}) g.push_back({"star", n, testing::StarEdges(n - 1)});
  for (const int n : {2, 3, 9, 40}) g.push_back({"complete", n, Generated(n, K::kComplete)});
  for (const int n : {2, 5, 33}) g.push_back({"path", n, testing::PathEdges(n)});
  for (const int d : {1, 2, 3, 4, 6, 9}) {
    for (const std::uint64_t seed : {1ULL, 2ULL, 77ULL}) {
      g.push_back({"regular" + std::to_string(d), 60, Generated(60, K::kRandomRegular, d, seed)});
    }
  }
  for (const double p : {0.02, 0.05, 0.1, 0.3, 0.7}) {
    for (const std::uint64_t seed : {3ULL, 4ULL, 5ULL}) {
      g.push_back({"gnp" + std::to_string(p), 70, Random(70, p, seed)});
    }
  }
  TopologyGeneratorSpec grid;
  grid.kind = K::kGrid;
  grid.rows = 6;
  grid.cols = 7;
  g.push_back({"grid", 42, GenerateEdges(42, grid)});
  grid.wrap = true;
  g.push_back({"torus", 42, GenerateEdges(42, grid)});
  g.push_back({"empty", 5, {}});
  g.push_back({"star_plus_isolated", 9, {{0, 1}, {0, 2}, {0, 3}}});
  return g;
}

TEST(SpectralBoundTest, EnclosureContainsTheDenseLambdaTopOnManyGraphs) {
  for (const Graph& g : ManyGraphs()) {
    SCOPED_TRACE(g.name + " n=" + std::to_string(g.n) + " |E|=" + std::to_string(g.edges.size()));
    const Topology t(g.n, g.edges);
    const Eigen::VectorXd ev = DenseShifted(g.n, g.edges);
    const double top = ev.maxCoeff();
    const double tol = 1e-12 * top;  // the dense solver's own rounding
    EXPECT_GE(1.0 + CalcAndersonMorleyBound(t), top - tol);
    EXPECT_GE(1.0 + t.CalcLemma1Bound(), top - tol);
    const LambdaTopEnclosure e = EncloseLambdaTop(t);
    EXPECT_LE(e.lower, top + tol);
    EXPECT_GE(e.upper, top - tol);
    EXPECT_LE(e.upper, 1.0 + CalcAndersonMorleyBound(t));
    // The residual interval around the Ritz value holds an eigenvalue.
    double nearest = 1e300;
    for (Eigen::Index k = 0; k < ev.size(); ++k)
      nearest = std::min(nearest, std::abs(ev(k) - e.ritz));
    EXPECT_LE(nearest, e.residual + 1e-9 * top);
    // Small graphs: Lanczos spans the whole space, so its estimate is the top itself.
    if (g.n <= 64) {
      EXPECT_NEAR(e.lower, top, 1e-6 * top);
    }
  }
}

TEST(SpectralBoundTest, ClosedFormsAndBipartiteTightness) {
  // Star K_{1,n-1}: lambda_max(L) = n, Grone–Merris d_max + 1 = n is tight from below and the
  // degree bounds d_i + m_i = n from above.
  for (const int n : {3, 10, 300}) {
    const LambdaTopEnclosure e = EncloseLambdaTop(Topology(n, testing::StarEdges(n - 1)));
    EXPECT_NEAR(e.lower, n + 1.0, 1e-9);
    EXPECT_NEAR(e.upper, n + 1.0, 1e-9);
  }
  // Complete K_n: lambda_max(L) = n.
  const LambdaTopEnclosure k =
      EncloseLambdaTop(Topology(30, Generated(30, TopologyGeneratorSpec::Kind::kComplete)));
  EXPECT_NEAR(k.lower, 31.0, 1e-9);
  // Even ring: lambda_max(L) = 4 exactly (the alternating vector), Anderson–Morley 4.
  const Topology ring(4096, Generated(4096, TopologyGeneratorSpec::Kind::kRing));
  const LambdaTopEnclosure r = EncloseLambdaTop(ring);
  EXPECT_EQ(r.upper, 5.0);
  EXPECT_LE(r.lower, 5.0);
  EXPECT_GT(r.lower, 5.0 - 1e-3);
  // Path P_n (bipartite, irregular): lambda_max(L) = 2 + 2 cos(pi / n); the Collatz–Wielandt
  // ratio of the signless Laplacian (similar to L on a bipartite graph) converges to it, below
  // Anderson–Morley's 4.
  const int n = 9;
  const LambdaTopEnclosure p =
      EncloseLambdaTop(Topology(n, testing::PathEdges(n)), {300, 1e-12, 2000});
  const double want = 3.0 + 2.0 * std::cos(std::numbers::pi / n);
  EXPECT_EQ(p.upper_method, "collatz_wielandt");
  EXPECT_GE(p.upper, want - 1e-12);
  EXPECT_LT(p.upper, want + 1e-6);
}

TEST(SpectralBoundTest, Regular6At4096IsEnclosedAroundTheKestenMcKayEdge) {
  // A random 6-regular graph: lambda_max(L) = 6 - lambda_min(W) ~ 6 + 2 sqrt(5) = 10.47 (Friedman:
  // within o(1) of the Kesten–McKay edge); Anderson–Morley gives 12.
  const Topology t(4096, Generated(4096, TopologyGeneratorSpec::Kind::kRandomRegular, 6));
  const LambdaTopEnclosure e = EncloseLambdaTop(t);
  EXPECT_EQ(e.upper, 13.0);
  EXPECT_GT(e.lower, 1.0 + 6.0 + 2.0 * std::sqrt(5.0) - 0.1);
  EXPECT_LT(e.lower, 1.0 + 6.0 + 2.0 * std::sqrt(5.0) + 0.1);
}

// The dense verdict for gains against the exact lambda_top.
bool DenseStable(const Gains& g, double top) { return CheckJury(g, kJurySigmaS, top); }

TEST(SpectralBoundTest, FastVerdictEqualsDenseWhereDecisiveAndAroundTheBoundary) {
  using K = TopologyGeneratorSpec::Kind;
  LinkModelSpec lossy;
  lossy.p = 0.7;
  const std::vector<Graph> graphs = {{"ring512", 512, Generated(512, K::kRing)},
                                     {"ring301", 301, Generated(301, K::kRing)},
                                     {"regular6_512", 512, Generated(512, K::kRandomRegular, 6)},
                                     {"regular3_400", 400, Generated(400, K::kRandomRegular, 3)},
                                     {"gnp300", 300, Random(300, 0.03, 9)},
                                     {"star300", 300, testing::StarEdges(300 - 1)}};
  for (const Graph& g : graphs) {
    SCOPED_TRACE(g.name);
    const Topology t(g.n, g.edges);
    const double top = DenseShifted(g.n, g.edges).maxCoeff();
    const ModeSet fast = CalcOccurringModes(t, lossy, 16, 101, /*dense_max_agents=*/0);
    ASSERT_EQ(fast.top_method, ModeSet::TopMethod::kSparseEnclosure);
    EXPECT_EQ(ModeSetMethodName(fast.method), "sparse_interval_bound");
    for (const double k1 : {0.02, 0.08, 0.5}) {
      // The Jury upper end at the exact top, and k2 values around it and across the gap.
      const double boundary = CalcJuryK2Interval(k1, kJurySigmaS, top).hi;
      const double upper_end = CalcJuryK2Interval(k1, kJurySigmaS, fast.lambda_top).hi;
      const double lower_end = CalcJuryK2Interval(k1, kJurySigmaS, fast.lambda_top_lower).hi;
      std::vector<double> k2s = {boundary * (1 - 1e-6),    boundary * (1 + 1e-6),
                                 upper_end * (1 - 1e-9),   lower_end * (1 + 1e-9),
                                 kJurySigmaS * k1 * 0.999, kJurySigmaS * k1 * 1.001};
      for (int s = 0; s <= 40; ++s) k2s.push_back(0.5 * upper_end + s * (lower_end * 1.5) / 40);
      for (const double k2 : k2s) {
        const Gains gains{k1, k2};
        const JuryVerdict v = DecideJury(gains, kJurySigmaS, fast);
        if (v != JuryVerdict::kUndecided) {
          EXPECT_EQ(v == JuryVerdict::kStable, DenseStable(gains, top)) << k1 << " " << k2;
        }
        // Undecided only strictly inside the gap between the two certified ends.
        if (v == JuryVerdict::kUndecided) {
          EXPECT_GE(k2, upper_end);
          EXPECT_LT(k2, lower_end);
        }
      }
      // Where the enclosure is tight (the even ring, the star), the boundary is decided exactly.
      // (Unless the interval is empty: k1 = 0.5 on the star, sigma k1 = 0.1 > 2 / (sigma 301)).
      if (fast.lambda_top - fast.lambda_top_lower < 1e-9 * top &&
          kJurySigmaS * k1 < boundary * (1 - 1e-6)) {
        EXPECT_EQ(DecideJury({k1, boundary * (1 - 1e-6)}, kJurySigmaS, fast), JuryVerdict::kStable);
        EXPECT_EQ(DecideJury({k1, boundary * (1 + 1e-6)}, kJurySigmaS, fast),
                  JuryVerdict::kUnstable);
      }
    }
  }
}

TEST(SpectralBoundTest, SmallSwarmsKeepTheDenseReport) {
  const Topology ring(256, Generated(256, TopologyGeneratorSpec::Kind::kRing));
  LinkModelSpec lossy;
  lossy.p = 0.7;
  const ModeSet m = CalcOccurringModes(ring, lossy);
  EXPECT_EQ(m.top_method, ModeSet::TopMethod::kDenseEigen);
  EXPECT_EQ(m.method, ModeSet::Method::kIntervalBound);
  EXPECT_EQ(m.lambda_top, m.lambda_top_lower);
  EXPECT_NEAR(m.lambda_top, 5.0, 1e-12);
  const ModeSet big =
      CalcOccurringModes(Topology(257, Generated(257, TopologyGeneratorSpec::Kind::kRing)), lossy);
  EXPECT_EQ(big.top_method, ModeSet::TopMethod::kSparseEnclosure);
  EXPECT_EQ(TopMethodName(big.top_method), "sparse_enclosure");
}

// A swarm spec on `edges` with the paper's sigma and the given gains.
SwarmSpec SpecOn(int n, std::vector<Edge> edges, Gains gains) {
  SwarmSpec s;
  s.num_agents = n;
  s.sigma_s = kJurySigmaS;
  s.gains = gains;
  s.edges = std::move(edges);
  s.link.p = 0.7;
  return s;
}

TEST(SpectralBoundTest, GateSaysUndecidedAndWhatToDo) {
  const int n = 1024;
  const std::vector<Edge> edges = Generated(n, TopologyGeneratorSpec::Kind::kRandomRegular, 6);
  const ModeSet m = CalcOccurringModes(Topology(n, edges), LinkModelSpec{});
  ASSERT_LT(m.lambda_top_lower, m.lambda_top);  // 6-regular: ~11.5 vs 13
  const double k1 = 0.08;
  const double mid = 0.5 * (CalcJuryK2Interval(k1, kJurySigmaS, m.lambda_top).hi +
                            CalcJuryK2Interval(k1, kJurySigmaS, m.lambda_top_lower).hi);
  const DelayFreeVerdict undecided = CheckDelayFreeStability(SpecOn(n, edges, {k1, mid}));
  EXPECT_FALSE(undecided.stable);
  EXPECT_TRUE(undecided.undecided);
  EXPECT_NE(undecided.reason.find("undecided"), std::string::npos) << undecided.reason;
  EXPECT_NE(undecided.reason.find("--force"), std::string::npos);
  EXPECT_NE(undecided.reason.find("skein-analyze"), std::string::npos);
  const DelayFreeVerdict ok = CheckDelayFreeStability(SpecOn(n, edges, {0.08, 0.13}));
  EXPECT_TRUE(ok.stable);
  const DelayFreeVerdict bad = CheckDelayFreeStability(SpecOn(n, edges, {0.08, 3.0}));
  EXPECT_FALSE(bad.stable);
  EXPECT_FALSE(bad.undecided);
  EXPECT_NE(bad.reason.find("a stable choice is"), std::string::npos) << bad.reason;
}

TEST(SpectralBoundTest, GateVerdictEqualsTheDenseJuryVerdictAtSmallN) {
  // The gate first tries the O(N · degree) upper bound at every N; below the dense limit its
  // verdict must still be the exact one, just inside and just outside the Jury boundary.
  using K = TopologyGeneratorSpec::Kind;
  const std::vector<Graph> graphs = {{"ring4", 4, Generated(4, K::kRing)},
                                     {"ring9", 9, Generated(9, K::kRing)},
                                     {"regular6_64", 64, Generated(64, K::kRandomRegular, 6)},
                                     {"gnp50", 50, Random(50, 0.1, 11)},
                                     {"star20", 20, testing::StarEdges(20 - 1)}};
  for (const Graph& g : graphs) {
    SCOPED_TRACE(g.name);
    const double top = DenseShifted(g.n, g.edges).maxCoeff();
    for (const double k1 : {0.01, 0.08}) {
      const double hi = CalcJuryK2Interval(k1, kJurySigmaS, top).hi;
      for (const double k2 :
           {hi * (1 - 1e-6), hi * (1 + 1e-6), 0.5 * hi, 2.0 * hi, kJurySigmaS * k1}) {
        const DelayFreeVerdict v = CheckDelayFreeStability(SpecOn(g.n, g.edges, {k1, k2}));
        EXPECT_EQ(v.stable, DenseStable({k1, k2}, top)) << k1 << " " << k2;
        EXPECT_FALSE(v.undecided);
      }
    }
  }
}

}  // namespace
}  // namespace skein::core
