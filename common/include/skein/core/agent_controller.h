#pragma once
/// @file
/// One agent's side of the protocol, as an agent process runs it: its own history, its internal
/// delay draws, and Eq. 12/21 applied to the neighbour samples it received. Pure and
/// deterministic; with the same samples it reproduces the reference simulator bit for bit.

#include <cstdint>
#include <span>
#include <vector>

#include "skein/core/controller.h"
#include "skein/core/delay_model.h"
#include "skein/core/history.h"
#include "skein/core/reference.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// A neighbour's sample as delivered: xi_j of step `sample_step` (t - tau_ji; may be negative,
/// meaning the initial state, before the start), used at step t.
struct NeighbourSample {
  int j = 0;  ///< 0-based agent index
  std::int64_t sample_step = 0;
  AgentState state;
};

/// The outcome of one control step of agent i.
struct AgentStepResult {
  Vec3 input{};            ///< u_i(t)
  AgentState next;         ///< xi_i(t+1)
  int internal_delay = 0;  ///< tau_ii(t) used
  int neighbours_used = 0;
};

class AgentController {
 public:
  /// @param agent 0-based index. @throws std::invalid_argument for an index outside [0, N).
  AgentController(const SwarmSpec& spec, int agent);

  int agent() const { return agent_; }
  std::int64_t step() const { return step_; }
  const AgentState& state() const { return state_; }
  const ReferenceModel& reference() const { return reference_; }
  const Topology& topology() const { return topology_; }

  /// Computes u_i(t) for t = step() from the agent's own state tau_ii(t) steps late (drawn from
  /// (seed, t, i) exactly as the simulator does) and `neighbours`, which must be sorted by j and
  /// hold at most one sample per alive link. Advances to t + 1.
  AgentStepResult Step(std::span<const NeighbourSample> neighbours);

  /// Goes on from step `step` with state `state`, as if the agent had always held it (its own
  /// history, for the internal delay, is filled with it): a process that lost its state rejoins.
  void Restart(std::int64_t step, const AgentState& state);

 private:
  SwarmSpec spec_;
  int agent_;
  Topology topology_;
  DelayModel delays_;
  ReferenceModel reference_;
  StateHistory history_;
  std::int64_t step_ = 0;
  AgentState state_;
  std::vector<ControlSample> scratch_;
};

}  // namespace skein::core
