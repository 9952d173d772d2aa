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
  BeginDraw(step, out);
  DrawPart(0, 1, out);
}

void NetworkProcess::BeginDraw(std::int64_t step, NetworkRealization* out) {
  out->step = step;
  out->internal_delay.resize(topology_.num_agents());
  out->channel_delay.resize(2 * static_cast<std::size_t>(topology_.num_edges()));
  if (links_.is_bernoulli()) {
    out->link_alive.resize(topology_.num_edges());
  } else {
    links_.Step(step, &out->link_alive);
  }
}

void NetworkProcess::DrawPart(int part, int parts, NetworkRealization* out) const {
  const StepKey key = MakeStepKey(seed_, out->step);
  const auto split = [&](int total, int k) {
    return static_cast<int>(static_cast<std::int64_t>(total) * k / parts);
  };
  const int n = topology_.num_agents();
  const int edges = topology_.num_edges();
  const int e0 = split(edges, part), e1 = split(edges, part + 1);
  if (links_.is_bernoulli()) links_.StepBernoulliRange(key, e0, e1, out->link_alive.data());
  int* internal = out->internal_delay.data();
  for (int i = split(n, part); i < split(n, part + 1); ++i) {
    internal[i] = delays_.InternalDelay(key, i);
  }
  int* channel = out->channel_delay.data();
  const Edge* ed = topology_.edges().data();
  for (int e = e0; e < e1; ++e) {
    const int c_ij = Topology::ChannelId(e, ed[e].i, ed[e].j);
    const int c_ji = Topology::ChannelId(e, ed[e].j, ed[e].i);
    channel[c_ij] = delays_.ChannelDelay(key, c_ij, ed[e].i, ed[e].j);
    channel[c_ji] = delays_.ChannelDelay(key, c_ji, ed[e].j, ed[e].i);
  }
}

}  // namespace skein::core
