#pragma once
/// @file
/// The paper's Algorithm 1 (Section III-B) for tau_m, exactly as printed; it is randomised, so it
/// is run many times and reported as a histogram.

#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "skein/core/mean_square.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

struct Algorithm1Options {
  int n = 50;        ///< product length n (the paper's n = 50)
  int tau_cap = 30;  ///< safety cap on tau_m (not in the paper)
  int runs = 100;
  std::uint64_t seed = 1;
  ScanDelayLaws laws = ScanDelayLaws::kAllUniform;
  std::function<void(const std::string&)> progress;
};

/// One run of Algorithm 1 as printed:
///
///     tau_m = 0, n = 50, T = 0
///     while tau_m >= 0:
///       T = T + 1
///       for i = 1..n: draw the alive links and a delay in {0..tau_m} per channel (and per agent);
///                     compute Phi_11^i and Phi_11^(i+1)
///       if ||Phi_11^(n+1)||_inf < ||Phi_11^n||_inf:
///         if T == 1: tau_m = tau_m + 1, T = 0   else: break
///       else: tau_m = tau_m - 1
///     return tau_m
///
/// Interpretation (the printed recursion is ambiguous): Phi_11^i is the top-left 2N x 2N block of
/// the product Phi(i) ... Phi(1) of freshly drawn random matrices Phi(t) (Eq. 14, one axis), with
/// n + 1 fresh draws per pass of the while loop; the draws are those of NetworkProcess under the
/// scan delay laws at the current tau_m (mean_square.h). It can return -1. If tau_m would exceed
/// options.tau_cap the run stops there and reports `capped`.
struct Algorithm1Run {
  int tau_m = 0;
  bool capped = false;
  int passes = 0;  ///< passes of the while loop
};
Algorithm1Run RunAlgorithm1Once(const SwarmSpec& spec, const Topology& topology, std::uint64_t seed,
                                const Algorithm1Options& options);

struct Algorithm1Result {
  int runs = 0;
  std::map<int, int> histogram;  ///< returned tau_m -> number of runs
  int cap_hits = 0;
  std::string note;  ///< states that the procedure is random
};

/// options.runs independent runs; run r uses the seed Draw(MakeStepKey(seed, 0), kAlgorithm1, r).
Algorithm1Result RunAlgorithm1(const SwarmSpec& spec, const Topology& topology,
                               const Algorithm1Options& options = {});

}  // namespace skein::core
