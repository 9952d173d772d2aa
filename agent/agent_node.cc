#include "agent/agent_node.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

#include "agent/agent_core.h"
#include "agent/rejoin.h"
#include "skein/cli/clock.h"
#include "skein/cli/latency_histogram.h"
#include "skein/cli/log.h"
#include "skein/cli/rt_priority.h"
#include "skein/cli/run_output.h"
#include "skein/cli/stop.h"
#include "skein/config/load.h"
#include "skein/core/gain_gate.h"
#include "skein/dds/convert.h"
#include "skein/dds/discovery_stall.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/link_dst_filter.h"
#include "skein/dds/lockstep_watch.h"
#include "skein/dds/mission_wait.h"
#include "skein/dds/state_readers.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace skein::agent {
namespace {

using StateWriter = dds::Writer<msg::AgentStatePubSubType, msg::AgentState>;
using SampleReader = dds::Reader<msg::LinkSamplePubSubType, msg::LinkSample>;
using ClockReader = dds::Reader<msg::ClockTickPubSubType, msg::ClockTick>;
using StatusReader = dds::Reader<msg::LinkStatusPubSubType, msg::LinkStatus>;

constexpr double kRepublishPeriodS = 0.2;      // lockstep: keep our state visible while waiting
constexpr double kLockstepLingerS = 5.0;       // after the last step, until netem says finished
constexpr double kReaderMatchTimeoutS = 10.0;  // before the first state: the recorder and netem
constexpr double kRejoinMatchTimeoutS = 3.0;   // a late (restarted) agent: its readers and netem
constexpr double kRejoinListenMaxS = 2.0;      // ... and how long it listens for its neighbours
constexpr auto kPoll = std::chrono::milliseconds(20);
constexpr auto kAckTimeout = std::chrono::seconds(3);  // at the end, for the recorder (and netem)

}  // namespace

class AgentNode::Impl {
 public:
  Impl(const core::SwarmSpec& spec, const config::DdsSettings& settings, const AgentOptions& opt)
      : spec_(spec),
        opt_(opt),
        realtime_(opt.mode == cli::RunMode::kRealtime),
        timing_(dds::MakeQosTiming(spec, realtime_)),
        participant_(settings, dds::AgentParticipantName(opt.id)),
        state_out_(participant_, dds::StateTopic(opt.id),
                   dds::MakeWriterQos(settings, dds::TopicKind::kState, timing_)),
        mission_in_(participant_, dds::kMissionTopic,
                    dds::MakeReaderQos(settings, dds::TopicKind::kMission, timing_)) {
    const bool realization = realtime_ && opt.relay == RelayMode::kRealization;
    if (opt.no_netem || realization) {
      states_in_.emplace(participant_, NeighbourIds(),
                         dds::MakeReaderQos(settings, dds::TopicKind::kState, timing_));
    }
    if (realization) {
      try {
        status_in_.emplace(participant_, dds::kLinkStatusTopic,
                           dds::MakeReaderQos(settings, dds::TopicKind::kLinkStatus, timing_));
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(std::string(e.what()) +
                                 " (--relay realization reads it: with DDS Security, the "
                                 "permissions must allow it; re-run skein-pki)");
      }
    } else if (!opt.no_netem) {
      samples_in_.emplace(
          participant_, dds::kLinkSampleTopic,
          dds::MakeReaderQos(settings, dds::TopicKind::kLinkSample, timing_),
          dds::ContentFilter{
              dds::kLinkDstExpression, {std::to_string(opt.id)}, dds::kLinkDstFilterClass});
    }
    if (!realtime_) {
      clock_in_.emplace(participant_, dds::kClockTopic,
                        dds::MakeReaderQos(settings, dds::TopicKind::kClock, timing_));
    }
  }

  int Run(bool recover_stalls) {
    recover_stalls_ = recover_stalls;
    spdlog::info("starting: N = {}, sigma = {} s, tau_m = {}, mode {}, {}", spec_.num_agents,
                 spec_.sigma_s, spec_.tau_m(), cli::ModeName(opt_.mode),
                 opt_.no_netem ? "direct (no netem)"
                 : status_in_  ? "via netem's link draws (--relay realization)"
                               : "via netem");
    const std::optional<dds::MissionInfo> mission = dds::WaitForMission(
        mission_in_, &spec_, opt_.mission_timeout_s, recover_stalls_ ? &participant_ : nullptr);
    if (!mission) return cli::StopRequested() ? cli::kExitOk : cli::kExitFailure;
    mission_ = *mission;
    core_.emplace(spec_, opt_.id);
    if (status_in_) core_->UseRealization();
    WaitForStateReaders();
    const int code = realtime_ ? RunRealtime() : RunLockstep();
    if (!state_out_.WaitForAcknowledgments(kAckTimeout)) {
      spdlog::warn("{} state readers did not acknowledge our last states within {} s",
                   state_out_.matched(), std::chrono::seconds(kAckTimeout).count());
    }
    LogFinalCounters();
    if (!opt_.stats_json.empty()) cli::WriteJsonFile(opt_.stats_json, StatsJson());
    return code;
  }

 private:
  // A state written before a reader has matched our writer is lost for that reader (volatile), and
  // only the writer can tell: before the first state, wait until the recorder and (with netem)
  // netem have matched, or until the realtime start or kReaderMatchTimeoutS.
  // An agent that starts after the mission's start (restarted) waits kRejoinMatchTimeoutS for
  // them and for its own sample reader: it rejoins from what its neighbours send.
  void WaitForStateReaders() {
    const int want = opt_.no_netem ? 1 : 2;
    std::int64_t deadline = cli::NowMonotonicNs() + cli::SecondsToNs(kReaderMatchTimeoutS);
    const bool late = realtime_ && cli::NowRealtimeNs() >= mission_.start_time_ns;
    if (late) {
      deadline = cli::NowMonotonicNs() + cli::SecondsToNs(kRejoinMatchTimeoutS);
    } else if (realtime_) {
      deadline =
          std::min(deadline, mission_.start_time_ns - cli::NowRealtimeNs() + cli::NowMonotonicNs());
    }
    const auto ready = [&] {
      const int inputs = samples_in_ ? samples_in_->matched() : states_in_->matched();
      if (recover_stalls_) dds::ThrowIfDiscoveryStalled(participant_);
      return state_out_.matched() >= want && (!late || inputs >= 1);
    };
    if (!cli::PollUntil(ready, deadline)) {
      spdlog::warn("{} of {} state readers matched before the first state", state_out_.matched(),
                   want);
    }
  }

  void Publish(const core::AgentStepResult* result) {
    last_ = core_->Report(result, mission_.revision, cli::NowRealtimeNs());
    state_out_.Write(dds::ToMsg(last_));
  }
  void Republish() {
    last_.source_time_ns = cli::NowRealtimeNs();
    state_out_.Write(dds::ToMsg(last_));
  }

  // ---- lockstep: netem releases each step; wait for exactly the samples it announced ----------
  int RunLockstep() {
    Publish(nullptr);
    std::optional<dds::ClockTickReport> tick;
    bool netem_finished = false;
    std::int64_t last_republish = cli::NowMonotonicNs();
    // Without netem, the clock, nothing moves: give up rather than wait forever.
    // Until netem is first matched it is still start-up: allow the mission timeout, so that netem's
    // recovery of a stalled discovery with this agent (10 s, then a new participant) can finish.
    const double netem_timeout_s = opt_.netem_timeout_s.value_or(
        dds::DefaultNetemTimeoutS(participant_.settings().lease_duration_s));
    dds::LockstepWatch watch(cli::SecondsToNs(netem_timeout_s), cli::NowMonotonicNs(),
                             cli::SecondsToNs(std::max(netem_timeout_s, opt_.mission_timeout_s)));
    const auto take_clock = [&] {
      clock_in_->TakeEach([&](const dds::Received<msg::ClockTick>& c) {
        dds::ClockTickReport t = dds::FromMsg(c.data);
        if (!watch.OnTick(c.writer, t, cli::NowMonotonicNs())) {
          cli::LogThrottled(clock_log_, cli::LogLevel::warn, "ignoring a clock tick from '{}'",
                            c.writer);
          return;
        }
        netem_finished = netem_finished || t.finished;
        if (t.step == core_->step()) tick = std::move(t);
      });
      watch.OnMatched(clock_in_->matched(), cli::NowMonotonicNs());
    };
    while (!cli::StopRequested() && !core_->finished()) {
      samples_in_->TakeEach([&](const dds::Received<msg::LinkSample>& r) {
        core_->OfferRelayedLockstep(r.writer, dds::FromMsg(r.data));
      });
      take_clock();
      if (watch.Check(cli::NowMonotonicNs())) {
        spdlog::error("stopping at step {}: {}", core_->step(), watch.reason());
        aborted_ = watch.reason();
        return cli::kExitFailure;
      }
      if (netem_finished) {
        spdlog::info("netem finished the run at step {}", core_->step());
        return cli::kExitOk;
      }
      const bool have_tick = tick && tick->step == core_->step();
      const auto index = static_cast<std::size_t>(opt_.id - 1);
      const std::size_t expected =
          have_tick && index < tick->expected_samples.size() ? tick->expected_samples[index] : 0;
      if (!have_tick || core_->arrived() < expected) {
        if (cli::NowMonotonicNs() - last_republish > cli::SecondsToNs(kRepublishPeriodS)) {
          Republish();  // idempotent for netem
          last_republish = cli::NowMonotonicNs();
        }
        if (have_tick) {
          samples_in_->Wait(kPoll);
        } else {
          clock_in_->Wait(kPoll);
        }
        continue;
      }
      const core::AgentStepResult result = core_->StepLockstep();
      Publish(&result);
      last_republish = cli::NowMonotonicNs();
    }
    // Stay visible until netem says it is finished (it may still be waiting on our last state).
    const std::int64_t until = cli::NowMonotonicNs() + cli::SecondsToNs(kLockstepLingerS);
    while (!cli::StopRequested() && !netem_finished && cli::NowMonotonicNs() < until) {
      take_clock();
      Republish();
      clock_in_->Wait(std::chrono::milliseconds(200));
    }
    return cli::kExitOk;
  }

  // ---- realtime: tick on our own clock; use the freshest young-enough sample per neighbour ----
  void Absorb() {
    if (status_in_) {
      // The draws first: a state whose draw is here is released in this same call.
      status_in_->TakeEach([&](const dds::Received<msg::LinkStatus>& r) {
        dds::FromMsg(r.data, &status_);  // into a kept report: the tick allocates nothing
        core_->OfferLinkStatus(r.writer, status_);
      });
      states_in_->TakeEach([&](const dds::Received<msg::AgentState>& r) {
        core_->OfferRealizedPeer(r.writer, dds::FromMsg(r.data));
      });
      core_->ReleaseRealized(cli::NowRealtimeNs());
    } else if (samples_in_) {
      samples_in_->TakeEach([&](const dds::Received<msg::LinkSample>& r) {
        core_->OfferRelayed(r.writer, dds::FromMsg(r.data));
      });
    } else {
      states_in_->TakeEach([&](const dds::Received<msg::AgentState>& r) {
        core_->OfferPeer(r.writer, dds::FromMsg(r.data));
      });
    }
  }

  int RunRealtime() {
    // Only this thread: the DDS threads, created with the participant, keep the normal policy.
    cli::UseRealtimePriority("control loop",
                             opt_.rt_priority);  // refused: a warning, not a failure
    // Step k is due at start_time + k sigma; map that realtime epoch to the monotonic clock once.
    const std::int64_t start_mono =
        mission_.start_time_ns - (cli::NowRealtimeNs() - cli::NowMonotonicNs());
    period_ns_ = cli::SecondsToNs(spec_.sigma_s);
    // The tick phase staggers agents sharing cores; ages are taken from the nominal instant, so it
    // never makes a sample look fresher than it is, and phase < sigma / 2 leaves time for the hop.
    const std::int64_t phase_ns = cli::SecondsToNs(
        ResolveTickPhase(opt_.tick_phase, opt_.id, spec_.num_agents) * spec_.sigma_s);
    if (cli::NowRealtimeNs() >= mission_.start_time_ns && !Rejoin()) return cli::kExitOk;
    Publish(nullptr);
    while (!cli::StopRequested() && !core_->finished()) {
      const std::int64_t k = core_->step();
      const std::int64_t due = start_mono + k * period_ns_ + phase_ns;
      cli::SleepUntilMonotonic(due);
      if (cli::StopRequested()) break;
      lateness_.Add(cli::NowMonotonicNs() - due);
      Absorb();
      const core::AgentStepResult result =
          core_->TickRealtime(mission_.start_time_ns + k * period_ns_);
      Publish(&result);
    }
    spdlog::info("loop jitter over {} ticks: p50 {:.1f} us, p99 {:.1f} us, max {:.1f} us",
                 lateness_.count(), lateness_.Percentile(0.5) / 1e3,
                 lateness_.Percentile(0.99) / 1e3, lateness_.max() / 1e3);
    // Linger briefly so the last state reaches the recorder.
    const std::int64_t until = cli::NowMonotonicNs() + 2 * period_ns_;
    while (!cli::StopRequested() && cli::NowMonotonicNs() < until) {
      Republish();
      cli::SleepUntilMonotonic(std::min(until, cli::NowMonotonicNs() + period_ns_ / 2));
    }
    return cli::kExitOk;
  }

  // The mission is flying already (this process was restarted, or is late): listen to the
  // neighbours' own states, following the mission's clock step by step, until every one has been
  // heard (at least RejoinListenNs, at most kRejoinListenMaxS), then take the next step due and
  // re-estimate our lost state from them (agent/rejoin.h). They are read from the neighbours' state
  // topics directly (as in direct mode, with the same identity checks): netem relays nothing to an
  // agent it declared dead until that agent publishes a state again, and we have none to publish
  // yet. Control then uses netem's relays only. @returns false if the mission is over.
  bool Rejoin() {
    const std::int64_t listen_ns = RejoinListenNs(period_ns_, cli::SecondsToNs(spec_.delays.t_m_s));
    const std::int64_t t0_rt = cli::NowRealtimeNs();
    const auto clock_step = [&](std::int64_t ahead_ns) {
      return RejoinStep(mission_.start_time_ns, period_ns_, cli::NowRealtimeNs() + ahead_ns,
                        spec_.steps);
    };
    std::optional<dds::StateReaders> own_reader;
    dds::StateReaders* peers = states_in_ ? &*states_in_ : nullptr;
    if (peers == nullptr) {
      try {
        own_reader.emplace(
            participant_, NeighbourIds(),
            dds::MakeReaderQos(participant_.settings(), dds::TopicKind::kState, timing_));
        peers = &*own_reader;
        cli::PollUntil([&] { return peers->matched() >= core_->degree(); },
                       cli::NowMonotonicNs() + cli::SecondsToNs(kRejoinMatchTimeoutS));
      } catch (const std::exception& e) {
        spdlog::warn(
            "cannot read the neighbours' states to rejoin ({}); starting from the "
            "mission's initial state",
            e.what());
      }
    }
    const std::int64_t t0 = cli::NowMonotonicNs();
    while (peers != nullptr && !cli::StopRequested() && clock_step(0) < spec_.steps) {
      core_->BeginRejoin(clock_step(0));  // samples are judged against the step now due
      peers->TakeEach([&](const dds::Received<msg::AgentState>& r) {
        core_->OfferPeer(r.writer, dds::FromMsg(r.data));
      });
      const std::int64_t listened = cli::NowMonotonicNs() - t0;
      const int heard = core_->neighbours_heard();
      if (listened >= cli::SecondsToNs(kRejoinListenMaxS) ||
          (listened >= listen_ns &&
           (heard == core_->degree() || (heard > 0 && listened >= 2 * listen_ns)))) {
        break;
      }
      peers->Wait(kPoll);
    }
    // Half a period ahead: time to publish xi(k) before step k is due.
    const std::int64_t k = clock_step(period_ns_ / 2);
    if (k >= spec_.steps) {
      spdlog::warn("the mission ended {:.1f} s ago: nothing to rejoin",
                   static_cast<double>(cli::NowRealtimeNs() - mission_.start_time_ns -
                                       spec_.steps * period_ns_) /
                       1e9);
      return false;
    }
    core_->BeginRejoin(k);
    const int used = core_->FinishRejoin(mission_.start_time_ns + k * period_ns_);
    rejoined_at_ = k;
    const core::AgentState x = core_->Report(nullptr, 0, 0).state;
    spdlog::warn(
        "rejoining the running mission at step {} ({:.2f} s after its start), the state "
        "re-estimated from {} of {} neighbours{}: pos ({:.3f}, {:.3f}, {:.3f})",
        k, static_cast<double>(t0_rt - mission_.start_time_ns) / 1e9, used, core_->degree(),
        used == 0 ? " (none heard: the mission's initial state)" : "", x.pos[0], x.pos[1],
        x.pos[2]);
    return true;
  }

  // The base graph's neighbours: the agents whose states this agent reads directly.
  std::vector<int> NeighbourIds() const {
    return dds::NeighbourIds(core::Topology(spec_.num_agents, spec_.edges), opt_.id);
  }

  std::uint64_t deadline_misses() const {
    return samples_in_ ? samples_in_->deadline_misses() : states_in_->deadline_misses();
  }

  void LogFinalCounters() const {
    const AgentCounters& c = core_->counters();
    spdlog::info(
        "final counters: accepted {}, rejected {}, stale drops (age > t_m) {}, writes refused by "
        "DDS {}, deadline misses {}",
        c.verdicts[core::SampleVerdict::kAccepted], c.verdicts.rejected(), c.stale_drops,
        state_out_.refused(), deadline_misses());
  }

  nlohmann::json StatsJson() const {
    const AgentCounters& c = core_->counters();
    nlohmann::json used = nlohmann::json::object();
    const core::Topology topology(spec_.num_agents, spec_.edges);
    for (const int* j = topology.neighbours_begin(opt_.id - 1);
         j != topology.neighbours_end(opt_.id - 1); ++j) {
      used[std::to_string(*j + 1)] = c.neighbour_steps[static_cast<std::size_t>(*j)];
    }
    nlohmann::json s = {{"agent", opt_.id},
                        {"mode", cli::ModeName(opt_.mode)},
                        {"steps_done", core_->step()},
                        {"verdicts", cli::VerdictsToJson(c.verdicts)},
                        {"rejected", c.verdicts.rejected()},
                        {"stale_drops", c.stale_drops},
                        {"stale_on_arrival", c.verdicts[core::SampleVerdict::kStale]},
                        {"writes_refused", state_out_.refused()},
                        {"deadline_misses", deadline_misses()},
                        {"link_changes", c.link_changes},
                        {"delivered", c.delivered},
                        {"relay", status_in_      ? "realization"
                                  : opt_.no_netem ? "direct"
                                                  : "samples"},
                        {"neighbour_steps", used}};
    if (!aborted_.empty()) s["aborted"] = aborted_;
    if (const RealizationGate* g = core_->gate()) {
      nlohmann::json statuses = nlohmann::json::object();
      for (int k = 0; k < kNumStatusVerdicts; ++k) {
        statuses[StatusVerdictName(static_cast<StatusVerdict>(k))] = c.statuses[k];
      }
      s["link_statuses"] = statuses;
      s["link_down_drops"] = g->link_down_drops();
      s["unrealized_drops"] = g->unrealized_drops();
    }
    if (realtime_) {
      s["ticks"] = lateness_.count();
      s["jitter_p50_us"] = lateness_.Percentile(0.5) / 1e3;
      s["jitter_p99_us"] = lateness_.Percentile(0.99) / 1e3;
      s["jitter_max_us"] = lateness_.max() / 1e3;
      s["late_ticks"] = lateness_.CountAbove(period_ns_);  // woke more than a period late
      s["rejoined_at_step"] = rejoined_at_;
    }
    return s;
  }

  core::SwarmSpec spec_;
  AgentOptions opt_;
  bool realtime_;
  bool recover_stalls_ = false;  // this Run: throw dds::DiscoveryStalled from start-up waits
  dds::QosTiming timing_;
  dds::Participant participant_;
  StateWriter state_out_;
  dds::MissionReader mission_in_;
  std::optional<SampleReader> samples_in_;
  std::optional<dds::StateReaders> states_in_;
  std::optional<ClockReader> clock_in_;
  std::optional<StatusReader> status_in_;  // realtime --relay realization
  dds::LinkStatusReport status_;
  dds::MissionInfo mission_;
  std::optional<AgentCore> core_;
  dds::StateReport last_;
  cli::LatencyHistogram lateness_;
  std::int64_t period_ns_ = 0;
  cli::LogThrottle clock_log_;
  std::string aborted_;            // why the run stopped early (stats), empty if it did not
  std::int64_t rejoined_at_ = -1;  // realtime: the step a late start rejoined at (-1: none)
};

AgentNode::AgentNode(const core::SwarmSpec& spec, const config::DdsSettings& dds,
                     const AgentOptions& options)
    : impl_(std::make_unique<Impl>(spec, dds, options)) {}
AgentNode::~AgentNode() = default;
int AgentNode::Run(bool recover_stalls) { return impl_->Run(recover_stalls); }

int RunAgent(const AgentOptions& given) {
  AgentOptions options = given;  // the host file may set the id
  config::HostConfig host;
  if (!options.host_config_path.empty()) host = config::LoadHostConfig(options.host_config_path);
  ApplyHostId(host, &options);
  cli::SetLogName("agent " + std::to_string(options.id));
  const core::SwarmSpec spec = config::LoadSwarmSpec(options.config_path);
  CheckAgentOptions(options, spec);
  cli::LoadedDds dds = cli::LoadDds(options.dds);
  config::ApplyHostConfig(host, &dds.settings);
  if (options.force) {
    spdlog::warn("--force given: the delay-free gain check is skipped");
  } else if (const core::DelayFreeVerdict verdict = core::CheckDelayFreeStability(spec);
             !verdict.stable) {
    spdlog::error("gains not {}stable without delay: {}", verdict.undecided ? "proven " : "",
                  verdict.reason);
    return cli::kExitUnstable;
  }
  if (options.check_only) {
    spdlog::info("--check-only: the start-up checks passed; no DDS entity created");
    return cli::kExitOk;
  }
  cli::InstallStopHandlers();
  return dds::RunRecreatingOnStall([&](bool recover) {
    AgentNode node(spec, dds.settings, options);
    return node.Run(recover);
  });
}

int AgentMain(int argc, const char* const* argv) noexcept {
  return cli::RunMain<AgentOptions>(argc, argv, "skein-agent",
                                    "One UAV of the swarm (paper Eq. 12/21 over Fast DDS).",
                                    AddAgentOptions, RunAgent);
}

}  // namespace skein::agent
