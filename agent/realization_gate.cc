#include "agent/realization_gate.h"

#include <algorithm>

#include "skein/dds/participant.h"

namespace skein::agent {

const char* StatusVerdictName(StatusVerdict v) {
  switch (v) {
    case StatusVerdict::kAccepted:
      return "accepted";
    case StatusVerdict::kNotNetem:
      return "not from netem";
    case StatusVerdict::kBadStep:
      return "bad step";
    case StatusVerdict::kBadLink:
      return "bad link";
    case StatusVerdict::kBadDelay:
      return "bad delay";
    case StatusVerdict::kDuplicate:
      return "duplicate step";
  }
  return "?";
}

RealizationGate::RealizationGate(const core::Topology& topology, int self, int history_steps,
                                 int max_delay_steps, std::int64_t sigma_ns)
    : self_(self),
      num_agents_(topology.num_agents()),
      history_(std::max(history_steps, 1) + 2),
      max_delay_(max_delay_steps),
      sigma_ns_(sigma_ns),
      neighbours_(topology.neighbours_begin(self), topology.neighbours_end(self)) {
  std::sort(neighbours_.begin(), neighbours_.end());
  const std::size_t degree = neighbours_.size();
  draws_.resize(static_cast<std::size_t>(history_));
  for (Draw& d : draws_) d.delay.assign(degree, -1);
  held_.resize(degree * static_cast<std::size_t>(history_));
  seen_.assign(degree, 0);
  scratch_delay_.assign(degree, -1);
}

int RealizationGate::Slot(int j) const {
  const auto it = std::lower_bound(neighbours_.begin(), neighbours_.end(), j);
  return it != neighbours_.end() && *it == j ? static_cast<int>(it - neighbours_.begin()) : -1;
}

const RealizationGate::Draw* RealizationGate::DrawOf(std::int64_t step) const {
  const Draw& d = draws_[static_cast<std::size_t>(step % history_)];
  return d.step == step ? &d : nullptr;
}

StatusVerdict RealizationGate::OfferStatus(std::string_view writer,
                                           const dds::LinkStatusReport& status) {
  if (writer != dds::kNetemParticipantName) return StatusVerdict::kNotNetem;
  if (status.step < 0) return StatusVerdict::kBadStep;
  if (DrawOf(status.step) != nullptr) return StatusVerdict::kDuplicate;
  // Validate the whole status before keeping any of it: a lie is refused, never half applied.
  std::fill(seen_.begin(), seen_.end(), 0);
  std::vector<int>& next = scratch_delay_;
  std::fill(next.begin(), next.end(), -1);
  for (const dds::LinkReport& l : status.links) {
    // Either order (netem lists a link as the scenario does), never a loop.
    if (l.i < 1 || l.j < 1 || l.i > num_agents_ || l.j > num_agents_ || l.i == l.j) {
      return StatusVerdict::kBadLink;
    }
    const int a = l.i - 1, b = l.j - 1;
    if (a != self_ && b != self_) continue;
    const int other = a == self_ ? b : a;
    const int k = Slot(other);
    if (k < 0) continue;  // a link added at runtime: not in our base graph, so never used
    if (seen_[static_cast<std::size_t>(k)] != 0) return StatusVerdict::kBadLink;
    seen_[static_cast<std::size_t>(k)] = 1;
    if (!l.alive) continue;
    const int d = a == self_ ? l.delay_ji : l.delay_ij;  // the channel other -> self
    if (d < 0 || d > max_delay_) return StatusVerdict::kBadDelay;
    next[static_cast<std::size_t>(k)] = d;
  }
  Draw& slot = draws_[static_cast<std::size_t>(status.step % history_)];
  if (slot.step > status.step) return StatusVerdict::kBadStep;  // older than what we keep
  slot.step = status.step;
  slot.delay.swap(next);  // same sizes: nothing is allocated
  return StatusVerdict::kAccepted;
}

void RealizationGate::OfferState(int j, std::int64_t step, std::int64_t source_time_ns,
                                 const core::AgentState& state) {
  const int k = Slot(j);
  if (k < 0 || step < 0) return;
  Held& h = held_[static_cast<std::size_t>(k) * static_cast<std::size_t>(history_) +
                  static_cast<std::size_t>(step % history_)];
  if (h.step >= step) return;  // a re-publication, or older than what we keep
  if (h.pending) ++unrealized_drops_;
  h = {step, true, source_time_ns, state};
}

void RealizationGate::ReleaseDue(std::int64_t now_rt_ns, std::vector<ReleasedState>* out) {
  for (std::size_t k = 0; k < neighbours_.size(); ++k) {
    const std::size_t first = out->size();
    for (int r = 0; r < history_; ++r) {
      Held& h = held_[k * static_cast<std::size_t>(history_) + static_cast<std::size_t>(r)];
      if (!h.pending) continue;
      const Draw* d = DrawOf(h.step);
      if (d == nullptr) continue;  // its step's draws are still to come
      const int delay = d->delay[k];
      if (delay < 0) {
        h.pending = false;
        ++link_down_drops_;
        continue;
      }
      if (h.source_time_ns + delay * sigma_ns_ > now_rt_ns) continue;  // still held
      h.pending = false;
      ++released_;
      out->push_back({neighbours_[k], h.step, delay, h.source_time_ns, h.state});
    }
    std::sort(out->begin() + static_cast<std::ptrdiff_t>(first), out->end(),
              [](const ReleasedState& a, const ReleasedState& b) { return a.step < b.step; });
  }
}

}  // namespace skein::agent
