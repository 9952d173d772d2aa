#include "netem/netem_node.h"

#include <unistd.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include <fmt/ranges.h>

#include "netem/control_plane.h"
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
#include "skein/dds/discovery_stall.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/mission_wait.h"
#include "skein/dds/state_check.h"
#include "skein/dds/state_readers.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace skein::netem {
namespace {

using ChangeReader = dds::Reader<msg::NetemChangePubSubType, msg::NetemChange>;
using ChangeWriter = dds::Writer<msg::NetemChangePubSubType, msg::NetemChange>;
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
constexpr const char* kSetParticipantName = "skein_netem_ctl";  // a change authority
// A short-lived tool waits less than a process before it counts netem's discovery as stalled.
constexpr std::chrono::seconds kSetStallAge{4};

// skein-netem set's DDS side: the change out, netem's answers in.
struct SetEndpoints {
  explicit SetEndpoints(const config::DdsSettings& s)
      : participant(s, kSetParticipantName),
        out(participant, dds::kNetemChangeTopic,
            dds::MakeWriterQos(s, dds::TopicKind::kNetemChange, {})),
        answers(participant, dds::kNetemConfigTopic,
                dds::MakeReaderQos(s, dds::TopicKind::kNetemConfig, {})) {}
  dds::Participant participant;
  ChangeWriter out;
  ConfigReader answers;
};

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
        admission_(spec.num_agents),
        timing_(dds::MakeQosTiming(spec, realtime_)),
        participant_(settings, dds::kNetemParticipantName),
        state_in_(participant_, dds::AllAgentIds(spec.num_agents),
                  dds::MakeReaderQos(settings, dds::TopicKind::kState, timing_)),
        mission_in_(participant_, dds::kMissionTopic,
                    dds::MakeReaderQos(settings, dds::TopicKind::kMission, timing_)),
        change_in_(participant_, dds::kNetemChangeTopic,
                   dds::MakeReaderQos(settings, dds::TopicKind::kNetemChange, timing_)),
        config_out_(participant_, dds::kNetemConfigTopic,
                    dds::MakeWriterQos(settings, dds::TopicKind::kNetemConfig, timing_)),
        sample_out_(participant_, dds::kLinkSampleTopic,
                    dds::MakeWriterQos(settings, dds::TopicKind::kLinkSample, timing_)),
        status_out_(participant_, dds::kLinkStatusTopic,
                    dds::MakeWriterQos(settings, dds::TopicKind::kLinkStatus, timing_)),
        clock_out_(participant_, dds::kClockTopic,
                   dds::MakeWriterQos(settings, dds::TopicKind::kClock, timing_)),
        rejection_log_(core::kNumSampleVerdicts),
        change_log_(kNumChangeRejections) {
    if (spec.tau_m() > kRelayHistorySteps) {
      throw std::invalid_argument("netem keeps at most " + std::to_string(kRelayHistorySteps) +
                                  " steps of history; tau_m is " + std::to_string(spec.tau_m()));
    }
    // The scenario's own bounds (a state it can reach is never "out of range"); tau_m is netem's
    // history, since it relays late states up to that age.
    limits_ = core::SampleLimitsFor(spec);
    limits_.tau_m = kRelayHistorySteps;
    fresh_.reserve(static_cast<std::size_t>(spec.num_agents) * 4);
  }

  int Run(bool recover_stalls) {
    recover_stalls_ = recover_stalls;
    const core::SwarmSpec& spec = network_.spec;
    spdlog::info("starting: N = {}, {} links, {}, tau_m = {}, seed {}, mode {}", spec.num_agents,
                 spec.edges.size(),
                 spec.link.kind == core::LinkModelSpec::Kind::kBernoulli
                     ? fmt::format("Bernoulli p = {}", spec.link.p)
                     : std::string("Gilbert-Elliott"),
                 spec.tau_m(), spec.seed, cli::ModeName(opt_.mode));
    spdlog::info("accepting states within |x| <= {} m, |v| <= {} m/s; changes on {} from {}",
                 limits_.max_abs_position_m, limits_.max_abs_velocity_mps, dds::kNetemChangeTopic,
                 fmt::join(kChangeAuthorities, " and "));
    dds::NetemConfigReport startup = RunningConfig(network_);
    startup.applied = true;
    startup.reason = "start-up configuration of " + opt_.config_path;
    PublishConfig(std::move(startup));
    const std::optional<dds::MissionInfo> mission =
        dds::WaitForMission(mission_in_, &network_.spec, opt_.startup_timeout_s,
                            recover_stalls ? &participant_ : nullptr);
    if (!mission) return cli::StopRequested() ? cli::kExitOk : cli::kExitFailure;
    mission_ = *mission;
    const int code = realtime_ ? RunRealtime() : RunLockstep();
    // The recorder may lag behind a fast run: what it has not acknowledged would die with us.
    if (!status_out_.WaitForAcknowledgments(std::chrono::seconds(3))) {
      spdlog::warn("the link-status readers did not acknowledge the last statuses within 3 s");
    }
    if (!opt_.stats_json.empty()) cli::WriteJsonFile(opt_.stats_json, StatsJson());
    return code;
  }

 private:
  // Validates and stores incoming states; fresh_ gets the (agent, step) pairs newly stored.
  void Absorb(std::int64_t newest_allowed) {
    fresh_.clear();
    if (realtime_ && mission_.start_time_ns > 0) {
      // Realtime: the bound is the clock step after the take, so a stall between the caller's
      // clock read and the take cannot make a fresh state look "future"; never below step 0,
      // whose states are published before the mission starts.
      newest_allowed =
          std::max(newest_allowed, NewestAllowedStep(cli::NowRealtimeNs(), mission_.start_time_ns,
                                                     cli::SecondsToNs(network_.spec.sigma_s)));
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
      if (liveness_ && liveness_->Heard(j, cli::NowMonotonicNs())) {
        revived_.push_back(j + 1);
        spdlog::warn("agent {} is back (a fresh state of step {}): live again, relaying it", j + 1,
                     s.step);
      }
    });
  }

  void Count(core::SampleVerdict v, int id) {
    verdicts_.Add(v);
    if (v == core::SampleVerdict::kAccepted) return;
    cli::LogThrottled(rejection_log_[static_cast<std::size_t>(v)], cli::LogLevel::warn,
                      "rejected a state claiming agent {}: {} ({} rejected so far)", id,
                      core::VerdictName(v), verdicts_.rejected());
  }

  // Admits the change requests that arrived, then applies those due at `step`, atomically each;
  // every request is answered on skein/netem_config (a re-delivery excepted).
  void ApplyChanges(std::int64_t step) {
    change_in_.TakeEach([&](const dds::Received<msg::NetemChange>& c) {
      Admission a = admission_.Admit(c.writer, c.data);
      if (!a.change) {
        RejectChange(a.rejection, c.data.revision(), std::string(c.writer), step, a.reason);
        return;
      }
      spdlog::info("change revision {} from '{}' admitted; due at step {}", a.change->revision,
                   c.writer, std::max(step, a.change->change.apply_at_step));
      pending_.push_back({std::move(*a.change), std::string(c.writer)});
    });
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->report.change.apply_at_step > step) {
        ++it;
        continue;
      }
      const config::NetemChange& change = it->report.change;
      const NetworkSettings before = network_;
      ReconfigurationResult r = ApplyNetemChange(change, &network_);
      if (r.applied && ChangesNetwork(change)) {
        try {
          sequencer_.Rebuild(network_.spec, step);
          relay_.Rebind(sequencer_.topology());
        } catch (const std::invalid_argument& e) {  // validated already; never half-applied
          network_ = before;
          r = {false, "", e.what()};
        }
      }
      if (r.applied) {
        ++changes_applied_;
        spdlog::info("step {}: applied change revision {} from '{}': {}", step, it->report.revision,
                     it->requester, r.description);
        dds::NetemConfigReport answer = RunningConfig(network_);
        answer.revision = it->report.revision;
        answer.requester = it->requester;
        answer.applied = true;
        answer.reason = r.description;
        answer.step = step;
        PublishConfig(std::move(answer));
      } else {
        RejectChange(ChangeRejection::kInvalid, it->report.revision, it->requester, step,
                     r.refusal);
      }
      it = pending_.erase(it);
    }
  }

  // Counts, logs (throttled per reason) and answers a refused change; the running config stays.
  void RejectChange(ChangeRejection why, std::uint32_t revision, const std::string& requester,
                    std::int64_t step, const std::string& reason) {
    const auto k = static_cast<std::size_t>(why);
    ++change_rejections_[k];
    ++changes_rejected_;
    cli::LogThrottled(change_log_[k], cli::LogLevel::warn,
                      "step {}: refused change revision {} from '{}' ({}): {} ({} {} so far)", step,
                      revision, requester.empty() ? "?" : requester, RejectionName(why), reason,
                      change_rejections_[k], RejectionName(why));
    if (why == ChangeRejection::kDuplicate) return;  // answered the first time
    dds::NetemConfigReport answer = RunningConfig(network_);
    answer.revision = revision;
    answer.requester = requester;
    answer.applied = false;
    answer.reason = std::string(RejectionName(why)) + ": " + reason;
    answer.step = step;
    PublishConfig(std::move(answer));
  }

  void PublishConfig(dds::NetemConfigReport report) {
    config_out_.Write(dds::ToMsg(report));
    last_config_ = std::move(report);
  }

  // Publishes one link sample; a refusal is counted and logged by the writer.
  void Relay(const core::Delivery& d, std::int64_t for_step, double delay_s) {
    const std::int64_t source = source_times_.Get(d.src, std::max<std::int64_t>(0, d.sample_step));
    if (sample_out_.Write(dds::MakeLinkSample(d, for_step, delay_s, source))) ++relayed_;
  }

  void PublishLinkStatus(const core::NetworkRealization& r) {
    dds::MakeLinkStatus(sequencer_.topology(), r, &status_msg_);
    if (status_out_.Write(status_msg_)) ++statuses_published_;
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
      // An agent whose endpoints netem never discovers would hold the swarm here until the
      // timeout; nothing has been stepped yet, so building netem again is safe.
      if (recover_stalls_) dds::ThrowIfDiscoveryStalled(participant_);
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
    if (!abort_reason_.empty()) {
      // Every process stops on this tick (exit 1); repeated, in case one is missed.
      dds::ClockTickReport abort;
      abort.step = steps_done_;
      abort.abort_reason = abort_reason_;
      for (int k = 0; k < kFinishedAnnouncements; ++k) {
        clock_out_.Write(dds::ToMsg(abort));
        cli::SleepForSeconds(kFinishedAnnounceS);
      }
      spdlog::error("{}", abort_reason_);
      return cli::kExitFailure;
    }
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

  // Waits until every agent has published `step`. Lockstep cannot go on without one: an agent
  // silent for --agent-timeout aborts the mission (abort_reason_).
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
        std::vector<int> silent;
        for (int j = 0; j < n; ++j) {
          if (live_[j] && !relay_.Has(j, step)) silent.push_back(j + 1);
        }
        abort_reason_ = LockstepAbortReason(silent, opt_.agent_timeout_s, step);
        return false;
      }
      state_in_.Wait(std::chrono::milliseconds(20));
    }
    return false;
  }

  // ---- realtime --------------------------------------------------------------------------------
  int RunRealtime() {
    cli::UseRealtimePriority("relay loop", opt_.rt_priority);  // refused: a warning, not a failure
    if (opt_.relay_realization) {
      spdlog::info(
          "--relay realization: publishing each step's link draws on {}; the agents apply them",
          dds::kLinkStatusTopic);
    }
    // Before step 0 is drawn: the agents' sample readers and the recorder's link reader, at most
    // until the mission starts.
    const int n = network_.spec.num_agents;
    // --relay realization: the agents read the link status (and the recorder does).
    const bool realization = opt_.relay_realization;
    cli::PollUntil(
        [&] {
          return realization ? status_out_.matched() >= n + 1
                             : sample_out_.matched() >= n && status_out_.matched() >= 1;
        },
        cli::NowMonotonicNs() + (mission_.start_time_ns - cli::NowRealtimeNs()));
    const std::int64_t period = cli::SecondsToNs(network_.spec.sigma_s);
    const std::int64_t end_rt =
        mission_.start_time_ns + (mission_.num_steps + network_.spec.tau_m() + 4) * period;
    std::vector<core::NetworkRealization> drawn(kDrawnSteps);  // ring, by step % kDrawnSteps
    for (core::NetworkRealization& r : drawn) sequencer_.Prepare(&r);
    // A netem (re)started mid-mission carries on from the clock's step: the draws are by absolute
    // step, so the earlier ones are not needed (and their link status is long recorded).
    const std::int64_t first_draw =
        std::max<std::int64_t>(0, (cli::NowRealtimeNs() - mission_.start_time_ns) / period);
    std::int64_t next_draw = first_draw;
    if (first_draw > 0) {
      spdlog::warn("the mission started {:.1f} s ago: resuming the relay at step {}",
                   cli::NsToSeconds(cli::NowRealtimeNs() - mission_.start_time_ns), first_draw);
    }
    // Nobody is dead before the mission has started and --dead-after has passed; and never
    // within 3 periods, a silence that is normal at a long sigma.
    const double dead_after_s = std::max(opt_.dead_after_s, 3 * network_.spec.sigma_s);
    liveness_.emplace(n, cli::SecondsToNs(dead_after_s),
                      cli::NowMonotonicNs() +
                          std::max<std::int64_t>(0, mission_.start_time_ns - cli::NowRealtimeNs()));
    std::vector<int> died;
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
        // A dead agent's links are down, in what is relayed and in what is recorded.
        if (!liveness_->all_live()) MaskDeadAgents(sequencer_.topology(), liveness_->live(), &r);
        PublishLinkStatus(r);
      }
    };
    while (!cli::StopRequested() && cli::NowRealtimeNs() < end_rt) {
      const std::int64_t clock_step = (cli::NowRealtimeNs() - mission_.start_time_ns) / period;
      // After the last step the agents are done, not dead.
      if (clock_step < mission_.num_steps) liveness_->Update(cli::NowMonotonicNs(), &died);
      for (const int j : died) {
        presumed_dead_.push_back(j + 1);
        spdlog::warn(
            "agent {} sent no state for {} s (--dead-after): declared dead at step {}, "
            "its links are down",
            j + 1, dead_after_s, std::max(next_draw, clock_step));
      }
      died.clear();
      draw_to(clock_step);
      Absorb(clock_step + 2);
      const ScheduleParams params{network_.spec.sigma_s, network_.drop_above_s,
                                  opt_.continuous_delay, network_.spec.seed, network_.spec.tau_m()};
      for (const auto& [j, s] : fresh_) {
        draw_to(s);
        if (realization) continue;  // the agents apply the draws themselves
        if (s < first_draw || s < next_draw - kDrawnSteps) continue;  // draws gone
        if (!liveness_->live()[static_cast<std::size_t>(j)]) continue;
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

  nlohmann::json ChangeRejectionsJson() const {
    nlohmann::json j = nlohmann::json::object();
    for (int k = 0; k < kNumChangeRejections; ++k) {
      j[std::string(RejectionName(static_cast<ChangeRejection>(k)))] = change_rejections_[k];
    }
    return j;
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
                        {"change_rejections", ChangeRejectionsJson()},
                        {"presumed_dead", presumed_dead_},
                        {"revived", revived_},
                        {"aborted", abort_reason_},
                        {"sample_limits",
                         {{"max_abs_position_m", limits_.max_abs_position_m},
                          {"max_abs_velocity_mps", limits_.max_abs_velocity_mps}}}};
    if (last_config_) {
      s["running_config"] = {{"revision", last_config_->revision},
                             {"p", last_config_->p ? nlohmann::json(*last_config_->p) : nullptr},
                             {"t_m_s", last_config_->t_m_s},
                             {"links", last_config_->links.size()}};
    }
    if (realtime_) {
      s["relay"] = opt_.relay_realization ? "realization" : "samples";
      s["link_statuses"] = statuses_published_;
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
  std::vector<std::uint8_t> live_;  // lockstep: every agent (a silent one aborts the mission)
  ChangeAdmission admission_;
  std::optional<Liveness> liveness_;  // realtime
  dds::QosTiming timing_;
  bool recover_stalls_ = false;  // this Run: throw dds::DiscoveryStalled from start-up waits
  dds::Participant participant_;
  dds::StateReaders state_in_;
  dds::MissionReader mission_in_;
  ChangeReader change_in_;
  ConfigWriter config_out_;
  SampleWriter sample_out_;
  StatusWriter status_out_;
  ClockWriter clock_out_;
  msg::LinkStatus status_msg_;
  dds::MissionInfo mission_;
  // A change admitted and waiting for its step, with who sent it. Nested, not in the anonymous
  // namespace: a member of Impl (external linkage) must not have an internal-linkage type.
  struct PendingChange {
    dds::NetemChangeReport report;
    std::string requester;
  };
  std::vector<PendingChange> pending_;
  std::optional<dds::NetemConfigReport> last_config_;
  std::vector<std::pair<int, std::int64_t>> fresh_;
  core::SampleLimits limits_;
  core::SampleCounters verdicts_;
  std::vector<cli::LogThrottle> rejection_log_;  // per verdict
  std::vector<cli::LogThrottle> change_log_;     // per ChangeRejection
  std::array<std::uint64_t, kNumChangeRejections> change_rejections_{};
  std::vector<int> presumed_dead_, revived_;  // realtime, ids in order
  std::string abort_reason_;                  // lockstep: non-empty once aborted
  std::uint64_t statuses_published_ = 0;
  std::uint64_t relayed_ = 0, dropped_over_t_m_ = 0, changes_applied_ = 0, changes_rejected_ = 0;
  std::int64_t steps_done_ = 0;
  double throughput_ = 0.0;
  cli::LatencyHistogram hold_lateness_;
};

NetemNode::NetemNode(const core::SwarmSpec& spec, const config::DdsSettings& dds,
                     const NetemOptions& options)
    : impl_(std::make_unique<Impl>(spec, dds, options)) {}
NetemNode::~NetemNode() = default;
int NetemNode::Run(bool recover_stalls) { return impl_->Run(recover_stalls); }

int RunNetem(const NetemOptions& options) {
  cli::SetLogName("netem");
  if (options.config_path.empty()) throw cli::UsageError("--config is required");
  if (options.relay_realization &&
      (options.mode != cli::RunMode::kRealtime || options.continuous_delay)) {
    // The link status carries whole-step delays; lockstep relays samples (netem is the clock).
    throw cli::UsageError("--relay realization needs --mode realtime, without --continuous-delay");
  }
  const core::SwarmSpec spec = config::LoadSwarmSpec(options.config_path);
  const cli::LoadedDds dds = cli::LoadDds(options.dds);
  cli::InstallStopHandlers();
  return dds::RunRecreatingOnStall([&](bool recover) {
    NetemNode node(spec, dds.settings, options);
    return node.Run(recover);
  });
}

std::uint32_t NewRevision() {
  // Unique per request (the seconds since the epoch were not: two sets in one second collided):
  // 32 random bits from the OS, mixed with the time and pid; never 0 (the start-up answer).
  std::random_device os;
  std::uint64_t x = (static_cast<std::uint64_t>(os()) << 32) ^ os() ^
                    static_cast<std::uint64_t>(cli::NowRealtimeNs()) ^
                    (static_cast<std::uint64_t>(::getpid()) << 16);
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  const auto r = static_cast<std::uint32_t>(x);
  return r == 0 ? 1 : r;
}

int PublishChange(const SetOptions& options, const cli::DdsOptions& dds_options) {
  cli::SetLogName("netem set");
  const dds::NetemChangeReport change{NewRevision(), config::LoadNetemChange(options.change_path)};
  const cli::LoadedDds dds = cli::LoadDds(dds_options);
  cli::InstallStopHandlers();
  // Both ways matched before writing, so that the answer cannot be missed. If discovery with
  // netem stalls (discovery_stall.h) for kSetStallAge, the participant is built again, within
  // the same --match-timeout.
  const std::int64_t match_deadline =
      cli::NowMonotonicNs() + cli::SecondsToNs(options.match_timeout_s);
  std::unique_ptr<SetEndpoints> io;
  const int matched = dds::RunRecreatingOnStall([&](bool recover) {
    io.reset();
    io = std::make_unique<SetEndpoints>(dds.settings);
    const auto ready = [&] {
      if (recover) {
        dds::ThrowIfDiscoveryStalled(io->participant, kSetStallAge, dds::kNetemParticipantName);
      }
      return io->out.matched() > 0 && io->answers.matched() > 0;
    };
    return cli::PollUntil(ready, match_deadline) ? 1 : 0;
  });
  if (matched == 0) {
    spdlog::error("no running netem found on DDS domain {} within {} s", dds.settings.domain_id,
                  options.match_timeout_s);
    return cli::kExitFailure;
  }
  ChangeWriter& out = io->out;
  ConfigReader& answers = io->answers;
  out.Write(dds::ToMsg(change));
  spdlog::info("change published (revision {}); waiting for netem's answer", change.revision);
  std::optional<dds::NetemConfigReport> answer;
  const std::int64_t deadline = cli::NowMonotonicNs() + cli::SecondsToNs(options.answer_timeout_s);
  while (!answer && !cli::StopRequested() && cli::NowMonotonicNs() < deadline) {
    answers.Wait(std::chrono::milliseconds(50));
    answers.TakeEach([&](const dds::Received<msg::NetemConfig>& r) {
      // Only netem answers; an answer to another request (or the durable last one) is not ours.
      if (r.writer != dds::kNetemParticipantName || r.data.revision() != change.revision) return;
      try {
        answer = dds::FromMsg(r.data);
      } catch (const std::invalid_argument& e) {
        spdlog::error("netem's answer to revision {} is malformed: {}", change.revision, e.what());
      }
    });
  }
  if (!answer) {
    if (cli::StopRequested()) return cli::kExitInterrupted;
    spdlog::error(
        "netem did not answer revision {} within {} s (--answer-timeout); it answers at the step "
        "the change applies at (apply_at_step {})",
        change.revision, options.answer_timeout_s, change.change.apply_at_step);
    return cli::kExitFailure;
  }
  if (!answer->applied) {
    spdlog::error("netem refused revision {}: {}", change.revision, answer->reason);
    return cli::kExitFailure;
  }
  std::printf("revision %u applied at step %lld: %s\n", change.revision,
              static_cast<long long>(answer->step), answer->reason.c_str());
  std::fflush(stdout);
  spdlog::info("revision {} applied at step {}: {}", change.revision, answer->step, answer->reason);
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
