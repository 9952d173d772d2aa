#include "skein/core/link_relay.h"

namespace skein::core {

LinkRelay::LinkRelay(const Topology& topology, int history_steps)
    : topology_(&topology), history_(topology.num_agents(), StateHistory(history_steps)) {}

void LinkRelay::Put(int j, std::int64_t step, const AgentState& state) {
  history_[j].Put(step, state);
  if (step == 0) history_[j].FillBefore(0, state);
}

bool LinkRelay::Get(int j, std::int64_t step, AgentState* out) const {
  const auto newest = history_[j].newest_step();
  return newest && *newest >= step &&
         history_[j].Lookup(*newest, static_cast<int>(*newest - step), out) == SampleStatus::kOk;
}

bool LinkRelay::Has(int j, std::int64_t step) const {
  AgentState unused;
  return Get(j, step, &unused);
}

void LinkRelay::Deliveries(std::int64_t t, const NetworkRealization& r,
                           const std::vector<std::uint8_t>& live,
                           std::vector<Delivery>* out) const {
  out->clear();
  for (int i = 0; i < topology_->num_agents(); ++i) {
    if (!live[i]) continue;
    const int* nb = topology_->neighbours_begin(i);
    const int* ne = topology_->neighbour_edges_begin(i);
    for (int k = 0; k < topology_->degree(i); ++k) {
      const int j = nb[k];
      if (!live[j] || !r.link_alive[ne[k]]) continue;
      Delivery d;
      d.src = j;
      d.dst = i;
      d.delay_steps = r.channel_delay[Topology::ChannelId(ne[k], j, i)];
      d.sample_step = t - d.delay_steps;
      if (history_[j].Lookup(t, d.delay_steps, &d.state) != SampleStatus::kOk) continue;
      out->push_back(d);
    }
  }
}

}  // namespace skein::core
