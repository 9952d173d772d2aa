// skein_netem: sits between the agents and imposes random link failures and per-link delays,
// seeded and reproducible (the same counter-based draws as skein-sim). Also the lockstep clock.

#include <iostream>

#include "netem_node.h"
#include "skein/cli/common_options.h"
#include "skein/cli/process.h"
#include "skein/config/load.h"

namespace {

std::vector<skein::cli::OptionSpec> Options() {
  auto o = skein::cli::CommonDdsOptions();
  o.insert(o.end(),
           {
               {"mode", "lockstep (netem is the clock) or realtime", true, "lockstep"},
               {"continuous-delay", "realtime: delays uniform in [0, t_m] seconds, not whole steps",
                false, ""},
               {"startup-timeout", "seconds to wait for the mission and every agent", true, "60"},
               {"agent-timeout", "lockstep: seconds of silence before an agent is presumed dead",
                true, "3"},
               {"stats-json", "write relay statistics to this file", true, ""},
               skein::cli::RealtimePriorityOption("relay loop"),
               {"set", "publish this runtime change file to a running netem and exit", true, ""},
           });
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace skein;
  try {
    const cli::Args args(
        argc, argv, "skein_netem",
        "Link-failure and delay emulator between skein agents (and the lockstep clock).",
        Options());
    if (args.help_requested()) {
      std::cout << args.Usage();
      return 0;
    }
    cli::InstallStopHandlers();
    const config::DdsSettings dds = cli::LoadDdsFromArgs(args);
    if (const auto change = args.Get("set")) return netem::PublishChange(*change, dds);
    const core::SwarmSpec spec = config::LoadSwarmSpec(args.Require("config"));
    netem::NetemOptions opt;
    const std::string mode = args.GetOr("mode", "lockstep");
    if (mode != "lockstep" && mode != "realtime")
      throw cli::UsageError("--mode must be lockstep or realtime");
    opt.realtime = mode == "realtime";
    opt.continuous_delay = args.Has("continuous-delay");
    opt.startup_timeout_s = args.GetDouble("startup-timeout", 60.0);
    opt.agent_timeout_s = args.GetDouble("agent-timeout", 3.0);
    opt.stats_json = args.GetOr("stats-json", "");
    opt.rt_priority = cli::GetRealtimePriority(args);
    return netem::RunNetem(spec, dds, opt);
  } catch (const cli::UsageError& e) {
    std::cerr << "skein_netem: " << e.what() << "\n(see skein_netem --help)\n";
    return 2;
  } catch (const config::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "skein_netem: " << e.what() << '\n';
    return 1;
  }
}
