#include "ground_station/ground_node.h"

#include <filesystem>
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
#include "ground_station/resume.h"
#include "ground_station/swarm_wait.h"
#include "ground_station/uplink_run.h"
#include "skein/cli/clock.h"
#include "skein/cli/log.h"
#include "skein/cli/run_output.h"
#include "skein/cli/stop.h"
#include "skein/config/load.h"
#include "skein/core/deployment_plan.h"
#include "skein/dds/convert.h"
#include "skein/dds/discovery_stall.h"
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
    case End::kAborted:
      return "aborted";
  }
  return "?";
}

// The ground station's participant and endpoints: the mission out; states, link statuses and, in
// lockstep, netem's clock in.
struct GroundEndpoints {
  GroundEndpoints(const config::DdsSettings& settings, const core::SwarmSpec& spec,
                  const dds::QosTiming& timing, bool realtime)
      : participant(settings, dds::kGroundParticipantName),
        mission_out(participant, dds::kMissionTopic,
                    dds::MakeWriterQos(settings, dds::TopicKind::kMission, timing)),
        states_in(participant, dds::AllAgentIds(spec.num_agents),
                  dds::MakeRecorderQos(settings, dds::TopicKind::kState, timing)),
        links_in(participant, dds::kLinkStatusTopic,
                 dds::MakeRecorderQos(settings, dds::TopicKind::kLinkStatus, timing)) {
    if (!realtime) {
      clock_in.emplace(participant, dds::kClockTopic,
                       dds::MakeReaderQos(settings, dds::TopicKind::kClock, timing));
    }
  }
  dds::Participant participant;
  MissionWriter mission_out;
  StateReader states_in;
  LinkReader links_in;
  std::optional<ClockReader> clock_in;
};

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
  if (o.steps) config::OverrideSteps(*o.steps, "--steps", &spec);
  RunSettings run = ResolveRunSettings(o, spec);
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
  if (o.resume && o.db_path.empty()) throw cli::UsageError("--resume needs --db");
  if (o.resume && uplink) {
    throw cli::UsageError(
        "--resume cannot fly Crazyflies (a flight in progress is not taken over)");
  }
  const std::string db_path = o.db_path.empty() ? DefaultDbPath(spec.name, started) : o.db_path;
  const bool resuming = o.resume && std::filesystem::exists(db_path);
  Recorder rec(db_path, resuming ? Recorder::OpenMode::kOpen : Recorder::OpenMode::kCreate);
  std::optional<ResumePoint> resumed;
  if (resuming) {
    try {
      resumed = CheckResumable(
          rec, {ReadFile(o.config_path), o.mode, spec.sigma_s, spec.tau_m(), cli::NowRealtimeNs()});
    } catch (const ResumeRefused& e) {
      spdlog::error("cannot resume: {}", e.what());
      return cli::kExitFailure;
    }
    if (o.steps && *o.steps != resumed->steps) {
      throw cli::UsageError("--steps " + std::to_string(*o.steps) + " differs from the " +
                            std::to_string(resumed->steps) + " steps of the recorded mission");
    }
    spec.steps = resumed->steps;
    run = ResolveRunSettings(o, spec);  // the realtime timeout follows the recorded step count
    // The meta of the first run stays; the restart and the time nothing was recorded are events.
    const std::int64_t now_ns = cli::NowRealtimeNs();
    rec.RecordEvent(now_ns, "resume",
                    "skein-ground restarted (run " + std::to_string(resumed->runs + 1) +
                        "): recording mission revision " + std::to_string(resumed->revision) +
                        " on from step " + std::to_string(resumed->last_step));
    rec.RecordEvent(now_ns, "gap", DescribeGap(*resumed, now_ns));
    rec.Commit();
    spdlog::warn("resuming the recording {} (mission revision {}, last recorded step {})", db_path,
                 resumed->revision, resumed->last_step);
  } else {
    WriteMeta(o, spec, qos.source, started, &rec);
    rec.RecordEvent(cli::NowRealtimeNs(), "start",
                    std::string("skein-ground ") + std::string(cli::ModeName(o.mode)));
  }
  if (spec.deployment_plan && !resuming) {
    // The targets O_i and their assignment, as the loader planned them for the mission.
    const std::string plan =
        core::PlanDeployment(*spec.deployment_plan, spec.num_agents, spec.sigma_s).Describe();
    spdlog::info("deployment plan:\n{}", plan);
    rec.RecordEvent(cli::NowRealtimeNs(), "deployment_plan", plan);
  }
  rec.Commit();

  cli::InstallStopHandlers();
  // The DDS side, built again (a new participant) if discovery stalls before the mission is out.
  const dds::QosTiming timing = dds::MakeQosTiming(spec, run.realtime);
  std::unique_ptr<GroundEndpoints> io;
  dds::RunRecreatingOnStall([&](bool recover) {
    io.reset();
    io = std::make_unique<GroundEndpoints>(qos.settings, spec, timing, run.realtime);
    WaitForSwarm(
        ExpectedMatches(run.expect_readers, spec.num_agents),
        [&] {
          if (recover) dds::ThrowIfDiscoveryStalled(io->participant);
          return MatchCounts{io->mission_out.matched(), io->states_in.matched(),
                             io->links_in.matched()};
        },
        run.match_timeout_s);
    return 0;
  });
  MissionWriter& mission_out = io->mission_out;
  StateReader& states_in = io->states_in;
  LinkReader& links_in = io->links_in;
  std::optional<ClockReader>& clock_in = io->clock_in;

  if (uplink && !resuming) {
    rec.RecordEvent(cli::NowRealtimeNs(), "uplink", "take-off (" + o.uplink + ")");
    rec.Commit();
    if (!uplink->TakeOffAndPosition()) {
      rec.RecordEvent(cli::NowRealtimeNs(), "uplink", "landed before the mission");
      rec.Commit();
    }
  }

  // The revision increases from run to run (seconds since the epoch), so agents that kept an
  // older mission recognise this one as newer. The mission is durable: late agents get it too.
  // A resumed run publishes the recorded mission again, unchanged: the durable mission died with
  // the previous ground station, and an agent restarting later must get the one being flown.
  const auto revision = resumed ? resumed->revision : static_cast<std::uint32_t>(started);
  const std::int64_t start_time_ns =
      resumed        ? resumed->start_time_ns
      : run.realtime ? cli::NowRealtimeNs() + cli::SecondsToNs(run.start_delay_s)
                     : 0;
  if (!mission_out.Write(dds::MakeMission(spec, revision, start_time_ns))) {
    throw std::runtime_error("cannot publish the mission");
  }
  if (!resumed) {
    rec.SetMeta(meta_key::kMissionRevision, std::to_string(revision));
    rec.SetMeta(meta_key::kMissionStartTimeNs, std::to_string(start_time_ns));
    rec.RecordEvent(cli::NowRealtimeNs(), "mission",
                    "revision " + std::to_string(revision) + ", start_time_ns " +
                        std::to_string(start_time_ns));
  }
  rec.Commit();
  spdlog::info(
      "published mission revision {} ({}, {} agents, {} steps, DDS domain {}{}); recording to {}",
      revision, cli::ModeName(o.mode), spec.num_agents, spec.steps, qos.settings.domain_id,
      run.realtime ? fmt::format(", starts in {} s", run.start_delay_s) : "", db_path);

  LiveView live(spec, run.step_timeout_s, cli::NowMonotonicS());
  RecordingSession session(spec, &rec, &live);
  session.set_mission_revision(revision);
  if (resumed) {
    // The summary covers the whole mission: what the previous runs recorded counts too.
    const double now_s = cli::NowMonotonicS();
    rec.ForEachState([&](const StoredState& s) {
      if (!s.state) return;
      live.AddState(s.agent_id, s.step, *s.state, s.step >= spec.steps, now_s);
      session.MarkSeen(s.agent_id);
    });
  }
  if (uplink) {
    session.set_state_observer([&](const dds::StateReport& s) { uplink->OnState(s); });
    uplink->Start(start_time_ns);
  }
  std::optional<dds::LockstepWatch> watch;
  if (clock_in) {
    watch.emplace(cli::SecondsToNs(o.netem_timeout_s.value_or(
                      dds::DefaultNetemTimeoutS(qos.settings.lease_duration_s))),
                  cli::NowMonotonicNs());
  }
  const End end = Receive(run.timeout_s, &session, &live, &rec, &states_in, &links_in,
                          {clock_in ? &*clock_in : nullptr, watch ? &*watch : nullptr});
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
  const std::int64_t steps_recorded = live.steps_closed();  // before Finish closes the rest
  const core::SimulationSummary summary = live.Finish();
  rec.RecordEvent(now_ns, EndName(end),
                  end == End::kFinished ? live.StatusLine()
                  : end == End::kAborted
                      ? watch->reason() + "; not finished: " + JoinAgents(unfinished)
                      : JoinAgents(unfinished));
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
                            {"resumed", resumed.has_value()},
                            {"recording", db_path}};
    if (uplink_report) stats["uplink"] = UplinkRun::ReportToJson(*uplink_report);
    if (end == End::kAborted) stats["abort_reason"] = watch->reason();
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
  if (end == End::kAborted) {
    spdlog::error("{}; stopped after {} steps recorded; recording kept in {}", watch->reason(),
                  steps_recorded, db_path);
    return cli::kExitFailure;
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
