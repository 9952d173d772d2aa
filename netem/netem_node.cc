#include "netem_node.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <queue>
#include <sstream>
#include <vector>

#include "skein/cli/output.h"
#include "skein/cli/process.h"
#include "skein/config/netem_change.h"
#include "skein/core/link_relay.h"
#include "skein/core/network_process.h"
#include "skein/core/random.h"
#include "skein/core/sample_check.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace skein::netem {
namespace {

using StateReader = dds::Reader<msg::AgentStatePubSubType, msg::AgentState>;
using MissionReader = dds::Reader<msg::MissionPubSubType, msg::Mission>;
using ConfigReader = dds::Reader<msg::NetemConfigPubSubType, msg::NetemConfig>;
using ConfigWriter = dds::Writer<msg::NetemConfigPubSubType, msg::NetemConfig>;
using SampleWriter = dds::Writer<msg::LinkSamplePubSubType, msg::LinkSample>;
using StatusWriter = dds::Writer<msg::LinkStatusPubSubType, msg::LinkStatus>;
using ClockWriter = dds::Writer<msg::ClockTickPubSubType, msg::ClockTick>;

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr int kRelayHistorySteps = 32;  // the largest delay a runtime change may ask for
constexpr const char* kName = "netem";

class NetemNode {
 public:
  NetemNode(const core::SwarmSpec& spec, const config::DdsSettings& settings,
            const NetemOptions& opt)
      : spec_(spec),
        opt_(opt),
        timing_(dds::MakeQosTiming(spec, opt.realtime)),
        drop_above_s_(spec.delays.t_m_s),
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
                   dds::MakeWriterQos(settings, dds::TopicKind::kClock, timing_)) {
    if (spec.tau_m() > kRelayHistorySteps) {
      throw std::invalid_argument("netem keeps at most " + std::to_string(kRelayHistorySteps) +
                                  " steps of history; tau_m is " + std::to_string(spec.tau_m()));
    }
    limits_.num_agents = spec.num_agents;
    limits_.tau_m = kRelayHistorySteps;
    Rebuild();
    relay_ = std::make_unique<core::LinkRelay>(*topology_, kRelayHistorySteps);
    live_.assign(spec.num_agents, 1);
  }

  int Run() {
    std::ostringstream os;
    os << "starting: N = " << spec_.num_agents << ", " << topology_->num_edges() << " links, "
       << (spec_.link.kind == core::LinkModelSpec::Kind::kBernoulli
               ? "Bernoulli p = " + std::to_string(spec_.link.p)
               : std::string("Gilbert-Elliott"))
       << ", tau_m = " << spec_.tau_m() << ", seed " << spec_.seed << ", mode "
       << (opt_.realtime ? "realtime" : "lockstep");
    cli::Log(kName, os.str());
    if (!WaitForMission()) return cli::StopRequested() ? 0 : 1;
    const int code = opt_.realtime ? RunRealtime() : RunLockstep();
    WriteStats();
    return code;
  }

 private:
  void Rebuild() {
    topology_ = std::make_unique<core::Topology>(spec_.num_agents, spec_.edges);
    network_ = std::make_unique<core::NetworkProcess>(spec_, *topology_);
    if (relay_) relay_->Rebind(*topology_);
  }

  bool WaitForMission() {
    const auto deadline =
        cli::NowMonotonicNs() + static_cast<std::int64_t>(opt_.startup_timeout_s * kNsPerS);
    cli::Log(kName, "waiting for the mission");
    while (!cli::StopRequested() && cli::NowMonotonicNs() < deadline) {
      mission_in_.Wait(std::chrono::milliseconds(100));
      for (const auto& m : mission_in_.Take()) {
        if (m.writer != dds::kGroundParticipantName ||
            m.data.num_agents() != static_cast<std::uint32_t>(spec_.num_agents)) {
          cli::Log(kName, "ignoring a mission from '" + m.writer + "'");
          continue;
        }
        mission_ = m.data;
        cli::Log(kName, "mission revision " + std::to_string(mission_.revision()) + ": " +
                            std::to_string(mission_.num_steps()) + " steps");
        return true;
      }
    }
    if (!cli::StopRequested()) cli::Log(kName, "no mission within the timeout; giving up");
    return false;
  }

  // Validates and stores incoming states. Returns the (agent, step) pairs newly stored.
  std::vector<std::pair<int, std::int64_t>> Absorb(std::int64_t newest_allowed) {
    std::vector<std::pair<int, std::int64_t>> fresh;
    auto taken = state_in_.Take();
    if (opt_.realtime && mission_.start_time_ns() > 0) {
      // Realtime: the bound is the clock step after the take (+2, as in RunRealtime), so a stall
      // between the caller's clock read and the take cannot make a fresh state look "future".
      const auto period = static_cast<std::int64_t>(std::llround(spec_.sigma_s * kNsPerS));
      newest_allowed =
          std::max(newest_allowed, (cli::NowRealtimeNs() - mission_.start_time_ns()) / period + 2);
    }
    for (const auto& r : taken) {
      const int id = static_cast<int>(r.data.id());
      const int writer_id = r.writer == dds::AgentParticipantName(id) ? id : -1;
      const core::AgentState s = dds::FromMsg(r.data);
      const std::int64_t step = r.data.step();
      core::SampleVerdict v = core::CheckSample(limits_, id, writer_id, step, newest_allowed, s);
      if (v == core::SampleVerdict::kStale) continue;  // an old re-publication: harmless
      Count(v, id);
      if (v != core::SampleVerdict::kAccepted) continue;
      if (relay_->Has(id - 1, step)) continue;  // duplicate
      relay_->Put(id - 1, step, s);
      source_time_[{id - 1, step}] = r.data.source_time_ns();
      // Keep this agent's last kRelayHistorySteps steps, as the relay does. (Evicting the smallest
      // (agent, step) key once 4096 entries were stored evicted agent 1's fresh entries.)
      source_time_.erase(
          source_time_.lower_bound({id - 1, std::numeric_limits<std::int64_t>::min()}),
          source_time_.lower_bound({id - 1, step - kRelayHistorySteps}));
      fresh.emplace_back(id - 1, step);
    }
    return fresh;
  }

  void Count(core::SampleVerdict v, int id) {
    counters_.Add(v);
    if (v == core::SampleVerdict::kAccepted) return;
    cli::Log(kName, "rejected a state claiming agent " + std::to_string(id) + ": " +
                        std::string(core::VerdictName(v)) + " (" +
                        std::to_string(counters_.rejected()) + " rejected so far)");
  }

  void ApplyChanges(std::int64_t step) {
    for (const auto& c : config_in_.Take()) pending_.push_back(c.data);
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->apply_at_step() > step) {
        ++it;
        continue;
      }
      std::ostringstream os;
      os << "step " << step << ": applying change revision " << it->revision() << ":";
      if (it->p() >= 0) {
        spec_.link.kind = core::LinkModelSpec::Kind::kBernoulli;
        spec_.link.p = it->p();
        os << " p = " << it->p();
      }
      if (it->tau_max_steps() >= 0) {
        const int tau = std::min(it->tau_max_steps(), kRelayHistorySteps);
        spec_.delays.t_m_s = tau * spec_.sigma_s;
        spec_.delays.internal_default = {core::DelaySpec::Kind::kUniform, 0};
        spec_.delays.channel_default = {core::DelaySpec::Kind::kUniform, 0};
        spec_.delays.channel_per_link.clear();
        os << " delays uniform on {0.." << tau << "}";
      }
      if (it->t_m_s() >= 0) {
        drop_above_s_ = it->t_m_s();
        os << " drop above t_m = " << it->t_m_s() << " s";
      }
      if (!it->links().empty()) {
        spec_.edges.clear();
        for (std::size_t k = 0; k + 1 < it->links().size(); k += 2) {
          spec_.edges.push_back(
              {static_cast<int>(it->links()[k]) - 1, static_cast<int>(it->links()[k + 1]) - 1});
        }
        spec_.delays.channel_per_link.clear();
        os << " " << spec_.edges.size() << " links";
      }
      try {
        Rebuild();
        cli::Log(kName, os.str());
      } catch (const std::exception& e) {
        cli::Log(kName, std::string("rejected change: ") + e.what());
      }
      // A rebuilt NetworkProcess restarts Gilbert-Elliott chains; draws stay counter-based.
      rebuilt_at_ = step;
      it = pending_.erase(it);
    }
  }

  void Draw(std::int64_t step, core::NetworkRealization* r) {
    // Gilbert-Elliott chains must be stepped in order from the (re)build step.
    if (spec_.link.kind == core::LinkModelSpec::Kind::kGilbertElliott) {
      for (std::int64_t s = ge_next_; s < step; ++s) network_->Draw(s - rebuilt_at_, r);
      ge_next_ = step + 1;
      network_->Draw(step - rebuilt_at_, r);
      r->step = step;
      return;
    }
    network_->Draw(step, r);
  }

  bool WaitForEndpoints() {
    // Volatile samples written before a reader matches are lost: wait for every agent's readers.
    const auto deadline =
        cli::NowMonotonicNs() + static_cast<std::int64_t>(opt_.startup_timeout_s * kNsPerS);
    const int n = spec_.num_agents;
    while (!cli::StopRequested() && cli::NowMonotonicNs() < deadline) {
      Absorb(0);
      int have = 0;
      for (int j = 0; j < n; ++j) have += relay_->Has(j, 0) ? 1 : 0;
      if (have == n && sample_out_.matched() >= n && clock_out_.matched() >= n) return true;
      state_in_.Wait(std::chrono::milliseconds(50));
    }
    if (!cli::StopRequested()) {
      std::ostringstream os;
      os << "startup timeout: agents without a first state:";
      for (int j = 0; j < n; ++j) {
        if (!relay_->Has(j, 0)) os << ' ' << j + 1;
      }
      os << "; link-sample readers matched " << sample_out_.matched() << "/" << n;
      cli::Log(kName, os.str());
    }
    return false;
  }

  msg::LinkSample ToSample(const core::Delivery& d, std::int64_t for_step, double delay_s) const {
    msg::LinkSample ls;
    ls.src(static_cast<std::uint32_t>(d.src + 1));
    ls.dst(static_cast<std::uint32_t>(d.dst + 1));
    ls.for_step(for_step);
    ls.delay_steps(d.delay_steps);
    ls.delay_s(delay_s);
    msg::AgentState st = dds::ToMsg(d.src, std::max<std::int64_t>(0, d.sample_step), d.state);
    const auto it = source_time_.find({d.src, std::max<std::int64_t>(0, d.sample_step)});
    st.source_time_ns(it == source_time_.end() ? 0 : it->second);
    ls.state(st);
    return ls;
  }

  // Publishes one link sample. A write the middleware refuses (resource limits, a full reliable
  // history) is counted and logged, never silently lost; in lockstep the receiver is then not
  // told to wait for it.
  bool Relay(const msg::LinkSample& sample) {
    if (sample_out_.Write(sample)) {
      ++relayed_;
      return true;
    }
    ++write_refused_;
    if (std::has_single_bit(write_refused_)) {  // the 1st, 2nd, 4th, ...: no flood
      cli::Log(kName, "DDS refused the link sample " + std::to_string(sample.src()) + "->" +
                          std::to_string(sample.dst()) + " of step " +
                          std::to_string(sample.state().step()) + " (" +
                          std::to_string(write_refused_) + " refused so far)");
    }
    return false;
  }

  // ---- lockstep --------------------------------------------------------------------------------
  int RunLockstep() {
    if (!WaitForEndpoints()) return cli::StopRequested() ? 0 : 1;
    cli::Log(kName, "all " + std::to_string(spec_.num_agents) + " agents ready; stepping");
    const std::int64_t steps = mission_.num_steps();
    core::NetworkRealization r;
    std::vector<core::Delivery> deliveries;
    const auto start = cli::NowMonotonicNs();
    for (std::int64_t t = 0; t < steps && !cli::StopRequested(); ++t) {
      ApplyChanges(t);
      Draw(t, &r);
      relay_->Deliveries(t, r, live_, &deliveries);
      msg::ClockTick tick;
      tick.step(t);
      tick.expected_samples().assign(spec_.num_agents, 0);
      for (const core::Delivery& d : deliveries) {
        const double delay_s = d.delay_steps * spec_.sigma_s;
        if (delay_s > drop_above_s_ + 1e-9) {
          ++dropped_over_t_m_;
          continue;
        }
        if (Relay(ToSample(d, t, delay_s))) ++tick.expected_samples()[d.dst];
      }
      status_out_.Write(dds::MakeLinkStatus(*topology_, r));
      for (int j = 0; j < spec_.num_agents; ++j) {
        if (live_[j]) tick.live_agents().push_back(static_cast<std::uint32_t>(j + 1));
      }
      clock_out_.Write(tick);
      if (!WaitForStep(t + 1, tick)) break;
      if ((t + 1) % 500 == 0) {
        cli::Log(kName, "step " + std::to_string(t + 1) + "/" + std::to_string(steps) + ", " +
                            std::to_string(relayed_) + " samples relayed");
      }
    }
    const double elapsed = static_cast<double>(cli::NowMonotonicNs() - start) * 1e-9;
    throughput_ = elapsed > 0 ? static_cast<double>(relayed_) / elapsed : 0.0;
    msg::ClockTick done;
    done.step(steps);
    done.finished(true);
    for (int k = 0; k < 5; ++k) {
      clock_out_.Write(done);
      cli::SleepUntilMonotonic(cli::NowMonotonicNs() + 100'000'000);
    }
    cli::Log(kName, "finished: " + std::to_string(relayed_) + " samples relayed, " +
                        std::to_string(dropped_over_t_m_) + " dropped over t_m, " +
                        std::to_string(write_refused_) + " refused by DDS, " +
                        std::to_string(counters_.rejected()) + " states rejected");
    return 0;
  }

  // Waits until every live agent has published `step`; a silent agent is presumed dead.
  bool WaitForStep(std::int64_t step, const msg::ClockTick& tick) {
    auto last_heard = cli::NowMonotonicNs();
    auto last_tick = last_heard;
    while (!cli::StopRequested()) {
      Absorb(step);
      bool all = true;
      for (int j = 0; j < spec_.num_agents; ++j) all = all && (!live_[j] || relay_->Has(j, step));
      if (all) return true;
      const auto now = cli::NowMonotonicNs();
      if (now - last_tick > 500'000'000) {  // re-announce (idempotent) in case a tick was missed
        clock_out_.Write(tick);
        last_tick = now;
      }
      if (now - last_heard > static_cast<std::int64_t>(opt_.agent_timeout_s * kNsPerS)) {
        for (int j = 0; j < spec_.num_agents; ++j) {
          if (live_[j] && !relay_->Has(j, step)) {
            live_[j] = 0;
            cli::Log(kName, "agent " + std::to_string(j + 1) + " silent for " +
                                std::to_string(opt_.agent_timeout_s) + " s at step " +
                                std::to_string(step) + ": presumed dead, its links are down");
          }
        }
        if (std::none_of(live_.begin(), live_.end(), [](auto l) { return l != 0; })) return false;
        return true;
      }
      state_in_.Wait(std::chrono::milliseconds(20));
    }
    return false;
  }

  // ---- realtime --------------------------------------------------------------------------------
  struct Scheduled {
    std::int64_t due_rt_ns;
    msg::LinkSample sample;
    bool operator>(const Scheduled& o) const { return due_rt_ns > o.due_rt_ns; }
  };

  int RunRealtime() {
    if (!cli::UseRealtimePriority(kName, "relay loop", opt_.rt_priority)) return 2;
    const std::int64_t steps = mission_.num_steps();
    const auto period = static_cast<std::int64_t>(std::llround(spec_.sigma_s * kNsPerS));
    const std::int64_t end_rt = mission_.start_time_ns() + (steps + spec_.tau_m() + 4) * period;
    std::priority_queue<Scheduled, std::vector<Scheduled>, std::greater<>> queue;
    std::map<std::int64_t, core::NetworkRealization> drawn;
    std::int64_t next_draw = 0;
    std::vector<double> lateness_ns;
    const auto start = cli::NowMonotonicNs();
    while (!cli::StopRequested() && cli::NowRealtimeNs() < end_rt) {
      const std::int64_t now_rt = cli::NowRealtimeNs();
      const std::int64_t clock_step = (now_rt - mission_.start_time_ns()) / period;
      // Draw every step up to the current one (and up to any state's step), publish link status.
      auto draw_to = [&](std::int64_t s) {
        for (; next_draw <= s; ++next_draw) {
          ApplyChanges(next_draw);
          core::NetworkRealization r;
          Draw(next_draw, &r);
          status_out_.Write(dds::MakeLinkStatus(*topology_, r));
          drawn[next_draw] = std::move(r);
          if (drawn.size() > 256) drawn.erase(drawn.begin());
        }
      };
      draw_to(clock_step);
      for (const auto& [j, s] : Absorb(clock_step + 2)) {
        draw_to(s);
        const auto it = drawn.find(s);
        if (it == drawn.end()) continue;  // too old
        Schedule(j, s, it->second, &queue);
      }
      while (!queue.empty() && queue.top().due_rt_ns <= cli::NowRealtimeNs()) {
        lateness_ns.push_back(static_cast<double>(cli::NowRealtimeNs() - queue.top().due_rt_ns));
        Relay(queue.top().sample);
        queue.pop();
      }
      const std::int64_t next_due = queue.empty() ? now_rt + 2'000'000 : queue.top().due_rt_ns;
      const std::int64_t wait =
          std::clamp<std::int64_t>(next_due - cli::NowRealtimeNs(), 0, 2'000'000);
      if (wait > 0) state_in_.Wait(std::chrono::nanoseconds(wait));
    }
    const double elapsed = static_cast<double>(cli::NowMonotonicNs() - start) * 1e-9;
    throughput_ = elapsed > 0 ? static_cast<double>(relayed_) / elapsed : 0.0;
    hold_lateness_ = cli::CalcPercentiles(lateness_ns);
    std::ostringstream os;
    os << "finished: " << relayed_ << " samples relayed (" << throughput_ << "/s), "
       << dropped_over_t_m_ << " dropped over t_m, " << write_refused_
       << " refused by DDS; hold lateness p50 " << hold_lateness_.p50 / 1e3 << " us, p99 "
       << hold_lateness_.p99 / 1e3 << " us";
    cli::Log(kName, os.str());
    return 0;
  }

  void Schedule(int j, std::int64_t s, const core::NetworkRealization& r,
                std::priority_queue<Scheduled, std::vector<Scheduled>, std::greater<>>* queue) {
    if (!live_[j]) return;
    const auto& topo = *topology_;
    const int* nb = topo.neighbours_begin(j);
    const int* ne = topo.neighbour_edges_begin(j);
    const auto src_time = source_time_[{j, s}];
    for (int k = 0; k < topo.degree(j); ++k) {
      const int i = nb[k];
      if (!r.link_alive[ne[k]]) continue;
      const int channel = core::Topology::ChannelId(ne[k], j, i);
      core::Delivery d;
      d.src = j;
      d.dst = i;
      d.delay_steps = r.channel_delay[channel];
      d.sample_step = s;
      double delay_s = d.delay_steps * spec_.sigma_s;
      if (opt_.continuous_delay) {
        const std::uint64_t u =
            core::Draw(core::MakeStepKey(spec_.seed, s), core::DrawStream::kChannelDelay,
                       core::ChannelEntity(j, i));
        delay_s = core::ToUnit(u) * spec_.tau_m() * spec_.sigma_s;
      }
      if (delay_s > drop_above_s_ + 1e-9) {
        ++dropped_over_t_m_;
        continue;
      }
      if (!relay_->Get(j, s, &d.state)) return;  // the state just received
      msg::LinkSample ls = ToSample(d, s + d.delay_steps, delay_s);
      queue->push({src_time + static_cast<std::int64_t>(delay_s * kNsPerS), std::move(ls)});
    }
  }

  void WriteStats() const {
    if (opt_.stats_json.empty()) return;
    std::ofstream f(opt_.stats_json);
    cli::JsonWriter w(f);
    w.BeginObject();
    w.Key("relayed");
    w.Integer(static_cast<long long>(relayed_));
    w.Key("samples_per_s");
    w.Number(throughput_);
    w.Key("dropped_over_t_m");
    w.Integer(static_cast<long long>(dropped_over_t_m_));
    w.Key("rejected");
    w.Integer(static_cast<long long>(counters_.rejected()));
    w.Key("write_refused");
    w.Integer(static_cast<long long>(write_refused_));
    w.Key("hold_lateness_p50_us");
    w.Number(hold_lateness_.p50 / 1e3);
    w.Key("hold_lateness_p99_us");
    w.Number(hold_lateness_.p99 / 1e3);
    w.EndObject();
  }

  core::SwarmSpec spec_;
  NetemOptions opt_;
  dds::QosTiming timing_;
  double drop_above_s_;
  dds::Participant participant_;
  StateReader state_in_;
  MissionReader mission_in_;
  ConfigReader config_in_;
  SampleWriter sample_out_;
  StatusWriter status_out_;
  ClockWriter clock_out_;
  std::unique_ptr<core::Topology> topology_;
  std::unique_ptr<core::NetworkProcess> network_;
  std::unique_ptr<core::LinkRelay> relay_;
  std::vector<std::uint8_t> live_;
  std::vector<msg::NetemConfig> pending_;
  std::map<std::pair<int, std::int64_t>, std::int64_t> source_time_;
  msg::Mission mission_;
  core::SampleLimits limits_;
  core::SampleCounters counters_;
  std::uint64_t relayed_ = 0, dropped_over_t_m_ = 0, write_refused_ = 0;
  double throughput_ = 0.0;
  cli::Percentiles hold_lateness_;
  std::int64_t rebuilt_at_ = 0, ge_next_ = 0;
};

}  // namespace

int RunNetem(const core::SwarmSpec& spec, const config::DdsSettings& dds, const NetemOptions& opt) {
  NetemNode node(spec, dds, opt);
  return node.Run();
}

int PublishChange(const std::string& change_file, const config::DdsSettings& settings) {
  const config::NetemChange c = config::LoadNetemChange(change_file);
  dds::Participant participant(settings, "skein_netem_ctl");
  ConfigWriter out(participant, dds::kNetemConfigTopic,
                   dds::MakeWriterQos(settings, dds::TopicKind::kNetemConfig, {}));
  msg::NetemConfig m;
  m.revision(static_cast<std::uint32_t>(cli::NowRealtimeNs() / kNsPerS));
  m.p(c.p.value_or(-1.0));
  m.t_m_s(c.t_m_s.value_or(-1.0));
  m.tau_max_steps(c.tau_max_steps.value_or(-1));
  if (c.links) {
    for (const core::Edge& e : *c.links) {
      m.links().push_back(static_cast<std::uint32_t>(e.i + 1));
      m.links().push_back(static_cast<std::uint32_t>(e.j + 1));
    }
  }
  m.apply_at_step(c.apply_at_step);
  const auto deadline = cli::NowMonotonicNs() + 10 * kNsPerS;
  while (out.matched() == 0 && cli::NowMonotonicNs() < deadline && !cli::StopRequested()) {
    cli::SleepUntilMonotonic(cli::NowMonotonicNs() + 50'000'000);
  }
  if (out.matched() == 0) {
    std::cerr << "skein_netem --set: no running netem found on domain " << settings.domain_id
              << '\n';
    return 1;
  }
  out.Write(m);
  cli::SleepUntilMonotonic(cli::NowMonotonicNs() + 500'000'000);  // let reliable delivery finish
  cli::Log("netem --set", "change published (revision " + std::to_string(m.revision()) + ")");
  return 0;
}

}  // namespace skein::netem
