// skein_ground: the headless ground station. Publishes the mission, records every agent's state
// and the link status into an SQLite recording, shows a status line every second, and prints the
// run's summary (the same fields as skein-sim). `skein_ground export` turns a recording into
// skein-sim's CSVs.

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "ground_station/export.h"
#include "ground_station/live_view.h"
#include "ground_station/recorder.h"
#include "skein/cli/args.h"
#include "skein/cli/common_options.h"
#include "skein/cli/output.h"
#include "skein/cli/process.h"
#include "skein/cli/run_output.h"
#include "skein/config/load.h"
#include "skein/config/qos.h"
#include "skein/core/sample_check.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/participant.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace {

namespace core = skein::core;
namespace dds = skein::dds;
namespace ground = skein::ground;
namespace msg = skein::msg;

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInterrupted = 130;

constexpr const char* kDefaultQosPath = "config/qos.yaml";
constexpr double kDefaultStartDelayS = 5.0;
constexpr double kDefaultMatchTimeoutS = 60.0;
constexpr double kDefaultStepTimeoutS = 2.0;
// Realtime default timeout: start delay + mission duration + this margin [s].
constexpr double kRealtimeTimeoutMarginS = 30.0;
constexpr auto kPollPeriod = std::chrono::milliseconds(100);
constexpr double kStatusPeriodS = 1.0;
// A batch is committed at least this often, even when no step completes [s].
constexpr double kMaxBatchAgeS = 1.0;
// After every agent finished, how long to wait for the last steps' link status [s].
constexpr double kDrainGraceS = 1.0;
// Rejected samples logged individually in the events table, per verdict.
constexpr std::uint64_t kMaxRejectionEvents = 100;

double MonotonicNowS() { return static_cast<double>(skein::cli::NowMonotonicNs()) * 1e-9; }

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

// "skein_<scenario>_<UTC time>.db" in the working directory.
std::string DefaultDbPath(const std::string& scenario, std::time_t now) {
  std::string name = scenario.empty() ? "run" : scenario;
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) c = '_';
  }
  return "skein_" + name + "_" + FormatUtc(now, "%Y%m%d-%H%M%S") + ".db";
}

// The agent id of a writer process named "skein_agent_<id>", or 0 for any other process.
int WriterAgentId(const std::string& writer) {
  constexpr std::string_view kPrefix = "skein_agent_";
  if (writer.rfind(kPrefix, 0) != 0) return 0;
  int id = 0;
  const char* first = writer.data() + kPrefix.size();
  const char* last = writer.data() + writer.size();
  const auto [end, ec] = std::from_chars(first, last, id);
  if (ec != std::errc() || end != last || id < 1 || dds::AgentParticipantName(id) != writer) {
    return 0;
  }
  return id;
}

// Accepts a state only from the agent's own process, with step in [0, num_steps].
core::SampleVerdict CheckState(const core::SampleLimits& limits, std::int64_t num_steps,
                               const dds::Received<msg::AgentState>& r) {
  const int writer_id = WriterAgentId(r.writer);
  const auto claimed = static_cast<int>(r.data.id());
  // The recorder keeps every step, so only the future and negative steps are out ("stale" means
  // step < 0 with tau_m = num_steps).
  core::SampleVerdict v =
      core::CheckSample(limits, claimed, writer_id, r.data.step(), num_steps, dds::FromMsg(r.data));
  if (v == core::SampleVerdict::kAccepted && writer_id == 0) v = core::SampleVerdict::kSpoofed;
  return v;
}

// Accepts a link status only from netem, with links between known agents.
core::SampleVerdict CheckLinks(int num_agents, std::int64_t num_steps,
                               const dds::Received<msg::LinkStatus>& r) {
  for (const msg::LinkState& l : r.data.links()) {
    if (l.i() < 1 || l.j() < 1 || l.i() > static_cast<std::uint32_t>(num_agents) ||
        l.j() > static_cast<std::uint32_t>(num_agents)) {
      return core::SampleVerdict::kUnknownId;
    }
  }
  if (r.writer != dds::kNetemParticipantName) return core::SampleVerdict::kSpoofed;
  if (r.data.step() > num_steps) return core::SampleVerdict::kFuture;
  if (r.data.step() < 0) return core::SampleVerdict::kStale;
  return core::SampleVerdict::kAccepted;
}

ground::StateSample ToSample(const dds::Received<msg::AgentState>& r, std::int64_t now_ns) {
  ground::StateSample s;
  s.agent_id = static_cast<int>(r.data.id());
  s.step = r.data.step();
  s.state = dds::FromMsg(r.data);
  s.input = dds::FromMsg(r.data.input());
  s.internal_delay = r.data.internal_delay();
  s.source_time_ns = r.data.source_time_ns();
  s.received_ns = r.reception_timestamp_ns != 0 ? r.reception_timestamp_ns : now_ns;
  return s;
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

// "3 (spoofed 2, non_finite 1)", or "0".
std::string RejectionCounts(const core::SampleCounters& c) {
  std::string out = std::to_string(c.rejected());
  std::string detail;
  for (int k = 1; k < core::kNumSampleVerdicts; ++k) {
    const auto v = static_cast<core::SampleVerdict>(k);
    if (c[v] == 0) continue;
    if (!detail.empty()) detail += ", ";
    detail += std::string(core::VerdictName(v)) + " " + std::to_string(c[v]);
  }
  return detail.empty() ? out : out + " (" + detail + ")";
}

std::vector<skein::cli::OptionSpec> RunOptions() {
  std::vector<skein::cli::OptionSpec> o = skein::cli::CommonDdsOptions();  // config, qos, domain
  for (auto& opt : o) {
    if (opt.name == "qos") {
      opt.help = "DDS settings YAML";
      opt.default_value = "$SKEIN_QOS, else ./" + std::string(kDefaultQosPath) +
                          " if present, else built-in defaults";
    }
  }
  o.insert(
      o.end(),
      {
          {"db", "SQLite recording to create (must not exist)", true,
           "skein_<scenario>_<UTC time>.db"},
          {"mode", "lockstep | realtime", true, "lockstep"},
          {"start-delay", "realtime: the mission starts this many seconds after publishing", true,
           "5"},
          {"expect-readers",
           "wait until this many mission readers (the agents, plus netem) and every agent's state "
           "writer (and, with netem, its link-status writer) have matched before publishing",
           true, "N (the agents)"},
          {"match-timeout", "publish anyway after waiting this many seconds for the swarm", true,
           "60"},
          {"step-timeout",
           "seconds to wait for a step's missing states; an agent silent this long after "
           "reporting counts as lost",
           true, "2"},
          {"timeout", "give up (exit 1) if the agents have not finished after this many seconds",
           true, "realtime: start delay + steps * sigma + 30; lockstep: 0 = none"},
          {"json", "print the summary as JSON on stdout", false, ""},
      });
  return o;
}

std::vector<skein::cli::OptionSpec> ExportOptions() {
  return {
      {"db", "the SQLite recording", true, ""},
      {"out", "directory for states.csv and links.csv (skein-sim's format)", true, ""},
  };
}

// The DDS settings and where they came from (for the recording's meta).
struct Qos {
  skein::config::DdsSettings settings;
  std::string source;
};

Qos LoadQos(const skein::cli::Args& args) {
  const char* env = std::getenv("SKEIN_QOS");
  const bool from_env = env != nullptr && *env != '\0';
  if (const auto path = args.Get("qos")) return {skein::cli::LoadDdsFromArgs(args), *path};
  if (from_env) return {skein::cli::LoadDdsFromArgs(args), env};
  Qos qos{{}, kDefaultQosPath};
  if (std::filesystem::exists(kDefaultQosPath)) {
    qos.settings = skein::config::LoadDdsSettings(kDefaultQosPath);
  } else {
    qos.source = "built-in defaults";
    std::cerr << "skein_ground: no " << kDefaultQosPath
              << " in the working directory; using the built-in DDS settings\n";
  }
  // --domain as in cli::LoadDdsFromArgs.
  const long long domain = args.GetInt("domain", qos.settings.domain_id);
  if (domain < 0 || domain > 232) throw skein::cli::UsageError("--domain must be in 0..232");
  qos.settings.domain_id = static_cast<int>(domain);
  return qos;
}

// Everything the receive loop updates.
class Session {
 public:
  Session(const core::SwarmSpec& spec, ground::Recorder* rec, ground::LiveView* live)
      : spec_(spec), rec_(rec), live_(live), seen_(static_cast<std::size_t>(spec.num_agents)) {
    limits_.num_agents = spec.num_agents;
    limits_.tau_m =
        static_cast<int>(std::min<std::int64_t>(spec.steps, std::numeric_limits<int>::max()));
  }

  void OnState(const dds::Received<msg::AgentState>& r, double now_s) {
    const std::int64_t now_ns = skein::cli::NowRealtimeNs();
    const core::SampleVerdict v = CheckState(limits_, spec_.steps, r);
    live_->AddVerdict(v);
    if (v != core::SampleVerdict::kAccepted) {
      LogRejection(v, now_ns,
                   "state of agent " + std::to_string(r.data.id()) + " step " +
                       std::to_string(r.data.step()) + " from '" + r.writer + "'");
      return;
    }
    const ground::StateSample s = ToSample(r, now_ns);
    rec_->RecordState(s, spec_.sigma_s);
    const bool finished = (r.data.flags() & msg::kStateFlagFinished) != 0;
    live_->AddState(s.agent_id, s.step, s.state, finished, now_s);
    if (!seen_[s.agent_id - 1]) {
      seen_[s.agent_id - 1] = true;
      rec_->RecordEvent(
          now_ns, "agent_seen",
          "agent " + std::to_string(s.agent_id) + " first state at step " + std::to_string(s.step));
    }
  }

  void OnLinks(const dds::Received<msg::LinkStatus>& r, double now_s) {
    const std::int64_t now_ns = skein::cli::NowRealtimeNs();
    const core::SampleVerdict v = CheckLinks(spec_.num_agents, spec_.steps, r);
    live_->AddVerdict(v);
    if (v != core::SampleVerdict::kAccepted) {
      LogRejection(
          v, now_ns,
          "link status of step " + std::to_string(r.data.step()) + " from '" + r.writer + "'");
      return;
    }
    int alive = 0;
    for (const msg::LinkState& l : r.data.links()) {
      rec_->RecordLink(r.data.step(), static_cast<int>(l.i()), static_cast<int>(l.j()), l.alive(),
                       l.delay_ij(), l.delay_ji());
      alive += l.alive() ? 1 : 0;
    }
    live_->AddLinkStatus(r.data.step(), alive, static_cast<int>(r.data.links().size()), now_s);
  }

 private:
  void LogRejection(core::SampleVerdict v, std::int64_t now_ns, const std::string& what) {
    if (live_->counters()[v] <= kMaxRejectionEvents) {
      rec_->RecordEvent(now_ns, "rejected", std::string(core::VerdictName(v)) + ": " + what);
    }
  }

  const core::SwarmSpec& spec_;
  ground::Recorder* rec_;
  ground::LiveView* live_;
  core::SampleLimits limits_;
  std::vector<bool> seen_;
};

void WriteMeta(const skein::cli::Args& args, const core::SwarmSpec& spec, const Qos& qos,
               bool realtime, std::time_t started, ground::Recorder* rec) {
  namespace key = ground::meta_key;
  const std::string config_path = args.Require("config");
  std::ostringstream sigma;
  sigma.precision(17);
  sigma << spec.sigma_s;
  rec->SetMeta(key::kConfigPath, config_path);
  rec->SetMeta(key::kScenarioYaml, ReadFile(config_path));
  rec->SetMeta(key::kScenarioName, spec.name);
  rec->SetMeta(key::kNumAgents, std::to_string(spec.num_agents));
  rec->SetMeta(key::kSigma, sigma.str());
  rec->SetMeta(key::kSteps, std::to_string(spec.steps));
  rec->SetMeta(key::kSeed, std::to_string(spec.seed));
  rec->SetMeta(key::kMode, realtime ? "realtime" : "lockstep");
  rec->SetMeta(key::kStartedAt, FormatUtc(started, "%Y-%m-%dT%H:%M:%SZ"));
  rec->SetMeta(key::kQosPath, qos.source);
}

void PrintSummary(const skein::cli::Args& args, const core::SwarmSpec& spec, bool realtime,
                  const ground::LiveView& live, const core::SimulationSummary& summary,
                  const std::string& db_path) {
  if (args.Has("json")) {
    skein::cli::JsonWriter w(std::cout);
    skein::cli::WriteSummaryJson(w, summary);
    std::cout << '\n';
    return;
  }
  std::cout << "scenario " << (spec.name.empty() ? args.Require("config") : spec.name)
            << ": N = " << spec.num_agents << ", sigma = " << spec.sigma_s
            << " s, tau_m = " << spec.tau_m() << ", " << (realtime ? "realtime" : "lockstep")
            << (spec.delay_compensated ? ", delay-compensated" : "") << '\n'
            << skein::cli::FormatSummary(summary) << "missing agent-steps: " << live.drops()
            << "; rejected samples: " << RejectionCounts(live.counters())
            << "\nrecording: " << db_path << '\n';
}

// The run's command-line settings, checked.
struct RunSettings {
  bool realtime = false;
  double start_delay_s = kDefaultStartDelayS;
  double step_timeout_s = kDefaultStepTimeoutS;
  double timeout_s = 0.0;  // 0: none
  int expect_readers = 0;
  double match_timeout_s = kDefaultMatchTimeoutS;
};

RunSettings ParseRunSettings(const skein::cli::Args& args, const core::SwarmSpec& spec) {
  RunSettings r;
  const std::string mode = args.GetOr("mode", "lockstep");
  if (mode != "lockstep" && mode != "realtime") {
    throw skein::cli::UsageError("--mode must be lockstep or realtime, not '" + mode + "'");
  }
  r.realtime = mode == "realtime";
  r.start_delay_s = args.GetDouble("start-delay", kDefaultStartDelayS);
  r.step_timeout_s = args.GetDouble("step-timeout", kDefaultStepTimeoutS);
  const double mission_s = static_cast<double>(spec.steps) * spec.sigma_s;
  r.timeout_s = args.GetDouble(
      "timeout", r.realtime ? r.start_delay_s + mission_s + kRealtimeTimeoutMarginS : 0.0);
  r.expect_readers = static_cast<int>(args.GetInt("expect-readers", spec.num_agents));
  r.match_timeout_s = args.GetDouble("match-timeout", kDefaultMatchTimeoutS);
  if (r.expect_readers < 0) throw skein::cli::UsageError("--expect-readers must be >= 0");
  if (!(r.match_timeout_s >= 0.0)) throw skein::cli::UsageError("--match-timeout must be >= 0");
  if (!(r.start_delay_s >= 0.0)) throw skein::cli::UsageError("--start-delay must be >= 0");
  if (!(r.step_timeout_s > 0.0)) throw skein::cli::UsageError("--step-timeout must be > 0");
  if (!(r.timeout_s >= 0.0)) throw skein::cli::UsageError("--timeout must be >= 0 (0: none)");
  return r;
}

enum class End { kFinished, kTimeout, kInterrupted };

// Before the mission is published, the recorder must hear everyone: a state or link status written
// before its reader matched is lost for good (volatile topics), and in realtime the start time is
// fixed at publication, so publishing before discovery ends would spend the start delay on it (64
// processes on 2 cores take 20 s or more). Waits until the expected mission readers have matched,
// every agent's state writer has matched the recorder and, when netem is among the readers, its
// link-status writer too; reports progress; gives up after --match-timeout (the mission is
// durable, so late agents still get it).
template <class MissionWriter, class StateReader, class LinkReader>
void WaitForSwarm(const RunSettings& run, int num_agents, const MissionWriter& mission,
                  const StateReader& states, const LinkReader& links) {
  const int link_writers = run.expect_readers > num_agents ? 1 : 0;
  const auto ready = [&] {
    return mission.matched() >= run.expect_readers && states.matched() >= num_agents &&
           links.matched() >= link_writers;
  };
  const auto counts = [&] {
    return "mission readers " + std::to_string(mission.matched()) + "/" +
           std::to_string(run.expect_readers) + ", state writers " +
           std::to_string(states.matched()) + "/" + std::to_string(num_agents) +
           ", link-status writers " + std::to_string(links.matched()) + "/" +
           std::to_string(link_writers);
  };
  const double t0 = MonotonicNowS();
  double last_report = t0;
  while (!ready() && !skein::cli::StopRequested()) {
    const double now = MonotonicNowS();
    if (now - t0 >= run.match_timeout_s) {
      std::cerr << "skein_ground: after " << run.match_timeout_s << " s only " << counts()
                << "; publishing anyway\n";
      return;
    }
    if (now - last_report >= 2.0) {
      std::cerr << "skein_ground: waiting for the swarm: " << counts() << '\n';
      last_report = now;
    }
    skein::cli::SleepUntilMonotonic(skein::cli::NowMonotonicNs() + 20'000'000);
  }
  std::cerr << "skein_ground: " << counts() << " matched after " << MonotonicNowS() - t0 << " s\n";
}

// Records states and link statuses until the mission is over, the timeout passes or a stop is
// requested; commits a batch whenever a step closes (and at least every kMaxBatchAgeS).
End Receive(const RunSettings& run, Session* session, ground::LiveView* live, ground::Recorder* rec,
            dds::Reader<msg::AgentStatePubSubType, msg::AgentState>* states,
            dds::Reader<msg::LinkStatusPubSubType, msg::LinkStatus>* links) {
  const double t0 = MonotonicNowS();
  double last_status = t0, last_commit = t0;
  std::optional<double> over_at;
  while (!skein::cli::StopRequested()) {
    states->Wait(kPollPeriod);
    const double now = MonotonicNowS();
    for (const auto& r : states->Take()) session->OnState(r, now);
    for (const auto& r : links->Take()) session->OnLinks(r, now);
    if (live->Poll(now) > 0 || now - last_commit >= kMaxBatchAgeS) {
      rec->Commit();
      last_commit = now;
    }
    if (now - last_status >= kStatusPeriodS) {
      std::cerr << live->StatusLine() << '\n';
      last_status = now;
    }
    if (live->mission_over(now)) {
      // Wait a little for the last steps' link status, then close whatever is left.
      if (!over_at) over_at = now;
      if (live->steps_closed() == live->num_steps() || now - *over_at >= kDrainGraceS) {
        return End::kFinished;
      }
    }
    if (run.timeout_s > 0.0 && now - t0 >= run.timeout_s) return End::kTimeout;
  }
  return End::kInterrupted;
}

int RunGround(const skein::cli::Args& args) {
  const std::string config_path = args.Require("config");
  const core::SwarmSpec spec = skein::config::LoadSwarmSpec(config_path);
  const RunSettings run = ParseRunSettings(args, spec);
  const Qos qos = LoadQos(args);
  const char* mode = run.realtime ? "realtime" : "lockstep";

  const std::time_t started = std::time(nullptr);
  const std::string db_path = args.GetOr("db", DefaultDbPath(spec.name, started));
  ground::Recorder rec(db_path, ground::Recorder::OpenMode::kCreate);
  WriteMeta(args, spec, qos, run.realtime, started, &rec);
  rec.RecordEvent(skein::cli::NowRealtimeNs(), "start", std::string("skein_ground ") + mode);
  rec.Commit();

  skein::cli::InstallStopHandlers();
  dds::Participant participant(qos.settings, dds::kGroundParticipantName);
  const dds::QosTiming timing = dds::MakeQosTiming(spec, run.realtime);
  // The recorder keeps late samples too: its readers are untimed (no LIFESPAN, which would drop
  // a state older than t_m before it is recorded, and no DEADLINE); they match timed writers.
  const dds::QosTiming record_timing = dds::MakeQosTiming(spec, false);
  dds::Writer<msg::MissionPubSubType, msg::Mission> mission_out(
      participant, dds::kMissionTopic,
      dds::MakeWriterQos(qos.settings, dds::TopicKind::kMission, timing));
  dds::Reader<msg::AgentStatePubSubType, msg::AgentState> states_in(
      participant, dds::kStateTopic,
      dds::MakeReaderQos(qos.settings, dds::TopicKind::kState, record_timing));
  dds::Reader<msg::LinkStatusPubSubType, msg::LinkStatus> links_in(
      participant, dds::kLinkStatusTopic,
      dds::MakeReaderQos(qos.settings, dds::TopicKind::kLinkStatus, record_timing));

  WaitForSwarm(run, spec.num_agents, mission_out, states_in, links_in);

  // The revision increases from run to run (seconds since the epoch), so agents that kept an
  // older mission recognise this one as newer. The mission is durable: late agents get it too.
  const auto revision = static_cast<std::uint32_t>(started);
  const std::int64_t start_time_ns =
      run.realtime
          ? skein::cli::NowRealtimeNs() + static_cast<std::int64_t>(run.start_delay_s * 1e9)
          : 0;
  if (!mission_out.Write(dds::MakeMission(spec, revision, start_time_ns))) {
    throw std::runtime_error("cannot publish the mission");
  }
  rec.SetMeta(ground::meta_key::kMissionRevision, std::to_string(revision));
  rec.SetMeta(ground::meta_key::kMissionStartTimeNs, std::to_string(start_time_ns));
  rec.RecordEvent(
      skein::cli::NowRealtimeNs(), "mission",
      "revision " + std::to_string(revision) + ", start_time_ns " + std::to_string(start_time_ns));
  rec.Commit();
  std::cerr << "skein_ground: published mission revision " << revision << " (" << mode << ", "
            << spec.num_agents << " agents, " << spec.steps << " steps, DDS domain "
            << qos.settings.domain_id;
  if (run.realtime) std::cerr << ", starts in " << run.start_delay_s << " s";
  std::cerr << "); recording to " << db_path << '\n';

  ground::LiveView live(spec, run.step_timeout_s, MonotonicNowS());
  Session session(spec, &rec, &live);
  const End end = Receive(run, &session, &live, &rec, &states_in, &links_in);

  const std::int64_t now_ns = skein::cli::NowRealtimeNs();
  const std::string unfinished = JoinAgents(live.unfinished_agents());
  if (end == End::kInterrupted) {
    rec.RecordEvent(now_ns, "interrupted", live.StatusLine());
    rec.Commit();
    std::cerr << live.StatusLine() << "\nskein_ground: interrupted; not finished: " << unfinished
              << "\nrecording kept in " << db_path << '\n';
    return kExitInterrupted;
  }
  if (end == End::kTimeout) {
    rec.RecordEvent(now_ns, "timeout", unfinished);
    rec.Commit();
    std::cerr << live.StatusLine() << "\nskein_ground: timeout after " << run.timeout_s
              << " s: " << live.unfinished_agents().size() << " of " << spec.num_agents
              << " agents never finished the mission: " << unfinished << "\nrecording kept in "
              << db_path << '\n';
    return kExitFailure;
  }
  const std::string lost = JoinAgents(live.lost_agents(MonotonicNowS()));
  const core::SimulationSummary summary = live.Finish();
  if (!lost.empty()) rec.RecordEvent(now_ns, "lost", lost);
  rec.RecordEvent(now_ns, "finished", live.StatusLine());
  rec.Commit();
  std::cerr << live.StatusLine() << '\n';
  if (!lost.empty()) {
    std::cerr << "skein_ground: lost before the end (silent for more than " << run.step_timeout_s
              << " s): " << lost << '\n';
  }
  if (live.counters().rejected() > 0) {
    std::cerr << "skein_ground: rejected " << RejectionCounts(live.counters()) << '\n';
  }
  PrintSummary(args, spec, run.realtime, live, summary, db_path);
  return 0;
}

int RunExport(const skein::cli::Args& args) {
  const ground::ExportResult r = ground::ExportRecording(args.Require("db"), args.Require("out"));
  std::cout << "states: " << r.states_path << " (" << r.state_rows << " rows)\n"
            << "links: " << r.links_path << " (" << r.link_rows << " rows)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const bool is_export = argc >= 2 && std::string_view(argv[1]) == "export";
  const char* program = is_export ? "skein_ground export" : "skein_ground";
  try {
    const skein::cli::Args args =
        is_export ? skein::cli::Args(argc - 1, argv + 1, program,
                                     "Writes a recording's states.csv and links.csv in skein-sim's "
                                     "format.",
                                     ExportOptions())
                  : skein::cli::Args(argc, argv, program,
                                     "Headless ground station: publishes the mission, records the "
                                     "swarm into SQLite, prints the summary.\n"
                                     "See also: skein_ground export --db PATH --out DIR",
                                     RunOptions());
    if (args.help_requested()) {
      std::cout << args.Usage();
      return 0;
    }
    return is_export ? RunExport(args) : RunGround(args);
  } catch (const skein::cli::UsageError& e) {
    std::cerr << program << ": " << e.what() << "\n(see " << program << " --help)\n";
    return kExitUsage;
  } catch (const skein::config::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return kExitFailure;
  }
}
