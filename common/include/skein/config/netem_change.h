#pragma once
/// @file
/// A runtime change for netem (`skein-netem set F`): new link survival p, delay bound, delay
/// law upper end, and/or link list, taking effect at a step boundary.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skein/core/swarm_spec.h"

namespace skein::config {

struct NetemChange {
  std::optional<double> p;                       ///< Bernoulli survival in [0, 1]
  std::optional<double> t_m_s;                   ///< delay bound [s] (samples older are dropped)
  std::optional<int> tau_max_steps;              ///< uniform delays on {0..tau_max}
  std::optional<std::vector<core::Edge>> links;  ///< replaces the base links (0-based)
  std::int64_t apply_at_step = 0;                ///< the first step boundary it applies at
};

/// Schema: `p: 0.5`, `t_m: 0.6`, `tau_max: 3`, `links: [[1,2],[2,3]]` (1-based ids),
/// `apply_at_step: 100`; every key optional, at least one change required.
/// @throws ConfigError naming file, key path and reason.
NetemChange LoadNetemChange(const std::string& path);
NetemChange ParseNetemChange(const std::string& yaml_text, const std::string& source_name);

}  // namespace skein::config
