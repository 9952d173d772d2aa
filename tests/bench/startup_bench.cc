// Start-up against stepping, in one run, at N = 4096 (ring, and the random 6-regular graph of the
// simulator benchmark): what skein-sim and skein-agent do before the first step — the scenario
// (config/scale_ring_4096.yaml; the 6-regular graph replaces its edges), the gain gate
// (core::CheckDelayFreeStability), the sparse enclosure of lambda_top with its Lanczos lower
// bound, the Simulator's construction — next to 500 Simulator::Step() calls (the 500-step run the
// issue timed). The dense spectrum the gate used before (AnalyzeDelayFree at every N) is timed at
// N = 256 and 1024 only: at 4096 it takes about 17 s.

#include <benchmark/benchmark.h>

#include <string>

#include "skein/config/load.h"
#include "skein/core/gain_gate.h"
#include "skein/core/simulator.h"
#include "skein/core/spectral_bound.h"
#include "skein/core/stability.h"
#include "skein/core/topology_generator.h"

namespace skein::core {
namespace {

const std::string kRingConfig = SKEIN_CONFIG_DIR "/scale_ring_4096.yaml";

// The 4096-ring scenario, at N agents; graph 1 swaps in the random 6-regular graph.
SwarmSpec Scenario(int n, int graph) {
  SwarmSpec spec = config::LoadSwarmSpec(kRingConfig);
  TopologyGeneratorSpec t;
  t.kind =
      graph == 0 ? TopologyGeneratorSpec::Kind::kRing : TopologyGeneratorSpec::Kind::kRandomRegular;
  t.degree = 6;
  spec.num_agents = n;
  spec.edges = GenerateEdges(n, t);
  return spec;
}

void SetLabel(benchmark::State& state, int graph) {
  state.SetLabel(graph == 0 ? "ring" : "regular6");
  state.counters["N"] = static_cast<double>(state.range(0));
}

// The whole start-up of skein-sim before its first step: load (and generate the graph), gate,
// Simulator construction.
void BM_Startup_LoadGateConstruct(benchmark::State& state) {
  const int graph = static_cast<int>(state.range(1));
  for (auto _ : state) {
    const SwarmSpec spec = Scenario(static_cast<int>(state.range(0)), graph);
    const DelayFreeVerdict v = CheckDelayFreeStability(spec);
    if (!v.stable) state.SkipWithError("the benchmark's gains must pass the gate");
    Simulator sim(spec);
    benchmark::DoNotOptimize(&sim);
  }
  SetLabel(state, graph);
}

void BM_Startup_GainGate(benchmark::State& state) {
  const SwarmSpec spec =
      Scenario(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    const DelayFreeVerdict v = CheckDelayFreeStability(spec);
    benchmark::DoNotOptimize(v.stable);
  }
  SetLabel(state, static_cast<int>(state.range(1)));
}

// The full enclosure (with Lanczos), as an unstable or undecided gate and the report compute it.
void BM_Startup_EncloseLambdaTop(benchmark::State& state) {
  const SwarmSpec spec =
      Scenario(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const Topology topology(spec.num_agents, spec.edges);
  for (auto _ : state) {
    const LambdaTopEnclosure e = EncloseLambdaTop(topology);
    benchmark::DoNotOptimize(e.lower);
    state.counters["lower"] = e.lower;
    state.counters["upper"] = e.upper;
    state.counters["lanczos_steps"] = e.lanczos_steps;
  }
  SetLabel(state, static_cast<int>(state.range(1)));
}

// The gate's work before this change: the dense spectrum at every N.
void BM_Startup_DenseDelayFree(benchmark::State& state) {
  const SwarmSpec spec =
      Scenario(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const Topology topology(spec.num_agents, spec.edges);
  for (auto _ : state) {
    const DelayFreeReport r = AnalyzeDelayFree(spec, topology, kMaxAgents);
    benchmark::DoNotOptimize(r.jury_stable);
  }
  SetLabel(state, static_cast<int>(state.range(1)));
}

// The peer: 500 steps of the same scenario (skein-sim's stepping for --steps 500).
void BM_Startup_Peer500Steps(benchmark::State& state) {
  const SwarmSpec spec =
      Scenario(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    state.PauseTiming();
    Simulator sim(spec);
    state.ResumeTiming();
    for (int s = 0; s < 500; ++s) benchmark::DoNotOptimize(&sim.Step());
  }
  SetLabel(state, static_cast<int>(state.range(1)));
}

BENCHMARK(BM_Startup_LoadGateConstruct)
    ->ArgNames({"N", "graph"})
    ->Args({4096, 0})
    ->Args({4096, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Startup_GainGate)
    ->ArgNames({"N", "graph"})
    ->Args({4096, 0})
    ->Args({4096, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Startup_EncloseLambdaTop)
    ->ArgNames({"N", "graph"})
    ->Args({4096, 0})
    ->Args({4096, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Startup_DenseDelayFree)
    ->ArgNames({"N", "graph"})
    ->Args({256, 0})
    ->Args({1024, 0})
    ->Args({1024, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Startup_Peer500Steps)
    ->ArgNames({"N", "graph"})
    ->Args({4096, 0})
    ->Args({4096, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skein::core
