#pragma once
/// @file
/// One step of the random network: which links are alive and every internal and channel delay.
/// The reference simulator, the analyses and (later) netem all draw through this one type.

#include <cstdint>
#include <utility>
#include <vector>

#include "skein/core/delay_model.h"
#include "skein/core/link_model.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// The network's realisation at step t: w_e(t) per undirected link, tau_ii(t) per agent and
/// tau_ji(t) per directed channel (indexed by Topology::ChannelId; meaningful only if alive).
struct NetworkRealization {
  std::int64_t step = 0;
  std::vector<std::uint8_t> link_alive;
  std::vector<int> internal_delay;
  std::vector<int> channel_delay;
};

/// Draws NetworkRealization for consecutive steps from (seed, step, entity).
class NetworkProcess {
 public:
  NetworkProcess(const SwarmSpec& spec, const Topology& topology);
  /// Same, with an explicit seed (for analyses that draw many independent runs).
  NetworkProcess(const SwarmSpec& spec, const Topology& topology, std::uint64_t seed);

  /// Draws step `step` (steps must be consecutive from 0 when links are Gilbert–Elliott).
  void Draw(std::int64_t step, NetworkRealization* out);

  /// Draw() in parts, for a threaded caller: BeginDraw (one thread: sizes `out`, draws
  /// Gilbert–Elliott links, which carry state) and then DrawPart(k, parts) for every k in
  /// [0, parts), concurrently if wanted (disjoint agents, links and channels). Together they give
  /// exactly Draw()'s bits, whatever `parts` is.
  void BeginDraw(std::int64_t step, NetworkRealization* out);
  void DrawPart(int part, int parts, NetworkRealization* out) const;

  const DelayModel& delay_model() const { return delays_; }
  const LinkModel& link_model() const { return links_; }

 private:
  const Topology& topology_;
  std::uint64_t seed_;
  LinkModel links_;
  DelayModel delays_;
  // The uniform delays are drawn in bulk (draw_kernels.h) over delays_'s entity hashes, and the
  // few fixed laws written over them.
  std::vector<std::pair<int, int>> internal_fixed_, channel_fixed_;  // (index, steps)
};

}  // namespace skein::core
