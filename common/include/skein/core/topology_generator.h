#pragma once
/// @file
/// Base-graph generators (ring, complete, grid/torus, random regular), so that a large scenario
/// names its topology instead of listing every edge. Pure and deterministic: the same spec gives
/// the same edge list, in the same order, on every machine.

#include <cstdint>
#include <vector>

#include "skein/core/swarm_spec.h"

namespace skein::core {

/// The default seed of the random regular generator: the graph seed of the benchmarks
/// (tests/bench/simulator_bench.cc, bench/peer_numpy.py), so that degree 6 with the default seed
/// is the benchmarks' 6-regular graph.
inline constexpr std::uint64_t kDefaultRandomRegularSeed = 0x5eed0006;
/// The largest degree of the random regular generator. For N >> d, a shuffle is accepted as
/// matching m + 1 (after m) with a probability of about exp(-m/2), so d = 16 takes some 5000
/// shuffles in all and larger degrees soon become impractical.
inline constexpr int kMaxRandomRegularDegree = 16;
/// The largest N of the complete generator (33.5 million edges), so that a typo cannot allocate
/// gigabytes.
inline constexpr int kMaxCompleteAgents = 8192;
/// Shuffles tried for one matching before the random regular generator gives up.
inline constexpr int kMaxShufflesPerMatching = 100000;

/// Which base graph to generate on N agents (0-based indices), and its parameters.
///
/// - kRing: edges {i, (i+1) mod N} for i = 0..N-1, in that order (the last one is {N-1, 0}).
///   N = 2 gives the single edge {0, 1}; N = 1 gives no edges. |E| = N for N >= 3.
/// - kComplete: every {i, j} with i < j, ordered by i then j. |E| = N(N-1)/2.
/// - kGrid: rows x cols = N agents, agent (r, c) at index r * cols + c (row-major), each linked to
///   its right (r, c+1) and lower (r+1, c) neighbour. With `wrap` (a torus) the last column links
///   to column 0 and the last row to row 0, except where that would repeat an edge: a dimension
///   of 2 wraps onto the edge that already exists and a dimension of 1 has no edges along it, so
///   each row (column) is a ring of cols (rows) agents as kRing builds it. Order: agents by index;
///   for each agent its right edge, then its lower edge. |E| = rows (cols-1) + (rows-1) cols
///   without wrap; rows R(cols) + cols R(rows) with wrap, R(1) = 0, R(2) = 1, R(n) = n for n >= 3.
/// - kRandomRegular: the union of d = `degree` random perfect matchings with no edge repeated.
///   Each matching adds one to every degree, so every agent has degree d; |E| = N d / 2 and N
///   must be even. Draw k (k = 0, 1, 2, ... over the whole generation, rejected shuffles
///   included) is SplitMix64(SplitMix64(seed) + k), uint64 wrap-around. A matching is a
///   Fisher-Yates shuffle of perm = [0, 1, ..., N-1]: for i = N-1 down to 1,
///   j = ToIndex(next draw, i + 1) and swap(perm[i], perm[j]) (skein/core/random.h); then the
///   pairs {perm[2m], perm[2m+1]} for m = 0..N/2-1. If any pair is already an edge, the whole
///   shuffle is rejected and the next N-1 draws make a new one. The edges of all d matchings are
///   returned as {min, max}, sorted by i then j. For N <= d + 1 the result is instead the
///   complete graph K_N, for any N and without draws: its degree N-1 is d only for N = d + 1,
///   and the 6-regular benchmark graph at N = 4 is K4.
struct TopologyGeneratorSpec {
  enum class Kind { kRing, kComplete, kGrid, kRandomRegular };
  Kind kind = Kind::kRing;
  int rows = 0;       ///< kGrid: number of rows, >= 1, rows * cols = N
  int cols = 0;       ///< kGrid: number of columns, >= 1
  bool wrap = false;  ///< kGrid: link the last row/column to the first (a torus)
  int degree = 6;     ///< kRandomRegular: d, 1..kMaxRandomRegularDegree
  std::uint64_t seed = kDefaultRandomRegularSeed;  ///< kRandomRegular: the draws' seed
};

/// The edges of the base graph `spec` on `num_agents` agents (0-based, no self-loops, no
/// duplicates), in the order documented on TopologyGeneratorSpec.
/// @pre num_agents >= 1.
/// @throws std::invalid_argument if num_agents < 1; for kComplete if num_agents exceeds
///   kMaxCompleteAgents; for kGrid if rows < 1, cols < 1 or rows * cols != num_agents; for
///   kRandomRegular if degree is outside [1, kMaxRandomRegularDegree], or if num_agents is odd
///   and greater than degree + 1 (a perfect matching needs an even N). The message starts with
///   the kind ("grid: ...", "random_regular: ...").
/// @throws std::runtime_error for kRandomRegular if kMaxShufflesPerMatching shuffles in a row all
///   repeat an edge (likely when d is close to N; another seed may succeed).
std::vector<Edge> GenerateEdges(int num_agents, const TopologyGeneratorSpec& spec);

}  // namespace skein::core
