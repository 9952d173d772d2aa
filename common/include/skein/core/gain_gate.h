#pragma once
/// @file
/// The start-up gate every process applies: refuse gains that are not stable even without delay
/// (the exact Jury region over every graph the link model can produce), with a suggested gain.

#include <string>

#include "skein/core/swarm_spec.h"

namespace skein::core {

struct DelayFreeVerdict {
  bool stable = false;
  /// Not stable because the sparse bounds (N > kDenseSpectrumMaxAgents) could not decide.
  bool undecided = false;
  std::string reason;  ///< why not, with the worst mode radius and a suggested stable gain
};

/// O(N^3) up to kDenseSpectrumMaxAgents agents (exact), O(N · degree) above (sound: "stable" only
/// for gains stable at a certified upper bound on lambda_top; see skein/core/stability.h).
DelayFreeVerdict CheckDelayFreeStability(const SwarmSpec& spec);

}  // namespace skein::core
