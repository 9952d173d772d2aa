#pragma once
/// @file
/// netem's runtime reconfiguration: a change (skein-netem set) applied to the scenario netem runs.
/// Atomic: a change that does not fit leaves everything as it was.

#include <string>

#include "skein/config/netem_change.h"
#include "skein/core/swarm_spec.h"

namespace skein::netem {

/// What netem runs and may change at run time.
struct NetworkSettings {
  core::SwarmSpec spec;  ///< links, link model, delay laws
  double drop_above_s;   ///< samples delayed beyond this are dropped (t_m)
};

struct ReconfigurationResult {
  bool applied = false;
  std::string description;  ///< what changed, e.g. "p = 0.5, delays uniform on {0..3}"
  std::string refusal;      ///< why not, when not applied
};

/// Applies `change` to `*settings`: p makes the links Bernoulli(p); tau_max makes every internal
/// and channel delay uniform on {0..tau_max} (capped at `max_tau_steps`, netem's history, and said
/// so) with t_m = tau_max sigma; t_m sets the drop bound; links replace the base graph (and its
/// per-link delay overrides). Refused, with nothing changed: p outside [0, 1], a negative or
/// non-finite t_m, a negative tau_max, links that are not a simple graph on the swarm's agents.
ReconfigurationResult ApplyNetemChange(const config::NetemChange& change, int max_tau_steps,
                                       NetworkSettings* settings);

}  // namespace skein::netem
