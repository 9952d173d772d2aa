#include "skein/core/sample_check.h"

#include <algorithm>
#include <cmath>

namespace skein::core {

std::string_view VerdictName(SampleVerdict v) {
  switch (v) {
    case SampleVerdict::kAccepted:
      return "accepted";
    case SampleVerdict::kNonFinite:
      return "non_finite";
    case SampleVerdict::kOutOfRange:
      return "out_of_range";
    case SampleVerdict::kUnknownId:
      return "unknown_id";
    case SampleVerdict::kSpoofed:
      return "spoofed";
    case SampleVerdict::kFuture:
      return "future";
    case SampleVerdict::kStale:
      return "stale";
    case SampleVerdict::kNotNeighbour:
      return "not_neighbour";
  }
  return "?";
}

SampleVerdict CheckSample(const SampleLimits& limits, int claimed_id, int writer_id,
                          std::int64_t sample_step, std::int64_t now_step, const AgentState& s) {
  if (claimed_id < 1 || claimed_id > limits.num_agents) return SampleVerdict::kUnknownId;
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(s.pos[a]) || !std::isfinite(s.vel[a])) return SampleVerdict::kNonFinite;
  }
  for (int a = 0; a < 3; ++a) {
    if (std::abs(s.pos[a]) > limits.max_abs_position_m ||
        std::abs(s.vel[a]) > limits.max_abs_velocity_mps) {
      return SampleVerdict::kOutOfRange;
    }
  }
  if (writer_id != 0 && writer_id != claimed_id) return SampleVerdict::kSpoofed;
  if (sample_step > now_step) return SampleVerdict::kFuture;
  if (sample_step < 0 || now_step - sample_step > limits.tau_m) return SampleVerdict::kStale;
  return SampleVerdict::kAccepted;
}

SampleLimits SampleLimitsFor(const SwarmSpec& spec) {
  SampleLimits limits;
  limits.num_agents = spec.num_agents;
  limits.tau_m = spec.tau_m();
  limits.max_abs_position_m = kSamplePositionFactor * kMaxCoordinateM;
  if (spec.sigma_s > 0.0) {
    limits.max_abs_velocity_mps =
        std::max(limits.max_abs_velocity_mps, 2.0 * limits.max_abs_position_m / spec.sigma_s);
  }
  return limits;
}

std::uint64_t SampleCounters::rejected() const {
  std::uint64_t r = 0;
  for (int k = 1; k < kNumSampleVerdicts; ++k) r += count[k];
  return r;
}

}  // namespace skein::core
