#pragma once
/// @file
/// netem's core: it keeps every agent's recent states and, for a step's network draws, says which
/// sample each directed link delivers (xi_j(t - tau_ji) over alive links between live agents).

#include <cstdint>
#include <vector>

#include "skein/core/controller.h"
#include "skein/core/history.h"
#include "skein/core/network_process.h"
#include "skein/core/topology.h"

namespace skein::core {

/// One sample to deliver: xi_src of step sample_step (= t - delay; negative means the initial
/// state, the constant initial function) to dst for use at step t.
struct Delivery {
  int src = 0;
  int dst = 0;
  int delay_steps = 0;
  std::int64_t sample_step = 0;
  AgentState state;
};

class LinkRelay {
 public:
  /// Keeps `history_steps` + 2 steps per agent (at least the largest delay it will be asked for).
  LinkRelay(const Topology& topology, int history_steps);

  /// Uses a new link list from now on (netem's runtime change); histories are kept.
  /// @pre same number of agents.
  void Rebind(const Topology& topology) { topology_ = &topology; }

  /// Stores agent j's state of `step`; the first state (step 0) also defines the history before it.
  void Put(int j, std::int64_t step, const AgentState& state);
  bool Has(int j, std::int64_t step) const;
  /// The stored state of agent j at `step`, if still held.
  bool Get(int j, std::int64_t step, AgentState* out) const;

  /// The deliveries of step t, in ascending (dst, src). `live[j]` false drops every link of j.
  /// A sample that is missing (never received, or older than tau_m) is not delivered.
  void Deliveries(std::int64_t t, const NetworkRealization& r,
                  const std::vector<std::uint8_t>& live, std::vector<Delivery>* out) const;

 private:
  const Topology* topology_;
  std::vector<StateHistory> history_;
};

}  // namespace skein::core
