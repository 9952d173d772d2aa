#include "skein/cli/common_options.h"

#include <cstdlib>
#include <string>

namespace skein::cli {

std::vector<OptionSpec> CommonDdsOptions() {
  return {
      {"config", "swarm scenario YAML (config/README.md)", true, ""},
      {"qos", "DDS settings YAML (config/qos.yaml)", true, "$SKEIN_QOS or built-in defaults"},
      {"domain", "override the DDS domain id", true, "from the QoS file"},
  };
}

config::DdsSettings LoadDdsFromArgs(const Args& args) {
  config::DdsSettings settings;
  std::optional<std::string> path = args.Get("qos");
  if (!path) {
    if (const char* env = std::getenv("SKEIN_QOS"); env != nullptr && *env != '\0') path = env;
  }
  if (path) settings = config::LoadDdsSettings(*path);
  const long long domain = args.GetInt("domain", settings.domain_id);
  if (domain < 0 || domain > 232) throw UsageError("--domain must be in 0..232");
  settings.domain_id = static_cast<int>(domain);
  return settings;
}

OptionSpec RealtimePriorityOption(const std::string& loop) {
  return {"rt-priority",
          "realtime: run the " + loop +
              " under SCHED_FIFO at this priority (1..99; needs CAP_SYS_NICE); the DDS threads "
              "keep the normal scheduler",
          true, "0 = off"};
}

int GetRealtimePriority(const Args& args) {
  const long long p = args.GetInt("rt-priority", 0);
  if (p < 0 || p > 99) throw UsageError("--rt-priority must be in 0..99 (0 = off)");
  return static_cast<int>(p);
}

}  // namespace skein::cli
