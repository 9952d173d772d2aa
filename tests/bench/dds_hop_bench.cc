// skein_hop_bench: what one netem hop costs. In one run, with the same AgentState type, the same
// QoS file and the same transport, it measures three cases, one after the other:
//
//   raw        publisher process ("skein_agent_1") -> subscriber process ("skein_agent_2"), both on
//              skein/state: one DDS hop.
//   relay_d0   publisher ("skein_agent_1", skein/state) -> a real `skein_netem --mode realtime` ->
//              subscriber ("skein_agent_2", skein/link_sample through the ContentFilteredTopic
//              dst = 2). Scenario: 2 agents, link 1-2, Bernoulli p = 1, channel delay fixed 0
//              steps.
//   relay_d1   the same with the channel delay fixed at 1 step (sigma = 1 / rate: 20 ms at 50 Hz).
//
// The publisher writes one AgentState per period (50 Hz by default) on its own absolute-deadline
// clock, stamping source_time_ns = CLOCK_REALTIME just before write(). The subscriber's latency is
//   latency = DDS reception timestamp - source_time_ns - imposed delay_s
// (delay_s is the hold netem reports in the LinkSample; 0 for raw). Both timestamps are
// CLOCK_REALTIME on this host. CLOCK_REALTIME at take() is recorded as well ("at take": it adds
// the listener -> condition variable -> take() wake-up). The first --warmup samples of each case
// are left out (discovery and first-sample transients).
//
// The bench is also the mission publisher: for the relay cases it creates a participant named
// "skein_ground" (the only one netem accepts a mission from) and publishes a realtime mission
// whose start_time_ns is CLOCK_REALTIME now + --lead seconds; the publisher's step k is due at
// start_time + k sigma, as an agent's would be. The participant lives through all three cases, so
// the set of DDS participants differs between raw and relay cases by netem alone.
//
// Processes are this binary re-executed with --role pub / --role sub (posix_spawn). --role mission
// is a stand-in ground station for tests/bench/swarm_scale_bench.py: it publishes a realtime
// mission once every mission reader (agents + netem) has matched.
//
// Target: each added hop costs <= 1.5x the raw hop at p50, i.e. (relay - raw) / raw <= 1.5.

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "skein/cli/args.h"
#include "skein/cli/output.h"
#include "skein/cli/process.h"
#include "skein/config/load.h"
#include "skein/config/qos.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/link_dst_filter.h"
#include "skein/dds/participant.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

extern char** environ;

namespace skein::bench {
namespace {

namespace fs = std::filesystem;
using MissionWriter = dds::Writer<msg::MissionPubSubType, msg::Mission>;
using StateWriter = dds::Writer<msg::AgentStatePubSubType, msg::AgentState>;
using StateReader = dds::Reader<msg::AgentStatePubSubType, msg::AgentState>;
using SampleReader = dds::Reader<msg::LinkSamplePubSubType, msg::LinkSample>;

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr const char* kName = "hop_bench";
constexpr int kPublisherId = 1;
constexpr int kSubscriberId = 2;
constexpr double kTargetRatio = 1.5;       // (relay - raw) / raw at p50
constexpr double kMatchTimeoutS = 20.0;    // discovery of the peer endpoints
constexpr double kIdleTimeoutS = 2.0;      // subscriber: silence after the first sample
constexpr double kChildGraceS = 10.0;      // beyond the expected duration of a case
constexpr double kPublisherLingerS = 0.5;  // keep the writer alive for reliable repairs
constexpr double kMissionLingerS = 3.0;    // --role mission: after the last step

// ---- small helpers ---------------------------------------------------------------------------

std::int64_t SecondsToNs(double s) { return static_cast<std::int64_t>(std::llround(s * kNsPerS)); }

void SleepS(double s) { cli::SleepUntilMonotonic(cli::NowMonotonicNs() + SecondsToNs(s)); }

// Waits until `ready()` or `timeout_s` passes (or a stop is requested). @returns ready().
template <class F>
bool WaitUntil(double timeout_s, F ready) {
  const std::int64_t deadline = cli::NowMonotonicNs() + SecondsToNs(timeout_s);
  while (!ready()) {
    if (cli::StopRequested() || cli::NowMonotonicNs() >= deadline) return false;
    SleepS(0.01);
  }
  return true;
}

const char* TransportName(config::DdsSettings::Transport t) {
  switch (t) {
    case config::DdsSettings::Transport::kShm:
      return "shm";
    case config::DdsSettings::Transport::kUdp:
      return "udp";
    case config::DdsSettings::Transport::kBoth:
      return "both";
    case config::DdsSettings::Transport::kXml:
      return "xml";
  }
  return "?";
}

// The 1-, 5- and 15-minute load averages (the bench shares the host with other work).
std::string LoadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string SelfPath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe: " + ec.message());
  return p.string();
}

// A child process (posix_spawn) with stdout and stderr in a log file. The destructor stops it
// (SIGTERM, then SIGKILL) if it is still running, so no child outlives the bench.
class Child {
 public:
  Child(std::string name, const std::vector<std::string>& argv, const std::string& log_path)
      : name_(std::move(name)) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const int rc = posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  }
  ~Child() { Stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // Waits up to `timeout_s` for the child to exit. @returns its exit code, or nullopt if it is
  // still running; a signal is reported as 128 + signal.
  std::optional<int> Wait(double timeout_s) {
    if (exit_code_) return exit_code_;
    const std::int64_t deadline = cli::NowMonotonicNs() + SecondsToNs(timeout_s);
    for (;;) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return exit_code_;
      }
      if (r < 0 && errno != EINTR) {
        exit_code_ = -1;
        return exit_code_;
      }
      if (cli::NowMonotonicNs() >= deadline) return std::nullopt;
      SleepS(0.01);
    }
  }
  // SIGTERM, up to 3 s for a clean exit, then SIGKILL.
  void Stop() {
    if (exit_code_) return;
    kill(pid_, SIGTERM);
    if (!WaitIgnoringStop(3.0)) {
      kill(pid_, SIGKILL);
      WaitIgnoringStop(5.0);
    }
  }
  const std::string& name() const { return name_; }

 private:
  bool WaitIgnoringStop(double timeout_s) {
    const std::int64_t deadline = cli::NowMonotonicNs() + SecondsToNs(timeout_s);
    while (cli::NowMonotonicNs() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return true;
      }
      timespec ts{0, 10'000'000};
      nanosleep(&ts, nullptr);
    }
    return false;
  }
  std::string name_;
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

// ---- --role pub ------------------------------------------------------------------------------

// Publishes `count` AgentStates of agent 1, step k due at start_time + k / rate.
int RunPublisher(const cli::Args& args, const config::DdsSettings& settings) {
  const double rate_hz = args.GetDouble("rate", 50.0);
  const double sigma_s = 1.0 / rate_hz;
  const auto count = args.GetInt("count", 0);
  const std::int64_t start_rt = std::stoll(args.Require("start-time-ns"));
  const dds::QosTiming timing{sigma_s, args.GetDouble("t-m", 2.0 * sigma_s), true};
  dds::Participant participant(settings, dds::AgentParticipantName(kPublisherId));
  StateWriter out(participant, dds::kStateTopic,
                  dds::MakeWriterQos(settings, dds::TopicKind::kState, timing));
  if (!WaitUntil(kMatchTimeoutS, [&] { return out.matched() >= 1; })) {
    cli::Log("pub", "no state reader matched");
    return 1;
  }
  const std::int64_t offset = cli::NowRealtimeNs() - cli::NowMonotonicNs();
  const std::int64_t start_mono = start_rt - offset;
  if (cli::NowMonotonicNs() > start_mono) {
    cli::Log("pub", "matched after the start time; raise --lead");
    return 1;
  }
  const std::int64_t period_ns = SecondsToNs(sigma_s);
  msg::AgentState m;
  m.id(kPublisherId);
  m.flags(msg::kStateFlagRunning);
  m.revision(1);
  m.internal_delay(-1);
  std::int64_t refused = 0;
  for (std::int64_t k = 0; k < count && !cli::StopRequested(); ++k) {
    cli::SleepUntilMonotonic(start_mono + k * period_ns);
    m.step(k);
    m.pos().x(0.01 * static_cast<double>(k % 100));
    m.source_time_ns(cli::NowRealtimeNs());
    if (!out.Write(m)) ++refused;
  }
  SleepS(kPublisherLingerS);
  cli::Log("pub", std::to_string(count) + " samples written, " + std::to_string(refused) +
                      " refused by the middleware");
  return 0;
}

// ---- --role sub ------------------------------------------------------------------------------

struct Record {
  std::int64_t step = 0;
  std::int64_t source_ns = 0;
  std::int64_t reception_ns = 0;
  std::int64_t take_ns = 0;
  double delay_s = 0.0;
};

// Reads agent 1's samples (raw: skein/state; relay: skein/link_sample with dst = 2) until the
// last step arrives or the stream goes quiet, and writes one Record per line to --out.
int RunSubscriber(const cli::Args& args, const config::DdsSettings& settings) {
  const double rate_hz = args.GetDouble("rate", 50.0);
  const double sigma_s = 1.0 / rate_hz;
  const auto count = args.GetInt("count", 0);
  const bool relay = args.Require("case") == "relay";
  const dds::QosTiming timing{sigma_s, args.GetDouble("t-m", 2.0 * sigma_s), true};
  dds::Participant participant(settings, dds::AgentParticipantName(kSubscriberId));
  std::optional<StateReader> states;
  std::optional<SampleReader> samples;
  if (relay) {
    samples.emplace(
        participant, dds::kLinkSampleTopic,
        dds::MakeReaderQos(settings, dds::TopicKind::kLinkSample, timing),
        dds::ContentFilter{
            dds::kLinkDstExpression, {std::to_string(kSubscriberId)}, dds::kLinkDstFilterClass});
    // Ready once netem's link-sample writer has matched, so no sample is written before it.
    if (!WaitUntil(kMatchTimeoutS, [&] { return samples->matched() >= 1; })) {
      cli::Log("sub", "netem's link-sample writer never matched");
      return 1;
    }
  } else {
    states.emplace(participant, dds::kStateTopic,
                   dds::MakeReaderQos(settings, dds::TopicKind::kState, timing));
  }
  std::ofstream(args.Require("ready")) << "ready\n";
  std::vector<Record> records;
  const std::int64_t give_up = cli::NowMonotonicNs() + SecondsToNs(args.GetDouble("timeout", 120));
  std::int64_t last_heard = 0;
  bool done = false;
  while (!done && !cli::StopRequested() && cli::NowMonotonicNs() < give_up) {
    if (last_heard != 0 && cli::NowMonotonicNs() - last_heard > SecondsToNs(kIdleTimeoutS)) break;
    auto keep = [&](const msg::AgentState& st, std::int64_t reception_ns, double delay_s) {
      if (st.id() != kPublisherId) return;
      records.push_back(
          {st.step(), st.source_time_ns(), reception_ns, cli::NowRealtimeNs(), delay_s});
      last_heard = cli::NowMonotonicNs();
      done = done || st.step() >= count - 1;
    };
    if (relay) {
      samples->Wait(std::chrono::milliseconds(100));
      for (const auto& r : samples->Take()) {
        if (r.writer != dds::kNetemParticipantName) continue;
        keep(r.data.state(), r.reception_timestamp_ns, r.data.delay_s());
      }
    } else {
      states->Wait(std::chrono::milliseconds(100));
      for (const auto& r : states->Take()) keep(r.data, r.reception_timestamp_ns, 0.0);
    }
  }
  std::ofstream out(args.Require("out"));
  out << std::setprecision(17);
  for (const Record& r : records) {
    out << r.step << ' ' << r.source_ns << ' ' << r.reception_ns << ' ' << r.take_ns << ' '
        << r.delay_s << '\n';
  }
  cli::Log("sub", std::to_string(records.size()) + " samples received");
  return out ? 0 : 1;
}

// ---- --role mission (stand-in ground station for swarm_scale_bench.py) -------------------------

// Publishes a realtime mission for --config as "skein_ground" once --expect-readers mission readers
// have matched (or --match-timeout passed), starting --start-delay s later; stays alive until the
// mission's last step plus a few seconds, or SIGTERM. Prints "start_time_ns <T>" on stdout.
int RunMission(const cli::Args& args, const config::DdsSettings& settings) {
  const core::SwarmSpec spec = config::LoadSwarmSpec(args.Require("config"));
  const auto expect = args.GetInt("expect-readers", spec.num_agents + 1);
  const double match_timeout_s = args.GetDouble("match-timeout", 60.0);
  const double start_delay_s = args.GetDouble("start-delay", 2.0);
  const dds::QosTiming timing = dds::MakeQosTiming(spec, true);
  dds::Participant participant(settings, dds::kGroundParticipantName);
  MissionWriter out(participant, dds::kMissionTopic,
                    dds::MakeWriterQos(settings, dds::TopicKind::kMission, timing));
  const std::int64_t t0 = cli::NowMonotonicNs();
  std::int64_t next_log = t0 + kNsPerS;
  if (!WaitUntil(match_timeout_s, [&] {
        if (cli::NowMonotonicNs() >= next_log) {
          cli::Log("mission", std::to_string(out.matched()) + " of " + std::to_string(expect) +
                                  " mission readers matched");
          next_log += kNsPerS;
        }
        return out.matched() >= expect;
      })) {
    if (cli::StopRequested()) return 130;
    cli::Log("mission", "only " + std::to_string(out.matched()) + " of " + std::to_string(expect) +
                            " mission readers matched; publishing anyway");
  }
  const double matched_after_s = static_cast<double>(cli::NowMonotonicNs() - t0) * 1e-9;
  const std::int64_t start_rt = cli::NowRealtimeNs() + SecondsToNs(start_delay_s);
  if (!out.Write(dds::MakeMission(spec, 1, start_rt))) {
    cli::Log("mission", "the middleware refused the mission");
    return 1;
  }
  std::cout << "start_time_ns " << start_rt << "\nmatched_readers " << out.matched()
            << "\nmatched_after_s " << matched_after_s << std::endl;
  cli::Log("mission", "published to " + std::to_string(out.matched()) + " readers after " +
                          std::to_string(matched_after_s) + " s; starts in " +
                          std::to_string(start_delay_s) + " s");
  const double run_s =
      start_delay_s + static_cast<double>(spec.steps) * spec.sigma_s + kMissionLingerS;
  SleepS(run_s);
  return 0;
}

// ---- the orchestrator --------------------------------------------------------------------------

struct CaseResult {
  std::string name;
  std::string description;
  int hops = 1;
  double imposed_delay_s = 0.0;
  std::int64_t expected = 0;
  std::int64_t received = 0;
  cli::Percentiles latency_us;          // reception timestamp - source time - delay
  cli::Percentiles latency_at_take_us;  // CLOCK_REALTIME at take() - source time - delay
  bool reception_timestamp_valid = true;
  std::string netem_stats_json;  // netem's --stats-json, verbatim (relay cases)
  std::vector<std::string> errors;
};

struct BenchOptions {
  std::string self;
  std::string netem;
  std::string qos_path;
  config::DdsSettings settings;
  double rate_hz = 50.0;
  std::int64_t samples = 1000;
  std::int64_t warmup = 50;
  double lead_s = 2.0;
  fs::path dir;
  std::string load_before;
  std::string load_after;
};

std::string ReadFile(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string Tail(const fs::path& p, std::size_t n) {
  const std::string s = ReadFile(p);
  return s.size() > n ? s.substr(s.size() - n) : s;
}

// A 2-agent, 1-link scenario for netem: p = 1, channel delay fixed at `delay_steps`, t_m = 2 sigma.
std::string WriteScenario(const BenchOptions& o, int delay_steps, std::int64_t steps) {
  const double sigma_s = 1.0 / o.rate_hz;
  const fs::path path = o.dir / ("relay_d" + std::to_string(delay_steps) + ".yaml");
  std::ofstream f(path);
  f << std::setprecision(17) << "# written by skein_hop_bench\n"
    << "name: hop_bench_delay" << delay_steps << "\n"
    << "num_agents: 2\n"
    << "sigma: " << sigma_s << "\n"
    << "gains: {k1: 1.0, k2: 1.5}\n"
    << "edges: [[1, 2]]\n"
    << "link_model: {kind: bernoulli, p: 1.0}\n"
    << "delays:\n"
    << "  t_m: " << 2.0 * sigma_s << "\n"
    << "  internal: {default: {kind: fixed, steps: 0}}\n"
    << "  channel: {default: {kind: fixed, steps: " << delay_steps << "}}\n"
    << "formation: {kind: circle_consistent, radius: 1.0, period_steps: 200}\n"
    << "initial: {kind: explicit, positions: [[0, 0, 0], [1, 0, 0]]}\n"
    << "seed: 1\n"
    << "steps: " << steps << "\n";
  if (!f) throw std::runtime_error("cannot write " + path.string());
  return path.string();
}

std::vector<std::string> CommonArgs(const BenchOptions& o) {
  return {"--qos",    o.qos_path,
          "--domain", std::to_string(o.settings.domain_id),
          "--rate",   std::to_string(o.rate_hz)};
}

// One case: spawn (netem,) subscriber and publisher, collect the subscriber's records.
CaseResult RunCase(const BenchOptions& o, dds::Participant& ground, const std::string& name,
                   std::optional<int> delay_steps) {
  CaseResult res;
  res.name = name;
  const bool relay = delay_steps.has_value();
  const double sigma_s = 1.0 / o.rate_hz;
  const std::int64_t count = o.warmup + o.samples;
  res.hops = relay ? 2 : 1;
  res.imposed_delay_s = relay ? *delay_steps * sigma_s : 0.0;
  res.expected = o.samples;
  std::ostringstream desc;
  if (relay) {
    desc << "agent -> netem -> agent, fixed delay " << *delay_steps << " step"
         << (*delay_steps == 1 ? "" : "s") << " (" << res.imposed_delay_s * 1e3 << " ms)";
  } else {
    desc << "publisher -> subscriber";
  }
  res.description = desc.str();
  cli::Log(kName, "case " + name + ": " + res.description + ", " + std::to_string(count) +
                      " samples at " + std::to_string(o.rate_hz) + " Hz");
  const fs::path dir = o.dir / name;
  fs::create_directories(dir);
  const fs::path ready = dir / "sub.ready";
  const fs::path records = dir / "sub.records";
  const fs::path netem_stats = dir / "netem_stats.json";
  const double case_s = o.lead_s + static_cast<double>(count) * sigma_s + kChildGraceS;

  std::unique_ptr<Child> netem;
  std::optional<MissionWriter> mission_out;
  if (relay) {
    const std::string scenario = WriteScenario(o, *delay_steps, count + 2);
    netem = std::make_unique<Child>(
        "netem",
        std::vector<std::string>{o.netem, "--config", scenario, "--qos", o.qos_path, "--domain",
                                 std::to_string(o.settings.domain_id), "--mode", "realtime",
                                 "--startup-timeout", "30", "--stats-json", netem_stats.string()},
        (dir / "netem.log").string());
    const core::SwarmSpec spec = config::LoadSwarmSpec(scenario);
    mission_out.emplace(ground, dds::kMissionTopic,
                        dds::MakeWriterQos(o.settings, dds::TopicKind::kMission,
                                           {spec.sigma_s, spec.delays.t_m_s, true}));
  }
  auto sub_args = std::vector<std::string>{o.self,
                                           "--role",
                                           "sub",
                                           "--case",
                                           relay ? "relay" : "raw",
                                           "--count",
                                           std::to_string(count),
                                           "--ready",
                                           ready.string(),
                                           "--out",
                                           records.string(),
                                           "--timeout",
                                           std::to_string(case_s + kMatchTimeoutS)};
  for (const auto& a : CommonArgs(o)) sub_args.push_back(a);
  Child sub("sub", sub_args, (dir / "sub.log").string());
  if (!WaitUntil(kMatchTimeoutS + 5, [&] { return fs::exists(ready); })) {
    res.errors.push_back("subscriber not ready: " + Tail(dir / "sub.log", 400));
    return res;
  }
  std::int64_t start_rt = 0;
  if (relay) {
    if (!WaitUntil(kMatchTimeoutS, [&] { return mission_out->matched() >= 1; })) {
      res.errors.push_back("netem's mission reader never matched: " + Tail(dir / "netem.log", 400));
      return res;
    }
    const core::SwarmSpec spec = config::LoadSwarmSpec(
        (o.dir / ("relay_d" + std::to_string(*delay_steps) + ".yaml")).string());
    start_rt = cli::NowRealtimeNs() + SecondsToNs(o.lead_s);
    mission_out->Write(
        dds::MakeMission(spec, static_cast<std::uint32_t>(1 + *delay_steps), start_rt));
  } else {
    start_rt = cli::NowRealtimeNs() + SecondsToNs(o.lead_s);
  }
  auto pub_args = std::vector<std::string>{o.self,
                                           "--role",
                                           "pub",
                                           "--count",
                                           std::to_string(count),
                                           "--start-time-ns",
                                           std::to_string(start_rt)};
  for (const auto& a : CommonArgs(o)) pub_args.push_back(a);
  Child pub("pub", pub_args, (dir / "pub.log").string());

  const auto pub_rc = pub.Wait(case_s);
  const auto sub_rc = sub.Wait(kIdleTimeoutS + 5.0);
  if (pub_rc != 0) res.errors.push_back("publisher failed: " + Tail(dir / "pub.log", 400));
  if (sub_rc != 0) res.errors.push_back("subscriber failed: " + Tail(dir / "sub.log", 400));
  if (netem) {
    // netem runs until start + (steps + tau_m + 4) sigma, then writes its statistics.
    if (netem->Wait(5.0) != 0)
      res.errors.push_back("netem failed: " + Tail(dir / "netem.log", 400));
    res.netem_stats_json = ReadFile(netem_stats);
    const std::string log = ReadFile(dir / "netem.log");
    if (log.find("rejected a state") != std::string::npos) {
      res.errors.push_back("netem rejected states: " + Tail(dir / "netem.log", 400));
    }
  }
  mission_out.reset();

  std::vector<double> lat_us, take_us;
  std::ifstream in(records);
  Record r;
  std::int64_t invalid_reception = 0;
  while (in >> r.step >> r.source_ns >> r.reception_ns >> r.take_ns >> r.delay_s) {
    if (r.step < o.warmup) continue;
    const double delay_ns = r.delay_s * 1e9;
    if (r.reception_ns <= 0 || r.reception_ns < r.source_ns) ++invalid_reception;
    lat_us.push_back((static_cast<double>(r.reception_ns - r.source_ns) - delay_ns) * 1e-3);
    take_us.push_back((static_cast<double>(r.take_ns - r.source_ns) - delay_ns) * 1e-3);
  }
  res.received = static_cast<std::int64_t>(lat_us.size());
  res.reception_timestamp_valid = invalid_reception == 0;
  res.latency_at_take_us = cli::CalcPercentiles(take_us);
  // Fall back to the take time if the middleware did not stamp the reception.
  res.latency_us =
      res.reception_timestamp_valid ? cli::CalcPercentiles(lat_us) : res.latency_at_take_us;
  return res;
}

double Ratio(const CaseResult& relay, const CaseResult& raw) {
  return (relay.latency_us.p50 - raw.latency_us.p50) / raw.latency_us.p50;
}

void PrintTable(const BenchOptions& o, const std::vector<CaseResult>& cases) {
  std::cout
      << "skein_hop_bench: AgentState at " << o.rate_hz << " Hz, " << o.samples
      << " samples per case (+" << o.warmup << " warm-up), transport "
      << TransportName(o.settings.transport) << ", QoS " << o.qos_path << "\n"
      << "latency = reception timestamp - source_time_ns - imposed delay_s [us]; load average "
      << o.load_before << " before, " << o.load_after << " after\n\n";
  std::cout << std::left << std::setw(10) << "case" << std::setw(54) << "path" << std::right
            << std::setw(9) << "received" << std::setw(10) << "p50" << std::setw(10) << "p99"
            << std::setw(10) << "max" << std::setw(14) << "p50 at take"
            << "\n";
  std::cout << std::fixed << std::setprecision(1);
  for (const CaseResult& c : cases) {
    std::ostringstream recv;
    recv << c.received << "/" << c.expected;
    std::cout << std::left << std::setw(10) << c.name << std::setw(54) << c.description
              << std::right << std::setw(9) << recv.str() << std::setw(10) << c.latency_us.p50
              << std::setw(10) << c.latency_us.p99 << std::setw(10) << c.latency_us.max
              << std::setw(14) << c.latency_at_take_us.p50 << "\n";
  }
  std::cout << "\n";
  for (std::size_t k = 1; k < cases.size(); ++k) {
    const double ratio = Ratio(cases[k], cases[0]);
    std::cout << "(" << cases[k].name << " - raw) / raw at p50 = " << std::setprecision(2) << ratio
              << "  (target <= " << kTargetRatio << ": "
              << (ratio <= kTargetRatio ? "met" : "NOT met") << ")\n";
  }
  for (const CaseResult& c : cases) {
    if (!c.reception_timestamp_valid) {
      std::cout << c.name << ": no usable DDS reception timestamp; latency is at take()\n";
    }
    for (const auto& e : c.errors) std::cout << c.name << ": ERROR " << e << "\n";
  }
  std::cout.unsetf(std::ios::floatfield);
}

void WritePercentiles(cli::JsonWriter& w, const cli::Percentiles& p) {
  w.BeginObject();
  w.Key("count");
  w.Integer(static_cast<long long>(p.count));
  w.Key("p50");
  w.Number(p.p50);
  w.Key("p99");
  w.Number(p.p99);
  w.Key("max");
  w.Number(p.max);
  w.EndObject();
}

void WriteJson(const std::string& path, const BenchOptions& o,
               const std::vector<CaseResult>& cases) {
  std::ofstream f(path);
  cli::JsonWriter w(f);
  w.BeginObject();
  w.Key("bench");
  w.String("skein_hop_bench");
  w.Key("rate_hz");
  w.Number(o.rate_hz);
  w.Key("samples");
  w.Integer(o.samples);
  w.Key("warmup");
  w.Integer(o.warmup);
  w.Key("qos");
  w.String(o.qos_path);
  w.Key("transport");
  w.String(TransportName(o.settings.transport));
  w.Key("domain");
  w.Integer(o.settings.domain_id);
  w.Key("loadavg_before");
  w.String(o.load_before);
  w.Key("loadavg_after");
  w.String(o.load_after);
  w.Key("latency_definition");
  w.String("reception_timestamp - source_time_ns - imposed delay_s, microseconds");
  w.Key("cases");
  w.BeginArray();
  for (const CaseResult& c : cases) {
    w.BeginObject();
    w.Key("name");
    w.String(c.name);
    w.Key("path");
    w.String(c.description);
    w.Key("hops");
    w.Integer(c.hops);
    w.Key("imposed_delay_s");
    w.Number(c.imposed_delay_s);
    w.Key("expected");
    w.Integer(c.expected);
    w.Key("received");
    w.Integer(c.received);
    w.Key("reception_timestamp_valid");
    w.Bool(c.reception_timestamp_valid);
    w.Key("latency_us");
    WritePercentiles(w, c.latency_us);
    w.Key("latency_at_take_us");
    WritePercentiles(w, c.latency_at_take_us);
    w.Key("errors");
    w.BeginArray();
    for (const auto& e : c.errors) w.String(e);
    w.EndArray();
    w.EndObject();
  }
  w.EndArray();
  w.Key("added_hop_over_raw_p50");
  w.BeginObject();
  for (std::size_t k = 1; k < cases.size(); ++k) {
    w.Key(cases[k].name);
    w.Number(Ratio(cases[k], cases[0]));
  }
  w.EndObject();
  w.Key("target_ratio");
  w.Number(kTargetRatio);
  bool met = true, ok = true;
  for (std::size_t k = 1; k < cases.size(); ++k)
    met = met && Ratio(cases[k], cases[0]) <= kTargetRatio;
  for (const CaseResult& c : cases) ok = ok && c.errors.empty() && c.received > 0;
  w.Key("target_met");
  w.Bool(met && ok);
  w.Key("ok");  // every case ran and received samples
  w.Bool(ok);
  w.EndObject();
  f << '\n';
  // netem's own statistics, kept apart so the document above stays flat.
  std::ofstream n(path + ".netem");
  for (const CaseResult& c : cases) {
    if (!c.netem_stats_json.empty()) n << c.name << ' ' << c.netem_stats_json << '\n';
  }
}

int RunOrchestrator(const cli::Args& args, const config::DdsSettings& settings) {
  BenchOptions o;
  o.self = SelfPath();
  o.netem = args.GetOr("netem", (fs::path(o.self).parent_path() / "skein_netem").string());
  o.qos_path = fs::absolute(args.GetOr("qos", SKEIN_CONFIG_DIR "/qos.yaml")).string();
  o.settings = settings;
  o.rate_hz = args.GetDouble("rate", 50.0);
  o.samples = args.GetInt("samples", 1000);
  o.warmup = args.GetInt("warmup", 50);
  o.lead_s = args.GetDouble("lead", 2.0);
  if (!(o.rate_hz > 0 && o.rate_hz <= 1000))
    throw cli::UsageError("--rate must be in (0, 1000] Hz");
  if (o.samples < 1 || o.warmup < 0) throw cli::UsageError("--samples >= 1, --warmup >= 0");
  if (!fs::exists(o.netem))
    throw cli::UsageError("skein_netem not found at " + o.netem + " (--netem)");
  std::string tmpl = (fs::temp_directory_path() / "skein_hop_bench_XXXXXX").string();
  if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot create a temp directory");
  o.dir = tmpl;
  cli::Log(kName, "temp dir " + o.dir.string());

  o.load_before = LoadAverage();
  std::vector<CaseResult> cases;
  {
    // The stand-in ground station, alive through all cases (see the file comment).
    dds::Participant ground(settings, dds::kGroundParticipantName);
    cases.push_back(RunCase(o, ground, "raw", std::nullopt));
    if (!cli::StopRequested()) cases.push_back(RunCase(o, ground, "relay_d0", 0));
    if (!cli::StopRequested()) cases.push_back(RunCase(o, ground, "relay_d1", 1));
  }
  if (cli::StopRequested()) {
    std::cerr << "skein_hop_bench: interrupted; temp files kept in " << o.dir << '\n';
    return 130;
  }
  o.load_after = LoadAverage();
  PrintTable(o, cases);
  if (const auto json = args.Get("json")) WriteJson(*json, o, cases);
  bool ok = true;
  for (const CaseResult& c : cases) ok = ok && c.errors.empty() && c.received > 0;
  if (args.Has("keep-temp") || !ok) {
    std::cerr << "skein_hop_bench: logs in " << o.dir << '\n';
  } else {
    fs::remove_all(o.dir);
  }
  return ok ? 0 : 1;
}

std::vector<cli::OptionSpec> Options() {
  return {
      {"qos", "DDS settings YAML, shared by every process of the bench", true,
       SKEIN_CONFIG_DIR "/qos.yaml"},
      {"domain", "DDS domain id", true, "88"},
      {"rate", "publication rate [Hz]; sigma = 1 / rate", true, "50"},
      {"samples", "measured samples per case", true, "1000"},
      {"warmup", "samples left out at the start of each case", true, "50"},
      {"lead", "seconds from the mission's publication to its start", true, "2"},
      {"netem", "the skein_netem binary", true, "next to this binary"},
      {"json", "also write the results as JSON to this file", true, ""},
      {"keep-temp", "keep the temp dir (scenarios, logs, raw records)", false, ""},
      {"role", "internal: pub | sub | mission (the bench's child processes)", true, ""},
      {"case", "internal (sub): raw | relay", true, ""},
      {"count", "internal (pub, sub): samples including warm-up", true, ""},
      {"start-time-ns", "internal (pub): CLOCK_REALTIME of step 0", true, ""},
      {"t-m", "internal (pub, sub): t_m for the QoS timing [s]", true, "2 / rate"},
      {"ready", "internal (sub): file created once the reader is ready", true, ""},
      {"out", "internal (sub): where to write the received samples", true, ""},
      {"timeout", "internal (sub): give up after this many seconds", true, "120"},
      {"config", "mission role: the swarm scenario", true, ""},
      {"expect-readers", "mission role: mission readers to wait for", true, "N + 1"},
      {"match-timeout", "mission role: seconds to wait for them", true, "60"},
      {"start-delay", "mission role: the mission starts this long after it is published [s]", true,
       "2"},
  };
}

}  // namespace
}  // namespace skein::bench

int main(int argc, char** argv) {
  using namespace skein;
  try {
    const cli::Args args(argc, argv, "skein_hop_bench",
                         "DDS one-hop latency vs agent -> netem -> agent latency (AgentState, same "
                         "QoS and transport).",
                         bench::Options());
    if (args.help_requested()) {
      std::cout << args.Usage();
      return 0;
    }
    cli::InstallStopHandlers();
    config::DdsSettings settings =
        config::LoadDdsSettings(args.GetOr("qos", SKEIN_CONFIG_DIR "/qos.yaml"));
    const long long domain = args.GetInt("domain", 88);
    if (domain < 0 || domain > 232) throw cli::UsageError("--domain must be in 0..232");
    settings.domain_id = static_cast<int>(domain);
    const std::string role = args.GetOr("role", "");
    if (role == "pub") return bench::RunPublisher(args, settings);
    if (role == "sub") return bench::RunSubscriber(args, settings);
    if (role == "mission") return bench::RunMission(args, settings);
    if (!role.empty()) throw cli::UsageError("--role must be pub, sub or mission");
    return bench::RunOrchestrator(args, settings);
  } catch (const cli::UsageError& e) {
    std::cerr << "skein_hop_bench: " << e.what() << "\n(see skein_hop_bench --help)\n";
    return 2;
  } catch (const config::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "skein_hop_bench: " << e.what() << '\n';
    return 1;
  }
}
