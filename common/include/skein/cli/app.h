#pragma once
/// @file
/// The command line of every skein binary, on CLI11: the options they share (same names and
/// checks everywhere), and RunMain, which parses, sets up logging and maps every failure to an
/// exit code and a clear message.

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "skein/config/qos.h"

namespace skein::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   ///< a runtime failure
inline constexpr int kExitUsage = 2;     ///< a bad command line or config file
inline constexpr int kExitUnstable = 3;  ///< gains not stable, and no --force
inline constexpr int kExitInterrupted = 130;

/// A bad combination of options found after parsing (exit code 2, with a pointer to --help).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// lockstep: netem is the clock and a step is logical time; realtime: every process ticks on its
/// own clock every sigma.
enum class RunMode { kLockstep, kRealtime };
std::string_view ModeName(RunMode mode);

/// Checks with short help text (CLI11's PositiveNumber prints a 300-digit range): a finite number
/// > 0, and a finite number >= 0. NaN is refused.
const CLI::Validator& Positive();
const CLI::Validator& NonNegative();

/// --config FILE: the scenario YAML (config/README.md).
CLI::Option* AddConfigOption(CLI::App& app, std::string* path);
/// --mode lockstep|realtime.
CLI::Option* AddModeOption(CLI::App& app, RunMode* mode);
/// --stats-json FILE: the process's counters, written at exit.
CLI::Option* AddStatsJsonOption(CLI::App& app, std::string* path);
/// --rt-priority P (0..99, 0 = off) for the thread that runs `loop`.
CLI::Option* AddRtPriorityOption(CLI::App& app, int* priority, const std::string& loop);

/// Where the DDS settings come from: --qos, else $SKEIN_QOS, else the built-in defaults; --domain
/// overrides the file's domain (one swarm per domain, per host or per test).
struct DdsOptions {
  std::string qos_path;
  std::optional<int> domain;
};
void AddDdsOptions(CLI::App& app, DdsOptions* options);

/// A command line with one subcommand (`skein-netem set`, `skein-ground export`): the options of a
/// run, those of the subcommand, and whether the subcommand was given.
template <class RunOptions, class SubOptions>
struct CommandLine {
  RunOptions run;
  SubOptions sub;
  const CLI::App* sub_command = nullptr;  ///< set when the subcommand is added
  bool sub_given() const { return sub_command != nullptr && sub_command->parsed(); }
};

/// The loaded settings and the file they came from ("built-in defaults" if none).
struct LoadedDds {
  config::DdsSettings settings;
  std::string source;
};
/// @throws config::ConfigError for a bad QoS file.
LoadedDds LoadDds(const DdsOptions& options);

/// Adds --log-level, parses, starts logging under the app's name, and runs `body`. Exit codes: the
/// body's; 0 for --help; 2 for a parse error, UsageError or config::ConfigError; 1 for any other
/// exception. Errors name the program and, for usage errors, point at --help.
int RunMain(CLI::App& app, int argc, const char* const* argv, const std::function<int()>& body);

namespace internal {
/// Runs `main`, turning any exception that escapes it into an exit code and a message.
int Guard(const char* program, const std::function<int()>& main) noexcept;
}  // namespace internal

/// The whole main of a binary: builds its command line (`add` puts the options into an Options),
/// then RunMain with `run(options)` as the body. Nothing escapes, from building the command line
/// either. Usage: `int main(int argc, char** argv) { return Main(argc, argv); }` with Main calling
/// this.
template <class Options>
int RunMain(int argc, const char* const* argv, const char* name, const char* description,
            void (*add)(CLI::App&, Options*), int (*run)(const Options&)) noexcept {
  return internal::Guard(name, [&] {
    CLI::App app{description, name};
    Options options;
    add(app, &options);
    return RunMain(app, argc, argv, [&] { return run(options); });
  });
}

/// Renames the process in log lines (e.g. "agent 3" once the id is known), keeping the level.
void SetLogName(std::string_view name);

}  // namespace skein::cli
