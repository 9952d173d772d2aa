#pragma once
/// @file
/// The reference simulator: N agents running the hybrid-delay formation protocol (Eq. 12/21) on
/// the model of Eq. 1, with link failures and delays drawn by NetworkProcess. O(N * degree) per
/// step; it never forms the 6N x 6N Kronecker matrices.

#include <cstdint>
#include <functional>
#include <memory>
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

/// How the simulator uses the machine; results are bit-identical for every setting.
struct SimulatorOptions {
  /// Threads for the step: 1 is serial; 0 is one per core. A threaded step partitions agents
  /// (links and channels for the draws) into disjoint parts with one join between the draws and the
  /// update, so every value is computed by the same expression as in the serial step. Small swarms
  /// (under 2 x kMinAgentsPerPart agents) always step serially.
  int threads = 1;
  static constexpr int kMinAgentsPerPart = 512;
};

namespace detail {
class SimulatorEngine;
}

/// Steps the swarm. Semantics, shared with the agent processes:
/// - at step t agent i uses its own state of step t - tau_ii(t) and, for every alive link j-i,
///   xi_j(t - tau_ji(t)); before step 0 the history is the initial state (constant initial
///   function);
/// - with delay compensation the sample of step s is compared with r(s), else with r(t);
/// - the state itself advances with the current velocity (Eq. 1).
/// Each error term s_j = k1 (x - r_x) + k2 (v - r_v) that a step needs is computed once per
/// (agent, delay) and shared by every neighbour that reads it (with compensation once per agent
/// and step, when the state is made); it is the same expression as the agents' CalcErrorTerm, so
/// the inputs are bit-identical to theirs.
class Simulator {
 public:
  explicit Simulator(const SwarmSpec& spec, const SimulatorOptions& options = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  const Topology& topology() const;
  std::int64_t step() const;
  /// xi(t) for the current step t.
  const std::vector<AgentState>& states() const;
  /// r(t) for the current step t.
  const std::vector<Reference>& refs() const;

  /// Draws the network of step t, computes u(t), advances to t+1, and returns the view of step t
  /// (valid until the next call).
  const StepView& Step();

 private:
  std::unique_ptr<detail::SimulatorEngine> engine_;
};

/// R replicas of one swarm that differ only in their seed (initial states and network draws),
/// stepped together for Monte Carlo: the topology, the adjacency tables and the references are
/// computed once for all. Replica r is bit-identical to Simulator(spec with seed = seeds[r]).
/// With several threads, each replica is stepped whole by one thread (replica r on thread
/// r mod threads), or split by agents when there are fewer replicas than threads.
class EnsembleSimulator {
 public:
  EnsembleSimulator(const SwarmSpec& spec, const std::vector<std::uint64_t>& seeds,
                    const SimulatorOptions& options = {});
  ~EnsembleSimulator();
  EnsembleSimulator(const EnsembleSimulator&) = delete;
  EnsembleSimulator& operator=(const EnsembleSimulator&) = delete;

  int replicas() const;
  const Topology& topology() const;
  std::int64_t step() const;
  /// xi(t) of replica r for the current step t.
  const std::vector<AgentState>& states(int r) const;
  /// r(t) for the current step t (the same for every replica).
  const std::vector<Reference>& refs() const;

  /// Steps every replica once; view r is replica r's step t (valid until the next call).
  std::span<const StepView> Step();

 private:
  std::unique_ptr<detail::SimulatorEngine> engine_;
};

/// Runs spec.steps steps, calling `observer` (if set) for each step, and summarises the error.
/// Stops early if the state becomes non-finite.
SimulationSummary RunSimulation(const SwarmSpec& spec,
                                const std::function<void(const StepView&)>& observer = {});

}  // namespace skein::core
