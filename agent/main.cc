// skein_agent: one UAV. Runs the hybrid-delay formation protocol every sigma, publishing its state
// over Fast DDS and taking its neighbours' samples from netem (or directly from their states).

#include <iostream>

#include "agent_node.h"
#include "skein/cli/common_options.h"
#include "skein/cli/process.h"
#include "skein/config/load.h"
#include "skein/core/gain_gate.h"

namespace {

std::vector<skein::cli::OptionSpec> Options() {
  auto o = skein::cli::CommonDdsOptions();
  o.insert(o.end(),
           {
               {"id", "agent id, 1..N", true, ""},
               {"mode", "lockstep (netem is the clock) or realtime", true, "lockstep"},
               {"no-netem", "realtime: read peers' states directly (the network is the delay)",
                false, ""},
               {"mission-timeout", "seconds to wait for the mission", true, "60"},
               {"stats-json", "realtime: write loop-jitter statistics to this file", true, ""},
               {"tick-phase",
                "realtime: tick this fraction of sigma after the nominal instant, in [0, 0.5); "
                "'spread' gives agent i (i - 1) / N * 0.5, so agents on shared cores do not all "
                "wake at once",
                true, "0"},
               skein::cli::RealtimePriorityOption("control loop"),
               {"force", "run even if the gains are not delay-free stable", false, ""},
           });
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace skein;
  try {
    const cli::Args args(argc, argv, "skein_agent",
                         "One UAV of the swarm (paper Eq. 12/21 over Fast DDS).", Options());
    if (args.help_requested()) {
      std::cout << args.Usage();
      return 0;
    }
    cli::InstallStopHandlers();
    const core::SwarmSpec spec = config::LoadSwarmSpec(args.Require("config"));
    const config::DdsSettings dds = cli::LoadDdsFromArgs(args);
    agent::AgentOptions opt;
    opt.id = static_cast<int>(args.GetInt("id", 0));
    if (opt.id < 1 || opt.id > spec.num_agents) {
      throw cli::UsageError("--id must be in 1.." + std::to_string(spec.num_agents));
    }
    const std::string mode = args.GetOr("mode", "lockstep");
    if (mode != "lockstep" && mode != "realtime")
      throw cli::UsageError("--mode must be lockstep or realtime");
    opt.realtime = mode == "realtime";
    opt.use_netem = !args.Has("no-netem");
    if (!opt.use_netem && !opt.realtime) throw cli::UsageError("--no-netem needs --mode realtime");
    opt.mission_timeout_s = args.GetDouble("mission-timeout", 60.0);
    opt.stats_json = args.GetOr("stats-json", "");
    const std::string phase = args.GetOr("tick-phase", "0");
    opt.tick_phase = phase == "spread" ? 0.5 * (opt.id - 1) / static_cast<double>(spec.num_agents)
                                       : args.GetDouble("tick-phase", 0.0);
    if (!(opt.tick_phase >= 0.0 && opt.tick_phase < 0.5)) {
      throw cli::UsageError("--tick-phase must be in [0, 0.5)");
    }
    opt.rt_priority = cli::GetRealtimePriority(args);
    const core::DelayFreeVerdict verdict = core::CheckDelayFreeStability(spec);
    if (!verdict.stable) {
      std::cerr << "skein_agent: gains not stable without delay: " << verdict.reason << '\n';
      if (!args.Has("force")) return 3;
    }
    return agent::RunAgent(spec, dds, opt);
  } catch (const cli::UsageError& e) {
    std::cerr << "skein_agent: " << e.what() << "\n(see skein_agent --help)\n";
    return 2;
  } catch (const config::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "skein_agent: " << e.what() << '\n';
    return 1;
  }
}
