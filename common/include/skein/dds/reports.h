#pragma once
/// @file
/// What the skein topics carry, in core types (skein/dds/convert.h maps them to and from the
/// generated wire types). Node logic works on these and never touches a generated type. Agent ids
/// are 1-based, as on the wire.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skein/config/netem_change.h"
#include "skein/core/controller.h"

namespace skein::dds {

/// Bits of StateReport::flags (idl/skein.idl kStateFlag*).
inline constexpr std::uint32_t kStateRunning = 1;   ///< the agent is flying the mission
inline constexpr std::uint32_t kStateFinished = 2;  ///< the mission's last step is published
inline constexpr std::uint32_t kStateInitial = 4;   ///< the step-0 state, before any control step

/// skein/state/<agent_id>: agent `agent_id`'s state xi(step), with the input u(step - 1) and the
/// internal delay tau_ii(step - 1) that produced it (-1 at step 0).
struct StateReport {
  int agent_id = 0;
  std::int64_t step = 0;
  core::AgentState state;
  core::Vec3 input{};  ///< [m/s^2]
  int internal_delay = -1;
  std::uint32_t flags = 0;
  std::uint32_t revision = 0;       ///< the mission revision being flown
  std::int64_t source_time_ns = 0;  ///< CLOCK_REALTIME when the state was produced
};

/// skein/link_sample: netem relays `state` (agent `state_id`'s xi of `state_step`) from `src` to
/// `dst` for use at step `for_step`, delayed by `delay_steps` (`delay_s` real seconds in
/// realtime), so an honest sample has state_id == src and state_step == max(0, for_step -
/// delay_steps).
struct RelayedSample {
  int src = 0;
  int dst = 0;
  std::int64_t for_step = 0;
  int delay_steps = 0;
  double delay_s = 0.0;
  int state_id = 0;
  std::int64_t state_step = 0;
  core::AgentState state;
  std::int64_t source_time_ns = 0;  ///< when the agent produced the state (0 if unknown)
};

/// One link of skein/link_status: i < j, the delays in steps (-1 when down).
struct LinkReport {
  int i = 0;
  int j = 0;
  bool alive = false;
  int delay_ij = -1;
  int delay_ji = -1;
};
struct LinkStatusReport {
  std::int64_t step = 0;
  std::vector<LinkReport> links;
};

/// skein/clock (lockstep): netem released `step`; `expected_samples[i - 1]` link samples were
/// sent to agent i for it; `finished` when there are no more steps.
struct ClockTickReport {
  std::int64_t step = 0;
  bool finished = false;
  std::vector<std::uint32_t> live_agents;
  std::vector<std::uint32_t> expected_samples;
  std::string abort_reason;  ///< non-empty: the lockstep mission is aborted, for this reason
};

/// What an agent or netem keeps of skein/mission besides the scenario parts it applies to its spec.
struct MissionInfo {
  std::uint32_t revision = 0;
  std::int64_t num_steps = 0;
  std::int64_t start_time_ns = 0;  ///< realtime: CLOCK_REALTIME of step 0; 0 in lockstep
};

/// skein/netem_change: a runtime change request and its revision (unique per request).
struct NetemChangeReport {
  std::uint32_t revision = 0;
  config::NetemChange change;
};

/// skein/netem_config (netem only): netem's answer to change `revision` from `requester`, and its
/// running network configuration after it. Revision 0: the start-up configuration.
struct NetemConfigReport {
  std::uint32_t revision = 0;
  std::string requester;
  bool applied = false;
  std::string reason;                ///< refused: why; applied: what changed
  std::int64_t step = 0;             ///< the step boundary it was applied or refused at
  std::optional<double> p;           ///< running Bernoulli survival; nullopt: Gilbert-Elliott links
  double t_m_s = 0.0;                ///< running drop bound [s]
  std::optional<int> tau_max_steps;  ///< running uniform delay upper end; nullopt: the scenario's
  std::vector<core::Edge> links;     ///< running links (0-based)
};

}  // namespace skein::dds
