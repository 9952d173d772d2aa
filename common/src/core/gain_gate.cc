#include "skein/core/gain_gate.h"

#include <sstream>

#include "skein/core/spectral_bound.h"
#include "skein/core/stability.h"
#include "skein/core/topology.h"

namespace skein::core {

DelayFreeVerdict CheckDelayFreeStability(const SwarmSpec& spec) {
  const Topology topology(spec.num_agents, spec.edges);
  DelayFreeVerdict v;
  // O(N · degree) first, at every N: gains in the Jury region at an upper bound on lambda_top are
  // in it at lambda_top (the region shrinks as lambda_top grows), which is the dense verdict.
  EnclosureOptions upper_only;
  upper_only.max_lanczos_steps = 0;
  if (CheckJury(spec.gains, spec.sigma_s, EncloseLambdaTop(topology, upper_only).upper)) {
    v.stable = true;
    return v;
  }
  const DelayFreeReport report = AnalyzeDelayFree(spec, topology);
  v.stable = report.jury_stable;
  v.undecided = report.jury_verdict == JuryVerdict::kUndecided;
  if (v.stable) return v;
  const ModeSet& m = report.modes;
  const bool sparse = m.top_method == ModeSet::TopMethod::kSparseEnclosure;
  std::ostringstream os;
  if (v.undecided) {
    // Only the sparse enclosure leaves a gap: k2 between the two Jury upper ends.
    os << "undecided: with N = " << spec.num_agents << " the check does not compute the spectrum; "
       << "it bounds lambda_top = 1 + lambda_max(L) in [" << m.lambda_top_lower << ", "
       << m.lambda_top << "] (upper: " << m.enclosure.upper_method << ", lower: Lanczos, "
       << m.enclosure.lanczos_steps << " steps). k2 < " << report.jury_k2_interval.hi
       << " is certified stable and k2 >= " << report.jury_k2_interval_outer.hi
       << " is unstable; k2 = " << spec.gains.k2 << " lies between. Choose a k2 in ("
       << report.jury_k2_interval.lo << ", " << report.jury_k2_interval.hi
       << "), check the exact spectrum with skein-analyze, or pass "
       << "--force to skip the check";
  } else {
    os << "the largest mode spectral radius is " << report.mode_radius.rho_max
       << " >= 1 (at lambda = " << report.mode_radius.lambda_at_max
       << (sparse ? ", sampled on [1, upper bound on lambda_top]" : "")
       << "); the Jury region needs k1 > 0 and " << report.jury_k2_interval_outer.lo << " < k2 < "
       << report.jury_k2_interval_outer.hi;
    if (sparse) {
      os << " (lambda_top >= " << m.lambda_top_lower << "; k2 < " << report.jury_k2_interval.hi
         << " is certified for lambda_top <= " << m.lambda_top << ")";
    }
  }
  if (report.suggestion) {
    os << "; a stable choice is k1 = " << report.suggestion->gains.k1
       << ", k2 = " << report.suggestion->gains.k2 << " (worst mode radius "
       << report.suggestion->rho_max << ")";
  }
  v.reason = os.str();
  return v;
}

}  // namespace skein::core
