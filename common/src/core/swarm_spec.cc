#include "skein/core/swarm_spec.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skein::core {

int TauMSteps(double t_m_s, double sigma_s) {
  if (!(t_m_s > 0.0) || !(sigma_s > 0.0)) return 0;
  // A small tolerance so that t_m = 0.4, sigma = 0.2 gives exactly 2 despite binary rounding.
  constexpr double kRatioTolerance = 1e-9;
  const double steps = std::ceil(t_m_s / sigma_s - kRatioTolerance);
  // Compared as a double before the cast: casting 1e300 (or inf) to int is undefined behaviour,
  // and in practice gave INT_MIN, which std::max(0, ...) turned into tau_m = 0.
  constexpr double kIntMax = static_cast<double>(std::numeric_limits<int>::max());
  if (!(steps < kIntMax)) return std::numeric_limits<int>::max();
  return std::max(0, static_cast<int>(steps));
}

int SwarmSpec::tau_m() const { return TauMSteps(delays.t_m_s, sigma_s); }

std::int64_t OutputBytesPerStep(const SwarmSpec& spec) {
  return static_cast<std::int64_t>(std::max(spec.num_agents, 0)) * kStateRowBytes +
         2 * static_cast<std::int64_t>(spec.edges.size()) * kLinkRowBytes;
}

std::int64_t MaxSteps(const SwarmSpec& spec) {
  const std::int64_t per_step = std::max<std::int64_t>(1, OutputBytesPerStep(spec));
  return std::max<std::int64_t>(1, std::min(kMaxSteps, kMaxOutputBytes / per_step));
}

}  // namespace skein::core
