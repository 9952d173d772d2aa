// Time of skein-analyze's parts on the paper's scenario (config/paper_switching_tau2.yaml: N = 4
// ring, sigma = 0.2 s, K = [0.08, 0.13], p = 0.7, delays uniform on {0..tau_m}), with the options
// skein-analyze uses by default:
//
//   BM_Analysis_DelayFree                Theorem 1, Jury, the mode radii over all 16 subgraphs
//   BM_Analysis_ConstantDelayMargin/c    the worst-case constant-delay margin of one delay class
//                                        (0 internal, 1 channel, 2 both), tau cap 8, budget 1e5
//   BM_Analysis_MeanSquareRadius/tau_m   rho(T) of Q -> E[Phi Q Phi^T] at one delay bound
//   BM_Analysis_MeanSquareScan           the scan tau_m = 0..12 (skein-analyze's mean_square part)
//
// DoNotOptimize takes addresses: with GCC 12 -O2, Debian's Google Benchmark 1.7.1 DoNotOptimize on
// a double lvalue (its "+m,r" asm constraint) left garbage in that double.
//
// Run them alone with --benchmark_filter=Analysis (about 6 s). The labels and counters give the
// results (margins, rho), so a faster run that computes something else shows.

#include <benchmark/benchmark.h>

#include <string>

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

BENCHMARK(BM_Analysis_DelayFree)->Unit(benchmark::kMicrosecond);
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
