#pragma once
/// @file
/// One agent's decisions, without DDS: which neighbour samples to accept, which are young enough
/// (realtime) or complete (lockstep), the control step (core::AgentController, paper Eq. 12/21),
/// the state to publish, and the counters. The process shell (agent_node.h) only moves samples.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string_view>
#include <vector>

#include "agent/neighbour_table.h"
#include "agent/realization_gate.h"
#include "agent/sample_acceptance.h"
#include "skein/cli/clock.h"
#include "skein/cli/log.h"
#include "skein/core/agent_controller.h"
#include "skein/core/sample_check.h"
#include "skein/core/swarm_spec.h"
#include "skein/dds/reports.h"

namespace skein::agent {

/// What the agent counted.
struct AgentCounters {
  core::SampleCounters verdicts;               ///< every sample checked
  std::uint64_t stale_drops = 0;               ///< held samples that aged past t_m (realtime)
  std::uint64_t link_changes = 0;              ///< steps whose set of usable neighbours changed
  std::vector<std::uint64_t> neighbour_steps;  ///< per agent (0-based): steps its sample was used
  /// Neighbour samples delivered (accepted relayed samples, or states the realization released).
  std::uint64_t delivered = 0;
  /// --relay realization: netem's link statuses by verdict (StatusVerdict).
  std::array<std::uint64_t, kNumStatusVerdicts> statuses{};
};

class AgentCore {
 public:
  /// @param spec the scenario with the mission applied (steps = the mission's).
  /// @param id 1-based. @throws std::invalid_argument for an id outside 1..N.
  AgentCore(const core::SwarmSpec& spec, int id);
  // Holds pointers into its own controller's topology.
  AgentCore(const AgentCore&) = delete;
  AgentCore& operator=(const AgentCore&) = delete;

  int id() const { return ctx_.self_id; }
  std::int64_t step() const { return controller_.step(); }
  std::int64_t num_steps() const { return spec_.steps; }
  bool finished() const { return step() >= spec_.steps; }
  const AgentCounters& counters() const { return counters_; }

  // ---- realtime: samples are offered whenever they arrive; each tick ages and uses them ---------
  void OfferRelayed(std::string_view writer, const dds::RelayedSample& s);
  void OfferPeer(std::string_view writer, const dds::StateReport& s);
  /// Step k = step(), due at `due_rt_ns` (CLOCK_REALTIME of the step's nominal instant).
  core::AgentStepResult TickRealtime(std::int64_t due_rt_ns);

  // ---- realtime, --relay realization: neighbours' own states, netem's draws applied here ------
  /// From now on neighbours' states offered with OfferRealizedPeer pass a RealizationGate.
  void UseRealization();
  bool realization() const { return gate_.has_value(); }
  /// netem's link draws of one step (skein/link_status); a refusal is counted and logged.
  StatusVerdict OfferLinkStatus(std::string_view writer, const dds::LinkStatusReport& s);
  /// A neighbour's own state (checked like OfferPeer), held until its link's draw releases it.
  void OfferRealizedPeer(std::string_view writer, const dds::StateReport& s);
  /// Moves the held states whose hold ended by `now_rt_ns` into the neighbour table.
  void ReleaseRealized(std::int64_t now_rt_ns);
  /// The gate (UseRealization), for its counters.
  const RealizationGate* gate() const { return gate_ ? &*gate_ : nullptr; }

  // ---- realtime rejoin (agent/rejoin.h): started after the mission's start ----------------------
  /// Goes on from step k (samples offered from now on are judged against it), with the mission's
  /// initial state until FinishRejoin. May be called again with a later k while listening.
  void BeginRejoin(std::int64_t k);
  /// Neighbours whose sample is held, of how many.
  int neighbours_heard() const { return table_.held(); }
  int degree() const { return table_.degree(); }
  /// Re-estimates xi(step()) from the neighbour samples held that are young enough at the step's
  /// nominal instant `due_rt_ns` (EstimateRejoinState), then forgets them: control uses only what
  /// arrives from then on. @returns the number of neighbours used.
  int FinishRejoin(std::int64_t due_rt_ns);

  // ---- lockstep: netem announces how many samples each step brings ------------------------------
  /// A relayed sample for step step() or step() + 1; any other step is refused.
  void OfferRelayedLockstep(std::string_view writer, const dds::RelayedSample& s);
  /// Samples netem sent us for step step() so far, accepted or not (to compare with the count its
  /// clock tick announces: a sample we refuse must not make us wait forever).
  std::size_t arrived() const;
  /// Steps with the samples collected for step().
  core::AgentStepResult StepLockstep();

  /// The report of the current state: step 0's initial state, or the step just taken (`result`).
  dds::StateReport Report(const core::AgentStepResult* result, std::uint32_t revision,
                          std::int64_t source_time_ns) const;

 private:
  void Count(core::SampleVerdict v, int src);
  core::AgentStepResult Step(std::span<const core::NeighbourSample> used);

  core::SwarmSpec spec_;
  core::AgentController controller_;
  AcceptanceContext ctx_;
  NeighbourTable table_;
  struct Pending {
    std::size_t arrived = 0;  // from netem, for us
    std::vector<core::NeighbourSample> accepted;
  };
  std::map<std::int64_t, Pending> lockstep_pending_;
  std::vector<core::NeighbourSample> lockstep_used_;
  AgentCounters counters_;
  std::optional<RealizationGate> gate_;
  std::vector<ReleasedState> released_;
  std::vector<int> last_neighbours_, neighbours_scratch_;
  std::vector<cli::LogThrottle> rejection_log_;  // per verdict
  std::vector<cli::LogThrottle> status_log_;     // per StatusVerdict
  cli::LogThrottle link_log_{1, cli::kNsPerS};   // one line a second
};

}  // namespace skein::agent
