#pragma once
/// @file
/// The agent process: one AgentCore wired to DDS (mission, clock and neighbour samples in, its own
/// state out), run in lockstep (netem is the clock) or in real time (a tick every sigma).

#include <memory>

#include "agent/agent_options.h"
#include "skein/config/qos.h"
#include "skein/core/swarm_spec.h"

namespace skein::agent {

class AgentNode {
 public:
  /// Creates the participant and endpoints. @throws std::runtime_error if DDS fails.
  AgentNode(const core::SwarmSpec& spec, const config::DdsSettings& dds,
            const AgentOptions& options);
  ~AgentNode();
  AgentNode(const AgentNode&) = delete;
  AgentNode& operator=(const AgentNode&) = delete;

  /// Waits for the mission and flies it, until it ends or a stop is requested; writes the stats
  /// file. With `recover_stalls`, throws dds::DiscoveryStalled if discovery stalls while it waits
  /// for the mission or its state readers. @returns the exit code.
  int Run(bool recover_stalls = false);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// skein-agent after parsing: loads the scenario and the DDS settings, applies the start-up checks
/// (options, delay-free stability unless --force) and runs an AgentNode; with --check-only it
/// returns before any DDS entity exists. The host file (--host-config) may set the id.
/// @returns the exit code.
int RunAgent(const AgentOptions& given);

/// skein-agent's main. @returns the exit code.
int AgentMain(int argc, const char* const* argv) noexcept;

}  // namespace skein::agent
