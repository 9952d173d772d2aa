// Time of skein-analyze's parts on the paper's scenario (config/paper_switching_tau2.yaml: N = 4
// ring, sigma = 0.2 s, K = [0.08, 0.13], p = 0.7, delays uniform on {0..tau_m}), with the options
// skein-analyze uses by default:
//
//   BM_Analysis_DelayFree                Theorem 1, Jury, the mode radii over all 16 subgraphs
//   BM_Analysis_ConstantDelayMargin/c    the worst-case constant-delay margin of one delay class
//                                        (0 internal, 1 channel, 2 both), tau cap 8, budget 1e5
//   BM_Analysis_MeanSquareRadius/tau_m   rho(T) of Q -> E[Phi Q Phi^T] at one delay bound
//   BM_Analysis_MeanSquareScan           the scan tau_m = 0..12 (skein-analyze's mean_square part)
//   BM_Analysis_RingMeanSquareRadius     rho(T) on an N-ring, ring Fourier path vs general path
//   BM_Analysis_RingConstantDelayMargin  one class's margin on an N-ring, structured vs full rho
//
// DoNotOptimize takes addresses: with GCC 12 -O2, Debian's Google Benchmark 1.7.1 DoNotOptimize on
// a double lvalue (its "+m,r" asm constraint) left garbage in that double.
//
// Run them alone with --benchmark_filter=Analysis (about 20 s). The labels and counters give the
// results (margins, rho), so a faster run that computes something else shows.

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "skein/config/load.h"
#include "skein/core/delay_margin.h"
#include "skein/core/mean_square.h"
#include "skein/core/stability.h"
#include "skein/core/topology.h"

namespace skein::core {
namespace {

const SwarmSpec& PaperSpec() {
  static const SwarmSpec spec =
      config::LoadSwarmSpec(SKEIN_CONFIG_DIR "/paper_switching_tau2.yaml");
  return spec;
}

const Topology& PaperTopology() {
  static const Topology topology(PaperSpec().num_agents, PaperSpec().edges);
  return topology;
}

void BM_Analysis_DelayFree(benchmark::State& state) {
  for (auto _ : state) {
    const DelayFreeReport r = AnalyzeDelayFree(PaperSpec(), PaperTopology());
    benchmark::DoNotOptimize(&r);
  }
}

void BM_Analysis_ConstantDelayMargin(benchmark::State& state) {
  const auto delay_class = static_cast<DelayClass>(state.range(0));
  DelayMarginOptions options;  // as skein-analyze: --tau-cap 8 --exhaustive-budget 1e5
  options.tau_cap = 8;
  options.exhaustive_budget = 1e5;
  options.seed = PaperSpec().seed;
  int margin = 0;
  for (auto _ : state) {
    margin = CalcConstantDelayMargin(PaperTopology(), PaperSpec().gains, PaperSpec().sigma_s,
                                     delay_class, options)
                 .margin;
    benchmark::DoNotOptimize(margin);
  }
  state.SetLabel(DelayClassName(delay_class) + ", margin " + std::to_string(margin));
}

void BM_Analysis_MeanSquareRadius(benchmark::State& state) {
  const int tau_m = static_cast<int>(state.range(0));
  const SwarmSpec spec = MakeDelayScanSpec(PaperSpec(), tau_m, ScanDelayLaws::kAllUniform);
  MeanSquareRadius r;
  for (auto _ : state) {
    r = CalcMeanSquareRadius(spec, PaperTopology());
    benchmark::DoNotOptimize(&r);  // not r.radius: see the file comment
  }
  state.SetLabel(r.method + ", dim " + std::to_string(r.dimension));
  state.counters["rho"] = r.radius;
}

void BM_Analysis_MeanSquareScan(benchmark::State& state) {
  MeanSquareOptions options;  // as skein-analyze: --mean-square-cap 12 --dense-limit 700
  options.tau_cap = 12;
  options.dense_limit = 700;
  int margin = 0;
  for (auto _ : state) {
    margin = ScanMeanSquare(PaperSpec(), PaperTopology(), options).margin;
    benchmark::DoNotOptimize(margin);
  }
  state.counters["margin"] = margin;
}

// The mean-square radius at one tau_m on an N-ring (the paper's gains, p = 0.7, delays uniform on
// {0..tau_m}), by the ring Fourier path (general = 0) or the general reduced + automorphism path
// (general = 1, dense up to --dense-limit 700, Arnoldi beyond), the in-run peer.
void BM_Analysis_RingMeanSquareRadius(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int tau_m = static_cast<int>(state.range(1));
  const bool general = state.range(2) != 0;
  SwarmSpec base = PaperSpec();
  base.num_agents = n;
  base.edges.clear();
  for (int i = 0; i < n; ++i) base.edges.push_back({i, (i + 1) % n});
  const SwarmSpec spec = MakeDelayScanSpec(base, tau_m, ScanDelayLaws::kAllUniform);
  const Topology topology(n, spec.edges);
  MeanSquareOptions options;
  options.use_structure = !general;
  MeanSquareRadius r;
  for (auto _ : state) {
    r = CalcMeanSquareRadius(spec, topology, options);
    benchmark::DoNotOptimize(&r);
  }
  state.SetLabel(r.method + ", dim " + std::to_string(r.dimension) +
                 (r.converged ? "" : ", NOT converged"));
  state.counters["rho"] = r.radius;
}

// The constant-delay margin of one class on an N-ring with the structured rho (per-mode for equal
// delays, compact companion otherwise; general = 0) or the full companion (general = 1).
void BM_Analysis_RingConstantDelayMargin(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto delay_class = static_cast<DelayClass>(state.range(1));
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i) edges.push_back({i, (i + 1) % n});
  const Topology topology(n, edges);
  DelayMarginOptions options;
  options.tau_cap = 8;
  options.exhaustive_budget = 1e5;
  options.seed = PaperSpec().seed;
  options.use_structure = state.range(2) == 0;
  int margin = 0;
  for (auto _ : state) {
    margin = CalcConstantDelayMargin(topology, PaperSpec().gains, PaperSpec().sigma_s, delay_class,
                                     options)
                 .margin;
    benchmark::DoNotOptimize(margin);
  }
  state.SetLabel(DelayClassName(delay_class) + ", margin " + std::to_string(margin));
}

BENCHMARK(BM_Analysis_DelayFree)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Analysis_RingMeanSquareRadius)
    ->ArgNames({"N", "tau_m", "general"})
    ->Args({16, 4, 0})
    ->Args({16, 4, 1})
    ->Args({64, 4, 0})
    ->Args({64, 4, 1})
    ->Args({64, 12, 0})
    ->Args({256, 12, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Analysis_RingConstantDelayMargin)
    ->ArgNames({"N", "class", "general"})
    ->Args({16, 0, 0})
    ->Args({16, 0, 1})
    ->Args({64, 0, 0})
    ->Args({64, 0, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Analysis_ConstantDelayMargin)
    ->ArgName("class")
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Analysis_MeanSquareRadius)
    ->ArgName("tau_m")
    ->Arg(2)
    ->Arg(12)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Analysis_MeanSquareScan)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skein::core
