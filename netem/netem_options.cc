#include "netem/netem_options.h"

namespace skein::netem {

void AddNetemOptions(CLI::App& app, NetemOptions* o) {
  cli::AddConfigOption(app, &o->config_path);
  cli::AddDdsOptions(app, &o->dds);
  cli::AddModeOption(app, &o->mode);
  app.add_flag("--continuous-delay", o->continuous_delay,
               "realtime: delays uniform in [0, t_m] seconds, not whole steps");
  app.add_option("--startup-timeout", o->startup_timeout_s,
                 "seconds to wait for the mission and every agent")
      ->capture_default_str()
      ->check(cli::Positive());
  app.add_option("--agent-timeout", o->agent_timeout_s,
                 "lockstep: seconds of silence before an agent is presumed dead")
      ->capture_default_str()
      ->check(cli::Positive());
  cli::AddRtPriorityOption(app, &o->rt_priority, "relay loop");
  cli::AddStatsJsonOption(app, &o->stats_json);
}

CLI::App* AddSetCommand(CLI::App& app, SetOptions* o) {
  CLI::App* set = app.add_subcommand(
      "set",
      "publish a runtime change (p, t_m, tau_max, links; config/README.md) to a running "
      "netem and exit");
  set->add_option("change", o->change_path, "the change YAML")->required();
  set->add_option("--match-timeout", o->match_timeout_s, "seconds to look for a running netem")
      ->capture_default_str()
      ->check(cli::Positive());
  set->fallthrough();
  return set;
}

void AddNetemCommandLine(CLI::App& app, NetemCommandLine* c) {
  AddNetemOptions(app, &c->run);
  c->sub_command = AddSetCommand(app, &c->sub);
}

}  // namespace skein::netem
