#pragma once
/// @file
/// The ground station process: waits for the swarm, publishes the mission durably, records the
/// run (RecordingSession) and reports it: the summary (the same fields as skein-sim), the stats
/// file, and the recording's meta and events.

#include <ctime>
#include <string>

#include "ground_station/ground_options.h"

namespace skein::ground {

/// "skein_<scenario>_<UTC time>.db" (characters outside [A-Za-z0-9_-] become '_').
std::string DefaultDbPath(const std::string& scenario, std::time_t now);

/// skein-ground after parsing. @returns the exit code (130 when interrupted, 1 on timeout).
int RunGround(const GroundOptions& options);

/// skein-ground export. @returns the exit code.
int RunExport(const ExportOptions& options);

/// skein-ground's main (a run, or `export`). @returns the exit code.
int GroundMain(int argc, const char* const* argv) noexcept;

}  // namespace skein::ground
