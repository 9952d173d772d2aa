#include "skein/dds/state_readers.h"

#include "skein/dds/topics.h"

namespace skein::dds {

StateReaders::StateReaders(Participant& p, const std::vector<int>& agent_ids,
                           const eprosima::fastdds::dds::DataReaderQos& qos)
    : participant_(p) {
  readers_.reserve(agent_ids.size());
  for (const int id : agent_ids) {
    readers_.push_back(
        std::make_unique<StateReader>(p, StateTopic(id), qos, ContentFilter{}, &notifier_));
  }
}

bool StateReaders::Wait(std::chrono::nanoseconds timeout) {
  participant_.RethrowCallbackError();
  return notifier_.Wait(timeout);
}

int StateReaders::matched() const {
  int n = 0;
  for (const auto& r : readers_) n += r->matched();
  return n;
}

std::uint64_t StateReaders::deadline_misses() const {
  std::uint64_t n = 0;
  for (const auto& r : readers_) n += r->deadline_misses();
  return n;
}

std::vector<int> AllAgentIds(int num_agents) {
  std::vector<int> ids;
  ids.reserve(static_cast<std::size_t>(std::max(num_agents, 0)));
  for (int i = 1; i <= num_agents; ++i) ids.push_back(i);
  return ids;
}

std::vector<int> NeighbourIds(const core::Topology& topology, int agent_id) {
  std::vector<int> ids;
  for (const int* j = topology.neighbours_begin(agent_id - 1);
       j != topology.neighbours_end(agent_id - 1); ++j) {
    ids.push_back(*j + 1);
  }
  return ids;
}

}  // namespace skein::dds
