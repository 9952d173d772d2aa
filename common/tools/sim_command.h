#pragma once
/// @file
/// skein-sim, the reference simulator: its command line (defaults stated once, here) and the run
/// (load the scenario, gate the gains, simulate, write the CSVs and the summary).

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>

namespace skein::tools {

struct SimOptions {
  std::string config_path;
  std::string out_dir;                ///< states.csv, links.csv and summary.json go here (created)
  std::string states_csv;             ///< overrides <out>/states.csv
  std::string links_csv;              ///< overrides <out>/links.csv
  bool json = false;                  ///< the summary as JSON on stdout instead of the text report
  std::optional<std::int64_t> steps;  ///< overrides the config's steps
  std::optional<std::uint64_t> seed;  ///< overrides the config's seed
  bool compensate = false;            ///< delay-compensated comparison (sets delay_compensated)
  bool force = false;                 ///< skip the delay-free gain check entirely
  bool quiet = false;                 ///< no progress lines on stderr
};

void AddSimOptions(CLI::App& app, SimOptions* options);

/// Runs the simulation and writes the report (text, or JSON with --json) to `out`; progress and
/// the gain gate's verdict go to the log (stderr). @returns 0, or cli::kExitUnstable if the gains
/// are not stable without delay and --force is not given.
/// @throws config::ConfigError for a bad scenario, std::runtime_error if an output cannot be
/// written.
int RunSim(const SimOptions& options, std::ostream& out);

/// skein-sim's main (the report on stdout). @returns the exit code.
int SimMain(int argc, const char* const* argv) noexcept;

}  // namespace skein::tools
