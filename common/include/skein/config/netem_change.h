#pragma once
/// @file
/// A runtime change for netem (`skein-netem set F`, or from the wire on skein/netem_change): new
/// link survival p, delay bound, delay law upper end, and/or link list, taking effect at a step
/// boundary. ValidateNetemChange holds the rules, the same for a change file and for the wire.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skein/core/swarm_spec.h"

namespace skein::config {

/// The largest tau_max a change may set [steps]: the history netem keeps per agent.
inline constexpr int kMaxChangeTauSteps = 32;
/// The largest t_m a change may set [s]; beyond an hour a "delay bound" is a configuration error.
inline constexpr double kMaxChangeTmS = 3600.0;

struct NetemChange {
  std::optional<double> p;                       ///< Bernoulli survival in [0, 1]
  std::optional<double> t_m_s;                   ///< delay bound [s] (samples older are dropped)
  std::optional<int> tau_max_steps;              ///< uniform delays on {0..tau_max}
  std::optional<std::vector<core::Edge>> links;  ///< replaces the base links (0-based)
  std::int64_t apply_at_step = 0;                ///< the first step boundary it applies at
};

/// Why a change is refused: the key at fault ("p", "links", ...), the index of the offending link
/// when the key is "links" (-1 otherwise), and the reason.
struct NetemChangeProblem {
  std::string key;
  int link_index = -1;
  std::string reason;
  /// "KEY: REASON", with "[k]" after links when one link is at fault.
  std::string Describe() const;
};

/// The one set of rules for a change, wherever it comes from: at least one of p, t_m, tau_max,
/// links; p a probability in [0, 1]; t_m finite in [0, kMaxChangeTmS]; tau_max in
/// [0, kMaxChangeTauSteps] (refused beyond, never capped); apply_at_step >= 0; links a non-empty
/// simple graph (no self-link, no duplicate) on agents 1..num_agents (num_agents <= 0: the swarm
/// size is not known here, only ids >= 1 are checked). @returns the first problem, or nullopt.
std::optional<NetemChangeProblem> ValidateNetemChange(const NetemChange& change, int num_agents);

/// Schema: `p: 0.5`, `t_m: 0.6`, `tau_max: 3`, `links: [[1,2],[2,3]]` (1-based ids),
/// `apply_at_step: 100`; every key optional, at least one change required; then
/// ValidateNetemChange(change, 0). @throws ConfigError naming file, key path and reason.
NetemChange LoadNetemChange(const std::string& path);
NetemChange ParseNetemChange(const std::string& yaml_text, const std::string& source_name);

}  // namespace skein::config
