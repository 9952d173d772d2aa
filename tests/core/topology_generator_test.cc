// The generated base graphs against independent derivations: edge counts from closed forms and
// hand counts, degrees, no self-loops or duplicates, and the Laplacian spectra of the ring, the
// complete graph, the grid and the torus against their closed forms. A grid is the Cartesian
// product of two paths and a torus of two rings, so their Laplacian eigenvalues are all the sums
// of one eigenvalue of each factor. That the random regular graph is the benchmarks' graph is
// checked against bench/peer_numpy.py by the topology.peer_numpy_* tests (CMakeLists.txt).

#include "skein/core/topology_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "graphs.h"
#include "skein/core/topology.h"

namespace skein::core {
namespace {

using Kind = TopologyGeneratorSpec::Kind;

TopologyGeneratorSpec Ring() { return TopologyGeneratorSpec{.kind = Kind::kRing}; }
TopologyGeneratorSpec Complete() { return TopologyGeneratorSpec{.kind = Kind::kComplete}; }
TopologyGeneratorSpec Grid(int rows, int cols, bool wrap) {
  return TopologyGeneratorSpec{.kind = Kind::kGrid, .rows = rows, .cols = cols, .wrap = wrap};
}
TopologyGeneratorSpec RandomRegular(int degree, std::uint64_t seed = kDefaultRandomRegularSeed) {
  return TopologyGeneratorSpec{.kind = Kind::kRandomRegular, .degree = degree, .seed = seed};
}

// Every edge joins two different agents in [0, N) and no undirected pair appears twice.
void ExpectSimpleGraph(int n, const std::vector<Edge>& edges) {
  std::set<std::pair<int, int>> seen;
  for (const Edge& e : edges) {
    ASSERT_GE(std::min(e.i, e.j), 0);
    ASSERT_LT(std::max(e.i, e.j), n);
    EXPECT_NE(e.i, e.j) << "self-loop at " << e.i;
    EXPECT_TRUE(seen.insert({std::min(e.i, e.j), std::max(e.i, e.j)}).second)
        << "duplicate edge " << e.i << " -- " << e.j;
  }
}

std::vector<int> Degrees(int n, const std::vector<Edge>& edges) {
  std::vector<int> degree(static_cast<std::size_t>(n), 0);
  for (const Edge& e : edges) {
    ++degree[static_cast<std::size_t>(e.i)];
    ++degree[static_cast<std::size_t>(e.j)];
  }
  return degree;
}

// Eigenvalues of L = D - W (Topology::CalcLaplacian), ascending.
std::vector<double> LaplacianSpectrum(int n, const std::vector<Edge>& edges) {
  const Eigen::MatrixXd laplacian = Topology(n, edges).CalcLaplacian();
  const Eigen::VectorXd ev =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(laplacian).eigenvalues();
  return {ev.data(), ev.data() + ev.size()};
}

// Closed forms. Path P_n: 2 - 2 cos(pi k / n). Cycle C_n (n >= 3): 2 - 2 cos(2 pi k / n).
// Complete K_n: 0 once and n with multiplicity n - 1.
std::vector<double> PathSpectrum(int n) {
  std::vector<double> out;
  for (int k = 0; k < n; ++k) out.push_back(2.0 - 2.0 * std::cos(std::numbers::pi * k / n));
  return out;
}
std::vector<double> CycleSpectrum(int n) {
  std::vector<double> out;
  for (int k = 0; k < n; ++k) out.push_back(2.0 - 2.0 * std::cos(2.0 * std::numbers::pi * k / n));
  return out;
}
std::vector<double> CompleteSpectrum(int n) {
  std::vector<double> out(static_cast<std::size_t>(n), static_cast<double>(n));
  out[0] = 0.0;
  return out;
}
// A wrapped dimension of 1 or 2 agents has no wrap-around edge (the ring of 2 is one edge, not a
// double edge), so it is the path P_1 or P_2; from 3 on it is the cycle.
std::vector<double> WrappedSpectrum(int n) { return n <= 2 ? PathSpectrum(n) : CycleSpectrum(n); }
// The spectrum of the Cartesian product G x H: all sums lambda_a(G) + mu_b(H).
std::vector<double> ProductSpectrum(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> out;
  for (double x : a) {
    for (double y : b) out.push_back(x + y);
  }
  return out;
}

// Runs `f` and expects it to throw E with a what() matching `pattern`.
template <typename E>
void ExpectThrows(const std::function<void()>& f, const std::string& pattern) {
  try {
    f();
    ADD_FAILURE() << "expected an exception matching /" << pattern << "/";
  } catch (const E& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern)))
        << "message: " << e.what() << "\npattern: " << pattern;
  }
}

// ---- Ring
// ----------------------------------------------------------------------------------------

TEST(TopologyGeneratorRing, EdgeCountAndDegreeTwo) {
  // Given N agents, when a ring is generated, then it has N edges and every degree is 2 (N >= 3),
  // one edge for N = 2 and none for N = 1.
  EXPECT_TRUE(GenerateEdges(1, Ring()).empty());
  const std::vector<Edge> two = GenerateEdges(2, Ring());
  ASSERT_EQ(two.size(), 1u);
  EXPECT_EQ(std::min(two[0].i, two[0].j), 0);
  EXPECT_EQ(std::max(two[0].i, two[0].j), 1);
  for (int n : {3, 4, 5, 16, 101, 4096}) {
    const std::vector<Edge> edges = GenerateEdges(n, Ring());
    EXPECT_EQ(edges.size(), static_cast<std::size_t>(n)) << "N = " << n;
    ExpectSimpleGraph(n, edges);
    for (int d : Degrees(n, edges)) EXPECT_EQ(d, 2) << "N = " << n;
  }
}

TEST(TopologyGeneratorRing, PaperRingInFileOrder) {
  // The paper's 4-ring as config/paper_fixed.yaml lists it: 1-2, 2-3, 3-4, 4-1 (0-based here).
  const std::vector<Edge> edges = GenerateEdges(4, Ring());
  const int expected[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  ASSERT_EQ(edges.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(edges[k].i, expected[k][0]) << "edge " << k;
    EXPECT_EQ(edges[k].j, expected[k][1]) << "edge " << k;
  }
}

TEST(TopologyGeneratorRing, SpectrumIsTwoMinusTwoCos) {
  for (int n : {3, 4, 5, 8, 13, 40}) {
    testing::ExpectSpectrum(CycleSpectrum(n), LaplacianSpectrum(n, GenerateEdges(n, Ring())), 1e-9);
  }
  testing::ExpectSpectrum({0.0, 2.0}, LaplacianSpectrum(2, GenerateEdges(2, Ring())), 1e-9);
}

// ---- Complete
// ------------------------------------------------------------------------------------

TEST(TopologyGeneratorComplete, EdgeCountDegreesAndOrder) {
  for (int n = 1; n <= 12; ++n) {
    const std::vector<Edge> edges = GenerateEdges(n, Complete());
    EXPECT_EQ(edges.size(), static_cast<std::size_t>(n * (n - 1) / 2)) << "N = " << n;
    ExpectSimpleGraph(n, edges);
    for (int d : Degrees(n, edges)) EXPECT_EQ(d, n - 1);
    for (std::size_t k = 0; k < edges.size(); ++k) {
      EXPECT_LT(edges[k].i, edges[k].j);
      if (k > 0) {
        EXPECT_TRUE(edges[k - 1].i < edges[k].i ||
                    (edges[k - 1].i == edges[k].i && edges[k - 1].j < edges[k].j));
      }
    }
  }
}

TEST(TopologyGeneratorComplete, SpectrumIsZeroAndN) {
  for (int n : {1, 2, 3, 5, 9, 20}) {
    testing::ExpectSpectrum(CompleteSpectrum(n), LaplacianSpectrum(n, GenerateEdges(n, Complete())),
                            1e-9);
  }
}

// ---- Grid and torus
// ------------------------------------------------------------------------------

struct GridCase {
  int rows;
  int cols;
  bool wrap;
  std::size_t edges;  // counted by hand
};

// Without wrap: rows (cols - 1) horizontal + (rows - 1) cols vertical. With wrap every row and
// column is a ring: n edges for n >= 3, 1 for n = 2, 0 for n = 1.
constexpr GridCase kGridCases[] = {
    {1, 1, false, 0},  {1, 5, false, 4},   {5, 1, false, 4}, {2, 2, false, 4}, {3, 4, false, 17},
    {4, 3, false, 17}, {7, 9, false, 110}, {1, 1, true, 0},  {1, 2, true, 1},  {1, 5, true, 5},
    {5, 1, true, 5},   {2, 2, true, 4},    {2, 3, true, 9},  {3, 2, true, 9},  {2, 5, true, 15},
    {3, 3, true, 18},  {4, 4, true, 32},   {3, 5, true, 30}, {6, 7, true, 84},
};

TEST(TopologyGeneratorGrid, EdgeCounts) {
  for (const GridCase& c : kGridCases) {
    const int n = c.rows * c.cols;
    const std::vector<Edge> edges = GenerateEdges(n, Grid(c.rows, c.cols, c.wrap));
    EXPECT_EQ(edges.size(), c.edges) << c.rows << " x " << c.cols << " wrap " << c.wrap;
    ExpectSimpleGraph(n, edges);
  }
}

TEST(TopologyGeneratorGrid, TorusIsFourRegular) {
  // Given both dimensions >= 3, when the grid wraps, then every agent has 4 neighbours.
  for (const auto& [rows, cols] : {std::pair{3, 3}, std::pair{4, 6}, std::pair{8, 8}}) {
    for (int d : Degrees(rows * cols, GenerateEdges(rows * cols, Grid(rows, cols, true)))) {
      EXPECT_EQ(d, 4) << rows << " x " << cols;
    }
  }
}

TEST(TopologyGeneratorGrid, SpectrumIsSumOfFactorSpectra) {
  for (const GridCase& c : kGridCases) {
    const int n = c.rows * c.cols;
    const std::vector<double> want =
        c.wrap ? ProductSpectrum(WrappedSpectrum(c.rows), WrappedSpectrum(c.cols))
               : ProductSpectrum(PathSpectrum(c.rows), PathSpectrum(c.cols));
    SCOPED_TRACE(std::to_string(c.rows) + " x " + std::to_string(c.cols) + (c.wrap ? " wrap" : ""));
    testing::ExpectSpectrum(
        want, LaplacianSpectrum(n, GenerateEdges(n, Grid(c.rows, c.cols, c.wrap))), 1e-9);
  }
}

TEST(TopologyGeneratorGrid, AgentsAreRowMajor) {
  // Agent (r, c) is r * cols + c: in a 2 x 3 grid agent 1 = (0, 1) neighbours 0, 2 and 4 = (1, 1).
  std::set<int> neighbours_of_1;
  for (const Edge& e : GenerateEdges(6, Grid(2, 3, false))) {
    if (e.i == 1) neighbours_of_1.insert(e.j);
    if (e.j == 1) neighbours_of_1.insert(e.i);
  }
  EXPECT_EQ(neighbours_of_1, (std::set<int>{0, 2, 4}));
}

// ---- Random regular
// ------------------------------------------------------------------------------

TEST(TopologyGeneratorRandomRegular, EveryDegreeIsD) {
  for (int d : {1, 2, 3, 6, 10, kMaxRandomRegularDegree}) {
    for (int n : {2 * d + 2, 64, 256, 1000, 4096}) {
      if (n <= d + 1) continue;
      SCOPED_TRACE("N = " + std::to_string(n) + ", d = " + std::to_string(d));
      const std::vector<Edge> edges = GenerateEdges(n, RandomRegular(d));
      EXPECT_EQ(edges.size(), static_cast<std::size_t>(n) * static_cast<std::size_t>(d) / 2);
      ExpectSimpleGraph(n, edges);
      const std::vector<int> degrees = Degrees(n, edges);
      EXPECT_TRUE(std::all_of(degrees.begin(), degrees.end(), [d](int x) { return x == d; }));
    }
  }
}

TEST(TopologyGeneratorRandomRegular, EdgesAreSortedLowHigh) {
  const std::vector<Edge> edges = GenerateEdges(256, RandomRegular(6));
  for (std::size_t k = 0; k < edges.size(); ++k) {
    EXPECT_LT(edges[k].i, edges[k].j);
    if (k > 0) {
      EXPECT_TRUE(edges[k - 1].i < edges[k].i ||
                  (edges[k - 1].i == edges[k].i && edges[k - 1].j < edges[k].j));
    }
  }
}

TEST(TopologyGeneratorRandomRegular, SmallNIsCompleteGraph) {
  // N <= d + 1: K_N (the benchmarks' "6-regular" graph at N = 4 is K4, degree 3).
  for (int n = 1; n <= 7; ++n) {
    const std::vector<Edge> edges = GenerateEdges(n, RandomRegular(6));
    EXPECT_EQ(edges.size(), static_cast<std::size_t>(n * (n - 1) / 2)) << "N = " << n;
    testing::ExpectSpectrum(CompleteSpectrum(n), LaplacianSpectrum(n, edges), 1e-9);
  }
}

TEST(TopologyGeneratorRandomRegular, SeedSelectsTheGraph) {
  const auto as_pairs = [](const std::vector<Edge>& edges) {
    std::vector<std::pair<int, int>> out;
    for (const Edge& e : edges) out.emplace_back(e.i, e.j);
    return out;
  };
  // The default seed is the benchmarks' graph seed.
  EXPECT_EQ(TopologyGeneratorSpec{}.seed, 0x5eed0006u);
  const auto a = as_pairs(GenerateEdges(256, RandomRegular(6, 1)));
  EXPECT_EQ(a, as_pairs(GenerateEdges(256, RandomRegular(6, 1))));
  EXPECT_NE(a, as_pairs(GenerateEdges(256, RandomRegular(6, 2))));
  EXPECT_NE(a, as_pairs(GenerateEdges(256, RandomRegular(6))));
}

TEST(TopologyGeneratorRandomRegular, NoMatchingLeftIsReported) {
  // N = 18, d = 16: after 15 matchings the unused pairs rarely hold a perfect matching.
  ExpectThrows<std::runtime_error>([] { GenerateEdges(18, RandomRegular(16)); },
                                   R"(^random_regular: no perfect matching without a repeated )"
                                   R"(edge in 100000 shuffles \(matching 1[0-9] of 16\))");
}

// ---- Invalid input
// -------------------------------------------------------------------------------

TEST(TopologyGeneratorInvalid, Refused) {
  ExpectThrows<std::invalid_argument>([] { GenerateEdges(0, Ring()); },
                                      "need at least one agent, got 0");
  ExpectThrows<std::invalid_argument>([] { GenerateEdges(10, Grid(3, 4, false)); },
                                      R"(^grid: rows x cols = 3 x 4 = 12, but num_agents = 10$)");
  ExpectThrows<std::invalid_argument>([] { GenerateEdges(4, Grid(0, 4, true)); },
                                      "^grid: rows and cols must be >= 1, got rows = 0, cols = 4$");
  ExpectThrows<std::invalid_argument>(
      [] { GenerateEdges(257, RandomRegular(6)); },
      R"(^random_regular: num_agents must be even \(a union of perfect matchings\), got 257$)");
  ExpectThrows<std::invalid_argument>([] { GenerateEdges(64, RandomRegular(0)); },
                                      R"(^random_regular: degree must be in \[1, 16\], got 0$)");
  ExpectThrows<std::invalid_argument>([] { GenerateEdges(64, RandomRegular(17)); },
                                      R"(^random_regular: degree must be in \[1, 16\], got 17$)");
  ExpectThrows<std::invalid_argument>([] { GenerateEdges(kMaxCompleteAgents + 1, Complete()); },
                                      "^complete: num_agents must be <= 8192, got 8193$");
  // An odd N is fine where the result is the complete graph.
  EXPECT_EQ(GenerateEdges(5, RandomRegular(6)).size(), 10u);
}

}  // namespace
}  // namespace skein::core
