#include "ground_station/recording_session.h"

#include <chrono>
#include <optional>
#include <string>

#include "ground_station/sample_validation.h"
#include "skein/cli/clock.h"
#include "skein/cli/log.h"
#include "skein/cli/stop.h"
#include "skein/dds/convert.h"

namespace skein::ground {
namespace {

constexpr auto kPollPeriod = std::chrono::milliseconds(100);
constexpr double kStatusPeriodS = 1.0;
constexpr double kMaxBatchAgeS = 1.0;  // a batch is committed at least this often
constexpr double kDrainGraceS = 1.0;   // after the mission, for the last steps' link status

}  // namespace

RecordingSession::RecordingSession(const core::SwarmSpec& spec, Recorder* rec, LiveView* live)
    : spec_(spec),
      limits_(core::SampleLimitsFor(spec)),
      rec_(rec),
      live_(live),
      seen_(static_cast<std::size_t>(spec.num_agents)) {}

void RecordingSession::LogRejection(core::SampleVerdict v, std::int64_t now_ns,
                                    const std::string& what) {
  if (live_->counters()[v] <= kMaxRejectionEvents) {
    rec_->RecordEvent(now_ns, "rejected", std::string(core::VerdictName(v)) + ": " + what);
  }
}

void RecordingSession::OnState(std::string_view writer, const dds::StateReport& s,
                               std::int64_t received_ns, double now_s) {
  const std::int64_t now_ns = cli::NowRealtimeNs();
  core::SampleVerdict v = CheckRecordedState(limits_, spec_.steps, writer, s);
  const bool other_mission =
      v == core::SampleVerdict::kAccepted && revision_ && s.revision != *revision_;
  if (other_mission) v = core::SampleVerdict::kStale;
  live_->AddVerdict(v);
  if (v != core::SampleVerdict::kAccepted) {
    LogRejection(v, now_ns,
                 "state of agent " + std::to_string(s.agent_id) + " step " +
                     std::to_string(s.step) + " from '" + std::string(writer) + "'" +
                     (other_mission ? " of mission revision " + std::to_string(s.revision) : ""));
    return;
  }
  StateSample sample;
  sample.agent_id = s.agent_id;
  sample.step = s.step;
  sample.state = s.state;
  sample.input = s.input;
  sample.internal_delay = s.internal_delay;
  sample.source_time_ns = s.source_time_ns;
  sample.received_ns = received_ns != 0 ? received_ns : now_ns;
  sample.has_input = (s.flags & dds::kStateInitial) == 0;
  rec_->RecordState(sample, spec_.sigma_s);
  live_->AddState(s.agent_id, s.step, s.state, (s.flags & dds::kStateFinished) != 0, now_s);
  if (observer_) observer_(s);
  if (!seen_[static_cast<std::size_t>(s.agent_id - 1)]) {
    seen_[static_cast<std::size_t>(s.agent_id - 1)] = true;
    rec_->RecordEvent(
        now_ns, "agent_seen",
        "agent " + std::to_string(s.agent_id) + " first state at step " + std::to_string(s.step));
  }
}

void RecordingSession::MarkSeen(int agent_id) {
  if (agent_id >= 1 && agent_id <= spec_.num_agents) {
    seen_[static_cast<std::size_t>(agent_id - 1)] = true;
  }
}

void RecordingSession::OnLinks(std::string_view writer, const dds::LinkStatusReport& r,
                               double now_s) {
  const core::SampleVerdict v = CheckRecordedLinks(spec_.num_agents, spec_.steps, writer, r);
  live_->AddVerdict(v);
  if (v != core::SampleVerdict::kAccepted) {
    LogRejection(
        v, cli::NowRealtimeNs(),
        "link status of step " + std::to_string(r.step) + " from '" + std::string(writer) + "'");
    return;
  }
  int alive = 0;
  for (const dds::LinkReport& l : r.links) {
    rec_->RecordLink(r.step, l.i, l.j, l.alive, l.delay_ij, l.delay_ji);
    alive += l.alive ? 1 : 0;
  }
  live_->AddLinkStatus(r.step, alive, static_cast<int>(r.links.size()), now_s);
}

End Receive(double timeout_s, RecordingSession* session, LiveView* live, Recorder* rec,
            StateReader* states, LinkReader* links, ClockWatch clock) {
  const double t0 = cli::NowMonotonicS();
  double last_status = t0, last_commit = t0;
  std::optional<double> over_at;
  while (!cli::StopRequested()) {
    states->Wait(kPollPeriod);
    const double now = cli::NowMonotonicS();
    bool took = false;
    states->TakeEach([&](const dds::Received<msg::AgentState>& r) {
      took = true;
      session->OnState(r.writer, dds::FromMsg(r.data), r.reception_timestamp_ns, now);
    });
    links->TakeEach([&](const dds::Received<msg::LinkStatus>& r) {
      session->OnLinks(r.writer, dds::FromMsg(r.data), now);
    });
    if (live->Poll(now) > 0 || now - last_commit >= kMaxBatchAgeS) {
      rec->Commit();
      last_commit = now;
    }
    if (now - last_status >= kStatusPeriodS) {
      spdlog::info("{}", live->StatusLine());
      last_status = now;
    }
    // Lockstep: netem's "finished" tick ends the mission too, should an agent's final state be
    // lost (a flood sharing its key can push it out of the reader's history).
    if (live->mission_over(now) || (clock.watch != nullptr && clock.watch->finished())) {
      // Wait a little for the last steps' link status, then close whatever is left; the grace
      // starts again while states still come in (a backlog behind a flood is still being taken).
      // Every step closed is not enough: netem's tick can overtake an agent's final state.
      if (!over_at || took) over_at = now;
      if ((live->steps_closed() == live->num_steps() && live->all_finished()) ||
          now - *over_at >= kDrainGraceS) {
        return End::kFinished;
      }
    }
    if (timeout_s > 0.0 && now - t0 >= timeout_s) return End::kTimeout;
    if (clock.watch != nullptr) {
      const std::int64_t now_ns = cli::NowMonotonicNs();
      clock.clock->TakeEach([&](const dds::Received<msg::ClockTick>& c) {
        clock.watch->OnTick(c.writer, dds::FromMsg(c.data), now_ns);
      });
      clock.watch->OnMatched(clock.clock->matched(), now_ns);
      if (clock.watch->Check(now_ns)) {
        rec->Commit();  // keep everything received so far
        return End::kAborted;
      }
    }
  }
  return End::kInterrupted;
}

}  // namespace skein::ground
