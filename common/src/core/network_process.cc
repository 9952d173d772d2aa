#include "skein/core/network_process.h"

#include "draw_kernels.h"

namespace skein::core {

NetworkProcess::NetworkProcess(const SwarmSpec& spec, const Topology& topology)
    : NetworkProcess(spec, topology, spec.seed) {}

NetworkProcess::NetworkProcess(const SwarmSpec& spec, const Topology& topology, std::uint64_t seed)
    : topology_(topology),
      seed_(seed),
      links_(spec.link, topology, seed),
      delays_(spec.delays, topology, spec.tau_m()) {
  for (int i = 0; i < topology.num_agents(); ++i) {
    const DelaySpec& law = delays_.internal_law(i);
    if (law.kind == DelaySpec::Kind::kFixed) internal_fixed_.emplace_back(i, law.steps);
  }
  for (int c = 0; c < static_cast<int>(delays_.channel_hashes().size()); ++c) {
    const DelaySpec& law = delays_.channel_law(c);
    if (law.kind == DelaySpec::Kind::kFixed) channel_fixed_.emplace_back(c, law.steps);
  }
}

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
  // Every delay as if uniform (DelayModel::Sample's uniform branch, in bulk), then the fixed laws
  // over them: the same values as DelayModel::InternalDelay / ChannelDelay.
  const int values = delays_.tau_m() + 1;
  const int i0 = split(n, part), i1 = split(n, part + 1);
  int* internal = out->internal_delay.data();
  if (internal_fixed_.size() !=
      delays_.internal_hashes().size()) {  // skip the draws if every law is fixed
    kernels::DrawIndices(key, delays_.internal_hashes().data(), values, i0, i1, internal);
  }
  for (const auto& [i, steps] : internal_fixed_) {
    if (i >= i0 && i < i1) internal[i] = steps;
  }
  int* channel = out->channel_delay.data();
  if (channel_fixed_.size() != delays_.channel_hashes().size()) {
    kernels::DrawIndices(key, delays_.channel_hashes().data(), values, 2 * e0, 2 * e1, channel);
  }
  for (const auto& [c, steps] : channel_fixed_) {
    if (c >= 2 * e0 && c < 2 * e1) channel[c] = steps;
  }
}

}  // namespace skein::core
