#pragma once
/// @file
/// netem's command line (skein-netem, and its `set` subcommand), with the defaults stated once.

#include <string>

#include <CLI/CLI.hpp>

#include "skein/cli/app.h"

namespace skein::netem {

struct NetemOptions {
  std::string config_path;
  cli::DdsOptions dds;
  cli::RunMode mode = cli::RunMode::kLockstep;
  bool continuous_delay = false;    ///< realtime: delay uniform in [0, t_m] seconds, not steps
  double startup_timeout_s = 60.0;  ///< wait for the mission and every agent's first state
  double agent_timeout_s = 5.0;     ///< lockstep: an agent silent this long aborts the mission
  double dead_after_s = 1.0;        ///< realtime: an agent silent this long is declared dead
  int rt_priority = 0;              ///< realtime: SCHED_FIFO priority of the relay loop
  std::string stats_json;
  /// realtime: publish only each step's link draws (skein/link_status), which the agents (run
  /// with --relay realization) apply to each other's states, instead of relaying every sample
  bool relay_realization = false;
};

/// `skein-netem set CHANGE`: publish a runtime change to the running netem.
struct SetOptions {
  std::string change_path;
  double match_timeout_s = 10.0;   ///< how long to look for a running netem
  double answer_timeout_s = 30.0;  ///< how long to wait for netem's answer
};

/// The whole command line: a run, or the `set` subcommand.
using NetemCommandLine = cli::CommandLine<NetemOptions, SetOptions>;

void AddNetemOptions(CLI::App& app, NetemOptions* options);
/// Adds the `set` subcommand; --qos and --domain given after it reach the parent's options.
CLI::App* AddSetCommand(CLI::App& app, SetOptions* options);
void AddNetemCommandLine(CLI::App& app, NetemCommandLine* command_line);

}  // namespace skein::netem
