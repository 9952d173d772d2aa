#pragma once
/// @file
/// netem's runtime reconfiguration: a change (skein-netem set, skein/netem_change) applied to the
/// scenario netem runs. Atomic: a change that does not fit leaves everything as it was.

#include <optional>
#include <string>

#include "skein/config/netem_change.h"
#include "skein/core/swarm_spec.h"
#include "skein/dds/reports.h"

namespace skein::netem {

/// What netem runs and may change at run time.
struct NetworkSettings {
  core::SwarmSpec spec;                ///< links, link model, delay laws
  double drop_above_s;                 ///< samples delayed beyond this are dropped (t_m)
  std::optional<int> tau_max_steps{};  ///< the uniform delay law set by a change, if any
};

struct ReconfigurationResult {
  bool applied = false;
  std::string description;  ///< what changed, e.g. "p = 0.5, delays uniform on {0..3}"
  std::string refusal;      ///< why not, when not applied
};

/// Applies `change` to `*settings`: p makes the links Bernoulli(p); tau_max makes every internal
/// and channel delay uniform on {0..tau_max} with t_m = tau_max sigma; t_m sets the drop bound;
/// links replace the base graph (and its per-link delay overrides). Refused, with nothing changed,
/// when config::ValidateNetemChange refuses it for this swarm (the one set of rules: out-of-range
/// values are refused, never capped).
ReconfigurationResult ApplyNetemChange(const config::NetemChange& change,
                                       NetworkSettings* settings);

/// The running configuration of `settings`, as netem publishes it on skein/netem_config (the
/// answer fields are left for the caller).
dds::NetemConfigReport RunningConfig(const NetworkSettings& settings);

}  // namespace skein::netem
