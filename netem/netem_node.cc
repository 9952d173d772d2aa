#include "netem/netem_node.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <vector>

#include "netem/link_sequencer.h"
#include "netem/reconfiguration.h"
#include "netem/relay_schedule.h"
#include "skein/cli/clock.h"
#include "skein/cli/latency_histogram.h"
#include "skein/cli/log.h"
#include "skein/cli/rt_priority.h"
#include "skein/cli/run_output.h"
#include "skein/cli/stop.h"
#include "skein/config/load.h"
#include "skein/core/link_relay.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/mission_wait.h"
#include "skein/dds/state_check.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace skein::netem {
namespace {

using StateReader = dds::Reader<msg::AgentStatePubSubType, msg::AgentState>;
using ConfigReader = dds::Reader<msg::NetemConfigPubSubType, msg::NetemConfig>;
using ConfigWriter = dds::Writer<msg::NetemConfigPubSubType, msg::NetemConfig>;
using SampleWriter = dds::Writer<msg::LinkSamplePubSubType, msg::LinkSample>;
using StatusWriter = dds::Writer<msg::LinkStatusPubSubType, msg::LinkStatus>;
using ClockWriter = dds::Writer<msg::ClockTickPubSubType, msg::ClockTick>;

constexpr int kDrawnSteps = 256;            // realtime: network draws kept for late states
constexpr double kTickRepeatS = 0.5;        // lockstep: re-announce a step (idempotent)
constexpr double kFinishedAnnounceS = 0.1;  // lockstep: period of the final "finished" tick
constexpr int kFinishedAnnouncements = 5;
constexpr std::int64_t kMaxIdleWaitNs = 2 * cli::kNsPerMs;  // realtime: poll at least this often
constexpr std::int64_t kProgressSteps = 500;

bool ChangesNetwork(const config::NetemChange& c) { return c.p || c.tau_max_steps || c.links; }

}  // namespace

class NetemNode::Impl {
 public:
  Impl(const core::SwarmSpec& spec, const config::DdsSettings& settings, const NetemOptions& opt)
      : opt_(opt),
        realtime_(opt.mode == cli::RunMode::kRealtime),
        network_{spec, spec.delays.t_m_s},
        sequencer_(spec),
        relay_(sequencer_.topology(), kRelayHistorySteps),
        source_times_(spec.num_agents, kRelayHistorySteps),
        live_(static_cast<std::size_t>(spec.num_agents), 1),
        timing_(dds::MakeQosTiming(spec, realtime_)),
        participant_(settings, dds::kNetemParticipantName),
        state_in_(participant_, dds::kStateTopic,
                  dds::MakeReaderQos(settings, dds::TopicKind::kState, timing_)),
        mission_in_(participant_, dds::kMissionTopic,
                    dds::MakeReaderQos(settings, dds::TopicKind::kMission, timing_)),
        config_in_(participant_, dds::kNetemConfigTopic,
                   dds::MakeReaderQos(settings, dds::TopicKind::kNetemConfig, timing_)),
        sample_out_(participant_, dds::kLinkSampleTopic,
                    dds::MakeWriterQos(settings, dds::TopicKind::kLinkSample, timing_)),
        status_out_(participant_, dds::kLinkStatusTopic,
                    dds::MakeWriterQos(settings, dds::TopicKind::kLinkStatus, timing_)),
        clock_out_(participant_, dds::kClockTopic,
                   dds::MakeWriterQos(settings, dds::TopicKind::kClock, timing_)),
        rejection_log_(core::kNumSampleVerdicts) {
    if (spec.tau_m() > kRelayHistorySteps) {
      throw std::invalid_argument("netem keeps at most " + std::to_string(kRelayHistorySteps) +
                                  " steps of history; tau_m is " + std::to_string(spec.tau_m()));
    }
    limits_.num_agents = spec.num_agents;
    limits_.tau_m = kRelayHistorySteps;
    fresh_.reserve(static_cast<std::size_t>(spec.num_agents) * 4);
  }

  int Run() {
    const core::SwarmSpec& spec = network_.spec;
    spdlog::info("starting: N = {}, {} links, {}, tau_m = {}, seed {}, mode {}", spec.num_agents,
                 spec.edges.size(),
                 spec.link.kind == core::LinkModelSpec::Kind::kBernoulli
                     ? fmt::format("Bernoulli p = {}", spec.link.p)
                     : std::string("Gilbert-Elliott"),
                 spec.tau_m(), spec.seed, cli::ModeName(opt_.mode));
    const std::optional<dds::MissionInfo> mission =
        dds::WaitForMission(mission_in_, &network_.spec, opt_.startup_timeout_s);
    if (!mission) return cli::StopRequested() ? cli::kExitOk : cli::kExitFailure;
    mission_ = *mission;
    const int code = realtime_ ? RunRealtime() : RunLockstep();
    if (!opt_.stats_json.empty()) cli::WriteJsonFile(opt_.stats_json, StatsJson());
    return code;
  }

 private:
  // Validates and stores incoming states; fresh_ gets the (agent, step) pairs newly stored.
  void Absorb(std::int64_t newest_allowed) {
    fresh_.clear();
    if (realtime_ && mission_.start_time_ns > 0) {
      // Realtime: the bound is the clock step after the take (+2, as in RunRealtime), so a stall
      // between the caller's clock read and the take cannot make a fresh state look "future".
      const std::int64_t period = cli::SecondsToNs(network_.spec.sigma_s);
      newest_allowed =
          std::max(newest_allowed, (cli::NowRealtimeNs() - mission_.start_time_ns) / period + 2);
    }
    state_in_.TakeEach([&](const dds::Received<msg::AgentState>& r) {
      const dds::StateReport s = dds::FromMsg(r.data);
      const core::SampleVerdict v = dds::CheckAgentState(limits_, r.writer, s, newest_allowed);
      if (v == core::SampleVerdict::kStale) return;  // an old re-publication: harmless
      Count(v, s.agent_id);
      if (v != core::SampleVerdict::kAccepted) return;
      const int j = s.agent_id - 1;
      if (relay_.Has(j, s.step)) return;  // a re-publication
      relay_.Put(j, s.step, s.state);
      source_times_.Put(j, s.step, s.source_time_ns);
      fresh_.emplace_back(j, s.step);
    });
  }

  void Count(core::SampleVerdict v, int id) {
    verdicts_.Add(v);
    if (v == core::SampleVerdict::kAccepted) return;
    cli::LogThrottled(rejection_log_[static_cast<std::size_t>(v)], cli::LogLevel::warn,
                      "rejected a state claiming agent {}: {} ({} rejected so far)", id,
                      core::VerdictName(v), verdicts_.rejected());
  }

  // Applies the runtime changes due at `step`, atomically each.
  void ApplyChanges(std::int64_t step) {
    config_in_.TakeEach([&](const dds::Received<msg::NetemConfig>& c) {
      try {
        pending_.push_back(dds::FromMsg(c.data));
      } catch (const std::invalid_argument& e) {
        ++changes_rejected_;
        spdlog::error("rejected a change from '{}': {}", c.writer, e.what());
      }
    });
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->change.apply_at_step > step) {
        ++it;
        continue;
      }
      const ReconfigurationResult r = ApplyNetemChange(it->change, kRelayHistorySteps, &network_);
      if (r.applied) {
        if (ChangesNetwork(it->change)) {
          sequencer_.Rebuild(network_.spec, step);
          relay_.Rebind(sequencer_.topology());
        }
        ++changes_applied_;
        spdlog::info("step {}: applied change revision {}: {}", step, it->revision, r.description);
      } else {
        ++changes_rejected_;
        spdlog::error("step {}: rejected change revision {}: {}", step, it->revision, r.refusal);
      }
      it = pending_.erase(it);
    }
  }

  // Publishes one link sample; a refusal is counted and logged by the writer.
  void Relay(const core::Delivery& d, std::int64_t for_step, double delay_s) {
    const std::int64_t source = source_times_.Get(d.src, std::max<std::int64_t>(0, d.sample_step));
    if (sample_out_.Write(dds::MakeLinkSample(d, for_step, delay_s, source))) ++relayed_;
  }

  void PublishLinkStatus(const core::NetworkRealization& r) {
    dds::MakeLinkStatus(sequencer_.topology(), r, &status_msg_);
    status_out_.Write(status_msg_);
  }

  // ---- lockstep --------------------------------------------------------------------------------
  // Volatile samples written before a reader matches are lost: wait for every agent's readers.
  bool WaitForAgents() {
    const std::int64_t deadline = cli::NowMonotonicNs() + cli::SecondsToNs(opt_.startup_timeout_s);
    const int n = network_.spec.num_agents;
    const auto have_all = [&] {
      for (int j = 0; j < n; ++j) {
        if (!relay_.Has(j, 0)) return false;
      }
      return true;
    };
    while (!cli::StopRequested() && cli::NowMonotonicNs() < deadline) {
      Absorb(0);
      // Writer-side matches: the agents' sample and clock readers, and the recorder's link
      // reader (a status written before it matched would be missing from the recording).
      if (have_all() && sample_out_.matched() >= n && clock_out_.matched() >= n &&
          status_out_.matched() >= 1) {
        return true;
      }
      state_in_.Wait(std::chrono::milliseconds(50));
    }
    if (cli::StopRequested()) return false;
    std::string missing;
    for (int j = 0; j < n; ++j) {
      if (!relay_.Has(j, 0)) missing += " " + std::to_string(j + 1);
    }
    spdlog::error(
        "startup timeout: agents without a first state:{}; link-sample readers matched {}/{}, "
        "clock readers {}/{}, link-status readers {}/1",
        missing, sample_out_.matched(), n, clock_out_.matched(), n, status_out_.matched());
    return false;
  }

  int RunLockstep() {
    if (!WaitForAgents()) return cli::StopRequested() ? cli::kExitOk : cli::kExitFailure;
    const int n = network_.spec.num_agents;
    spdlog::info("all {} agents ready; stepping", n);
    core::NetworkRealization r;
    std::vector<core::Delivery> deliveries;
    const std::int64_t start = cli::NowMonotonicNs();
    for (std::int64_t t = 0; t < mission_.num_steps && !cli::StopRequested(); ++t) {
      ApplyChanges(t);
      sequencer_.Draw(t, &r);
      relay_.Deliveries(t, r, live_, &deliveries);
      dds::ClockTickReport tick;
      tick.step = t;
      tick.expected_samples.assign(static_cast<std::size_t>(n), 0);
      for (const core::Delivery& d : deliveries) {
        const double delay_s = d.delay_steps * network_.spec.sigma_s;
        if (BeyondDropBound(delay_s, network_.drop_above_s)) {
          ++dropped_over_t_m_;
          continue;
        }
        const std::uint64_t before = relayed_;
        Relay(d, t, delay_s);
        if (relayed_ > before) ++tick.expected_samples[static_cast<std::size_t>(d.dst)];
      }
      PublishLinkStatus(r);
      for (int j = 0; j < n; ++j) {
        if (live_[static_cast<std::size_t>(j)]) {
          tick.live_agents.push_back(static_cast<std::uint32_t>(j + 1));
        }
      }
      const msg::ClockTick tick_msg = dds::ToMsg(tick);
      clock_out_.Write(tick_msg);
      if (!WaitForStep(t + 1, tick_msg)) break;
      steps_done_ = t + 1;
      if (steps_done_ % kProgressSteps == 0) {
        spdlog::info("step {}/{}, {} samples relayed", steps_done_, mission_.num_steps, relayed_);
      }
    }
    NoteThroughput(start);
    dds::ClockTickReport done;
    done.step = mission_.num_steps;
    done.finished = true;
    for (int k = 0; k < kFinishedAnnouncements; ++k) {
      clock_out_.Write(dds::ToMsg(done));
      cli::SleepForSeconds(kFinishedAnnounceS);
    }
    spdlog::info(
        "finished: {} samples relayed, {} dropped over t_m, {} refused by DDS, {} states rejected",
        relayed_, dropped_over_t_m_, sample_out_.refused(), verdicts_.rejected());
    return cli::kExitOk;
  }

  // Waits until every live agent has published `step`; a silent agent is presumed dead.
  bool WaitForStep(std::int64_t step, const msg::ClockTick& tick) {
    const int n = network_.spec.num_agents;
    const std::int64_t since = cli::NowMonotonicNs();
    std::int64_t last_tick = since;
    while (!cli::StopRequested()) {
      Absorb(step);
      bool all = true;
      for (int j = 0; j < n; ++j) all = all && (!live_[j] || relay_.Has(j, step));
      if (all) return true;
      const std::int64_t now = cli::NowMonotonicNs();
      if (now - last_tick > cli::SecondsToNs(kTickRepeatS)) {  // in case a tick was missed
        clock_out_.Write(tick);
        last_tick = now;
      }
      if (now - since > cli::SecondsToNs(opt_.agent_timeout_s)) {
        for (int j = 0; j < n; ++j) {
          if (live_[j] && !relay_.Has(j, step)) {
            live_[j] = 0;
            presumed_dead_.push_back(j + 1);
            spdlog::warn("agent {} silent for {} s at step {}: presumed dead, its links are down",
                         j + 1, opt_.agent_timeout_s, step);
          }
        }
        return std::any_of(live_.begin(), live_.end(), [](std::uint8_t l) { return l != 0; });
      }
      state_in_.Wait(std::chrono::milliseconds(20));
    }
    return false;
  }

  // ---- realtime --------------------------------------------------------------------------------
  int RunRealtime() {
    if (!cli::UseRealtimePriority("relay loop", opt_.rt_priority)) return cli::kExitUsage;
    // Before step 0 is drawn: the agents' sample readers and the recorder's link reader, at most
    // until the mission starts.
    const int n = network_.spec.num_agents;
    cli::PollUntil([&] { return sample_out_.matched() >= n && status_out_.matched() >= 1; },
                   cli::NowMonotonicNs() + (mission_.start_time_ns - cli::NowRealtimeNs()));
    const std::int64_t period = cli::SecondsToNs(network_.spec.sigma_s);
    const std::int64_t end_rt =
        mission_.start_time_ns + (mission_.num_steps + network_.spec.tau_m() + 4) * period;
    std::vector<core::NetworkRealization> drawn(kDrawnSteps);  // ring, by step % kDrawnSteps
    for (core::NetworkRealization& r : drawn) sequencer_.Prepare(&r);
    std::int64_t next_draw = 0;
    // Each directed channel holds at most tau_m + 1 samples in flight.
    RelayQueue queue(2 * network_.spec.edges.size() *
                     static_cast<std::size_t>(network_.spec.tau_m() + 2));
    ScheduledSample due;
    const std::int64_t start = cli::NowMonotonicNs();
    // Draws every step up to `s`, publishing the link status of each.
    const auto draw_to = [&](std::int64_t s) {
      for (; next_draw <= s; ++next_draw) {
        ApplyChanges(next_draw);
        core::NetworkRealization& r = drawn[static_cast<std::size_t>(next_draw % kDrawnSteps)];
        sequencer_.Draw(next_draw, &r);
        PublishLinkStatus(r);
      }
    };
    while (!cli::StopRequested() && cli::NowRealtimeNs() < end_rt) {
      const std::int64_t clock_step = (cli::NowRealtimeNs() - mission_.start_time_ns) / period;
      draw_to(clock_step);
      Absorb(clock_step + 2);
      const ScheduleParams params{network_.spec.sigma_s, network_.drop_above_s,
                                  opt_.continuous_delay, network_.spec.seed, network_.spec.tau_m()};
      for (const auto& [j, s] : fresh_) {
        draw_to(s);
        if (s < 0 || s < next_draw - kDrawnSteps || !live_[j]) continue;  // draws gone
        core::AgentState state;
        relay_.Get(j, s, &state);
        dropped_over_t_m_ += static_cast<std::uint64_t>(ScheduleDeliveries(
            sequencer_.topology(), drawn[static_cast<std::size_t>(s % kDrawnSteps)], j, s, state,
            source_times_.Get(j, s), params, &queue));
      }
      while (queue.PopDue(cli::NowRealtimeNs(), &due)) {
        hold_lateness_.Add(cli::NowRealtimeNs() - due.due_rt_ns);
        Relay(due.delivery, due.for_step, due.delay_s);
      }
      const std::int64_t now = cli::NowRealtimeNs();
      const std::int64_t wait = std::clamp<std::int64_t>(
          (queue.empty() ? now + kMaxIdleWaitNs : queue.next_due_ns()) - now, 0, kMaxIdleWaitNs);
      if (wait > 0) state_in_.Wait(std::chrono::nanoseconds(wait));
    }
    steps_done_ = std::min<std::int64_t>(next_draw, mission_.num_steps);
    NoteThroughput(start);
    spdlog::info(
        "finished: {} samples relayed ({:.1f}/s), {} dropped over t_m, {} refused by DDS; hold "
        "lateness p50 {:.1f} us, p99 {:.1f} us",
        relayed_, throughput_, dropped_over_t_m_, sample_out_.refused(),
        hold_lateness_.Percentile(0.5) / 1e3, hold_lateness_.Percentile(0.99) / 1e3);
    return cli::kExitOk;
  }

  // Samples relayed per second since the monotonic time `start_ns`.
  void NoteThroughput(std::int64_t start_ns) {
    const double elapsed_s = cli::NsToSeconds(cli::NowMonotonicNs() - start_ns);
    throughput_ = elapsed_s > 0 ? static_cast<double>(relayed_) / elapsed_s : 0.0;
  }

  nlohmann::json StatsJson() const {
    nlohmann::json s = {{"mode", cli::ModeName(opt_.mode)},
                        {"steps", steps_done_},
                        {"relayed", relayed_},
                        {"samples_per_s", throughput_},
                        {"dropped_over_t_m", dropped_over_t_m_},
                        {"verdicts", cli::VerdictsToJson(verdicts_)},
                        {"rejected", verdicts_.rejected()},
                        {"writes_refused", sample_out_.refused()},
                        {"changes_applied", changes_applied_},
                        {"changes_rejected", changes_rejected_},
                        {"presumed_dead", presumed_dead_}};
    if (realtime_) {
      s["hold_lateness_p50_us"] = hold_lateness_.Percentile(0.5) / 1e3;
      s["hold_lateness_p99_us"] = hold_lateness_.Percentile(0.99) / 1e3;
    }
    return s;
  }

  NetemOptions opt_;
  bool realtime_;
  NetworkSettings network_;
  LinkSequencer sequencer_;
  core::LinkRelay relay_;
  SourceTimes source_times_;
  std::vector<std::uint8_t> live_;
  dds::QosTiming timing_;
  dds::Participant participant_;
  StateReader state_in_;
  dds::MissionReader mission_in_;
  ConfigReader config_in_;
  SampleWriter sample_out_;
  StatusWriter status_out_;
  ClockWriter clock_out_;
  msg::LinkStatus status_msg_;
  dds::MissionInfo mission_;
  std::vector<dds::NetemChangeReport> pending_;
  std::vector<std::pair<int, std::int64_t>> fresh_;
  core::SampleLimits limits_;
  core::SampleCounters verdicts_;
  std::vector<cli::LogThrottle> rejection_log_;  // per verdict
  std::vector<int> presumed_dead_;
  std::uint64_t relayed_ = 0, dropped_over_t_m_ = 0, changes_applied_ = 0, changes_rejected_ = 0;
  std::int64_t steps_done_ = 0;
  double throughput_ = 0.0;
  cli::LatencyHistogram hold_lateness_;
};

NetemNode::NetemNode(const core::SwarmSpec& spec, const config::DdsSettings& dds,
                     const NetemOptions& options)
    : impl_(std::make_unique<Impl>(spec, dds, options)) {}
NetemNode::~NetemNode() = default;
int NetemNode::Run() { return impl_->Run(); }

int RunNetem(const NetemOptions& options) {
  cli::SetLogName("netem");
  if (options.config_path.empty()) throw cli::UsageError("--config is required");
  const core::SwarmSpec spec = config::LoadSwarmSpec(options.config_path);
  const cli::LoadedDds dds = cli::LoadDds(options.dds);
  cli::InstallStopHandlers();
  NetemNode node(spec, dds.settings, options);
  return node.Run();
}

int PublishChange(const SetOptions& options, const cli::DdsOptions& dds_options) {
  cli::SetLogName("netem set");
  const dds::NetemChangeReport change{
      static_cast<std::uint32_t>(cli::NowRealtimeNs() / cli::kNsPerS),
      config::LoadNetemChange(options.change_path)};
  const cli::LoadedDds dds = cli::LoadDds(dds_options);
  cli::InstallStopHandlers();
  dds::Participant participant(dds.settings, "skein_netem_ctl");
  ConfigWriter out(participant, dds::kNetemConfigTopic,
                   dds::MakeWriterQos(dds.settings, dds::TopicKind::kNetemConfig, {}));
  if (!cli::PollUntil([&] { return out.matched() > 0; },
                      cli::NowMonotonicNs() + cli::SecondsToNs(options.match_timeout_s))) {
    spdlog::error("no running netem found on DDS domain {}", dds.settings.domain_id);
    return cli::kExitFailure;
  }
  out.Write(dds::ToMsg(change));
  cli::SleepForSeconds(0.5);  // let reliable delivery finish
  spdlog::info("change published (revision {})", change.revision);
  return cli::kExitOk;
}

int NetemMain(int argc, const char* const* argv) noexcept {
  return cli::RunMain<NetemCommandLine>(
      argc, argv, "skein-netem",
      "Link-failure and delay emulator between skein agents (and the lockstep clock).",
      AddNetemCommandLine, [](const NetemCommandLine& c) {
        return c.sub_given() ? PublishChange(c.sub, c.run.dds) : RunNetem(c.run);
      });
}

}  // namespace skein::netem
