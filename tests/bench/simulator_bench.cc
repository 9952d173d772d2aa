// Throughput of the reference simulator: core::Simulator::Step() in agent-steps per second
// (items/s), for N = 4, 256, 4096 on a ring and on a random 6-regular graph, with the paper's
// settings: sigma = 0.2 s, t_m = 0.4 s (tau_m = 2, internal and channel delays uniform on
// {0, 1, 2}), Bernoulli links with p = 0.7, the consistent circle formation and K = [0.08, 0.13].
// The timed loop is Step() only: no observer, no summary, no I/O. items_per_second is per CPU
// second (Google Benchmark's default), so a busy machine inflates wall time but not the rate.
//
// The 6-regular graph is the union of six random perfect matchings (each adds one to every degree)
// drawn with SplitMix64 (a matching that repeats an edge is redrawn), so it is the same graph on
// every machine; the numpy peer (bench/peer_numpy.py) builds it with the same algorithm. A
// 6-regular graph needs N >= 7; for smaller N the builder returns the complete graph (K4 at N = 4,
// degree 3).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "skein/core/random.h"
#include "skein/core/simulator.h"
#include "skein/core/swarm_spec.h"

namespace skein::core {
namespace {

constexpr std::uint64_t kGraphSeed = 0x5eed0006;
constexpr int kMatchings = 6;

std::vector<Edge> MakeRing(int n) {
  std::vector<Edge> edges;
  if (n == 2) return {{0, 1}};
  for (int i = 0; i < n; ++i) edges.push_back({i, (i + 1) % n});
  return edges;
}

std::vector<Edge> MakeComplete(int n) {
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) edges.push_back({i, j});
  }
  return edges;
}

/// Union of kMatchings random perfect matchings without repeated edges (N even, N >= 8).
/// Draw k of the generator is SplitMix64(SplitMix64(kGraphSeed) + k); a matching is a Fisher-Yates
/// shuffle (j = ToIndex(draw, i + 1) for i = N-1 .. 1) paired as (perm[2m], perm[2m+1]).
std::vector<Edge> MakeRegular6(int n) {
  if (n <= kMatchings + 1) return MakeComplete(n);
  if (n % 2 != 0) throw std::invalid_argument("MakeRegular6: N must be even");
  const std::uint64_t base = SplitMix64(kGraphSeed);
  std::uint64_t counter = 0;
  std::set<std::pair<int, int>> seen;
  std::vector<Edge> edges;
  std::vector<int> perm(n);
  for (int m = 0; m < kMatchings; ++m) {
    for (int attempt = 0;; ++attempt) {
      if (attempt > 100000) throw std::runtime_error("MakeRegular6: no matching found");
      for (int i = 0; i < n; ++i) perm[i] = i;
      for (int i = n - 1; i > 0; --i) {
        const int j = ToIndex(SplitMix64(base + counter++), i + 1);
        std::swap(perm[i], perm[j]);
      }
      std::vector<std::pair<int, int>> pairs;
      bool ok = true;
      for (int k = 0; k < n && ok; k += 2) {
        const std::pair<int, int> e{std::min(perm[k], perm[k + 1]), std::max(perm[k], perm[k + 1])};
        ok = seen.count(e) == 0;
        pairs.push_back(e);
      }
      if (!ok) continue;
      for (const auto& e : pairs) {
        seen.insert(e);
        edges.push_back({e.first, e.second});
      }
      break;
    }
  }
  std::sort(edges.begin(), edges.end(),
            [](const Edge& a, const Edge& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  return edges;
}

enum class Graph { kRing, kRegular6 };

SwarmSpec MakeSpec(int n, Graph graph) {
  SwarmSpec s;
  s.name = "bench";
  s.num_agents = n;
  s.sigma_s = 0.2;
  s.gains = {0.08, 0.13};
  s.edges = graph == Graph::kRing ? MakeRing(n) : MakeRegular6(n);
  s.link.kind = LinkModelSpec::Kind::kBernoulli;
  s.link.p = 0.7;
  s.delays.t_m_s = 0.4;
  s.delays.internal_default.kind = DelaySpec::Kind::kUniform;
  s.delays.channel_default.kind = DelaySpec::Kind::kUniform;
  s.formation.kind = FormationSpec::Kind::kCircleConsistent;
  s.formation.radius_m = 1.0;
  s.formation.period_steps = 48;
  s.initial.kind = InitialStateSpec::Kind::kRandom;
  s.initial.position_range_m = 5.0;
  s.seed = 20240601;
  return s;
}

bool AllFinite(const std::vector<AgentState>& states) {
  return std::all_of(states.begin(), states.end(), [](const AgentState& a) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(a.pos[k]) || !std::isfinite(a.vel[k])) return false;
    }
    return true;
  });
}

void RunStepBenchmark(benchmark::State& state, Graph graph) {
  const int n = static_cast<int>(state.range(0));
  const SwarmSpec spec = MakeSpec(n, graph);
  Simulator sim(spec);
  // Warm up past the initial function (t < tau_m) so the timed loop sees steady-state lookups.
  for (int t = 0; t < 8; ++t) sim.Step();
  for (auto _ : state) {
    const StepView& v = sim.Step();
    benchmark::DoNotOptimize(&v);
    benchmark::ClobberMemory();
  }
  if (!AllFinite(sim.states())) {
    state.SkipWithError("state became non-finite");
    return;
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["N"] = n;
  state.counters["edges"] = static_cast<double>(spec.edges.size());
}

void BM_SimulatorStep_Ring(benchmark::State& state) { RunStepBenchmark(state, Graph::kRing); }
void BM_SimulatorStep_Regular6(benchmark::State& state) {
  RunStepBenchmark(state, Graph::kRegular6);
}

BENCHMARK(BM_SimulatorStep_Ring)->ArgName("N")->Arg(4)->Arg(256)->Arg(4096);
BENCHMARK(BM_SimulatorStep_Regular6)->ArgName("N")->Arg(4)->Arg(256)->Arg(4096);

}  // namespace
}  // namespace skein::core
