#pragma once
/// @file
/// The link model: which undirected, reciprocal links of the base graph are alive at each step
/// (Bernoulli survival p, or a Gilbert–Elliott two-state chain per link), from counter-based draws.

#include <cstdint>
#include <vector>

#include "skein/core/random.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// Draws w_ij(t) for every base-graph link. Bernoulli links are a pure function of (seed, step,
/// link); Gilbert–Elliott links carry a good/bad state, so steps must be advanced in order.
class LinkModel {
 public:
  LinkModel(const LinkModelSpec& spec, const Topology& topology, std::uint64_t seed);

  /// Fills alive[e] (size num_edges) for `step`. For Gilbert–Elliott, `step` must be 0 on the first
  /// call and then increase by one per call.
  /// @throws std::logic_error if a Gilbert–Elliott model is stepped out of order.
  void Step(std::int64_t step, std::vector<std::uint8_t>* alive);

  /// Bernoulli links only: alive[e] for e in [begin, end) at the step of `key` (MakeStepKey(seed,
  /// step)), the same bits as Step(); a pure function, so disjoint ranges may run concurrently.
  void StepBernoulliRange(StepKey key, int begin, int end, std::uint8_t* alive) const;
  bool is_bernoulli() const { return spec_.kind == LinkModelSpec::Kind::kBernoulli; }
  std::uint64_t seed() const { return seed_; }

  /// Replaces the probabilities (netem's runtime reconfiguration); takes effect at the next Step.
  void set_spec(const LinkModelSpec& spec) { spec_ = spec; }
  const LinkModelSpec& spec() const { return spec_; }

  /// The probability that a link is alive at a step in steady state (p, or the GE mixture).
  static double StationarySurvival(const LinkModelSpec& spec);

 private:
  LinkModelSpec spec_;
  std::vector<std::uint64_t> entity_;         // LinkEntity per edge
  std::vector<std::uint64_t> survival_hash_;  // EntityHash(kLinkSurvival, entity_[e])
  std::uint64_t seed_;
  std::vector<std::uint8_t> bad_;  // Gilbert–Elliott: 1 if the link is in the bad state
  std::int64_t next_step_ = 0;
};

}  // namespace skein::core
