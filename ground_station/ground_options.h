#pragma once
/// @file
/// The ground station's command line (skein-ground, and `skein-ground export`), with the defaults
/// stated once.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "skein/cli/app.h"
#include "skein/core/swarm_spec.h"

namespace skein::ground {

struct GroundOptions {
  std::string config_path;
  cli::DdsOptions dds;
  std::string db_path;  ///< empty: skein_<scenario>_<UTC time>.db in the working directory
  cli::RunMode mode = cli::RunMode::kLockstep;
  std::optional<std::int64_t> steps;  ///< overrides the scenario's step count
  double start_delay_s = 5.0;         ///< realtime: the mission starts this long after publishing
  std::optional<int> expect_readers;  ///< mission readers to wait for (default: N)
  double match_timeout_s = 60.0;      ///< publish anyway after waiting this long for the swarm
  double step_timeout_s = 2.0;        ///< an agent silent this long after reporting is lost
  std::optional<double> timeout_s;    ///< give up; default: realtime flight + 30 s, lockstep none
  bool json = false;                  ///< print the summary as JSON on stdout
  std::string stats_json;
  std::string crazyflies_path;    ///< fleet file: fly Crazyflies (realtime); empty: none
  std::string uplink = "stream";  ///< stream | upload
  double fit_error_m = 0.01;      ///< upload: poly4d fit bound
  /// --db may exist: go on recording the unfinished mission in it (a restart by systemd)
  bool resume = false;
  /// lockstep: stop (exit 1) when netem shows no sign of life this long; nullopt: lease + 5 s
  std::optional<double> netem_timeout_s;
};

/// Realtime default timeout: start delay + mission duration + this margin [s].
inline constexpr double kRealtimeTimeoutMarginS = 30.0;

/// The run's settings once the scenario is known (the defaults that depend on it filled in).
struct RunSettings {
  bool realtime = false;
  double start_delay_s = 0.0;
  double step_timeout_s = 0.0;
  double timeout_s = 0.0;  ///< 0: none
  int expect_readers = 0;
  double match_timeout_s = 0.0;
};
RunSettings ResolveRunSettings(const GroundOptions& options, const core::SwarmSpec& spec);

struct ExportOptions {
  std::string db_path;
  std::string out_dir;
};

/// The whole command line: a run, or the `export` subcommand.
using GroundCommandLine = cli::CommandLine<GroundOptions, ExportOptions>;

void AddGroundOptions(CLI::App& app, GroundOptions* options);
CLI::App* AddExportCommand(CLI::App& app, ExportOptions* options);
void AddGroundCommandLine(CLI::App& app, GroundCommandLine* command_line);

}  // namespace skein::ground
