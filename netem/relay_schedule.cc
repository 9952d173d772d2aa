#include "netem/relay_schedule.h"

#include <algorithm>

#include "skein/cli/clock.h"
#include "skein/core/random.h"

namespace skein::netem {
namespace {

bool Later(const ScheduledSample& a, const ScheduledSample& b) { return a.due_rt_ns > b.due_rt_ns; }

}  // namespace

void RelayQueue::Push(const ScheduledSample& s) {
  heap_.push_back(s);
  std::push_heap(heap_.begin(), heap_.end(), Later);
}

bool RelayQueue::PopDue(std::int64_t now_rt_ns, ScheduledSample* out) {
  if (heap_.empty() || heap_.front().due_rt_ns > now_rt_ns) return false;
  std::pop_heap(heap_.begin(), heap_.end(), Later);
  *out = heap_.back();
  heap_.pop_back();
  return true;
}

bool BeyondDropBound(double delay_s, double drop_above_s) {
  constexpr double kToleranceS = 1e-9;
  return delay_s > drop_above_s + kToleranceS;
}

int ScheduleDeliveries(const core::Topology& topology, const core::NetworkRealization& r, int j,
                       std::int64_t s, const core::AgentState& state, std::int64_t source_time_ns,
                       const ScheduleParams& params, RelayQueue* queue) {
  int dropped = 0;
  const int* nb = topology.neighbours_begin(j);
  const int* ne = topology.neighbour_edges_begin(j);
  for (int k = 0; k < topology.degree(j); ++k) {
    if (!r.link_alive[ne[k]]) continue;
    const int i = nb[k];
    ScheduledSample out;
    out.delivery.src = j;
    out.delivery.dst = i;
    out.delivery.delay_steps = r.channel_delay[core::Topology::ChannelId(ne[k], j, i)];
    out.delivery.sample_step = s;
    out.delivery.state = state;
    out.delay_s = out.delivery.delay_steps * params.sigma_s;
    if (params.continuous_delay) {
      const std::uint64_t u =
          core::Draw(core::MakeStepKey(params.seed, s), core::DrawStream::kChannelDelay,
                     core::ChannelEntity(j, i));
      out.delay_s = core::ToUnit(u) * params.tau_m * params.sigma_s;
    }
    if (BeyondDropBound(out.delay_s, params.drop_above_s)) {
      ++dropped;
      continue;
    }
    out.for_step = s + out.delivery.delay_steps;
    out.source_time_ns = source_time_ns;
    out.due_rt_ns = source_time_ns + cli::SecondsToNs(out.delay_s);
    queue->Push(out);
  }
  return dropped;
}

SourceTimes::SourceTimes(int num_agents, int history_steps)
    : history_(history_steps + 2),
      entries_(static_cast<std::size_t>(num_agents) * static_cast<std::size_t>(history_)) {}

void SourceTimes::Put(int j, std::int64_t step, std::int64_t source_time_ns) {
  if (step < 0) return;
  entries_[static_cast<std::size_t>(j) * history_ + static_cast<std::size_t>(step % history_)] = {
      step, source_time_ns};
}

std::int64_t SourceTimes::Get(int j, std::int64_t step) const {
  if (step < 0) return 0;
  const Entry& e =
      entries_[static_cast<std::size_t>(j) * history_ + static_cast<std::size_t>(step % history_)];
  return e.step == step ? e.time_ns : 0;
}

}  // namespace skein::netem
