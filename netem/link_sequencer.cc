#include "netem/link_sequencer.h"

namespace skein::netem {

LinkSequencer::LinkSequencer(const core::SwarmSpec& spec) { Rebuild(spec, 0); }

void LinkSequencer::Rebuild(const core::SwarmSpec& spec, std::int64_t at_step) {
  auto topology = std::make_unique<core::Topology>(spec.num_agents, spec.edges);
  auto network = std::make_unique<core::NetworkProcess>(spec, *topology);
  spec_ = spec;
  network_ = std::move(network);  // refers to *topology, which outlives it below
  topology_ = std::move(topology);
  rebuilt_at_ = at_step;
  next_chain_step_ = at_step;
}

void LinkSequencer::Prepare(core::NetworkRealization* out) const {
  out->link_alive.resize(static_cast<std::size_t>(topology_->num_edges()));
  out->internal_delay.resize(static_cast<std::size_t>(topology_->num_agents()));
  out->channel_delay.resize(2 * static_cast<std::size_t>(topology_->num_edges()));
}

void LinkSequencer::Draw(std::int64_t step, core::NetworkRealization* out) {
  if (spec_.link.kind != core::LinkModelSpec::Kind::kGilbertElliott) {
    network_->Draw(step, out);
    return;
  }
  // The chain's own step counts from the rebuild; every step in between is stepped in order.
  for (; next_chain_step_ < step; ++next_chain_step_) {
    network_->Draw(next_chain_step_ - rebuilt_at_, out);
  }
  network_->Draw(step - rebuilt_at_, out);
  next_chain_step_ = step + 1;
  out->step = step;
}

}  // namespace skein::netem
