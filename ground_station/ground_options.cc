#include "ground_station/ground_options.h"

namespace skein::ground {

void AddGroundOptions(CLI::App& app, GroundOptions* o) {
  cli::AddConfigOption(app, &o->config_path);
  cli::AddDdsOptions(app, &o->dds);
  app.add_option("--db", o->db_path, "SQLite recording to create (must not exist, unless --resume)")
      ->type_name("FILE")
      ->default_str("skein_<scenario>_<UTC time>.db");
  cli::AddModeOption(app, &o->mode);
  app.add_option("--steps", o->steps, "override the scenario's number of steps")
      ->check(cli::Positive());
  app.add_option("--start-delay", o->start_delay_s,
                 "realtime: the mission starts this many seconds after publishing")
      ->capture_default_str()
      ->check(cli::NonNegative());
  app.add_option("--expect-readers", o->expect_readers,
                 "wait until this many mission readers (the agents, plus netem) and every agent's "
                 "state writer (and, with netem, its link-status writer) have matched before "
                 "publishing")
      ->default_str("N (the agents)")
      ->check(cli::NonNegative());
  app.add_option("--match-timeout", o->match_timeout_s,
                 "publish anyway after waiting this many seconds for the swarm")
      ->capture_default_str()
      ->check(cli::NonNegative());
  app.add_option("--step-timeout", o->step_timeout_s,
                 "seconds to wait for a step's missing states; an agent silent this long after "
                 "reporting counts as lost")
      ->capture_default_str()
      ->check(cli::Positive());
  app.add_option("--timeout", o->timeout_s,
                 "give up (exit 1) if the agents have not finished after this many seconds; 0: "
                 "none")
      ->default_str("realtime: start delay + steps * sigma + 30; lockstep: none")
      ->check(cli::NonNegative());
  app.add_flag("--json", o->json, "print the summary as JSON on stdout");
  cli::AddStatsJsonOption(app, &o->stats_json);
  app.add_option("--crazyflies", o->crazyflies_path,
                 "fleet file (crazyswarm2-style crazyflies.yaml): fly these Crazyflies with the "
                 "swarm (realtime only)")
      ->type_name("FILE")
      ->check(CLI::ExistingFile);
  app.add_option("--uplink", o->uplink,
                 "stream: position setpoints from the agents' live states; upload: each UAV's "
                 "planned flight as poly4d pieces, started together by broadcast")
      ->capture_default_str()
      ->check(CLI::IsMember({"stream", "upload"}));
  app.add_option("--fit-error", o->fit_error_m, "upload: maximum poly4d fit error [m]")
      ->capture_default_str()
      ->check(cli::Positive());
  app.add_flag("--resume", o->resume,
               "if --db exists, go on recording the unfinished mission in it and publish that same "
               "mission again (for a supervised restart, e.g. systemd Restart=on-failure); "
               "otherwise create it");
  app.add_option("--netem-timeout", o->netem_timeout_s,
                 "lockstep: stop (exit 1, the recording kept) when netem, the clock, has shown no "
                 "sign of life for this many seconds")
      ->default_str("the QoS lease_duration + 5")
      ->check(cli::Positive());
}

CLI::App* AddExportCommand(CLI::App& app, ExportOptions* o) {
  CLI::App* cmd = app.add_subcommand("export",
                                     "write a recording's states.csv and links.csv in skein-sim's "
                                     "format");
  cmd->add_option("--db", o->db_path, "the SQLite recording")->required();
  cmd->add_option("--out", o->out_dir, "directory for states.csv and links.csv")->required();
  return cmd;
}

void AddGroundCommandLine(CLI::App& app, GroundCommandLine* c) {
  AddGroundOptions(app, &c->run);
  c->sub_command = AddExportCommand(app, &c->sub);
}

RunSettings ResolveRunSettings(const GroundOptions& o, const core::SwarmSpec& spec) {
  RunSettings r;
  r.realtime = o.mode == cli::RunMode::kRealtime;
  r.start_delay_s = o.start_delay_s;
  r.step_timeout_s = o.step_timeout_s;
  r.expect_readers = o.expect_readers.value_or(spec.num_agents);
  r.match_timeout_s = o.match_timeout_s;
  const double flight_s = static_cast<double>(spec.steps) * spec.sigma_s;
  r.timeout_s =
      o.timeout_s.value_or(r.realtime ? r.start_delay_s + flight_s + kRealtimeTimeoutMarginS : 0.0);
  return r;
}

}  // namespace skein::ground
