#include "skein/cli/app.h"

#include <cstdlib>
#include <iostream>
#include <map>

#include "skein/cli/log.h"
#include "skein/config/load.h"

namespace skein::cli {

std::string_view ModeName(RunMode mode) {
  return mode == RunMode::kRealtime ? "realtime" : "lockstep";
}

CLI::Option* AddConfigOption(CLI::App& app, std::string* path) {
  return app.add_option("--config", *path, "swarm scenario YAML (config/README.md)");
}

CLI::Option* AddModeOption(CLI::App& app, RunMode* mode) {
  const std::map<std::string, RunMode> modes{{"lockstep", RunMode::kLockstep},
                                             {"realtime", RunMode::kRealtime}};
  return app
      .add_option("--mode", *mode,
                  "lockstep (netem is the clock; a step is logical time) or realtime (every "
                  "process ticks every sigma)")
      ->transform(CLI::CheckedTransformer(modes))
      ->default_str("lockstep");
}

CLI::Option* AddStatsJsonOption(CLI::App& app, std::string* path) {
  return app.add_option("--stats-json", *path, "write this process's counters to FILE at exit");
}

CLI::Option* AddRtPriorityOption(CLI::App& app, int* priority, const std::string& loop) {
  return app
      .add_option("--rt-priority", *priority,
                  "realtime: run the " + loop +
                      " under SCHED_FIFO at this priority (1..99, 0 = off; needs CAP_SYS_NICE); "
                      "the DDS threads keep the normal scheduler")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
}

void AddDdsOptions(CLI::App& app, DdsOptions* options) {
  app.add_option("--qos", options->qos_path,
                 "DDS settings YAML (config/qos.yaml); default: $SKEIN_QOS, else built-in");
  app.add_option("--domain", options->domain, "override the DDS domain id")
      ->check(CLI::Range(0, config::kMaxDomainId));
}

LoadedDds LoadDds(const DdsOptions& options) {
  LoadedDds out{{}, options.qos_path};
  if (out.source.empty()) {
    if (const char* env = std::getenv("SKEIN_QOS"); env != nullptr && *env != '\0')
      out.source = env;
  }
  if (out.source.empty()) {
    out.source = "built-in defaults";
  } else {
    out.settings = config::LoadDdsSettings(out.source);
  }
  if (options.domain) out.settings.domain_id = *options.domain;
  return out;
}

void SetLogName(std::string_view name) { InitLogging(name, spdlog::default_logger()->level()); }

int RunMain(CLI::App& app, int argc, const char* const* argv, const std::function<int()>& body) {
  const std::map<std::string, LogLevel> levels{
      {"trace", LogLevel::trace}, {"debug", LogLevel::debug}, {"info", LogLevel::info},
      {"warn", LogLevel::warn},   {"error", LogLevel::err},   {"critical", LogLevel::critical},
      {"off", LogLevel::off}};
  LogLevel level = LogLevel::info;
  app.add_option("--log-level", level, "trace, debug, info, warn, error, critical or off")
      ->transform(CLI::CheckedTransformer(levels))
      ->default_str("info");
  const std::string program = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints the help (rc 0) or the error
    return rc == 0 ? kExitOk : kExitUsage;
  }
  InitLogging(program, level);
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << program << ": " << e.what() << "\nRun with --help for more information.\n";
    return kExitUsage;
  } catch (const config::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return kExitFailure;
  }
}

}  // namespace skein::cli
