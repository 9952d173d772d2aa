#include "agent_node.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "skein/cli/output.h"
#include "skein/cli/process.h"
#include "skein/core/agent_controller.h"
#include "skein/core/sample_check.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/link_dst_filter.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace skein::agent {
namespace {

using StateWriter = dds::Writer<msg::AgentStatePubSubType, msg::AgentState>;
using StateReader = dds::Reader<msg::AgentStatePubSubType, msg::AgentState>;
using SampleReader = dds::Reader<msg::LinkSamplePubSubType, msg::LinkSample>;
using MissionReader = dds::Reader<msg::MissionPubSubType, msg::Mission>;
using ClockReader = dds::Reader<msg::ClockTickPubSubType, msg::ClockTick>;

constexpr std::int64_t kNsPerS = 1'000'000'000;

class AgentNode {
 public:
  AgentNode(const core::SwarmSpec& spec, const config::DdsSettings& settings,
            const AgentOptions& opt)
      : spec_(spec),
        opt_(opt),
        index_(opt.id - 1),
        name_("agent " + std::to_string(opt.id)),
        timing_(dds::MakeQosTiming(spec, opt.realtime)),
        participant_(settings, dds::AgentParticipantName(opt.id)),
        state_out_(participant_, dds::kStateTopic,
                   dds::MakeWriterQos(settings, dds::TopicKind::kState, timing_)),
        mission_in_(participant_, dds::kMissionTopic,
                    dds::MakeReaderQos(settings, dds::TopicKind::kMission, timing_)) {
    limits_.num_agents = spec.num_agents;
    limits_.tau_m = spec.tau_m();
    if (opt.use_netem) {
      samples_in_.emplace(
          participant_, dds::kLinkSampleTopic,
          dds::MakeReaderQos(settings, dds::TopicKind::kLinkSample, timing_),
          dds::ContentFilter{
              dds::kLinkDstExpression, {std::to_string(opt.id)}, dds::kLinkDstFilterClass});
    } else {
      states_in_.emplace(participant_, dds::kStateTopic,
                         dds::MakeReaderQos(settings, dds::TopicKind::kState, timing_));
    }
    if (!opt.realtime) {
      clock_in_.emplace(participant_, dds::kClockTopic,
                        dds::MakeReaderQos(settings, dds::TopicKind::kClock, timing_));
    }
  }

  int Run() {
    std::ostringstream os;
    os << "starting: N = " << spec_.num_agents << ", sigma = " << spec_.sigma_s
       << " s, tau_m = " << spec_.tau_m() << ", mode " << (opt_.realtime ? "realtime" : "lockstep")
       << (opt_.use_netem ? ", via netem" : ", direct (no netem)");
    cli::Log(name_, os.str());
    if (!WaitForMission()) return cli::StopRequested() ? 0 : 1;
    controller_.emplace(spec_, index_);
    const int code = opt_.realtime ? RunRealtime() : RunLockstep();
    LogCounters(true);
    return code;
  }

 private:
  bool WaitForMission() {
    const std::int64_t deadline =
        cli::NowMonotonicNs() + static_cast<std::int64_t>(opt_.mission_timeout_s * kNsPerS);
    cli::Log(name_, "waiting for the mission");
    while (!cli::StopRequested() && cli::NowMonotonicNs() < deadline) {
      mission_in_.Wait(std::chrono::milliseconds(100));
      for (const auto& m : mission_in_.Take()) {
        if (m.writer != dds::kGroundParticipantName) {
          cli::Log(name_, "ignoring a mission from '" + m.writer + "' (not the ground station)");
          continue;
        }
        try {
          dds::ApplyMission(m.data, &spec_);
        } catch (const std::exception& e) {
          cli::Log(name_, std::string("rejecting mission: ") + e.what());
          continue;
        }
        mission_ = m.data;
        cli::Log(name_, "mission revision " + std::to_string(m.data.revision()) + ": " +
                            std::to_string(m.data.num_steps()) + " steps");
        return true;
      }
    }
    if (!cli::StopRequested()) cli::Log(name_, "no mission within the timeout; giving up");
    return false;
  }

  void Publish(std::int64_t step, const core::AgentState& s, const core::Vec3& input, int tau,
               std::uint32_t flags) {
    msg::AgentState m = dds::ToMsg(index_, step, s);
    m.source_time_ns(cli::NowRealtimeNs());
    m.input(dds::ToMsg(input));
    m.internal_delay(tau);
    m.flags(flags);
    m.revision(mission_.revision());
    last_published_ = m;
    Write(m);
  }

  void Republish() {
    if (!last_published_) return;
    last_published_->source_time_ns(cli::NowRealtimeNs());
    Write(*last_published_);
  }

  // A state the middleware refuses is counted and logged (the 1st, 2nd, 4th, ... time).
  void Write(const msg::AgentState& m) {
    if (state_out_.Write(m)) return;
    ++write_refused_;
    if (std::has_single_bit(write_refused_)) {
      cli::Log(name_, "DDS refused the state of step " + std::to_string(m.step()) + " (" +
                          std::to_string(write_refused_) + " refused so far)");
    }
  }

  bool IsNeighbour(int j) const {
    const auto& topo = controller_->topology();
    return std::binary_search(topo.neighbours_begin(index_), topo.neighbours_end(index_), j);
  }

  // Checks a sample relayed by netem for use at step t. Returns the verdict.
  core::SampleVerdict CheckRelayed(const dds::Received<msg::LinkSample>& r, std::int64_t t) const {
    const msg::LinkSample& ls = r.data;
    if (r.writer != dds::kNetemParticipantName) return core::SampleVerdict::kSpoofed;
    if (static_cast<int>(ls.dst()) != opt_.id) return core::SampleVerdict::kSpoofed;
    if (ls.state().id() != ls.src()) return core::SampleVerdict::kSpoofed;
    const int src = static_cast<int>(ls.src());
    if (src < 1 || src > spec_.num_agents) return core::SampleVerdict::kUnknownId;
    if (!IsNeighbour(src - 1)) return core::SampleVerdict::kNotNeighbour;
    if (ls.delay_steps() < 0) return core::SampleVerdict::kFuture;
    const std::int64_t sample_step = ls.for_step() - ls.delay_steps();
    if (ls.state().step() != std::max<std::int64_t>(0, sample_step))
      return core::SampleVerdict::kSpoofed;
    return core::CheckSample(limits_, src, 0, std::max<std::int64_t>(0, sample_step), t,
                             dds::FromMsg(ls.state()));
  }

  void Count(core::SampleVerdict v) {
    counters_.Add(v);
    if (v != core::SampleVerdict::kAccepted) LogCounters(false);
  }

  void LogCounters(bool final_line) {
    const std::uint64_t rejected = counters_.rejected();
    if (!final_line && rejected == logged_rejected_ && stale_drops_ == logged_stale_) return;
    logged_rejected_ = rejected;
    logged_stale_ = stale_drops_;
    std::ostringstream os;
    os << (final_line ? "final counters:" : "counters:") << " accepted "
       << counters_[core::SampleVerdict::kAccepted];
    for (int k = 1; k < core::kNumSampleVerdicts; ++k) {
      const auto v = static_cast<core::SampleVerdict>(k);
      if (counters_[v] > 0) os << ", " << core::VerdictName(v) << ' ' << counters_[v];
    }
    os << ", stale drops (age > t_m) " << stale_drops_;
    if (write_refused_ > 0) os << ", writes refused by DDS " << write_refused_;
    if (samples_in_) os << ", deadline misses " << samples_in_->deadline_misses();
    if (states_in_) os << ", deadline misses " << states_in_->deadline_misses();
    cli::Log(name_, os.str());
  }

  void NoteNeighbours(std::int64_t t, const std::vector<core::NeighbourSample>& used) {
    std::vector<int> ids;
    for (const auto& n : used) ids.push_back(n.j + 1);
    if (ids == last_neighbours_) return;
    last_neighbours_ = ids;
    ++link_changes_;
    const std::int64_t now = cli::NowMonotonicNs();
    if (now - last_link_log_ns_ < kNsPerS) return;  // at most one line per second
    last_link_log_ns_ = now;
    std::ostringstream os;
    os << "step " << t << ": links up to {";
    for (std::size_t k = 0; k < ids.size(); ++k) os << (k ? "," : "") << ids[k];
    os << "} (" << link_changes_ << " changes so far)";
    cli::Log(name_, os.str());
  }

  // ---- lockstep: netem releases each step; wait for exactly the samples it announced ----------
  int RunLockstep() {
    const std::int64_t steps = mission_.num_steps();
    Publish(0, controller_->state(), {0, 0, 0}, -1,
            msg::kStateFlagInitial | msg::kStateFlagRunning);
    std::map<std::int64_t, std::vector<dds::Received<msg::LinkSample>>> pending;
    std::optional<msg::ClockTick> tick;
    std::int64_t last_republish = cli::NowMonotonicNs();
    while (!cli::StopRequested() && controller_->step() < steps) {
      const std::int64_t t = controller_->step();
      for (auto& s : samples_in_->Take()) pending[s.data.for_step()].push_back(std::move(s));
      for (const auto& c : clock_in_->Take()) {
        if (c.writer != dds::kNetemParticipantName) {
          cli::Log(name_, "ignoring a clock tick from '" + c.writer + "'");
          continue;
        }
        if (c.data.finished()) {
          cli::Log(name_, "netem finished the run at step " + std::to_string(c.data.step()));
          return 0;
        }
        if (c.data.step() == t) tick = c.data;
      }
      const bool have_tick = tick && tick->step() == t;
      const std::size_t expected =
          have_tick && static_cast<std::size_t>(index_) < tick->expected_samples().size()
              ? tick->expected_samples()[index_]
              : 0;
      if (!have_tick || pending[t].size() < expected) {
        // Keep our latest state visible (idempotent for netem) while we wait.
        if (cli::NowMonotonicNs() - last_republish > 200'000'000) {
          Republish();
          last_republish = cli::NowMonotonicNs();
        }
        if (have_tick) {
          samples_in_->Wait(std::chrono::milliseconds(20));
        } else {
          clock_in_->Wait(std::chrono::milliseconds(20));
        }
        continue;
      }
      std::vector<core::NeighbourSample> used;
      for (const auto& r : pending[t]) {
        const core::SampleVerdict v = CheckRelayed(r, t);
        Count(v);
        if (v != core::SampleVerdict::kAccepted) continue;
        used.push_back({static_cast<int>(r.data.src()) - 1, t - r.data.delay_steps(),
                        dds::FromMsg(r.data.state())});
      }
      pending.erase(pending.begin(), pending.upper_bound(t));
      std::sort(used.begin(), used.end(), [](const auto& a, const auto& b) { return a.j < b.j; });
      used.erase(std::unique(used.begin(), used.end(),
                             [](const auto& a, const auto& b) { return a.j == b.j; }),
                 used.end());
      NoteNeighbours(t, used);
      const core::AgentStepResult res = controller_->Step(used);
      const bool last = controller_->step() == steps;
      Publish(controller_->step(), res.next, res.input, res.internal_delay,
              msg::kStateFlagRunning | (last ? msg::kStateFlagFinished : 0u));
      last_republish = cli::NowMonotonicNs();
    }
    // Stay visible until netem says it is finished (it may still be waiting on our last state).
    const std::int64_t until = cli::NowMonotonicNs() + 5 * kNsPerS;
    while (!cli::StopRequested() && cli::NowMonotonicNs() < until) {
      for (const auto& c : clock_in_->Take()) {
        if (c.writer == dds::kNetemParticipantName && c.data.finished()) return 0;
      }
      Republish();
      clock_in_->Wait(std::chrono::milliseconds(200));
    }
    return 0;
  }

  // ---- realtime: tick on our own monotonic clock; take the freshest sample per neighbour ------
  struct Latest {
    std::int64_t step = -1;
    std::int64_t source_time_ns = 0;
    core::AgentState state;
  };

  void Absorb(std::int64_t k, std::map<int, Latest>* latest) {
    auto keep = [&](int src, std::int64_t step, std::int64_t src_time, const msg::AgentState& st) {
      // A neighbour's state of step k+1 can legitimately arrive before our tick k: not future.
      // It is checked as a sample for step k (one of step k+1 is held for the next tick).
      const core::SampleVerdict v =
          core::CheckSample(limits_, src, 0, std::min(step, k), k, dds::FromMsg(st));
      if (step > k + 1) {
        Count(core::SampleVerdict::kFuture);
        return;
      }
      Count(v);
      if (v != core::SampleVerdict::kAccepted) return;
      Latest& l = (*latest)[src];
      if (step > l.step) l = {step, src_time, dds::FromMsg(st)};
    };
    if (samples_in_) {
      for (const auto& r : samples_in_->Take()) {
        const auto& ls = r.data;
        if (r.writer != dds::kNetemParticipantName || static_cast<int>(ls.dst()) != opt_.id ||
            ls.state().id() != ls.src()) {
          Count(core::SampleVerdict::kSpoofed);
          continue;
        }
        const int src = static_cast<int>(ls.src());
        if (src < 1 || src > spec_.num_agents) {
          Count(core::SampleVerdict::kUnknownId);
          continue;
        }
        if (!IsNeighbour(src - 1)) {
          Count(core::SampleVerdict::kNotNeighbour);
          continue;
        }
        keep(src, ls.state().step(), ls.state().source_time_ns(), ls.state());
      }
    } else {
      for (const auto& r : states_in_->Take()) {
        const int src = static_cast<int>(r.data.id());
        if (src == opt_.id && r.writer == participant_.name()) continue;  // our own state
        if (src < 1 || src > spec_.num_agents) {
          Count(core::SampleVerdict::kUnknownId);
          continue;
        }
        if (r.writer != dds::AgentParticipantName(src)) {
          Count(core::SampleVerdict::kSpoofed);
          continue;
        }
        if (!IsNeighbour(src - 1)) continue;  // not ours to use; not an attack
        keep(src, r.data.step(), r.data.source_time_ns(), r.data);
      }
    }
  }

  int RunRealtime() {
    // Only this thread: the DDS threads, created with the participant, keep the normal policy.
    if (!cli::UseRealtimePriority(name_, "control loop", opt_.rt_priority)) return 2;
    const std::int64_t steps = mission_.num_steps();
    const double sigma = spec_.sigma_s;
    const double t_m = spec_.delays.t_m_s;
    if (t_m < sigma) {
      cli::Log(name_,
               "realtime needs t_m >= sigma (a neighbour's newest sample is one period old)");
      return 2;
    }
    // Step k is due at start_time + k sigma; map that realtime epoch to the monotonic clock once.
    const std::int64_t offset = cli::NowRealtimeNs() - cli::NowMonotonicNs();
    const std::int64_t start_mono = mission_.start_time_ns() - offset;
    const auto period_ns = static_cast<std::int64_t>(std::llround(sigma * kNsPerS));
    // Tick phase: agent i ticks phase_i after the nominal instant start + k sigma, so that N agents
    // sharing a few cores do not all wake at once. A state is still published within one period of
    // its step's nominal instant (phase < sigma / 2 leaves half a period for the hop), and ages are
    // taken from the nominal instant, so the phase never makes a sample look fresher than it is.
    const auto phase_ns =
        static_cast<std::int64_t>(std::llround(opt_.tick_phase * sigma * kNsPerS));
    Publish(0, controller_->state(), {0, 0, 0}, -1,
            msg::kStateFlagInitial | msg::kStateFlagRunning);
    std::map<int, Latest> latest;
    std::vector<double> lateness_ns;
    while (!cli::StopRequested() && controller_->step() < steps) {
      const std::int64_t k = controller_->step();
      const std::int64_t due = start_mono + k * period_ns + phase_ns;
      cli::SleepUntilMonotonic(due);
      if (cli::StopRequested()) break;
      lateness_ns.push_back(static_cast<double>(cli::NowMonotonicNs() - due));
      Absorb(k, &latest);
      // The age of a sample is taken at this step's nominal instant, so our own wake-up lateness
      // and tick phase do not make a sample stale. The state of step s is produced at tick s-1, one
      // period before it is due, and a neighbour's state used with delay tau is (tau + 1) sigma
      // old: its delay is its age less that period. A sample whose delay exceeds t_m is dropped.
      const std::int64_t due_rt = mission_.start_time_ns() + k * period_ns;
      std::vector<core::NeighbourSample> used;
      for (auto it = latest.begin(); it != latest.end();) {
        const Latest& l = it->second;
        const double delay_s = static_cast<double>(due_rt - l.source_time_ns) * 1e-9 - sigma;
        if (delay_s > t_m || k - l.step > spec_.tau_m()) {
          ++stale_drops_;  // the neighbour counts as down until a fresh sample arrives
          LogCounters(false);
          it = latest.erase(it);
          continue;
        }
        if (l.step <= k) used.push_back({it->first - 1, l.step, l.state});
        ++it;
      }
      NoteNeighbours(k, used);
      const core::AgentStepResult res = controller_->Step(used);
      const bool last = controller_->step() == steps;
      Publish(controller_->step(), res.next, res.input, res.internal_delay,
              msg::kStateFlagRunning | (last ? msg::kStateFlagFinished : 0u));
    }
    const cli::Percentiles p = cli::CalcPercentiles(lateness_ns);
    std::ostringstream os;
    os << "loop jitter over " << p.count << " ticks: p50 " << p.p50 / 1e3 << " us, p99 "
       << p.p99 / 1e3 << " us, max " << p.max / 1e3 << " us";
    cli::Log(name_, os.str());
    if (!opt_.stats_json.empty()) {
      std::ofstream f(opt_.stats_json);
      cli::JsonWriter w(f);
      w.BeginObject();
      w.Key("agent");
      w.Integer(opt_.id);
      w.Key("ticks");
      w.Integer(static_cast<long long>(p.count));
      w.Key("jitter_p50_us");
      w.Number(p.p50 / 1e3);
      w.Key("jitter_p99_us");
      w.Number(p.p99 / 1e3);
      w.Key("jitter_max_us");
      w.Number(p.max / 1e3);
      w.Key("late_ticks");  // woke more than one period late: a missed deadline
      w.Integer(std::count_if(lateness_ns.begin(), lateness_ns.end(),
                              [&](double v) { return v > static_cast<double>(period_ns); }));
      w.Key("stale_drops");  // held samples that aged past t_m (or tau_m steps) before use
      w.Integer(static_cast<long long>(stale_drops_));
      w.Key("stale_on_arrival");  // samples already more than tau_m steps old when they arrived
      w.Integer(static_cast<long long>(counters_[core::SampleVerdict::kStale]));
      w.Key("rejected");
      w.Integer(static_cast<long long>(counters_.rejected()));
      w.EndObject();
    }
    // Linger briefly so the last state reaches the recorder.
    const std::int64_t until = cli::NowMonotonicNs() + 2 * period_ns;
    while (!cli::StopRequested() && cli::NowMonotonicNs() < until) {
      Republish();
      cli::SleepUntilMonotonic(std::min(until, cli::NowMonotonicNs() + period_ns / 2));
    }
    return 0;
  }

  core::SwarmSpec spec_;
  AgentOptions opt_;
  int index_;
  std::string name_;
  dds::QosTiming timing_;
  dds::Participant participant_;
  StateWriter state_out_;
  MissionReader mission_in_;
  std::optional<SampleReader> samples_in_;
  std::optional<StateReader> states_in_;
  std::optional<ClockReader> clock_in_;
  std::optional<core::AgentController> controller_;
  msg::Mission mission_;
  std::optional<msg::AgentState> last_published_;
  core::SampleLimits limits_;
  core::SampleCounters counters_;
  std::uint64_t stale_drops_ = 0, logged_rejected_ = 0, logged_stale_ = 0, write_refused_ = 0;
  std::vector<int> last_neighbours_;
  std::uint64_t link_changes_ = 0;
  std::int64_t last_link_log_ns_ = 0;
};

}  // namespace

int RunAgent(const core::SwarmSpec& spec, const config::DdsSettings& dds, const AgentOptions& opt) {
  AgentNode node(spec, dds, opt);
  return node.Run();
}

}  // namespace skein::agent
