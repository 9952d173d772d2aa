// Throughput of the reference simulator: core::Simulator::Step() in agent-steps per second
// (items/s), for N = 4, 256, 4096 on a ring and on a random 6-regular graph, with the paper's
// settings: sigma = 0.2 s, t_m = 0.4 s (tau_m = 2, internal and channel delays uniform on
// {0, 1, 2}), Bernoulli links with p = 0.7, the consistent circle formation and K = [0.08, 0.13].
// The timed loop is Step() only: no observer, no summary, no I/O. items_per_second is per CPU
// second (Google Benchmark's default), so a busy machine inflates wall time but not the rate.
//
// Both graphs come from core::GenerateEdges (skein/core/topology_generator.h). The 6-regular graph
// is the union of six random perfect matchings (each adds one to every degree) drawn with
// SplitMix64 from the seed 0x5eed0006 (a matching that repeats an edge is redrawn), so it is the
// same graph on every machine; the numpy peer (bench/peer_numpy.py) builds it with its own copy of
// the algorithm. A 6-regular graph needs N >= 7; for smaller N the generator returns the complete
// graph (K4 at N = 4, degree 3).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "skein/core/simulator.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology_generator.h"

namespace skein::core {
namespace {

enum class Graph { kRing, kRegular6 };

// The ring, or the 6-regular graph with the generator's default seed kDefaultRandomRegularSeed
// (0x5eed0006, the numpy peer's GRAPH_SEED).
std::vector<Edge> MakeEdges(int n, Graph graph) {
  TopologyGeneratorSpec topology;
  if (graph == Graph::kRing) {
    topology.kind = TopologyGeneratorSpec::Kind::kRing;
  } else {
    topology.kind = TopologyGeneratorSpec::Kind::kRandomRegular;
    topology.degree = 6;
  }
  return GenerateEdges(n, topology);
}

SwarmSpec MakeSpec(int n, Graph graph) {
  SwarmSpec s;
  s.name = "bench";
  s.num_agents = n;
  s.sigma_s = 0.2;
  s.gains = {0.08, 0.13};
  s.edges = MakeEdges(n, graph);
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
