#pragma once
/// @file
/// netem's realtime relay: when each agent's state is due at each neighbour (its source time plus
/// the link's delay), the queue that releases samples when due, and the source times it needs.
/// Fixed storage once warm: nothing is allocated per sample.

#include <cstdint>
#include <vector>

#include "skein/core/link_relay.h"
#include "skein/core/network_process.h"
#include "skein/core/topology.h"

namespace skein::netem {

/// One relay to make: `delivery` for use at `for_step`, held `delay_s`, due at `due_rt_ns`.
struct ScheduledSample {
  std::int64_t due_rt_ns = 0;
  core::Delivery delivery;
  std::int64_t for_step = 0;
  double delay_s = 0.0;
  std::int64_t source_time_ns = 0;
};

/// Min-heap of ScheduledSample by due time.
class RelayQueue {
 public:
  explicit RelayQueue(std::size_t reserve = 0) { heap_.reserve(reserve); }
  void Push(const ScheduledSample& s);
  /// Pops the earliest sample if it is due at `now_rt_ns`.
  bool PopDue(std::int64_t now_rt_ns, ScheduledSample* out);
  /// The earliest due time; only when !empty().
  std::int64_t next_due_ns() const { return heap_.front().due_rt_ns; }
  bool empty() const { return heap_.empty(); }
  std::size_t size() const { return heap_.size(); }

 private:
  std::vector<ScheduledSample> heap_;
};

struct ScheduleParams {
  double sigma_s = 0.2;
  double drop_above_s = 0.4;      ///< delays beyond this are dropped (t_m)
  bool continuous_delay = false;  ///< delay uniform in [0, tau_m sigma] s instead of whole steps
  std::uint64_t seed = 1;         ///< for the continuous delays (same counter-based draws)
  int tau_m = 2;
};

/// True if a sample held `delay_s` must be dropped rather than relayed: its delay exceeds the drop
/// bound (t_m) by more than 1 ns (a delay of tau_m sigma is t_m up to rounding).
bool BeyondDropBound(double delay_s, double drop_above_s);

/// Schedules agent j's state of step s (`state`, produced at `source_time_ns`) to every neighbour
/// over a link alive in `r` (the draws of step s): due at source time + delay, where the delay is
/// the channel's delay in steps times sigma, or with continuous_delay
/// ToUnit(Draw(step key of s, kChannelDelay, channel j -> i)) tau_m sigma. A delay beyond
/// drop_above_s (BeyondDropBound) is not scheduled. @returns how many were dropped.
int ScheduleDeliveries(const core::Topology& topology, const core::NetworkRealization& r, int j,
                       std::int64_t s, const core::AgentState& state, std::int64_t source_time_ns,
                       const ScheduleParams& params, RelayQueue* queue);

/// The source time of each agent's recent states (the last `history_steps`), by step.
class SourceTimes {
 public:
  SourceTimes(int num_agents, int history_steps);
  void Put(int j, std::int64_t step, std::int64_t source_time_ns);
  /// 0 if not held.
  std::int64_t Get(int j, std::int64_t step) const;

 private:
  struct Entry {
    std::int64_t step = -1;
    std::int64_t time_ns = 0;
  };
  int history_;
  std::vector<Entry> entries_;  // agent-major rings
};

}  // namespace skein::netem
