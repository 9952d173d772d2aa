#include "agent/neighbour_table.h"

#include <algorithm>

namespace skein::agent {

std::int64_t SampleDelayNs(const AgeingRule& rule, std::int64_t due_rt_ns,
                           std::int64_t source_time_ns) {
  return due_rt_ns - source_time_ns - rule.sigma_ns;
}

bool IsAgedOut(const AgeingRule& rule, std::int64_t k, std::int64_t due_rt_ns,
               std::int64_t sample_step, std::int64_t source_time_ns) {
  return SampleDelayNs(rule, due_rt_ns, source_time_ns) > rule.t_m_ns ||
         k - sample_step > rule.tau_m;
}

NeighbourTable::NeighbourTable(const core::Topology& topology, int self, AgeingRule rule)
    : neighbours_(topology.neighbours_begin(self)),
      degree_(topology.degree(self)),
      rule_(rule),
      slots_(static_cast<std::size_t>(degree_)) {
  used_.reserve(slots_.size());
}

void NeighbourTable::Offer(int j, std::int64_t step, std::int64_t source_time_ns,
                           const core::AgentState& state) {
  const int* end = neighbours_ + degree_;
  const int* it = std::lower_bound(neighbours_, end, j);
  if (it == end || *it != j) return;
  Slot& s = slots_[static_cast<std::size_t>(it - neighbours_)];
  if (s.held && step <= s.step) return;
  s = {true, step, source_time_ns, state};
}

std::span<const core::NeighbourSample> NeighbourTable::Collect(std::int64_t k,
                                                               std::int64_t due_rt_ns,
                                                               std::uint64_t* dropped) {
  used_.clear();
  for (int n = 0; n < degree_; ++n) {
    Slot& s = slots_[static_cast<std::size_t>(n)];
    if (!s.held) continue;
    if (IsAgedOut(rule_, k, due_rt_ns, s.step, s.source_time_ns)) {
      s.held = false;
      ++*dropped;
      continue;
    }
    if (s.step <= k) used_.push_back({neighbours_[n], s.step, s.state});
  }
  return used_;
}

int NeighbourTable::held() const {
  return static_cast<int>(
      std::count_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.held; }));
}

void NeighbourTable::Clear() {
  for (Slot& s : slots_) s.held = false;
}

}  // namespace skein::agent
