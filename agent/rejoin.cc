#include "agent/rejoin.h"

#include <algorithm>

namespace skein::agent {

std::int64_t RejoinStep(std::int64_t start_time_ns, std::int64_t sigma_ns, std::int64_t ready_rt_ns,
                        std::int64_t num_steps) {
  if (ready_rt_ns < start_time_ns) return 0;
  return std::min(num_steps, (ready_rt_ns - start_time_ns) / sigma_ns + 1);
}

std::int64_t RejoinListenNs(std::int64_t sigma_ns, std::int64_t t_m_ns) {
  return t_m_ns + 2 * sigma_ns;
}

core::AgentState EstimateRejoinState(const core::ReferenceModel& reference, int self,
                                     std::int64_t k,
                                     std::span<const core::NeighbourSample> neighbours,
                                     const core::AgentState& fallback) {
  if (neighbours.empty()) return fallback;
  core::Vec3 pos_err{}, vel_err{};
  for (const core::NeighbourSample& n : neighbours) {
    const core::Reference r = reference.At(n.j, n.sample_step);
    for (int a = 0; a < 3; ++a) {
      pos_err[a] += n.state.pos[a] - r.pos[a];
      vel_err[a] += n.state.vel[a] - r.vel[a];
    }
  }
  const double count = static_cast<double>(neighbours.size());
  const core::Reference mine = reference.At(self, k);
  core::AgentState out;
  for (int a = 0; a < 3; ++a) {
    out.pos[a] = mine.pos[a] + pos_err[a] / count;
    out.vel[a] = mine.vel[a] + vel_err[a] / count;
  }
  return out;
}

}  // namespace skein::agent
