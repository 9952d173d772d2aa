#include "skein/core/network_process.h"

namespace skein::core {

NetworkProcess::NetworkProcess(const SwarmSpec& spec, const Topology& topology)
    : NetworkProcess(spec, topology, spec.seed) {}

NetworkProcess::NetworkProcess(const SwarmSpec& spec, const Topology& topology, std::uint64_t seed)
    : topology_(topology),
      seed_(seed),
      links_(spec.link, topology, seed),
      delays_(spec.delays, topology, spec.tau_m()) {}

void NetworkProcess::Draw(std::int64_t step, NetworkRealization* out) {
  out->step = step;
  links_.Step(step, &out->link_alive);
  const StepKey key = MakeStepKey(seed_, step);
  const int n = topology_.num_agents();
  out->internal_delay.resize(n);
  for (int i = 0; i < n; ++i) out->internal_delay[i] = delays_.InternalDelay(key, i);
  out->channel_delay.resize(2 * static_cast<std::size_t>(topology_.num_edges()));
  for (int e = 0; e < topology_.num_edges(); ++e) {
    const Edge& ed = topology_.edges()[e];
    const int c_ij = Topology::ChannelId(e, ed.i, ed.j);
    const int c_ji = Topology::ChannelId(e, ed.j, ed.i);
    out->channel_delay[c_ij] = delays_.ChannelDelay(key, c_ij, ed.i, ed.j);
    out->channel_delay[c_ji] = delays_.ChannelDelay(key, c_ji, ed.j, ed.i);
  }
}

}  // namespace skein::core
