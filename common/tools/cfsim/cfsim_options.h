#pragma once
/// @file
/// skein-cfsim's command line and run: N simulated Crazyflies on UDP ports base..base+N-1, until
/// SIGINT/SIGTERM (or --duration), then the per-drone stats as JSON.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/tools/cfsim/dynamics.h"
#include "common/tools/cfsim/sim_crazyflie.h"

namespace skein::cfsim {

struct CfsimOptions {
  int count = 1;                   ///< drones
  int base_port = 19850;           ///< drone i listens on base_port + i (cflib's udp range)
  std::string host = "127.0.0.1";  ///< IPv4 address to bind
  std::string initial_positions;   ///< "x,y,z;x,y,z;..." [m], one per drone; else the grid
  double spacing_m = 0.5;          ///< grid spacing
  int grid_columns = 0;            ///< grid columns along x (0: ceil(sqrt(count)))
  double rate_hz = 500.0;          ///< physics rate (>= 100)
  double duration_s = 0.0;         ///< stop after this long (0: run until a signal)
  std::string stats_json;          ///< write the stats here at exit
};

void AddCfsimOptions(CLI::App& app, CfsimOptions* options);

/// Start positions: the --initial-positions list, or a grid row by row along x then y, on the
/// ground (z = 0), `spacing_m` apart, starting at the origin.
/// @throws cli::UsageError for a malformed list or one whose length is not `count`.
std::vector<Vec3> CalcInitialPositions(const CfsimOptions& options);

/// Per drone: port, packets, malformed, unsupported, setpoints, HL commands, param and memory
/// writes, external positions, log packets, watchdog events, commander mode, final pose.
nlohmann::json StatsToJson(const SimulatedCrazyflie& drone, int port);

/// Serves until a stop signal (or the duration), writes --stats-json. Exit code 0.
int RunCfsim(const CfsimOptions& options);

/// The whole main (cli::RunMain with the options above).
int CfsimMain(int argc, const char* const* argv);

}  // namespace skein::cfsim
