#pragma once
/// @file
/// The start-up gate every process applies: refuse gains that are not stable even without delay
/// (the exact Jury region over every graph the link model can produce), with a suggested gain.

#include <string>

#include "skein/core/swarm_spec.h"

namespace skein::core {

struct DelayFreeVerdict {
  bool stable = false;
  std::string reason;  ///< why not, with the worst mode radius and a suggested stable gain
};

DelayFreeVerdict CheckDelayFreeStability(const SwarmSpec& spec);

}  // namespace skein::core
