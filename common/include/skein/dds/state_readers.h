#pragma once
/// @file
/// The states of several agents, each read from that agent's own topic (StateTopic), behind the
/// interface of one Reader: take from all, wait for any.

#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "skein/core/topology.h"
#include "skein/dds/endpoint.h"
#include "skeinPubSubTypes.h"

namespace skein::dds {

/// One reader per agent id, all waking one DataNotifier. Not thread-safe: one owning thread takes
/// and waits.
class StateReaders {
 public:
  using StateReader = Reader<msg::AgentStatePubSubType, msg::AgentState>;

  /// Readers of the states of `agent_ids` (1-based), all with `qos`.
  StateReaders(Participant& p, const std::vector<int>& agent_ids,
               const eprosima::fastdds::dds::DataReaderQos& qos);

  /// Takes every sample available from every reader, in id order, calling
  /// fn(const Received<msg::AgentState>&) on each. @returns the number taken.
  template <class F>
  std::size_t TakeEach(F&& fn) {
    std::size_t n = 0;
    for (const auto& r : readers_) n += r->TakeEach(fn);
    return n;
  }
  std::vector<Received<msg::AgentState>> Take() {
    std::vector<Received<msg::AgentState>> out;
    TakeEach([&](const Received<msg::AgentState>& r) { out.push_back(r); });
    return out;
  }
  /// Waits until a sample arrived on any reader since the last wait, or `timeout` passes.
  bool Wait(std::chrono::nanoseconds timeout);
  /// Writers matched, over all readers.
  int matched() const;
  std::uint64_t deadline_misses() const;
  std::size_t size() const { return readers_.size(); }

 private:
  Participant& participant_;
  DataNotifier notifier_;  // before readers_: their callbacks use it until they are deleted
  std::vector<std::unique_ptr<StateReader>> readers_;
};

/// 1..num_agents: every agent (netem, the recorder).
std::vector<int> AllAgentIds(int num_agents);
/// The 1-based ids of agent `agent_id`'s neighbours in `topology`, ascending.
std::vector<int> NeighbourIds(const core::Topology& topology, int agent_id);

}  // namespace skein::dds
