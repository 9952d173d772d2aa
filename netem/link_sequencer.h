#pragma once
/// @file
/// netem's network draws, step after step, across runtime rebuilds: Bernoulli links are drawn by
/// absolute step (counter-based, as skein-sim does), Gilbert–Elliott chains restart at a rebuild
/// and are stepped in order from there.

#include <cstdint>
#include <memory>

#include "skein/core/network_process.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::netem {

class LinkSequencer {
 public:
  explicit LinkSequencer(const core::SwarmSpec& spec);

  /// Draws from `spec` (new links, link model or delay laws) from step `at_step` on.
  /// @throws std::invalid_argument if the spec's links do not form a simple graph.
  void Rebuild(const core::SwarmSpec& spec, std::int64_t at_step);
  /// The draws of `step` (>= every step drawn before; skipped Gilbert–Elliott steps are stepped).
  void Draw(std::int64_t step, core::NetworkRealization* out);
  /// Sizes `*out` for the current graph, so that drawing into it later allocates nothing.
  void Prepare(core::NetworkRealization* out) const;
  /// The graph drawn from (valid until the next Rebuild).
  const core::Topology& topology() const { return *topology_; }

 private:
  core::SwarmSpec spec_;
  std::unique_ptr<core::Topology> topology_;
  std::unique_ptr<core::NetworkProcess> network_;
  std::int64_t rebuilt_at_ = 0;
  std::int64_t next_chain_step_ = 0;  // Gilbert–Elliott: the next absolute step to step
};

}  // namespace skein::netem
