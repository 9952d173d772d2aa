#pragma once
// The agent process shell: wires one core::AgentController to DDS (mission, clock, neighbour
// samples in; own state out), in lockstep or realtime mode. No maths here.

#include <cstdint>
#include <string>

#include "skein/config/qos.h"
#include "skein/core/swarm_spec.h"

namespace skein::agent {

struct AgentOptions {
  int id = 1;             ///< 1-based agent id
  bool realtime = false;  ///< false: lockstep (netem is the clock)
  bool use_netem = true;  ///< false (realtime only): read peers' states directly
  double mission_timeout_s = 60.0;
  double sample_timeout_s = 10.0;  ///< lockstep: how long to wait for a step's samples
  std::string stats_json;          ///< realtime: write loop-jitter statistics here
  int rt_priority = 0;             ///< realtime: SCHED_FIFO priority of the control loop (0: off)
  double tick_phase = 0.0;         ///< realtime: tick this fraction of sigma late, in [0, 0.5)
};

/// Runs the agent until the mission ends or SIGINT/SIGTERM. @returns the process exit code.
int RunAgent(const core::SwarmSpec& spec, const config::DdsSettings& dds, const AgentOptions& opt);

}  // namespace skein::agent
