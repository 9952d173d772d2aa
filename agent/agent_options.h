#pragma once
/// @file
/// The agent's command line (skein-agent): its options, with their defaults stated once here, and
/// the checks that need the scenario.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "skein/cli/app.h"
#include "skein/config/host.h"
#include "skein/core/swarm_spec.h"

namespace skein::agent {

/// How a realtime agent gets its neighbours' samples through netem: netem relays each one
/// (skein/link_sample), or netem publishes each step's link draws (skein/link_status) and the agent
/// applies them to the neighbours' own states (agent/realization_gate.h).
enum class RelayMode { kSamples, kRealization };

struct AgentOptions {
  std::string config_path;
  std::string host_config_path;  ///< --host-config: the per-host file (skein/config/host.h)
  cli::DdsOptions dds;
  int id = 0;  ///< 1-based; 0 until --id or the host file gives it
  cli::RunMode mode = cli::RunMode::kLockstep;
  bool no_netem = false;              ///< realtime: read peers' states directly
  double mission_timeout_s = 60.0;    ///< how long to wait for the mission
  std::string tick_phase = "spread";  ///< realtime: a fraction of sigma in [0, 0.5), or "spread"
  int rt_priority = 0;                ///< realtime: SCHED_FIFO priority of the control loop
  bool force = false;                 ///< skip the delay-free gain check entirely
  /// Run the start-up checks (scenario, host file, DDS settings, gains) and exit before any DDS
  /// entity exists: 0 if they pass (times the start-up, validates a deployment).
  bool check_only = false;
  std::string stats_json;
  /// realtime via netem: --relay samples | realization
  RelayMode relay = RelayMode::kSamples;
  /// lockstep: give up (exit 1) when netem, the clock, shows no sign of life this long [s];
  /// nullopt: DefaultNetemTimeoutS(the QoS lease)
  std::optional<double> netem_timeout_s;
};

void AddAgentOptions(CLI::App& app, AgentOptions* options);

/// Takes the id from the host file when --id was not given; both given must agree (a unit's
/// instance name and the host file naming different UAVs is a mistake to stop at, not to guess).
/// @throws cli::UsageError for a conflict, or when neither gives an id.
void ApplyHostId(const config::HostConfig& host, AgentOptions* options);

/// The tick phase of agent `id` of `n` as a fraction of sigma: the number given, or for "spread"
/// (id - 1) / n * 0.5, so that agents sharing a few cores do not all wake at once.
/// @throws cli::UsageError unless the result is in [0, 0.5).
double ResolveTickPhase(const std::string& text, int id, int n);

/// Checks what the options say against the scenario (id in 1..N, --no-netem and --relay
/// realization only in realtime and not together,
/// realtime needs t_m >= sigma, the tick phase). @throws cli::UsageError.
void CheckAgentOptions(const AgentOptions& options, const core::SwarmSpec& spec);

}  // namespace skein::agent
