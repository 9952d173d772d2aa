#pragma once
/// @file
/// Realtime relay by realization (`--relay realization`): netem publishes each step's link draws
/// (skein/link_status) and the agent applies them to its neighbours' own states, holding the state
/// of step s from neighbour j until source time + delay_ji(s) sigma and dropping it if link j-i is
/// down at s, which is what netem's relay of samples does (netem/relay_schedule.h) without one
/// DDS sample per link. Fixed storage: nothing is allocated per sample.

#include <cstdint>
#include <vector>

#include "skein/core/controller.h"
#include "skein/core/topology.h"
#include "skein/dds/reports.h"

namespace skein::agent {

/// Why a link status was refused (a malformed or lying status changes nothing).
enum class StatusVerdict {
  kAccepted,
  kNotNetem,   ///< not written by netem
  kBadStep,    ///< a negative step
  kBadLink,    ///< an id outside 1..N, i == j, or one of our links listed twice
  kBadDelay,   ///< an alive link of ours with a delay outside 0..max_delay_steps
  kDuplicate,  ///< a step already held (a re-delivery, or a second opinion)
};
inline constexpr int kNumStatusVerdicts = 6;
const char* StatusVerdictName(StatusVerdict v);

/// A neighbour's state released to the agent: as netem would have relayed it.
struct ReleasedState {
  int j = 0;  ///< 0-based neighbour
  std::int64_t step = 0;
  int delay_steps = 0;
  std::int64_t source_time_ns = 0;
  core::AgentState state;
};

class RealizationGate {
 public:
  /// For agent `self` (0-based) of `topology` (the base graph), holding `history_steps` steps of
  /// draws and of each neighbour's states; delays up to `max_delay_steps` are believed.
  RealizationGate(const core::Topology& topology, int self, int history_steps, int max_delay_steps,
                  std::int64_t sigma_ns);

  /// netem's draws of one step, from participant `writer`. Only our own links are read; a link of
  /// ours that is missing from the list is down at that step (a runtime change removed it).
  StatusVerdict OfferStatus(std::string_view writer, const dds::LinkStatusReport& status);
  /// Neighbour j's (0-based) own state of `step`, already checked (CheckPeerState). A j that is not
  /// a neighbour is ignored.
  void OfferState(int j, std::int64_t step, std::int64_t source_time_ns,
                  const core::AgentState& state);
  /// Appends to `*out` every held state whose link was alive at its step and whose hold has ended
  /// by `now_rt_ns`, in ascending (neighbour, step); states whose link was down are dropped.
  void ReleaseDue(std::int64_t now_rt_ns, std::vector<ReleasedState>* out);

  /// States dropped because their link was down at their step.
  std::uint64_t link_down_drops() const { return link_down_drops_; }
  /// States released.
  std::uint64_t released() const { return released_; }
  /// States overwritten before their step's draws arrived (netem silent, or too slow).
  std::uint64_t unrealized_drops() const { return unrealized_drops_; }

 private:
  struct Draw {  // one step's draws of our links
    std::int64_t step = -1;
    std::vector<int> delay;  // per neighbour: channel delay j -> self, -1 when down
  };
  struct Held {
    std::int64_t step = -1;
    bool pending = false;
    std::int64_t source_time_ns = 0;
    core::AgentState state;
  };
  int Slot(int j) const;  // the neighbour's index, or -1
  const Draw* DrawOf(std::int64_t step) const;

  int self_;
  int num_agents_;
  int history_;
  int max_delay_;
  std::int64_t sigma_ns_;
  std::vector<int> neighbours_;     // ascending, 0-based
  std::vector<Draw> draws_;         // ring by step % history_
  std::vector<Held> held_;          // neighbour-major rings by step % history_
  std::vector<std::int8_t> seen_;   // scratch: which of our links a status listed
  std::vector<int> scratch_delay_;  // scratch: the status being checked
  std::uint64_t link_down_drops_ = 0, released_ = 0, unrealized_drops_ = 0;
};

}  // namespace skein::agent
