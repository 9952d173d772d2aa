#include "skein/core/simulator.h"

#include <algorithm>
#include <cmath>

#include "skein/core/random.h"

namespace skein::core {

std::vector<AgentState> MakeInitialStates(const SwarmSpec& spec) {
  std::vector<AgentState> out(spec.num_agents);
  const InitialStateSpec& init = spec.initial;
  if (init.kind == InitialStateSpec::Kind::kExplicit) {
    for (int i = 0; i < spec.num_agents; ++i) {
      out[i].pos = init.positions[i];
      if (!init.velocities.empty()) out[i].vel = init.velocities[i];
    }
    return out;
  }
  const StepKey key = MakeStepKey(spec.seed, 0);
  for (int i = 0; i < spec.num_agents; ++i) {
    for (int a = 0; a < 3; ++a) {
      const auto entity = (static_cast<std::uint64_t>(i) << 8);
      const double up = ToUnit(Draw(key, DrawStream::kInitialState, entity | a));
      const double uv = ToUnit(Draw(key, DrawStream::kInitialState, entity | (a + 3)));
      out[i].pos[a] = (2.0 * up - 1.0) * init.position_range_m;
      out[i].vel[a] = (2.0 * uv - 1.0) * init.velocity_range_mps;
    }
  }
  return out;
}

Simulator::Simulator(const SwarmSpec& spec)
    : spec_(spec),
      topology_(spec.num_agents, spec.edges),
      network_(spec_, topology_),
      reference_(spec_),
      tau_m_(spec.tau_m()),
      states_(MakeInitialStates(spec)),
      next_states_(states_.size()),
      ring_((static_cast<std::size_t>(spec.tau_m()) + 2) * spec.num_agents),
      ring_step_(static_cast<std::size_t>(spec.tau_m()) + 2),
      ref_ring_(static_cast<std::size_t>(spec.tau_m()) + 3),
      inputs_(spec.num_agents) {
  // The channel j -> i of every adjacency entry (i, k), in adjacency order.
  adj_channel_.reserve(2 * static_cast<std::size_t>(topology_.num_edges()));
  for (int i = 0; i < topology_.num_agents(); ++i) {
    const int* nb = topology_.neighbours_begin(i);
    const int* ne = topology_.neighbour_edges_begin(i);
    for (int k = 0; k < topology_.degree(i); ++k) {
      adj_channel_.push_back(Topology::ChannelId(ne[k], nb[k], i));
    }
  }
  const std::size_t slots = ring_step_.size();
  for (std::size_t k = 0; k < slots; ++k) {
    const std::int64_t s = -static_cast<std::int64_t>(k);  // steps 0, -1, ..., -(tau_m + 1)
    const std::size_t slot = StateHistory::SlotIndex(s, tau_m_);
    ring_step_[slot] = s;
    std::copy(states_.begin(), states_.end(), ring_.begin() + slot * spec.num_agents);
  }
  for (std::int64_t s = -tau_m_; s <= 1; ++s) reference_.FillAll(s, &RefSlot(s));
  view_.topology = &topology_;
  view_.network = &realization_;
}

std::vector<Reference>& Simulator::RefSlot(std::int64_t step) {
  const auto n = static_cast<std::int64_t>(ref_ring_.size());
  return ref_ring_[static_cast<std::size_t>((step % n + n) % n)];
}

const std::vector<Reference>& Simulator::RefsAt(std::int64_t step) const {
  return const_cast<Simulator*>(this)->RefSlot(step);
}

const StepView& Simulator::Step() {
  const std::int64_t t = step_;
  network_.Draw(t, &realization_);
  const std::vector<Reference>& r_now = RefsAt(t);
  const std::vector<Reference>& r_next = RefsAt(t + 1);
  const bool compensated = spec_.delay_compensated;
  const int n = topology_.num_agents();
  // Every history has tau_m + 2 slots, so the slot of step t is the same for all agents.
  const std::size_t slot_t = StateHistory::SlotIndex(t, tau_m_);
  // Plain pointers for the hot loop: the stores into the samples below may otherwise make the
  // compiler reload every vector's data pointer.
  const std::uint8_t* alive = realization_.link_alive.data();
  const int* internal_delay = realization_.internal_delay.data();
  const int* channel_delay = realization_.channel_delay.data();
  const Reference* ref_now = r_now.data();
  const Reference* ref_next = r_next.data();
  const AgentState* xi = states_.data();
  AgentState* xi_next = next_states_.data();
  Vec3* inputs = inputs_.data();
  const Gains gains = spec_.gains;
  const double sigma_s = spec_.sigma_s;
  const std::size_t slots = ring_step_.size();
  const std::size_t nn = static_cast<std::size_t>(n);
  const AgentState* ring = ring_.data();
  const std::int64_t* ring_step = ring_step_.data();
  const int* adj_channel = adj_channel_.data();
  // Where xi_j(t - delay) lives in the ring, or nullptr if that step is not held (the link is then
  // treated as down, as in the agents' StateHistory).
  const auto sample = [&](int delay, int j) -> const AgentState* {
    if (delay < 0 || delay > tau_m_) return nullptr;
    const std::size_t back = slot_t + slots - static_cast<std::size_t>(delay);
    const std::size_t slot = back >= slots ? back - slots : back;
    if (ring_step[slot] != t - delay) return nullptr;
    return ring + slot * nn + static_cast<std::size_t>(j);
  };
  for (int i = 0; i < n; ++i) {
    const int tau_ii = internal_delay[i];
    const AgentState* self = sample(tau_ii, i);
    const Vec3 s_i = CalcErrorTerm(gains, self != nullptr ? *self : AgentState{},
                                   compensated ? RefsAt(t - tau_ii)[i] : ref_now[i]);
    const Vec3 ff = reference_.Feedforward(ref_now[i], ref_next[i]);
    Vec3 u = StartControlInput(s_i, ff);
    const int* nb = topology_.neighbours_begin(i);
    const int* ne = topology_.neighbour_edges_begin(i);
    const int* ch = adj_channel + topology_.adjacency_offset(i);
    const int degree = topology_.degree(i);
    for (int k = 0; k < degree; ++k) {
      const int j = nb[k];
      const int tau_ji = channel_delay[ch[k]];
      const AgentState* x = sample(tau_ji, j);
      const bool w_ij = x != nullptr && alive[ne[k]] != 0;
      const Reference& r_j = compensated ? RefsAt(t - tau_ji)[j] : ref_now[j];
      // A missing sample still goes through the arithmetic (on a zero state) and is then
      // discarded by the select in AddConsensusTerm, so the loop has no data-dependent branch.
      AddConsensusTerm(s_i, CalcErrorTerm(gains, x != nullptr ? *x : AgentState{}, r_j), w_ij, &u);
    }
    inputs[i] = u;
    xi_next[i] = StepModel(xi[i], u, sigma_s);
  }
  std::swap(states_, next_states_);  // states_ = xi(t+1); next_states_ keeps xi(t) for the view
  view_.step = t;
  view_.states = next_states_;
  view_.refs = r_now;
  view_.inputs = inputs_;
  {
    const std::size_t slot = StateHistory::SlotIndex(t + 1, tau_m_);
    ring_step_[slot] = t + 1;
    std::copy(states_.begin(), states_.end(), ring_.begin() + slot * nn);
  }
  step_ = t + 1;
  // r(t + 2) replaces r(t - tau_m - 1); r(t) stays valid for the returned view.
  reference_.FillAll(t + 2, &RefSlot(t + 2));
  return view_;
}

SimulationSummary RunSimulation(const SwarmSpec& spec,
                                const std::function<void(const StepView&)>& observer) {
  Simulator sim(spec);
  SummaryBuilder summary(spec.num_agents, spec.steps, spec.divergence_threshold_m);
  const int links_total = sim.topology().num_edges();
  for (std::int64_t t = 0; t < spec.steps; ++t) {
    const StepView& v = sim.Step();
    const int alive = static_cast<int>(
        std::count(v.network->link_alive.begin(), v.network->link_alive.end(), std::uint8_t{1}));
    summary.Add(v.step, v.states, v.refs, alive, links_total);
    if (observer) observer(v);
    const bool finite = std::all_of(v.states.begin(), v.states.end(), [](const AgentState& s) {
      return std::isfinite(s.pos[0]) && std::isfinite(s.pos[1]) && std::isfinite(s.pos[2]);
    });
    if (!finite) break;
  }
  return summary.Finish();
}

}  // namespace skein::core
