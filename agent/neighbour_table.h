#pragma once
/// @file
/// The realtime agent's view of its neighbours: the freshest accepted sample of each, and at every
/// tick the ones young enough to use (a sample whose delay exceeds t_m is dropped and the link
/// counts as down until a fresh one arrives). Fixed storage: nothing is allocated per tick.

#include <cstdint>
#include <span>
#include <vector>

#include "skein/core/agent_controller.h"
#include "skein/core/topology.h"

namespace skein::agent {

/// The ageing rule of the realtime protocol. Step k is due at start + k sigma, and the state of
/// step s is published at tick s - 1, one period before it is due; so a neighbour's state used
/// with delay tau is (tau + 1) sigma old at the nominal instant of the step that uses it, and its
/// delay is its age less sigma. A sample is too old when that delay exceeds t_m or when it is more
/// than tau_m steps behind. Times in integer nanoseconds, so that a delay of exactly t_m is not
/// lost to rounding.
struct AgeingRule {
  std::int64_t sigma_ns = 200'000'000;
  std::int64_t t_m_ns = 400'000'000;
  int tau_m = 2;
};

/// The delay [ns] of a sample produced at `source_time_ns`, used at the step due at `due_rt_ns`.
std::int64_t SampleDelayNs(const AgeingRule& rule, std::int64_t due_rt_ns,
                           std::int64_t source_time_ns);
/// True if a sample of step `sample_step` must not be used at step k (see AgeingRule).
bool IsAgedOut(const AgeingRule& rule, std::int64_t k, std::int64_t due_rt_ns,
               std::int64_t sample_step, std::int64_t source_time_ns);

class NeighbourTable {
 public:
  /// Slots for the neighbours of agent `self` (0-based) in `topology`.
  NeighbourTable(const core::Topology& topology, int self, AgeingRule rule);

  /// Keeps agent `j`'s (0-based) sample of `step` if it is newer than the one held. A j that is
  /// not a neighbour is ignored (the caller's acceptance check refuses those).
  void Offer(int j, std::int64_t step, std::int64_t source_time_ns, const core::AgentState& state);

  /// The samples to use at step k (due at `due_rt_ns`), ascending by neighbour, in a span over
  /// the table's own storage (valid until the next call). Samples too old are dropped (counted in
  /// `*dropped`); a sample of a later step than k is held for a later tick.
  std::span<const core::NeighbourSample> Collect(std::int64_t k, std::int64_t due_rt_ns,
                                                 std::uint64_t* dropped);
  /// Neighbours with a sample held (not yet aged out by Collect).
  int held() const;
  /// Forgets every sample held.
  void Clear();
  int degree() const { return degree_; }

 private:
  struct Slot {
    bool held = false;
    std::int64_t step = -1;
    std::int64_t source_time_ns = 0;
    core::AgentState state;
  };
  const int* neighbours_;
  int degree_;
  AgeingRule rule_;
  std::vector<Slot> slots_;  // per neighbour, in ascending neighbour order
  std::vector<core::NeighbourSample> used_;
};

}  // namespace skein::agent
