#include "agent/agent_options.h"

#include <charconv>

namespace skein::agent {

void AddAgentOptions(CLI::App& app, AgentOptions* o) {
  cli::AddConfigOption(app, &o->config_path)->required();
  cli::AddDdsOptions(app, &o->dds);
  app.add_option("--id", o->id, "agent id, 1..N (required unless the --host-config file has id:)");
  app.add_option("--host-config", o->host_config_path,
                 "per-host YAML file (id, interface, discovery_server), e.g. /etc/skein/host.yaml; "
                 "an --id must equal its id");
  cli::AddModeOption(app, &o->mode);
  app.add_flag("--no-netem", o->no_netem,
               "realtime: read peers' states directly (the real network is the delay)");
  app.add_option_function<std::string>(
         "--relay",
         [o](const std::string& v) {
           o->relay = v == "realization" ? RelayMode::kRealization : RelayMode::kSamples;
         },
         "realtime via netem: 'samples' (netem relays each neighbour sample) or 'realization' "
         "(netem publishes each step's link draws and this agent applies them to its neighbours' "
         "own states: the same failures and delays, with far fewer DDS samples)")
      ->check(CLI::IsMember({"samples", "realization"}).description(""))
      ->type_name("samples|realization")
      ->default_str("samples");
  app.add_option("--mission-timeout", o->mission_timeout_s, "seconds to wait for the mission")
      ->capture_default_str()
      ->check(cli::Positive());
  app.add_option("--tick-phase", o->tick_phase,
                 "realtime: tick this fraction of sigma after the nominal instant, in [0, 0.5); "
                 "'spread' gives agent i (i - 1) / N * 0.5, so that agents sharing cores do not "
                 "all wake at once (loop jitter p99 at 16 agents x 50 Hz on an idle 2-core host: "
                 "0.6 ms, against 4.5 ms with 0)")
      ->capture_default_str();
  cli::AddRtPriorityOption(app, &o->rt_priority, "control loop");
  app.add_flag("--force", o->force,
               "skip the delay-free gain check (run even if the gains are unstable)");
  app.add_flag("--check-only", o->check_only,
               "run the start-up checks (scenario, host file, DDS settings, gains) and exit before "
               "creating any DDS entity");
  cli::AddStatsJsonOption(app, &o->stats_json);
  app.add_option("--netem-timeout", o->netem_timeout_s,
                 "lockstep: stop with exit 1 when netem (the clock) has shown no sign of life for "
                 "this many seconds")
      ->default_str("the QoS lease_duration + 5")
      ->check(cli::Positive());
}

void ApplyHostId(const config::HostConfig& host, AgentOptions* o) {
  if (host.id) {
    if (o->id != 0 && o->id != *host.id) {
      throw cli::UsageError("--id " + std::to_string(o->id) + " conflicts with id: " +
                            std::to_string(*host.id) + " in the host file " + host.source);
    }
    o->id = *host.id;
  }
  if (o->id == 0) throw cli::UsageError("--id is required (or id: in the --host-config file)");
}

double ResolveTickPhase(const std::string& text, int id, int n) {
  double phase = -1.0;
  if (text == "spread") {
    phase = 0.5 * (id - 1) / static_cast<double>(n);
  } else {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), phase);
    if (ec != std::errc() || end != text.data() + text.size()) phase = -1.0;
  }
  if (!(phase >= 0.0 && phase < 0.5)) {
    throw cli::UsageError("--tick-phase must be a number in [0, 0.5) or 'spread', not '" + text +
                          "'");
  }
  return phase;
}

void CheckAgentOptions(const AgentOptions& o, const core::SwarmSpec& spec) {
  if (o.id < 1 || o.id > spec.num_agents) {
    throw cli::UsageError("--id must be in 1.." + std::to_string(spec.num_agents));
  }
  const bool realtime = o.mode == cli::RunMode::kRealtime;
  if (o.no_netem && !realtime) throw cli::UsageError("--no-netem needs --mode realtime");
  if (o.relay == RelayMode::kRealization && (!realtime || o.no_netem)) {
    throw cli::UsageError("--relay realization needs --mode realtime, without --no-netem");
  }
  if (realtime && spec.delays.t_m_s < spec.sigma_s) {
    throw cli::UsageError(
        "realtime needs t_m >= sigma (a neighbour's newest sample is one period old)");
  }
  ResolveTickPhase(o.tick_phase, o.id, spec.num_agents);
}

}  // namespace skein::agent
