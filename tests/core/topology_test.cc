// The Laplacian spectra of rings, paths, stars and complete graphs against their closed forms, the
// Lemma 1 bound, degrees, and the monotonicity of lambda_max under link removal.

#include "skein/core/topology.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "graphs.h"
#include "skein/core/random.h"

namespace skein::core {
namespace {

// Eigenvalues of L (ascending) from the topology's shifted spectrum eig(I + L).
std::vector<double> LaplacianSpectrum(const Topology& t,
                                      const std::vector<std::uint8_t>& alive = {}) {
  const Eigen::VectorXd ev = t.CalcShiftedLaplacianEigenvalues(alive);
  std::vector<double> out(ev.data(), ev.data() + ev.size());
  for (double& x : out) x -= 1.0;
  std::sort(out.begin(), out.end());
  return out;
}

TEST(TopologyTest, RingSpectrumIsTwoMinusTwoCos) {
  for (int n = 3; n <= 12; ++n) {
    std::vector<double> want;
    for (int k = 0; k < n; ++k)
      want.push_back(2.0 - 2.0 * std::cos(2.0 * std::numbers::pi * k / n));
    testing::ExpectSpectrum(want, LaplacianSpectrum(Topology(n, testing::RingEdges(n))), 1e-10);
  }
}

TEST(TopologyTest, PathSpectrumIsTwoMinusTwoCosOfHalfAngles) {
  for (int n = 2; n <= 10; ++n) {
    std::vector<double> want;
    for (int k = 0; k < n; ++k) want.push_back(2.0 - 2.0 * std::cos(std::numbers::pi * k / n));
    testing::ExpectSpectrum(want, LaplacianSpectrum(Topology(n, testing::PathEdges(n))), 1e-10);
  }
}

TEST(TopologyTest, RingWithOneLinkDownIsAPath) {
  // Killing link N-1 -> 0 of a ring leaves the path 0-1-...-(N-1).
  for (int n = 3; n <= 9; ++n) {
    std::vector<std::uint8_t> alive(n, 1);
    alive[n - 1] = 0;
    std::vector<double> want;
    for (int k = 0; k < n; ++k) want.push_back(2.0 - 2.0 * std::cos(std::numbers::pi * k / n));
    testing::ExpectSpectrum(want, LaplacianSpectrum(Topology(n, testing::RingEdges(n)), alive),
                            1e-10);
  }
}

TEST(TopologyTest, CompleteGraphSpectrumIsZeroAndN) {
  for (int n = 2; n <= 9; ++n) {
    std::vector<double> want(n, static_cast<double>(n));
    want[0] = 0.0;
    testing::ExpectSpectrum(want, LaplacianSpectrum(Topology(n, testing::CompleteEdges(n))), 1e-10);
  }
}

TEST(TopologyTest, StarSpectrumIsZeroOnesAndLeavesPlusOne) {
  for (int m = 1; m <= 8; ++m) {
    std::vector<double> want(m + 1, 1.0);
    want[0] = 0.0;
    want[m] = m + 1.0;
    testing::ExpectSpectrum(want, LaplacianSpectrum(Topology(m + 1, testing::StarEdges(m))), 1e-10);
  }
}

TEST(TopologyTest, LaplacianRowsSumToZeroAndDegreesMatch) {
  const Topology t(6, {{0, 1}, {0, 2}, {0, 3}, {3, 4}, {4, 5}});
  const Eigen::MatrixXd l = t.CalcLaplacian();
  EXPECT_LT((l - l.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(l.rowwise().sum().cwiseAbs().maxCoeff(), 1e-15);
  const int want_degree[] = {3, 1, 1, 2, 2, 1};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(t.degree(i), want_degree[i]);
    EXPECT_DOUBLE_EQ(l(i, i), want_degree[i]);
    EXPECT_EQ(t.neighbours_end(i) - t.neighbours_begin(i), want_degree[i]);
  }
  EXPECT_EQ(t.max_degree(), 3);
  EXPECT_TRUE(std::is_sorted(t.neighbours_begin(0), t.neighbours_end(0)));
  // The adjacency of the subgraph without link 0 (0-1) has no 0-1 entry and agent 1 is isolated.
  const Eigen::MatrixXd w = t.CalcAdjacency({0, 1, 1, 1, 1});
  EXPECT_EQ(w(0, 1), 0.0);
  EXPECT_EQ(w.row(1).sum(), 0.0);
  EXPECT_EQ(w(0, 2), 1.0);
}

TEST(TopologyTest, ChannelIdsAreDistinctPerDirection) {
  const Topology t(4, testing::RingEdges(4));
  std::vector<int> ids;
  for (int e = 0; e < t.num_edges(); ++e) {
    const Edge& ed = t.edges()[e];
    ids.push_back(Topology::ChannelId(e, ed.i, ed.j));
    ids.push_back(Topology::ChannelId(e, ed.j, ed.i));
  }
  std::sort(ids.begin(), ids.end());
  for (int k = 0; k < 8; ++k) EXPECT_EQ(ids[k], k);
}

TEST(TopologyTest, Lemma1BoundsLambdaMax) {
  std::vector<std::pair<int, std::vector<Edge>>> graphs = {
      {4, testing::RingEdges(4)}, {7, testing::RingEdges(7)},
      {6, testing::PathEdges(6)}, {5, testing::CompleteEdges(5)},
      {6, testing::StarEdges(5)}, {6, {{0, 1}, {0, 2}, {0, 3}, {3, 4}, {4, 5}, {1, 2}}}};
  // A few seeded random graphs on 8 agents.
  for (int g = 0; g < 5; ++g) {
    std::vector<Edge> e;
    for (int i = 0; i < 8; ++i) {
      for (int j = i + 1; j < 8; ++j) {
        if (ToUnit(Draw(MakeStepKey(77, g), DrawStream::kMonteCarlo, LinkEntity(i, j))) < 0.4) {
          e.push_back({i, j});
        }
      }
    }
    graphs.push_back({8, e});
  }
  for (const auto& [n, edges] : graphs) {
    const Topology t(n, edges);
    const double lmax = LaplacianSpectrum(t).back();
    EXPECT_GE(t.CalcLemma1Bound() + 1e-12, lmax);
  }
  // Closed forms: d_i + m_i = 4 on every ring; on a star K_{1,m} it is m + 1 = lambda_max.
  EXPECT_DOUBLE_EQ(Topology(5, testing::RingEdges(5)).CalcLemma1Bound(), 4.0);
  EXPECT_DOUBLE_EQ(Topology(6, testing::StarEdges(5)).CalcLemma1Bound(), 6.0);
  EXPECT_DOUBLE_EQ(Topology(5, testing::CompleteEdges(5)).CalcLemma1Bound(), 8.0);  // (N-1) + (N-1)
  EXPECT_DOUBLE_EQ(Topology(3, {}).CalcLemma1Bound(), 0.0);
}

TEST(TopologyTest, RemovingLinksNeverRaisesLambdaMax) {
  const Topology t(6, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 0}, {0, 3}, {1, 4}});
  const double base = LaplacianSpectrum(t).back();
  for (int mask = 0; mask < (1 << t.num_edges()); ++mask) {
    std::vector<std::uint8_t> alive(t.num_edges());
    for (int e = 0; e < t.num_edges(); ++e) alive[e] = (mask >> e) & 1;
    EXPECT_LE(LaplacianSpectrum(t, alive).back(), base + 1e-12) << "mask " << mask;
  }
}

TEST(TopologyTest, RejectsBadEdges) {
  EXPECT_THROW(Topology(3, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(Topology(3, {{0, 1}, {1, 0}}), std::invalid_argument);
  EXPECT_THROW(Topology(3, {{0, 3}}), std::invalid_argument);
  // The first bad edge in list order is the one named, whatever its kind.
  const auto message = [](std::vector<Edge> edges) {
    try {
      Topology(4, std::move(edges));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_EQ(message({{0, 1}, {2, 3}, {1, 0}, {2, 2}}), "Topology: duplicate edge 2");
  EXPECT_EQ(message({{0, 1}, {2, 2}, {1, 0}}), "Topology: self-loop at edge 1");
  EXPECT_EQ(message({{0, 1}, {5, 5}, {1, 0}}), "Topology: edge 1 names an agent outside [0, 4)");
  EXPECT_EQ(message({{0, 1}, {1, 2}, {2, 1}, {1, 0}}), "Topology: duplicate edge 2");
  EXPECT_EQ(message({{0, 1}, {1, 2}, {3, 2}, {2, 3}, {1, 0}}), "Topology: duplicate edge 3");
}

}  // namespace
}  // namespace skein::core
