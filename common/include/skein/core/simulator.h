#pragma once
/// @file
/// The reference simulator: N agents running the hybrid-delay formation protocol (Eq. 12/21) on
/// the model of Eq. 1, with link failures and delays drawn by NetworkProcess. O(N * degree) per
/// step; it never forms the 6N x 6N Kronecker matrices.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "skein/core/controller.h"
#include "skein/core/history.h"
#include "skein/core/network_process.h"
#include "skein/core/reference.h"
#include "skein/core/summary.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// What step t looked like: xi(t), r(t), u(t) and the network draws that produced u(t).
struct StepView {
  std::int64_t step = 0;
  std::span<const AgentState> states;
  std::span<const Reference> refs;
  std::span<const Vec3> inputs;
  const NetworkRealization* network = nullptr;
  const Topology* topology = nullptr;
};

/// Initial states xi_i(0) from the spec: explicit, or uniform in a box from counter-based draws
/// (stream kInitialState, entity (i<<8)|component, components 0-2 position, 3-5 velocity).
std::vector<AgentState> MakeInitialStates(const SwarmSpec& spec);

/// Steps the swarm. Semantics, shared with the agent processes:
/// - at step t agent i uses its own state of step t - tau_ii(t) and, for every alive link j-i,
///   xi_j(t - tau_ji(t)); before step 0 the history is the initial state (constant initial
///   function);
/// - with delay compensation the sample of step s is compared with r(s), else with r(t);
/// - the state itself advances with the current velocity (Eq. 1).
class Simulator {
 public:
  explicit Simulator(const SwarmSpec& spec);
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  const Topology& topology() const { return topology_; }
  std::int64_t step() const { return step_; }
  /// xi(t) for the current step t.
  const std::vector<AgentState>& states() const { return states_; }
  /// r(t) for the current step t.
  const std::vector<Reference>& refs() const { return RefsAt(step_); }

  /// Draws the network of step t, computes u(t), advances to t+1, and returns the view of step t
  /// (valid until the next call).
  const StepView& Step();

 private:
  const std::vector<Reference>& RefsAt(std::int64_t step) const;
  std::vector<Reference>& RefSlot(std::int64_t step);

  SwarmSpec spec_;
  Topology topology_;
  NetworkProcess network_;
  ReferenceModel reference_;
  int tau_m_;
  std::int64_t step_ = 0;
  std::vector<AgentState> states_, next_states_;
  // xi(s) for s in [t - tau_m - 1, t + 1], slot-major: ring_[SlotIndex(s) * N + i]; every agent
  // is stored at every step, so one step per slot says what the slot holds.
  std::vector<AgentState> ring_;
  std::vector<std::int64_t> ring_step_;
  std::vector<std::vector<Reference>> ref_ring_;  // r(s) for s in [t - tau_m - 1, t + 1]
  std::vector<Vec3> inputs_;
  std::vector<int> adj_channel_;  // channel id j -> i per adjacency entry of i, in adjacency order
  NetworkRealization realization_;
  StepView view_;
};

/// Runs spec.steps steps, calling `observer` (if set) for each step, and summarises the error.
/// Stops early if the state becomes non-finite.
SimulationSummary RunSimulation(const SwarmSpec& spec,
                                const std::function<void(const StepView&)>& observer = {});

}  // namespace skein::core
