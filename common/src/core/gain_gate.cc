#include "skein/core/gain_gate.h"

#include <sstream>

#include "skein/core/stability.h"
#include "skein/core/topology.h"

namespace skein::core {

DelayFreeVerdict CheckDelayFreeStability(const SwarmSpec& spec) {
  const Topology topology(spec.num_agents, spec.edges);
  const DelayFreeReport report = AnalyzeDelayFree(spec, topology);
  DelayFreeVerdict v;
  v.stable = report.jury_stable;
  if (v.stable) return v;
  std::ostringstream os;
  os << "the largest mode spectral radius is " << report.mode_radius.rho_max
     << " >= 1 (at lambda = " << report.mode_radius.lambda_at_max
     << "); the Jury region needs k1 > 0 and " << report.jury_k2_interval.lo << " < k2 < "
     << report.jury_k2_interval.hi;
  if (report.suggestion) {
    os << "; a stable choice is k1 = " << report.suggestion->gains.k1
       << ", k2 = " << report.suggestion->gains.k2 << " (worst mode radius "
       << report.suggestion->rho_max << ")";
  }
  v.reason = os.str();
  return v;
}

}  // namespace skein::core
