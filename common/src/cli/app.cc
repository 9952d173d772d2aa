#include "skein/cli/app.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include <fmt/ranges.h>

#include "skein/cli/log.h"
#include "skein/config/load.h"

namespace skein::cli {

namespace {

// A validator of a finite number that `ok` accepts, described as `what`.
CLI::Validator NumberCheck(const std::string& what, bool (*ok)(double)) {
  return CLI::Validator(
      [what, ok](const std::string& text) -> std::string {
        double v = 0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          return "not a number: " + text;
        }
        if (used != text.size() || !std::isfinite(v) || !ok(v)) {
          return "must be a finite number " + what + ", not " + text;
        }
        return "";
      },
      what);
}

// A string option that takes one of `names`, stored through `set`.
template <class T>
CLI::Option* AddChoice(CLI::App& app, const std::string& name, T* out,
                       const std::vector<std::pair<std::string, T>>& choices,
                       const std::string& help, const std::string& default_name) {
  std::vector<std::string> names;
  names.reserve(choices.size());
  for (const auto& c : choices) names.push_back(c.first);
  return app
      .add_option_function<std::string>(
          name,
          [out, choices](const std::string& v) {
            for (const auto& c : choices) {
              if (c.first == v) *out = c.second;
            }
          },
          help)
      ->check(CLI::IsMember(names).description(""))  // the type name lists them
      ->type_name(fmt::format("{}", fmt::join(names, "|")))
      ->default_str(default_name);
}

}  // namespace

const CLI::Validator& Positive() {
  static const CLI::Validator v = NumberCheck("> 0", [](double x) { return x > 0; });
  return v;
}

const CLI::Validator& NonNegative() {
  static const CLI::Validator v = NumberCheck(">= 0", [](double x) { return x >= 0; });
  return v;
}

std::string_view ModeName(RunMode mode) {
  return mode == RunMode::kRealtime ? "realtime" : "lockstep";
}

CLI::Option* AddConfigOption(CLI::App& app, std::string* path) {
  return app.add_option("--config", *path, "swarm scenario YAML (config/README.md)")
      ->type_name("FILE");
}

CLI::Option* AddModeOption(CLI::App& app, RunMode* mode) {
  return AddChoice<RunMode>(app, "--mode", mode,
                            {{"lockstep", RunMode::kLockstep}, {"realtime", RunMode::kRealtime}},
                            "lockstep (netem is the clock; a step is logical time) or realtime "
                            "(every process ticks every sigma)",
                            std::string(ModeName(*mode)));
}

CLI::Option* AddStatsJsonOption(CLI::App& app, std::string* path) {
  return app.add_option("--stats-json", *path, "write this process's counters to FILE at exit")
      ->type_name("FILE");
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
                 "DDS settings YAML (config/qos.yaml); default: $SKEIN_QOS, else built-in")
      ->type_name("FILE");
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
  LogLevel level = LogLevel::info;
  AddChoice<LogLevel>(app, "--log-level", &level,
                      {{"trace", LogLevel::trace},
                       {"debug", LogLevel::debug},
                       {"info", LogLevel::info},
                       {"warn", LogLevel::warn},
                       {"error", LogLevel::err},
                       {"critical", LogLevel::critical},
                       {"off", LogLevel::off}},
                      "how much to log on stderr", "info");
  const std::string program = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // help
    std::cerr << program << ": " << e.what() << "\nRun with --help for more information.\n";
    return kExitUsage;
  }
  InitLogging(program, level);
  return internal::Guard(program.c_str(), body);
}

namespace internal {

int Guard(const char* program, const std::function<int()>& main) noexcept {
  try {
    try {
      return main();
    } catch (const UsageError& e) {
      std::cerr << program << ": " << e.what() << "\nRun with --help for more information.\n";
      return kExitUsage;
    } catch (const config::ConfigError& e) {
      std::cerr << e.what() << '\n';
      return kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << program << ": " << e.what() << '\n';
      return kExitFailure;
    } catch (...) {
      std::cerr << program << ": unknown failure\n";
      return kExitFailure;
    }
  } catch (...) {  // writing the message failed
    return kExitFailure;
  }
}

}  // namespace internal

}  // namespace skein::cli
