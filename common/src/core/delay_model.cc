#include "skein/core/delay_model.h"

#include <stdexcept>
#include <string>

namespace skein::core {
namespace {

void CheckLaw(const DelaySpec& law, int tau_m, const std::string& what) {
  if (law.kind == DelaySpec::Kind::kFixed && (law.steps < 0 || law.steps > tau_m)) {
    throw std::invalid_argument("DelayModel: " + what + ": fixed delay " +
                                std::to_string(law.steps) +
                                " outside [0, tau_m = " + std::to_string(tau_m) + "]");
  }
}

}  // namespace

DelayModel::DelayModel(const DelayModelSpec& spec, const Topology& topology, int tau_m)
    : tau_m_(tau_m) {
  if (tau_m < 0) throw std::invalid_argument("DelayModel: tau_m must be >= 0");
  const int n = topology.num_agents();
  internal_.assign(n, spec.internal_default);
  CheckLaw(spec.internal_default, tau_m, "internal default");
  for (int i = 0; i < n && i < static_cast<int>(spec.internal_per_agent.size()); ++i) {
    if (spec.internal_per_agent[i]) internal_[i] = *spec.internal_per_agent[i];
    CheckLaw(internal_[i], tau_m, "internal delay of agent " + std::to_string(i + 1));
  }
  for (int i = 0; i < n; ++i) internal_hash_.push_back(EntityHash(DrawStream::kInternalDelay, i));
  channel_hash_.resize(2 * static_cast<std::size_t>(topology.num_edges()));
  for (int e = 0; e < topology.num_edges(); ++e) {
    const Edge& ed = topology.edges()[e];
    channel_hash_[Topology::ChannelId(e, ed.i, ed.j)] =
        EntityHash(DrawStream::kChannelDelay, ChannelEntity(ed.i, ed.j));
    channel_hash_[Topology::ChannelId(e, ed.j, ed.i)] =
        EntityHash(DrawStream::kChannelDelay, ChannelEntity(ed.j, ed.i));
  }
  channel_.assign(2 * static_cast<std::size_t>(topology.num_edges()), spec.channel_default);
  CheckLaw(spec.channel_default, tau_m, "channel default");
  for (const ChannelDelayOverride& o : spec.channel_per_link) {
    int found = -1;
    for (int e = 0; e < topology.num_edges(); ++e) {
      const Edge& ed = topology.edges()[e];
      if ((ed.i == o.from && ed.j == o.to) || (ed.i == o.to && ed.j == o.from)) found = e;
    }
    const std::string name = std::to_string(o.from + 1) + "->" + std::to_string(o.to + 1);
    if (found < 0)
      throw std::invalid_argument("DelayModel: channel " + name + " is not a base link");
    CheckLaw(o.delay, tau_m, "channel " + name);
    channel_[Topology::ChannelId(found, o.from, o.to)] = o.delay;
  }
}

double DelayModel::Probability(const DelaySpec& law, int l) const {
  if (l < 0 || l > tau_m_) return 0.0;
  if (law.kind == DelaySpec::Kind::kFixed) return law.steps == l ? 1.0 : 0.0;
  // ToIndex maps the top 32 bits onto {0..tau_m}; the bias is below (tau_m+1) * 2^-32.
  return 1.0 / (tau_m_ + 1);
}

}  // namespace skein::core
