// skein-hop-bench: what one netem hop costs. In one run, with the same AgentState type, the same
// QoS file and the same transport, it measures three cases, one after the other:
//
//   raw        publisher process ("skein_agent_1") -> subscriber process ("skein_agent_2"), both on
//              skein/state/1: one DDS hop.
//   relay_d0   publisher ("skein_agent_1", skein/state/1) -> a real `skein-netem --mode realtime`
//   ->
//              subscriber ("skein_agent_2", skein/link_sample through the ContentFilteredTopic
//              dst = 2). Scenario: 2 agents, link 1-2, Bernoulli p = 1, channel delay fixed 0
//              steps.
//   relay_d1   the same with the channel delay fixed at 1 step (sigma = 1 / rate: 20 ms at 50 Hz).
//
// The publisher writes one AgentState per period (50 Hz by default) on its own absolute-deadline
// clock, stamping source_time_ns = CLOCK_REALTIME just before write(). The subscriber's latency is
//   latency = DDS reception timestamp - source_time_ns - imposed delay_s
// (delay_s is the hold netem reports in the LinkSample; 0 for raw). Both timestamps are
// CLOCK_REALTIME on this host. CLOCK_REALTIME when the subscriber takes the sample is recorded as
// well ("at take": it adds the wake-up of the subscriber's loop). The first --warmup samples of
// each case are left out (discovery and first-sample transients).
//
// The bench is also the mission publisher: for the relay cases it creates a participant named
// "skein_ground" (the only one netem accepts a mission from) and publishes a realtime mission
// whose start_time_ns is CLOCK_REALTIME now + --lead seconds; the publisher's step k is due at
// start_time + k sigma, as an agent's would be. The participant lives through all three cases, so
// the set of DDS participants differs between raw and relay cases by netem alone.
//
// The publisher and the subscriber are this binary re-executed with --role pub / --role sub
// (posix_spawn); netem is `skein-netem` from the same build directory (--netem).
//
// Target: each added hop costs <= 1.5x the raw hop at p50, i.e. (relay - raw) / raw <= 1.5.

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "skein/cli/app.h"
#include "skein/cli/clock.h"
#include "skein/cli/run_output.h"
#include "skein/cli/stop.h"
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
using nlohmann::json;
using MissionWriter = dds::Writer<msg::MissionPubSubType, msg::Mission>;
using StateWriter = dds::Writer<msg::AgentStatePubSubType, msg::AgentState>;
using StateReader = dds::Reader<msg::AgentStatePubSubType, msg::AgentState>;
using SampleReader = dds::Reader<msg::LinkSamplePubSubType, msg::LinkSample>;

constexpr const char* kProgram = "skein-hop-bench";
constexpr int kPublisherId = 1;
constexpr int kSubscriberId = 2;
constexpr double kTargetRatio = 1.5;       // (relay - raw) / raw at p50
constexpr double kMatchTimeoutS = 20.0;    // discovery of the peer endpoints
constexpr double kIdleTimeoutS = 2.0;      // subscriber: silence after the first sample
constexpr double kChildGraceS = 10.0;      // beyond the expected duration of a case
constexpr double kPublisherLingerS = 0.5;  // keep the writer alive for reliable repairs

// ---- the command line --------------------------------------------------------------------------

struct HopBenchOptions {
  std::string qos_path = SKEIN_CONFIG_DIR "/qos.yaml";  ///< shared by every process of the bench
  int domain = 88;
  double rate_hz = 50.0;  ///< sigma = 1 / rate
  std::int64_t samples = 1000;
  std::int64_t warmup = 50;
  double lead_s = 2.0;  ///< from the mission's publication to its start
  std::string netem;    ///< default: skein-netem next to this binary
  std::string json_path;
  bool keep_temp = false;
  // The child processes (--role pub | sub).
  std::string role;
  std::string sub_case = "raw";  ///< sub: raw | relay
  std::int64_t count = 0;        ///< samples including the warm-up
  std::int64_t start_time_ns = 0;
  std::optional<double> t_m_s;  ///< default 2 / rate
  std::string ready_path;
  std::string out_path;
  double timeout_s = 120.0;
};

void AddHopBenchOptions(CLI::App& app, HopBenchOptions* o) {
  app.add_option("--qos", o->qos_path, "DDS settings YAML, shared by every process of the bench")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  app.add_option("--domain", o->domain, "DDS domain id")
      ->capture_default_str()
      ->check(CLI::Range(0, config::kMaxDomainId));
  app.add_option("--rate", o->rate_hz, "publication rate [Hz]; sigma = 1 / rate")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 1000.0));
  app.add_option("--samples", o->samples, "measured samples per case")
      ->capture_default_str()
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{10'000'000}));
  app.add_option("--warmup", o->warmup, "samples left out at the start of each case")
      ->capture_default_str()
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{10'000'000}));
  app.add_option("--lead", o->lead_s, "seconds from the mission's publication to its start")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 600.0));
  app.add_option("--netem", o->netem, "the skein-netem binary (default: next to this binary)");
  app.add_option("--json", o->json_path, "also write the results as JSON to this file");
  app.add_flag("--keep-temp", o->keep_temp, "keep the temp dir (scenarios, logs, raw records)");

  const std::string internal = "Internal (the bench's child processes)";
  app.add_option("--role", o->role, "pub or sub: run as the publisher or the subscriber")
      ->check(CLI::IsMember({"pub", "sub"}))
      ->group(internal);
  app.add_option("--case", o->sub_case, "sub: raw (skein/state/1) or relay (skein/link_sample)")
      ->capture_default_str()
      ->check(CLI::IsMember({"raw", "relay"}))
      ->group(internal);
  app.add_option("--count", o->count, "pub, sub: samples including the warm-up")
      ->check(cli::Positive())
      ->group(internal);
  app.add_option("--start-time-ns", o->start_time_ns, "pub: CLOCK_REALTIME of step 0")
      ->group(internal);
  app.add_option("--t-m", o->t_m_s, "pub, sub: t_m for the QoS timing [s] (default: 2 / rate)")
      ->check(cli::Positive())
      ->group(internal);
  app.add_option("--ready", o->ready_path, "sub: file created once the reader is ready")
      ->group(internal);
  app.add_option("--out", o->out_path, "sub: where to write the received samples")->group(internal);
  app.add_option("--timeout", o->timeout_s, "sub: give up after this many seconds")
      ->capture_default_str()
      ->check(cli::Positive())
      ->group(internal);
}

// ---- small helpers ---------------------------------------------------------------------------

// Waits until `ready()` or `timeout_s` passes (or a stop is requested). @returns ready().
template <class F>
bool WaitUntil(double timeout_s, F ready) {
  return cli::PollUntil(ready, cli::NowMonotonicNs() + cli::SecondsToNs(timeout_s));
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

// p50 / p99 / max of a set of latencies (exact: the smallest value with at least ceil(q n) values
// at or below it).
struct Percentiles {
  std::size_t count = 0;
  double p50 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};

Percentiles CalcPercentiles(std::vector<double> values) {
  Percentiles p;
  p.count = values.size();
  if (values.empty()) return p;
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size()))) - 1;
    return values[std::min(k, values.size() - 1)];
  };
  p.p50 = at(0.50);
  p.p99 = at(0.99);
  p.max = values.back();
  return p;
}

// A child process (posix_spawn) with stdout and stderr in a log file. The destructor stops it
// (SIGTERM, then SIGKILL) if it is still running, so no child outlives the bench.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& log_path) {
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

  // Waits up to `timeout_s` (or until a stop is requested) for the child to exit. @returns its exit
  // code, or nullopt if it is still running; a signal is reported as 128 + signal.
  std::optional<int> Wait(double timeout_s) {
    const std::int64_t deadline = cli::NowMonotonicNs() + cli::SecondsToNs(timeout_s);
    while (!Reap()) {
      if (cli::StopRequested() || cli::NowMonotonicNs() >= deadline) return std::nullopt;
      cli::SleepForSeconds(0.01);
    }
    return exit_code_;
  }
  // SIGTERM, up to 3 s for a clean exit, then SIGKILL (also after a stop request).
  void Stop() {
    if (exit_code_) return;
    kill(pid_, SIGTERM);
    if (!ReapWithin(3.0)) {
      kill(pid_, SIGKILL);
      ReapWithin(5.0);
    }
  }

 private:
  // @returns true once the child has exited (exit_code_ set).
  bool Reap() {
    if (exit_code_) return true;
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    } else if (r < 0 && errno != EINTR) {
      exit_code_ = -1;
    }
    return exit_code_.has_value();
  }
  // As Wait, but sleeping with nanosleep, which a stop request does not cut short.
  bool ReapWithin(double timeout_s) {
    const std::int64_t deadline = cli::NowMonotonicNs() + cli::SecondsToNs(timeout_s);
    while (!Reap()) {
      if (cli::NowMonotonicNs() >= deadline) return false;
      const timespec ts{0, 10'000'000};
      nanosleep(&ts, nullptr);
    }
    return true;
  }
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

dds::QosTiming ChildTiming(const HopBenchOptions& o) {
  const double sigma_s = 1.0 / o.rate_hz;
  return {sigma_s, o.t_m_s.value_or(2.0 * sigma_s), true};
}

void RequireForRole(bool given, const std::string& option) {
  if (!given) throw cli::UsageError("--role " + option);
}

// ---- --role pub ------------------------------------------------------------------------------

// Publishes --count AgentStates of agent 1, step k due at --start-time-ns + k / rate.
int RunPublisher(const HopBenchOptions& o, const config::DdsSettings& settings) {
  RequireForRole(o.count > 0 && o.start_time_ns > 0, "pub needs --count and --start-time-ns");
  dds::Participant participant(settings, dds::AgentParticipantName(kPublisherId));
  StateWriter out(participant, dds::StateTopic(kPublisherId),
                  dds::MakeWriterQos(settings, dds::TopicKind::kState, ChildTiming(o)));
  if (!WaitUntil(kMatchTimeoutS, [&] { return out.matched() >= 1; })) {
    spdlog::error("no state reader matched");
    return cli::kExitFailure;
  }
  const std::int64_t start_mono = o.start_time_ns - (cli::NowRealtimeNs() - cli::NowMonotonicNs());
  if (cli::NowMonotonicNs() > start_mono) {
    spdlog::error("matched after the start time; raise --lead");
    return cli::kExitFailure;
  }
  const std::int64_t period_ns = cli::SecondsToNs(1.0 / o.rate_hz);
  dds::StateReport report;
  report.agent_id = kPublisherId;
  report.flags = dds::kStateRunning;
  report.revision = 1;
  report.internal_delay = -1;
  std::int64_t refused = 0;
  for (std::int64_t k = 0; k < o.count && !cli::StopRequested(); ++k) {
    cli::SleepUntilMonotonic(start_mono + k * period_ns);
    report.step = k;
    report.state.pos[0] = 0.01 * static_cast<double>(k % 100);
    report.source_time_ns = cli::NowRealtimeNs();
    if (!out.Write(dds::ToMsg(report))) ++refused;
  }
  cli::SleepForSeconds(kPublisherLingerS);
  spdlog::info("{} samples written, {} refused by the middleware", o.count, refused);
  return cli::kExitOk;
}

// ---- --role sub ------------------------------------------------------------------------------

struct Record {
  std::int64_t step = 0;
  std::int64_t source_ns = 0;
  std::int64_t reception_ns = 0;
  std::int64_t take_ns = 0;
  double delay_s = 0.0;
};

// Reads agent 1's samples (raw: skein/state/1; relay: skein/link_sample with dst = 2, from netem)
// until the last step arrives or the stream goes quiet, and writes one Record per line to --out.
int RunSubscriber(const HopBenchOptions& o, const config::DdsSettings& settings) {
  RequireForRole(o.count > 0 && !o.ready_path.empty() && !o.out_path.empty(),
                 "sub needs --count, --ready and --out");
  const bool relay = o.sub_case == "relay";
  const dds::QosTiming timing = ChildTiming(o);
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
      spdlog::error("netem's link-sample writer never matched");
      return cli::kExitFailure;
    }
  } else {
    states.emplace(participant, dds::StateTopic(kPublisherId),
                   dds::MakeReaderQos(settings, dds::TopicKind::kState, timing));
  }
  std::ofstream(o.ready_path) << "ready\n";

  std::vector<Record> records;
  records.reserve(static_cast<std::size_t>(o.count));
  const std::int64_t give_up = cli::NowMonotonicNs() + cli::SecondsToNs(o.timeout_s);
  std::int64_t last_heard = 0;
  bool done = false;
  const auto keep = [&](int id, std::int64_t step, std::int64_t source_ns,
                        std::int64_t reception_ns, double delay_s) {
    if (id != kPublisherId) return;
    records.push_back({step, source_ns, reception_ns, cli::NowRealtimeNs(), delay_s});
    last_heard = cli::NowMonotonicNs();
    done = done || step >= o.count - 1;
  };
  while (!done && !cli::StopRequested() && cli::NowMonotonicNs() < give_up) {
    if (last_heard != 0 && cli::NowMonotonicNs() - last_heard > cli::SecondsToNs(kIdleTimeoutS)) {
      break;
    }
    if (relay) {
      samples->Wait(std::chrono::milliseconds(100));
      samples->TakeEach([&](const dds::Received<msg::LinkSample>& r) {
        if (r.writer != dds::kNetemParticipantName) return;
        const dds::RelayedSample s = dds::FromMsg(r.data);
        keep(s.state_id, s.state_step, s.source_time_ns, r.reception_timestamp_ns, s.delay_s);
      });
    } else {
      states->Wait(std::chrono::milliseconds(100));
      states->TakeEach([&](const dds::Received<msg::AgentState>& r) {
        const dds::StateReport s = dds::FromMsg(r.data);
        keep(s.agent_id, s.step, s.source_time_ns, r.reception_timestamp_ns, 0.0);
      });
    }
  }
  std::ofstream out(o.out_path);
  out << std::setprecision(17);
  for (const Record& r : records) {
    out << r.step << ' ' << r.source_ns << ' ' << r.reception_ns << ' ' << r.take_ns << ' '
        << r.delay_s << '\n';
  }
  spdlog::info("{} samples received", records.size());
  return out ? cli::kExitOk : cli::kExitFailure;
}

// ---- the orchestrator --------------------------------------------------------------------------

struct CaseResult {
  std::string name;
  std::string description;
  int hops = 1;
  double imposed_delay_s = 0.0;
  std::int64_t expected = 0;
  std::int64_t received = 0;
  Percentiles latency_us;          // reception timestamp - source time - delay
  Percentiles latency_at_take_us;  // CLOCK_REALTIME at take - source time - delay
  bool reception_timestamp_valid = true;
  json netem_stats;  // netem's --stats-json (relay cases); null if none
  std::vector<std::string> errors;
};

struct Bench {
  HopBenchOptions options;
  std::string self;
  std::string netem;
  std::string qos_path;  // absolute, for the children
  config::DdsSettings settings;
  fs::path dir;
  std::string load_before;
  std::string load_after;
};

// A 2-agent, 1-link scenario for netem: p = 1, channel delay fixed at `delay_steps`, t_m = 2 sigma.
std::string WriteScenario(const Bench& b, int delay_steps, std::int64_t steps) {
  const double sigma_s = 1.0 / b.options.rate_hz;
  const fs::path path = b.dir / ("relay_d" + std::to_string(delay_steps) + ".yaml");
  std::ofstream f(path);
  f << std::setprecision(17) << "# written by skein-hop-bench\n"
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

// The options every child gets, then its own.
std::vector<std::string> ChildArgs(const Bench& b, std::vector<std::string> own) {
  std::vector<std::string> args{b.self,
                                "--qos",
                                b.qos_path,
                                "--domain",
                                std::to_string(b.settings.domain_id),
                                "--rate",
                                fmt::format("{}", b.options.rate_hz)};
  args.insert(args.end(), own.begin(), own.end());
  return args;
}

// The latencies [us] of the subscriber's records past the warm-up.
void ReadRecords(const fs::path& records, std::int64_t warmup, CaseResult* res) {
  std::vector<double> lat_us, take_us;
  std::ifstream in(records);
  Record r;
  std::int64_t invalid_reception = 0;
  while (in >> r.step >> r.source_ns >> r.reception_ns >> r.take_ns >> r.delay_s) {
    if (r.step < warmup) continue;
    const double delay_ns = r.delay_s * 1e9;
    if (r.reception_ns <= 0 || r.reception_ns < r.source_ns) ++invalid_reception;
    lat_us.push_back((static_cast<double>(r.reception_ns - r.source_ns) - delay_ns) * 1e-3);
    take_us.push_back((static_cast<double>(r.take_ns - r.source_ns) - delay_ns) * 1e-3);
  }
  res->received = static_cast<std::int64_t>(lat_us.size());
  res->reception_timestamp_valid = invalid_reception == 0;
  res->latency_at_take_us = CalcPercentiles(take_us);
  // Fall back to the take time if the middleware did not stamp the reception.
  res->latency_us =
      res->reception_timestamp_valid ? CalcPercentiles(lat_us) : res->latency_at_take_us;
}

// One case: spawn (netem,) subscriber and publisher, collect the subscriber's records.
CaseResult RunCase(const Bench& b, dds::Participant& ground, const std::string& name,
                   std::optional<int> delay_steps) {
  const HopBenchOptions& o = b.options;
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
  spdlog::info("case {}: {}, {} samples at {} Hz", name, res.description, count, o.rate_hz);
  const fs::path dir = b.dir / name;
  fs::create_directories(dir);
  const fs::path ready = dir / "sub.ready";
  const fs::path records = dir / "sub.records";
  const fs::path netem_stats = dir / "netem_stats.json";
  const double case_s = o.lead_s + static_cast<double>(count) * sigma_s + kChildGraceS;

  std::unique_ptr<Child> netem;
  std::optional<MissionWriter> mission_out;
  std::optional<core::SwarmSpec> spec;
  if (relay) {
    const std::string scenario = WriteScenario(b, *delay_steps, count + 2);
    spec = config::LoadSwarmSpec(scenario);
    netem = std::make_unique<Child>(
        std::vector<std::string>{b.netem, "--config", scenario, "--qos", b.qos_path, "--domain",
                                 std::to_string(b.settings.domain_id), "--mode", "realtime",
                                 "--startup-timeout", "30", "--stats-json", netem_stats.string()},
        (dir / "netem.log").string());
    mission_out.emplace(
        ground, dds::kMissionTopic,
        dds::MakeWriterQos(b.settings, dds::TopicKind::kMission, dds::MakeQosTiming(*spec, true)));
  }
  Child sub(
      ChildArgs(b, {"--role", "sub", "--case", relay ? "relay" : "raw", "--count",
                    std::to_string(count), "--ready", ready.string(), "--out", records.string(),
                    "--timeout", fmt::format("{}", case_s + kMatchTimeoutS)}),
      (dir / "sub.log").string());
  if (!WaitUntil(kMatchTimeoutS + 5, [&] { return fs::exists(ready); })) {
    res.errors.push_back("subscriber not ready: " + Tail(dir / "sub.log", 400));
    return res;
  }
  if (relay && !WaitUntil(kMatchTimeoutS, [&] { return mission_out->matched() >= 1; })) {
    res.errors.push_back("netem's mission reader never matched: " + Tail(dir / "netem.log", 400));
    return res;
  }
  const std::int64_t start_rt = cli::NowRealtimeNs() + cli::SecondsToNs(o.lead_s);
  if (relay) {
    mission_out->Write(
        dds::MakeMission(*spec, static_cast<std::uint32_t>(1 + *delay_steps), start_rt));
  }
  Child pub(ChildArgs(b, {"--role", "pub", "--count", std::to_string(count), "--start-time-ns",
                          std::to_string(start_rt)}),
            (dir / "pub.log").string());

  const auto pub_rc = pub.Wait(case_s);
  const auto sub_rc = sub.Wait(kIdleTimeoutS + 5.0);
  if (pub_rc != 0) res.errors.push_back("publisher failed: " + Tail(dir / "pub.log", 400));
  if (sub_rc != 0) res.errors.push_back("subscriber failed: " + Tail(dir / "sub.log", 400));
  if (netem) {
    // netem runs until start + (steps + tau_m + 4) sigma, then writes its statistics.
    if (netem->Wait(5.0) != 0) {
      res.errors.push_back("netem failed: " + Tail(dir / "netem.log", 400));
    }
    if (fs::exists(netem_stats)) {
      res.netem_stats = json::parse(ReadFile(netem_stats), nullptr, /*allow_exceptions=*/false);
      if (res.netem_stats.is_discarded()) {
        res.errors.push_back("netem's --stats-json is not JSON");
        res.netem_stats = nullptr;
      }
    }
    if (ReadFile(dir / "netem.log").find("rejected a state") != std::string::npos) {
      res.errors.push_back("netem rejected states: " + Tail(dir / "netem.log", 400));
    }
  }
  mission_out.reset();
  ReadRecords(records, o.warmup, &res);
  return res;
}

double Ratio(const CaseResult& relay, const CaseResult& raw) {
  return (relay.latency_us.p50 - raw.latency_us.p50) / raw.latency_us.p50;
}

bool AllOk(const std::vector<CaseResult>& cases) {
  return std::all_of(cases.begin(), cases.end(),
                     [](const CaseResult& c) { return c.errors.empty() && c.received > 0; });
}

void PrintTable(const Bench& b, const std::vector<CaseResult>& cases) {
  const HopBenchOptions& o = b.options;
  std::cout << kProgram << ": AgentState at " << o.rate_hz << " Hz, " << o.samples
            << " samples per case (+" << o.warmup << " warm-up), transport "
            << TransportName(b.settings.transport) << ", QoS " << b.qos_path << "\n"
            << "latency = reception timestamp - source_time_ns - imposed delay_s [us]; load "
               "average "
            << b.load_before << " before, " << b.load_after << " after\n\n";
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
      std::cout << c.name << ": no usable DDS reception timestamp; latency is at take\n";
    }
    for (const auto& e : c.errors) std::cout << c.name << ": ERROR " << e << "\n";
  }
  std::cout.unsetf(std::ios::floatfield);
}

json PercentilesToJson(const Percentiles& p) {
  return {{"count", p.count}, {"p50", p.p50}, {"p99", p.p99}, {"max", p.max}};
}

// The results document (tests/bench/README.md), and netem's statistics per relay case in
// `path`.netem, one "name {json}" line each, so the document stays flat.
void WriteJson(const std::string& path, const Bench& b, const std::vector<CaseResult>& cases) {
  const HopBenchOptions& o = b.options;
  json list = json::array();
  for (const CaseResult& c : cases) {
    list.push_back({{"name", c.name},
                    {"path", c.description},
                    {"hops", c.hops},
                    {"imposed_delay_s", c.imposed_delay_s},
                    {"expected", c.expected},
                    {"received", c.received},
                    {"reception_timestamp_valid", c.reception_timestamp_valid},
                    {"latency_us", PercentilesToJson(c.latency_us)},
                    {"latency_at_take_us", PercentilesToJson(c.latency_at_take_us)},
                    {"errors", c.errors}});
  }
  json ratios = json::object();
  bool met = true;
  for (std::size_t k = 1; k < cases.size(); ++k) {
    ratios[cases[k].name] = Ratio(cases[k], cases[0]);
    met = met && Ratio(cases[k], cases[0]) <= kTargetRatio;
  }
  const bool ok = AllOk(cases);
  const json doc = {
      {"bench", kProgram},
      {"rate_hz", o.rate_hz},
      {"samples", o.samples},
      {"warmup", o.warmup},
      {"qos", b.qos_path},
      {"transport", TransportName(b.settings.transport)},
      {"domain", b.settings.domain_id},
      {"loadavg_before", b.load_before},
      {"loadavg_after", b.load_after},
      {"latency_definition",
       "reception_timestamp - source_time_ns - imposed delay_s, microseconds"},
      {"cases", std::move(list)},
      {"added_hop_over_raw_p50", std::move(ratios)},
      {"target_ratio", kTargetRatio},
      {"target_met", met && ok},
      {"ok", ok},  // every case ran and received samples
  };
  cli::WriteJsonFile(path, doc);
  std::ofstream n(path + ".netem");
  for (const CaseResult& c : cases) {
    if (!c.netem_stats.is_null()) n << c.name << ' ' << c.netem_stats.dump() << '\n';
  }
}

int RunOrchestrator(const HopBenchOptions& o, const config::DdsSettings& settings) {
  Bench b;
  b.options = o;
  b.self = SelfPath();
  b.netem = o.netem.empty() ? (fs::path(b.self).parent_path() / "skein-netem").string() : o.netem;
  b.qos_path = fs::absolute(o.qos_path).string();
  b.settings = settings;
  if (!fs::exists(b.netem)) {
    throw cli::UsageError("skein-netem not found at " + b.netem + " (--netem)");
  }
  std::string tmpl = (fs::temp_directory_path() / "skein_hop_bench_XXXXXX").string();
  if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot create a temp directory");
  b.dir = tmpl;
  spdlog::info("temp dir {}", b.dir.string());

  b.load_before = LoadAverage();
  std::vector<CaseResult> cases;
  {
    // The stand-in ground station, alive through all cases (see the file comment).
    dds::Participant ground(settings, dds::kGroundParticipantName);
    cases.push_back(RunCase(b, ground, "raw", std::nullopt));
    if (!cli::StopRequested()) cases.push_back(RunCase(b, ground, "relay_d0", 0));
    if (!cli::StopRequested()) cases.push_back(RunCase(b, ground, "relay_d1", 1));
  }
  if (cli::StopRequested()) {
    spdlog::warn("interrupted; temp files kept in {}", b.dir.string());
    return cli::kExitInterrupted;
  }
  b.load_after = LoadAverage();
  PrintTable(b, cases);
  if (!o.json_path.empty()) WriteJson(o.json_path, b, cases);
  const bool ok = AllOk(cases);
  if (o.keep_temp || !ok) {
    spdlog::info("logs in {}", b.dir.string());
  } else {
    fs::remove_all(b.dir);
  }
  return ok ? cli::kExitOk : cli::kExitFailure;
}

int RunHopBench(const HopBenchOptions& o) {
  cli::InstallStopHandlers();
  config::DdsSettings settings = config::LoadDdsSettings(o.qos_path);
  settings.domain_id = o.domain;
  if (o.role == "pub") {
    cli::SetLogName(std::string(kProgram) + " pub");
    return RunPublisher(o, settings);
  }
  if (o.role == "sub") {
    cli::SetLogName(std::string(kProgram) + " sub");
    return RunSubscriber(o, settings);
  }
  return RunOrchestrator(o, settings);
}

}  // namespace
}  // namespace skein::bench

int main(int argc, char** argv) {
  return skein::cli::RunMain<skein::bench::HopBenchOptions>(
      argc, argv, skein::bench::kProgram,
      "DDS one-hop latency vs agent -> netem -> agent latency (AgentState, same QoS and "
      "transport).",
      skein::bench::AddHopBenchOptions, skein::bench::RunHopBench);
}
