#include "ground_station/ground_node.h"

#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <vector>

#include "ground_station/export.h"
#include "ground_station/live_view.h"
#include "ground_station/recorder.h"
#include "ground_station/recording_session.h"
#include "ground_station/swarm_wait.h"
#include "ground_station/uplink_run.h"
#include "skein/cli/clock.h"
#include "skein/cli/log.h"
#include "skein/cli/run_output.h"
#include "skein/cli/stop.h"
#include "skein/config/load.h"
#include "skein/core/deployment_plan.h"
#include "skein/dds/convert.h"
#include "skein/dds/participant.h"
#include "skein/dds/topics.h"

namespace skein::ground {
namespace {

using MissionWriter = dds::Writer<msg::MissionPubSubType, msg::Mission>;

std::string FormatUtc(std::time_t t, const char* format) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// "agent 2 (last step 14), agent 3 (never reported)".
std::string JoinAgents(const std::vector<std::pair<int, std::int64_t>>& agents) {
  std::string out;
  for (const auto& [id, last] : agents) {
    if (!out.empty()) out += ", ";
    out += "agent " + std::to_string(id) +
           (last < 0 ? " (never reported)" : " (last step " + std::to_string(last) + ")");
  }
  return out;
}

std::vector<int> Ids(const std::vector<std::pair<int, std::int64_t>>& agents) {
  std::vector<int> ids;
  ids.reserve(agents.size());
  for (const auto& a : agents) ids.push_back(a.first);
  return ids;
}

// "3 (spoofed 2, non_finite 1)", or "0".
std::string RejectionCounts(const core::SampleCounters& c) {
  std::string detail;
  for (int k = 1; k < core::kNumSampleVerdicts; ++k) {
    const auto v = static_cast<core::SampleVerdict>(k);
    if (c[v] == 0) continue;
    if (!detail.empty()) detail += ", ";
    detail += std::string(core::VerdictName(v)) + " " + std::to_string(c[v]);
  }
  const std::string total = std::to_string(c.rejected());
  return detail.empty() ? total : total + " (" + detail + ")";
}

void WriteMeta(const GroundOptions& o, const core::SwarmSpec& spec, const std::string& qos_source,
               std::time_t started, Recorder* rec) {
  namespace key = meta_key;
  std::ostringstream sigma;
  sigma.precision(17);
  sigma << spec.sigma_s;
  rec->SetMeta(key::kConfigPath, o.config_path);
  rec->SetMeta(key::kScenarioYaml, ReadFile(o.config_path));
  rec->SetMeta(key::kScenarioName, spec.name);
  rec->SetMeta(key::kNumAgents, std::to_string(spec.num_agents));
  rec->SetMeta(key::kSigma, sigma.str());
  rec->SetMeta(key::kSteps, std::to_string(spec.steps));
  rec->SetMeta(key::kSeed, std::to_string(spec.seed));
  rec->SetMeta(key::kMode, std::string(cli::ModeName(o.mode)));
  rec->SetMeta(key::kStartedAt, FormatUtc(started, "%Y-%m-%dT%H:%M:%SZ"));
  rec->SetMeta(key::kQosPath, qos_source);
}

const char* EndName(End end) {
  switch (end) {
    case End::kFinished:
      return "finished";
    case End::kTimeout:
      return "timeout";
    case End::kInterrupted:
      return "interrupted";
  }
  return "?";
}

}  // namespace

std::string DefaultDbPath(const std::string& scenario, std::time_t now) {
  std::string name = scenario.empty() ? "run" : scenario;
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) c = '_';
  }
  return "skein_" + name + "_" + FormatUtc(now, "%Y%m%d-%H%M%S") + ".db";
}

int RunGround(const GroundOptions& o) {
  cli::SetLogName("ground");
  if (o.config_path.empty()) throw cli::UsageError("--config is required");
  core::SwarmSpec spec = config::LoadSwarmSpec(o.config_path);
  if (o.steps) spec.steps = *o.steps;
  const RunSettings run = ResolveRunSettings(o, spec);
  const cli::LoadedDds qos = cli::LoadDds(o.dds);

  // Crazyflies: the plan is checked and the fleet connected before anything is recorded or sent.
  std::unique_ptr<UplinkRun> uplink;
  if (!o.crazyflies_path.empty()) {
    if (!run.realtime) {
      throw cli::UsageError("--crazyflies flies in real time: add --mode realtime");
    }
    try {
      uplink = std::make_unique<UplinkRun>(
          o.crazyflies_path, o.uplink == "upload" ? UplinkMode::kUpload : UplinkMode::kStream,
          o.fit_error_m, spec);
    } catch (const PlanRefused& e) {
      spdlog::error("{}", e.what());
      return cli::kExitUsage;
    }
  }

  const std::time_t started = std::time(nullptr);
  const std::string db_path = o.db_path.empty() ? DefaultDbPath(spec.name, started) : o.db_path;
  Recorder rec(db_path, Recorder::OpenMode::kCreate);
  WriteMeta(o, spec, qos.source, started, &rec);
  rec.RecordEvent(cli::NowRealtimeNs(), "start",
                  std::string("skein-ground ") + std::string(cli::ModeName(o.mode)));
  if (spec.deployment_plan) {
    // The targets O_i and their assignment, as the loader planned them for the mission.
    const std::string plan =
        core::PlanDeployment(*spec.deployment_plan, spec.num_agents, spec.sigma_s).Describe();
    spdlog::info("deployment plan:\n{}", plan);
    rec.RecordEvent(cli::NowRealtimeNs(), "deployment_plan", plan);
  }
  rec.Commit();

  cli::InstallStopHandlers();
  dds::Participant participant(qos.settings, dds::kGroundParticipantName);
  const dds::QosTiming timing = dds::MakeQosTiming(spec, run.realtime);
  MissionWriter mission_out(participant, dds::kMissionTopic,
                            dds::MakeWriterQos(qos.settings, dds::TopicKind::kMission, timing));
  StateReader states_in(participant, dds::kStateTopic,
                        dds::MakeRecorderQos(qos.settings, dds::TopicKind::kState, timing));
  LinkReader links_in(participant, dds::kLinkStatusTopic,
                      dds::MakeRecorderQos(qos.settings, dds::TopicKind::kLinkStatus, timing));

  WaitForSwarm(
      ExpectedMatches(run.expect_readers, spec.num_agents),
      [&] {
        return MatchCounts{mission_out.matched(), states_in.matched(), links_in.matched()};
      },
      run.match_timeout_s);

  if (uplink) {
    rec.RecordEvent(cli::NowRealtimeNs(), "uplink", "take-off (" + o.uplink + ")");
    rec.Commit();
    if (!uplink->TakeOffAndPosition()) {
      rec.RecordEvent(cli::NowRealtimeNs(), "uplink", "landed before the mission");
      rec.Commit();
    }
  }

  // The revision increases from run to run (seconds since the epoch), so agents that kept an
  // older mission recognise this one as newer. The mission is durable: late agents get it too.
  const auto revision = static_cast<std::uint32_t>(started);
  const std::int64_t start_time_ns =
      run.realtime ? cli::NowRealtimeNs() + cli::SecondsToNs(run.start_delay_s) : 0;
  if (!mission_out.Write(dds::MakeMission(spec, revision, start_time_ns))) {
    throw std::runtime_error("cannot publish the mission");
  }
  rec.SetMeta(meta_key::kMissionRevision, std::to_string(revision));
  rec.SetMeta(meta_key::kMissionStartTimeNs, std::to_string(start_time_ns));
  rec.RecordEvent(
      cli::NowRealtimeNs(), "mission",
      "revision " + std::to_string(revision) + ", start_time_ns " + std::to_string(start_time_ns));
  rec.Commit();
  spdlog::info(
      "published mission revision {} ({}, {} agents, {} steps, DDS domain {}{}); recording to {}",
      revision, cli::ModeName(o.mode), spec.num_agents, spec.steps, qos.settings.domain_id,
      run.realtime ? fmt::format(", starts in {} s", run.start_delay_s) : "", db_path);

  LiveView live(spec, run.step_timeout_s, cli::NowMonotonicS());
  RecordingSession session(spec, &rec, &live);
  if (uplink) {
    session.set_state_observer([&](const dds::StateReport& s) { uplink->OnState(s); });
    uplink->Start(start_time_ns);
  }
  const End end = Receive(run.timeout_s, &session, &live, &rec, &states_in, &links_in);
  std::optional<UplinkReport> uplink_report;
  if (uplink) {
    uplink_report = uplink->Finish();
    rec.RecordEvent(
        cli::NowRealtimeNs(), "uplink",
        std::string("landed: ") + LandReasonName(uplink_report->landing.reason) +
            (uplink_report->landing.message.empty() ? ""
                                                    : " (" + uplink_report->landing.message + ")"));
    rec.Commit();
  }

  const std::int64_t now_ns = cli::NowRealtimeNs();
  const auto unfinished = live.unfinished_agents();
  const auto lost = end == End::kFinished ? live.lost_agents(cli::NowMonotonicS())
                                          : decltype(live.lost_agents(0.0)){};
  const core::SimulationSummary summary = live.Finish();
  rec.RecordEvent(now_ns, EndName(end),
                  end == End::kFinished ? live.StatusLine() : JoinAgents(unfinished));
  if (!lost.empty()) rec.RecordEvent(now_ns, "lost", JoinAgents(lost));
  rec.Commit();
  spdlog::info("{}", live.StatusLine());
  if (!o.stats_json.empty()) {
    nlohmann::json stats = {{"summary", cli::SummaryToJson(summary)},
                            {"verdicts", cli::VerdictsToJson(live.counters())},
                            {"rejected", live.counters().rejected()},
                            {"missing_agent_steps", live.drops()},
                            {"lost_agents", Ids(lost)},
                            {"unfinished_agents", Ids(unfinished)},
                            {"end", EndName(end)},
                            {"recording", db_path}};
    if (uplink_report) stats["uplink"] = UplinkRun::ReportToJson(*uplink_report);
    cli::WriteJsonFile(o.stats_json, stats);
  }
  if (uplink_report) {
    for (const UavReport& u : uplink_report->uavs) {
      spdlog::info("UAV {} ({}): {} setpoints, tracking RMS {:.3f} m, max {:.3f} m{}", u.agent_id,
                   u.name, u.setpoints, u.tracking_rms_m, u.tracking_max_m, u.lost ? ", LOST" : "");
    }
  }
  if (end == End::kInterrupted) {
    spdlog::warn("interrupted; not finished: {}; recording kept in {}", JoinAgents(unfinished),
                 db_path);
    return cli::kExitInterrupted;
  }
  if (end == End::kTimeout) {
    spdlog::error(
        "timeout after {} s: {} of {} agents never finished the mission: {}; recording "
        "kept in {}",
        run.timeout_s, unfinished.size(), spec.num_agents, JoinAgents(unfinished), db_path);
    return cli::kExitFailure;
  }
  if (!lost.empty()) {
    spdlog::warn("lost before the end (silent for more than {} s): {}", run.step_timeout_s,
                 JoinAgents(lost));
  }
  if (live.counters().rejected() > 0) {
    spdlog::warn("rejected {}", RejectionCounts(live.counters()));
  }
  if (o.json) {
    std::cout << cli::SummaryToJson(summary).dump() << '\n';
  } else {
    std::cout << "scenario " << (spec.name.empty() ? o.config_path : spec.name)
              << ": N = " << spec.num_agents << ", sigma = " << spec.sigma_s
              << " s, tau_m = " << spec.tau_m() << ", " << cli::ModeName(o.mode)
              << (spec.delay_compensated ? ", delay-compensated" : "") << '\n'
              << cli::FormatSummary(summary) << "missing agent-steps: " << live.drops()
              << "; rejected samples: " << RejectionCounts(live.counters())
              << "\nrecording: " << db_path << '\n';
  }
  return cli::kExitOk;
}

int RunExport(const ExportOptions& o) {
  const ExportResult r = ExportRecording(o.db_path, o.out_dir);
  std::cout << "states: " << r.states_path << " (" << r.state_rows << " rows)\n"
            << "links: " << r.links_path << " (" << r.link_rows << " rows)\n";
  return cli::kExitOk;
}

int GroundMain(int argc, const char* const* argv) noexcept {
  return cli::RunMain<GroundCommandLine>(
      argc, argv, "skein-ground",
      "Headless ground station: publishes the mission, records the swarm into SQLite, prints the "
      "summary.",
      AddGroundCommandLine, [](const GroundCommandLine& c) {
        return c.sub_given() ? RunExport(c.sub) : RunGround(c.run);
      });
}

}  // namespace skein::ground
