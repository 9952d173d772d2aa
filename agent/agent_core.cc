#include "agent/agent_core.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "agent/rejoin.h"
#include "skein/cli/clock.h"
#include "skein/config/netem_change.h"
#include "skein/dds/participant.h"

namespace skein::agent {
namespace {

AgeingRule MakeAgeingRule(const core::SwarmSpec& spec) {
  return {cli::SecondsToNs(spec.sigma_s), cli::SecondsToNs(spec.delays.t_m_s), spec.tau_m()};
}

}  // namespace

AgentCore::AgentCore(const core::SwarmSpec& spec, int id)
    : spec_(spec),
      controller_(spec, id - 1),
      table_(controller_.topology(), id - 1, MakeAgeingRule(spec)),
      rejection_log_(core::kNumSampleVerdicts),
      status_log_(kNumStatusVerdicts) {
  ctx_.self_id = id;
  ctx_.topology = &controller_.topology();
  ctx_.limits = core::SampleLimitsFor(spec);
  counters_.neighbour_steps.assign(static_cast<std::size_t>(spec.num_agents), 0);
  const int degree = controller_.topology().degree(id - 1);
  lockstep_used_.reserve(static_cast<std::size_t>(degree));
  last_neighbours_.reserve(static_cast<std::size_t>(degree));
  neighbours_scratch_.reserve(static_cast<std::size_t>(degree));
}

void AgentCore::Count(core::SampleVerdict v, int src) {
  counters_.verdicts.Add(v);
  if (v == core::SampleVerdict::kAccepted) return;
  cli::LogThrottled(rejection_log_[static_cast<std::size_t>(v)], cli::LogLevel::warn,
                    "rejected a sample claiming agent {}: {} ({} of this kind so far)", src,
                    core::VerdictName(v), counters_.verdicts[v]);
}

void AgentCore::OfferRelayed(std::string_view writer, const dds::RelayedSample& s) {
  // A neighbour's state of step k + 1 can legitimately arrive before our tick k: lookahead 1.
  const core::SampleVerdict v = CheckRelayedSample(ctx_, writer, s, step(), 1);
  Count(v, s.src);
  if (v == core::SampleVerdict::kAccepted) {
    ++counters_.delivered;
    table_.Offer(s.src - 1, s.state_step, s.source_time_ns, s.state);
  }
}

void AgentCore::UseRealization() {
  // A runtime change may raise netem's delays up to kMaxChangeTauSteps (the table then ages out
  // what exceeds t_m); a state is held at most that long, and a draw may arrive a few periods
  // after its state.
  constexpr int kSpareSteps = 8;
  const int history = config::kMaxChangeTauSteps + kSpareSteps;
  gate_.emplace(controller_.topology(), id() - 1, history, config::kMaxChangeTauSteps,
                cli::SecondsToNs(spec_.sigma_s));
  released_.reserve(static_cast<std::size_t>(table_.degree()) *
                    static_cast<std::size_t>(history + 2));
}

StatusVerdict AgentCore::OfferLinkStatus(std::string_view writer, const dds::LinkStatusReport& s) {
  const StatusVerdict v = gate_->OfferStatus(writer, s);
  const auto k = static_cast<std::size_t>(v);
  ++counters_.statuses[k];
  if (v != StatusVerdict::kAccepted && v != StatusVerdict::kDuplicate) {
    cli::LogThrottled(status_log_[k], cli::LogLevel::warn,
                      "refused a link status of step {} from '{}': {} ({} of this kind so far)",
                      s.step, writer, StatusVerdictName(v), counters_.statuses[k]);
  }
  return v;
}

void AgentCore::OfferRealizedPeer(std::string_view writer, const dds::StateReport& s) {
  const std::optional<core::SampleVerdict> v = CheckPeerState(ctx_, writer, s, step(), 1);
  if (!v) return;
  Count(*v, s.agent_id);
  if (*v == core::SampleVerdict::kAccepted) {
    gate_->OfferState(s.agent_id - 1, s.step, s.source_time_ns, s.state);
  }
}

void AgentCore::ReleaseRealized(std::int64_t now_rt_ns) {
  released_.clear();
  gate_->ReleaseDue(now_rt_ns, &released_);
  for (const ReleasedState& r : released_) {
    ++counters_.delivered;
    table_.Offer(r.j, r.step, r.source_time_ns, r.state);
  }
}

void AgentCore::OfferPeer(std::string_view writer, const dds::StateReport& s) {
  const std::optional<core::SampleVerdict> v = CheckPeerState(ctx_, writer, s, step(), 1);
  if (!v) return;
  Count(*v, s.agent_id);
  if (*v == core::SampleVerdict::kAccepted) {
    table_.Offer(s.agent_id - 1, s.step, s.source_time_ns, s.state);
  }
}

core::AgentStepResult AgentCore::TickRealtime(std::int64_t due_rt_ns) {
  return Step(table_.Collect(step(), due_rt_ns, &counters_.stale_drops));
}

void AgentCore::BeginRejoin(std::int64_t k) { controller_.Restart(k, controller_.state()); }

int AgentCore::FinishRejoin(std::int64_t due_rt_ns) {
  const std::int64_t k = step();
  const std::span<const core::NeighbourSample> held =
      table_.Collect(k, due_rt_ns, &counters_.stale_drops);
  const std::vector<core::NeighbourSample> samples(held.begin(), held.end());
  controller_.Restart(
      k, EstimateRejoinState(controller_.reference(), id() - 1, k, samples, controller_.state()));
  table_.Clear();  // control uses only what arrives from now on
  return static_cast<int>(samples.size());
}

void AgentCore::OfferRelayedLockstep(std::string_view writer, const dds::RelayedSample& s) {
  const std::int64_t t = step();
  core::SampleVerdict v = core::SampleVerdict::kAccepted;
  if (s.for_step > t + 1) {
    v = core::SampleVerdict::kFuture;  // netem releases one step at a time
  } else if (s.for_step < t) {
    v = core::SampleVerdict::kStale;  // for a step already taken
  } else {
    v = CheckRelayedSample(ctx_, writer, s, s.for_step, 0);
  }
  Count(v, s.src);
  if (s.for_step < t || s.for_step > t + 1) return;
  Pending& p = lockstep_pending_[s.for_step];
  if (writer == dds::kNetemParticipantName && s.dst == id()) ++p.arrived;
  // The sample step may be negative (before the start): the reference of compensated control.
  if (v == core::SampleVerdict::kAccepted) {
    p.accepted.push_back({s.src - 1, s.for_step - s.delay_steps, s.state});
  }
}

std::size_t AgentCore::arrived() const {
  const auto it = lockstep_pending_.find(step());
  return it == lockstep_pending_.end() ? 0 : it->second.arrived;
}

core::AgentStepResult AgentCore::StepLockstep() {
  lockstep_used_.clear();
  if (auto it = lockstep_pending_.find(step()); it != lockstep_pending_.end()) {
    lockstep_used_ = std::move(it->second.accepted);
  }
  lockstep_pending_.erase(lockstep_pending_.begin(), lockstep_pending_.upper_bound(step()));
  // One sample per neighbour, ascending (the controller's summation order).
  std::sort(lockstep_used_.begin(), lockstep_used_.end(),
            [](const auto& a, const auto& b) { return a.j < b.j; });
  lockstep_used_.erase(std::unique(lockstep_used_.begin(), lockstep_used_.end(),
                                   [](const auto& a, const auto& b) { return a.j == b.j; }),
                       lockstep_used_.end());
  return Step(lockstep_used_);
}

core::AgentStepResult AgentCore::Step(std::span<const core::NeighbourSample> used) {
  neighbours_scratch_.clear();
  for (const core::NeighbourSample& n : used) {
    neighbours_scratch_.push_back(n.j);
    ++counters_.neighbour_steps[static_cast<std::size_t>(n.j)];
  }
  if (neighbours_scratch_ != last_neighbours_) {
    last_neighbours_.swap(neighbours_scratch_);
    ++counters_.link_changes;
    if (spdlog::should_log(cli::LogLevel::info)) {
      std::uint64_t suppressed = 0;
      if (link_log_.Allow(cli::NowMonotonicNs(), &suppressed)) {
        fmt::memory_buffer ids;
        for (const int j : last_neighbours_) {
          fmt::format_to(std::back_inserter(ids), "{}{}", ids.size() ? "," : "", j + 1);
        }
        spdlog::info("step {}: links up to {{{}}} ({} changes so far)", step(), fmt::to_string(ids),
                     counters_.link_changes);
      }
    }
  }
  return controller_.Step(used);
}

dds::StateReport AgentCore::Report(const core::AgentStepResult* result, std::uint32_t revision,
                                   std::int64_t source_time_ns) const {
  dds::StateReport r;
  r.agent_id = id();
  r.step = step();
  r.state = controller_.state();
  r.flags = dds::kStateRunning;
  if (result == nullptr) {
    r.flags |= dds::kStateInitial;
  } else {
    r.input = result->input;
    r.internal_delay = result->internal_delay;
  }
  if (finished()) r.flags |= dds::kStateFinished;
  r.revision = revision;
  r.source_time_ns = source_time_ns;
  return r;
}

}  // namespace skein::agent
