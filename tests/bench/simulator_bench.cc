// Throughput of the reference simulator: core::Simulator::Step() in agent-steps per second
// (items/s), for N = 4, 256, 4096 on a ring and on a random 6-regular graph, with the paper's
// settings: sigma = 0.2 s, t_m = 0.4 s (tau_m = 2, internal and channel delays uniform on
// {0, 1, 2}), Bernoulli links with p = 0.7, the consistent circle formation and K = [0.08, 0.13].
// The timed loop is Step() only: no observer, no summary, no I/O. items_per_second is per CPU
// second (Google Benchmark's default), so a busy machine inflates wall time but not the rate;
// the threaded, ensemble and Monte Carlo cases below use real time instead.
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
#include <memory>
#include <vector>

#include "skein/core/lyapunov.h"
#include "skein/core/simulator.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology_generator.h"

namespace skein::core {
namespace {

enum class Graph { kRing, kRegular6 };

// Steps of one timed flight (the paper's missions are about this long); see RunStepBenchmark.
constexpr std::int64_t kFlightSteps = 2000;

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

void RunStepBenchmark(benchmark::State& state, Graph graph, int threads = 1) {
  const int n = static_cast<int>(state.range(0));
  const SwarmSpec spec = MakeSpec(n, graph);
  auto sim = std::make_unique<Simulator>(spec, SimulatorOptions{.threads = threads});
  // Warm up past the initial function (t < tau_m) so the timed loop sees steady-state lookups.
  for (int t = 0; t < 8; ++t) sim->Step();
  std::int64_t flown = 0;
  for (auto _ : state) {
    const StepView& v = sim->Step();
    benchmark::DoNotOptimize(&v);
    benchmark::ClobberMemory();
    // Flights of kFlightSteps: after ~1e4 steps the converged vertical errors underflow to
    // subnormals, which makes every step ~4x slower and would make the rate depend on how long
    // Google Benchmark chooses to run.
    if (++flown == kFlightSteps) {
      state.PauseTiming();
      if (!AllFinite(sim->states())) {
        state.ResumeTiming();
        state.SkipWithError("state became non-finite");
        return;
      }
      sim = std::make_unique<Simulator>(spec, SimulatorOptions{.threads = threads});
      for (int t = 0; t < 8; ++t) sim->Step();
      flown = 0;
      state.ResumeTiming();
    }
  }
  if (!AllFinite(sim->states())) {
    state.SkipWithError("state became non-finite");
    return;
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["N"] = n;
  state.counters["edges"] = static_cast<double>(spec.edges.size());
  state.counters["threads"] = threads;
}

void BM_SimulatorStep_Ring(benchmark::State& state) { RunStepBenchmark(state, Graph::kRing); }
void BM_SimulatorStep_Regular6(benchmark::State& state) {
  RunStepBenchmark(state, Graph::kRegular6);
}

BENCHMARK(BM_SimulatorStep_Ring)->ArgName("N")->Arg(4)->Arg(256)->Arg(4096);
BENCHMARK(BM_SimulatorStep_Regular6)->ArgName("N")->Arg(4)->Arg(256)->Arg(4096);

// The threaded step on two threads (SimulatorOptions::threads = 2). Real time, not CPU time:
// items_per_second counts agent-steps per wall second, since two threads use two CPU seconds per
// second (UseRealTime); on a busy machine this rate drops with the load.
void BM_SimulatorStepThreads2_Ring(benchmark::State& state) {
  RunStepBenchmark(state, Graph::kRing, 2);
}
void BM_SimulatorStepThreads2_Regular6(benchmark::State& state) {
  RunStepBenchmark(state, Graph::kRegular6, 2);
}
BENCHMARK(BM_SimulatorStepThreads2_Ring)->ArgName("N")->Arg(4096)->Arg(65536)->UseRealTime();
BENCHMARK(BM_SimulatorStepThreads2_Regular6)->ArgName("N")->Arg(4096)->Arg(65536)->UseRealTime();
// The same large N on one thread, for the 2-thread speed-up.
BENCHMARK(BM_SimulatorStep_Ring)->ArgName("N")->Arg(65536)->UseRealTime();
BENCHMARK(BM_SimulatorStep_Regular6)->ArgName("N")->Arg(65536)->UseRealTime();

// EnsembleSimulator: R = 8 replicas of the N = 256 ring (Monte Carlo), agent-steps summed over
// replicas, on 1 and 2 threads (real time).
void BM_EnsembleStep_Ring256(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const SwarmSpec spec = MakeSpec(256, Graph::kRing);
  std::vector<std::uint64_t> seeds;
  for (int r = 0; r < 8; ++r) seeds.push_back(spec.seed + static_cast<std::uint64_t>(r));
  EnsembleSimulator ens(spec, seeds, {.threads = threads});
  for (int t = 0; t < 8; ++t) ens.Step();
  for (auto _ : state) {
    const std::span<const StepView> v = ens.Step();
    benchmark::DoNotOptimize(v.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * 256 * static_cast<std::int64_t>(seeds.size()));
  state.counters["threads"] = threads;
}
BENCHMARK(BM_EnsembleStep_Ring256)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime();

// The Lyapunov Monte Carlo (EstimateLyapunovExponent) of the paper's swarm (N = 4 ring,
// p = 0.7, tau_m = 2 uniform): 8 runs x 5000 steps on 1 and 2 threads (real time); items are
// run-steps.
void BM_LyapunovMonteCarlo(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  SwarmSpec spec = MakeSpec(4, Graph::kRing);
  const Topology topology(spec.num_agents, spec.edges);
  for (auto _ : state) {
    const LyapunovEstimate e = EstimateLyapunovExponent(spec, topology, 8, 5000, 1, {}, threads);
    benchmark::DoNotOptimize(e.exponent);
  }
  state.SetItemsProcessed(state.iterations() * 8 * 5000);
  state.counters["threads"] = threads;
}
BENCHMARK(BM_LyapunovMonteCarlo)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The same 8 runs x 5000 steps stepped by EnsembleSimulator instead, on one thread: the paper's
// swarm with zero references (offsets formation at the origin, no deployment), so that its states
// are the error system's, three axes at once, and each step's squared norm is summed as the
// estimate needs. A lower bound on that path's cost (it leaves out the renormalisation), against
// BM_LyapunovMonteCarlo/threads:1 in the same run; it is why EstimateLyapunovExponent keeps its
// matrix-free products (README, Benchmarks). Items are run-steps; one thread.
void BM_LyapunovOnEnsemble(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  SwarmSpec spec = MakeSpec(4, Graph::kRing);
  spec.formation.kind = FormationSpec::Kind::kOffsets;
  spec.formation.offsets.assign(4, Vec3{0.0, 0.0, 0.0});
  spec.initial.velocity_range_mps = 1.0;
  std::vector<std::uint64_t> seeds;
  for (int r = 0; r < 8; ++r) seeds.push_back(spec.seed + static_cast<std::uint64_t>(r));
  for (auto _ : state) {
    EnsembleSimulator ensemble(spec, seeds, {.threads = threads});
    double log_norms = 0.0;
    for (int t = 0; t < 5000; ++t) {
      for (const StepView& v : ensemble.Step()) {
        double squared = 0.0;
        for (const AgentState& a : v.states) {
          for (int k = 0; k < 3; ++k) squared += a.pos[k] * a.pos[k] + a.vel[k] * a.vel[k];
        }
        log_norms += std::log(squared);
      }
    }
    benchmark::DoNotOptimize(log_norms);
  }
  state.SetItemsProcessed(state.iterations() * 8 * 5000);
  state.counters["threads"] = threads;
}
BENCHMARK(BM_LyapunovOnEnsemble)
    ->ArgName("threads")
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skein::core
