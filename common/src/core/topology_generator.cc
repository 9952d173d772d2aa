#include "skein/core/topology_generator.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "skein/core/random.h"

namespace skein::core {
namespace {

std::vector<Edge> RingEdges(int n) {
  if (n == 1) return {};
  if (n == 2) return {{0, 1}};
  std::vector<Edge> edges;
  edges.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) edges.push_back({i, (i + 1) % n});
  return edges;
}

std::vector<Edge> CompleteEdges(int n) {
  if (n > kMaxCompleteAgents) {
    throw std::invalid_argument("complete: num_agents must be <= " +
                                std::to_string(kMaxCompleteAgents) + ", got " + std::to_string(n));
  }
  std::vector<Edge> edges;
  edges.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n - 1) / 2);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) edges.push_back({i, j});
  }
  return edges;
}

// The neighbour one step further along a line (or ring, with wrap) of `length` agents, or -1 if
// that edge does not exist or, on a ring of 2, is the one already made from the other end.
int NextAlong(int position, int length, bool wrap) {
  if (position + 1 < length) return position + 1;
  if (wrap && length >= 3) return 0;
  return -1;
}

std::vector<Edge> GridEdges(int n, int rows, int cols, bool wrap) {
  if (rows < 1 || cols < 1) {
    throw std::invalid_argument("grid: rows and cols must be >= 1, got rows = " +
                                std::to_string(rows) + ", cols = " + std::to_string(cols));
  }
  if (static_cast<std::int64_t>(rows) * cols != n) {
    throw std::invalid_argument("grid: rows x cols = " + std::to_string(rows) + " x " +
                                std::to_string(cols) + " = " +
                                std::to_string(static_cast<std::int64_t>(rows) * cols) +
                                ", but num_agents = " + std::to_string(n));
  }
  std::vector<Edge> edges;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int agent = r * cols + c;
      if (const int right = NextAlong(c, cols, wrap); right >= 0) {
        edges.push_back({agent, r * cols + right});
      }
      if (const int below = NextAlong(r, rows, wrap); below >= 0) {
        edges.push_back({agent, below * cols + c});
      }
    }
  }
  return edges;
}

// The union of `degree` random perfect matchings, as documented on TopologyGeneratorSpec.
std::vector<Edge> RandomRegularEdges(int n, int degree, std::uint64_t seed) {
  if (degree < 1 || degree > kMaxRandomRegularDegree) {
    throw std::invalid_argument("random_regular: degree must be in [1, " +
                                std::to_string(kMaxRandomRegularDegree) + "], got " +
                                std::to_string(degree));
  }
  if (n <= degree + 1) return CompleteEdges(n);
  if (n % 2 != 0) {
    throw std::invalid_argument(
        "random_regular: num_agents must be even (a union of perfect matchings), got " +
        std::to_string(n));
  }
  const std::uint64_t base = SplitMix64(seed);
  std::uint64_t counter = 0;
  // neighbours[a]: the agents already linked to a (at most degree of them).
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(n));
  const auto linked = [&](int a, int b) {
    const std::vector<int>& list = neighbours[static_cast<std::size_t>(a)];
    return std::find(list.begin(), list.end(), b) != list.end();
  };
  std::vector<int> perm(static_cast<std::size_t>(n));
  std::vector<Edge> edges;
  edges.reserve(static_cast<std::size_t>(n) / 2 * static_cast<std::size_t>(degree));
  for (int matching = 0; matching < degree; ++matching) {
    bool accepted = false;
    for (int shuffle = 0; shuffle < kMaxShufflesPerMatching && !accepted; ++shuffle) {
      std::iota(perm.begin(), perm.end(), 0);
      for (int i = n - 1; i > 0; --i) {
        const int j = ToIndex(SplitMix64(base + counter++), i + 1);
        std::swap(perm[static_cast<std::size_t>(i)], perm[static_cast<std::size_t>(j)]);
      }
      accepted = true;
      for (int k = 0; k < n && accepted; k += 2) {
        accepted =
            !linked(perm[static_cast<std::size_t>(k)], perm[static_cast<std::size_t>(k) + 1]);
      }
    }
    if (!accepted) {
      throw std::runtime_error("random_regular: no perfect matching without a repeated edge in " +
                               std::to_string(kMaxShufflesPerMatching) + " shuffles (matching " +
                               std::to_string(matching + 1) + " of " + std::to_string(degree) +
                               "); try another seed or a smaller degree");
    }
    for (int k = 0; k < n; k += 2) {
      const int a = perm[static_cast<std::size_t>(k)];
      const int b = perm[static_cast<std::size_t>(k) + 1];
      neighbours[static_cast<std::size_t>(a)].push_back(b);
      neighbours[static_cast<std::size_t>(b)].push_back(a);
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(edges.begin(), edges.end(),
            [](const Edge& x, const Edge& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
  return edges;
}

}  // namespace

std::vector<Edge> GenerateEdges(int num_agents, const TopologyGeneratorSpec& spec) {
  if (num_agents < 1) {
    throw std::invalid_argument("topology generator: need at least one agent, got " +
                                std::to_string(num_agents));
  }
  using K = TopologyGeneratorSpec::Kind;
  switch (spec.kind) {
    case K::kRing:
      return RingEdges(num_agents);
    case K::kComplete:
      return CompleteEdges(num_agents);
    case K::kGrid:
      return GridEdges(num_agents, spec.rows, spec.cols, spec.wrap);
    case K::kRandomRegular:
      return RandomRegularEdges(num_agents, spec.degree, spec.seed);
  }
  throw std::invalid_argument("topology generator: unknown kind");
}

}  // namespace skein::core
