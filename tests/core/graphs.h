#pragma once
// Base graphs written out edge by edge (independent of core::GenerateEdges), and a spectrum check,
// for the topology and stability tests.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core::testing {

/// The cycle 0-1-...-(n-1)-0.
inline std::vector<Edge> RingEdges(int n) {
  std::vector<Edge> e;
  for (int i = 0; i < n; ++i) e.push_back({i, (i + 1) % n});
  return e;
}
inline Topology RingTopology(int n) { return Topology(n, RingEdges(n)); }

/// The path 0-1-...-(n-1).
inline std::vector<Edge> PathEdges(int n) {
  std::vector<Edge> e;
  for (int i = 0; i + 1 < n; ++i) e.push_back({i, i + 1});
  return e;
}

/// Every pair of n agents.
inline std::vector<Edge> CompleteEdges(int n) {
  std::vector<Edge> e;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) e.push_back({i, j});
  }
  return e;
}

/// Agent 0 joined to each of agents 1..leaves (leaves + 1 agents).
inline std::vector<Edge> StarEdges(int leaves) {
  std::vector<Edge> e;
  for (int k = 1; k <= leaves; ++k) e.push_back({0, k});
  return e;
}

/// got (ascending) equals want (any order) within tol per eigenvalue.
inline void ExpectSpectrum(std::vector<double> want, const std::vector<double>& got, double tol) {
  std::sort(want.begin(), want.end());
  ASSERT_EQ(want.size(), got.size());
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(got[k], want[k], tol) << "k = " << k;
}

}  // namespace skein::core::testing
