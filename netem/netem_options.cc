#include "netem/netem_options.h"

namespace skein::netem {

void AddNetemOptions(CLI::App& app, NetemOptions* o) {
  cli::AddConfigOption(app, &o->config_path);
  cli::AddDdsOptions(app, &o->dds);
  cli::AddModeOption(app, &o->mode);
  app.add_flag("--continuous-delay", o->continuous_delay,
               "realtime: delays uniform in [0, t_m] seconds, not whole steps");
  app.add_option_function<std::string>(
         "--relay", [o](const std::string& v) { o->relay_realization = v == "realization"; },
         "realtime: 'samples' (relay every neighbour sample on skein/link_sample, held for its "
         "delay) or 'realization' (publish only each step's link draws on skein/link_status; the "
         "agents, run with --relay realization, apply them to each other's states)")
      ->check(CLI::IsMember({"samples", "realization"}).description(""))
      ->type_name("samples|realization")
      ->default_str("samples");
  app.add_option("--startup-timeout", o->startup_timeout_s,
                 "seconds to wait for the mission and every agent")
      ->capture_default_str()
      ->check(cli::Positive());
  app.add_option("--agent-timeout", o->agent_timeout_s,
                 "lockstep: seconds an agent may stay silent at a step; then netem aborts the "
                 "mission (a ClockTick with abort_reason) and exits 1")
      ->capture_default_str()
      ->check(cli::Positive());
  app.add_option("--dead-after", o->dead_after_s,
                 "realtime: seconds without a fresh state (at least 3 sigma) before an agent is "
                 "declared dead (its links down, in the relay and in skein/link_status) until its "
                 "next state")
      ->capture_default_str()
      ->check(cli::Positive());
  cli::AddRtPriorityOption(app, &o->rt_priority, "relay loop");
  cli::AddStatsJsonOption(app, &o->stats_json);
}

CLI::App* AddSetCommand(CLI::App& app, SetOptions* o) {
  CLI::App* set = app.add_subcommand(
      "set",
      "send a runtime change (p, t_m, tau_max, links; config/README.md) to the running netem, "
      "as skein_netem_ctl on skein/netem_change, and wait for its answer: exit 0 once applied "
      "(\"applied at step S\"), 1 if refused (netem's reason), not found or not answered");
  set->add_option("change", o->change_path, "the change YAML")->required();
  set->add_option("--match-timeout", o->match_timeout_s, "seconds to look for a running netem")
      ->capture_default_str()
      ->check(cli::Positive());
  set->add_option("--answer-timeout", o->answer_timeout_s,
                  "seconds to wait for netem's answer (it answers at the step the change applies "
                  "at: raise this for a distant apply_at_step)")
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
