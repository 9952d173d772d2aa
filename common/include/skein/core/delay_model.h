#pragma once
/// @file
/// The delay model (paper Section III-B, Assumption 1): the internal delay tau_ii(t) of each agent
/// and the channel delay tau_ji(t) of each directed link, in steps, each fixed or uniform on
/// {0..tau_m}, from counter-based draws.

#include <cstdint>
#include <vector>

#include "skein/core/random.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// Whether two delay laws are the same random variable: both uniform on {0..tau_m}, or both the
/// same fixed T.
inline bool SameDelayLaw(const DelaySpec& a, const DelaySpec& b) {
  return a.kind == b.kind && (a.kind == DelaySpec::Kind::kUniform || a.steps == b.steps);
}

/// Pure function of (seed, step, entity): any process can draw any delay in any order.
class DelayModel {
 public:
  /// @throws std::invalid_argument if a fixed delay is outside [0, tau_m] or an override names a
  /// link that is not in the base graph.
  DelayModel(const DelayModelSpec& spec, const Topology& topology, int tau_m);

  int tau_m() const { return tau_m_; }

  /// tau_ii(t) for agent i.
  int InternalDelay(StepKey key, int i) const {
    return Sample(internal_[i], key, internal_hash_[i]);
  }
  /// tau_ji(t) for the directed channel `channel` (Topology::ChannelId) from -> to.
  int ChannelDelay(StepKey key, int channel, int from, int to) const {
    (void)from;
    (void)to;
    return Sample(channel_[channel], key, channel_hash_[channel]);
  }

  /// The law of tau_ii and of channel `channel`, for the analyses.
  const DelaySpec& internal_law(int i) const { return internal_[i]; }
  const DelaySpec& channel_law(int channel) const { return channel_[channel]; }

  /// The per-entity halves of the draws (EntityHash), per agent and per channel id, for the bulk
  /// draws of NetworkProcess.
  const std::vector<std::uint64_t>& internal_hashes() const { return internal_hash_; }
  const std::vector<std::uint64_t>& channel_hashes() const { return channel_hash_; }

  /// P(delay == l) under `law` for l in 0..tau_m.
  double Probability(const DelaySpec& law, int l) const;

 private:
  int Sample(const DelaySpec& law, StepKey key, std::uint64_t entity_hash) const {
    if (law.kind == DelaySpec::Kind::kFixed) return law.steps;
    return ToIndex(DrawHashed(key, entity_hash), tau_m_ + 1);
  }

  int tau_m_;
  std::vector<DelaySpec> internal_;           // per agent
  std::vector<DelaySpec> channel_;            // per directed channel id
  std::vector<std::uint64_t> internal_hash_;  // EntityHash(kInternalDelay, i)
  std::vector<std::uint64_t> channel_hash_;   // EntityHash(kChannelDelay, ChannelEntity(from, to))
};

}  // namespace skein::core
