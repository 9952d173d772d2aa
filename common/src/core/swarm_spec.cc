#include "skein/core/swarm_spec.h"

#include <algorithm>
#include <cmath>

namespace skein::core {

int SwarmSpec::tau_m() const {
  if (!(delays.t_m_s > 0.0) || !(sigma_s > 0.0)) return 0;
  // A small tolerance so that t_m = 0.4, sigma = 0.2 gives exactly 2 despite binary rounding.
  constexpr double kRatioTolerance = 1e-9;
  return std::max(0, static_cast<int>(std::ceil(delays.t_m_s / sigma_s - kRatioTolerance)));
}

}  // namespace skein::core
