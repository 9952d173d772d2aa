#include "skein/dds/discovery_stall.h"

#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "skein/cli/log.h"

namespace skein::dds {

void ThrowIfDiscoveryStalled(const Participant& participant, std::chrono::seconds min_age,
                             std::string_view only_peer) {
  std::vector<std::string> stalled = participant.StalledPeers(min_age);
  if (!only_peer.empty())
    std::erase_if(stalled, [&](const std::string& n) { return n != only_peer; });
  if (stalled.empty()) return;
  throw DiscoveryStalled(fmt::format(
      "discovery stalled: {} authenticated {} s ago or more, but none of {} endpoints has been "
      "discovered",
      fmt::join(stalled, ", "), min_age.count(), stalled.size() == 1 ? "its" : "their"));
}

int RunRecreatingOnStall(const std::function<int(bool recover)>& run) {
  for (int restarts = 0;; ++restarts) {
    const bool recover = restarts < kMaxDiscoveryRestarts;
    try {
      return run(recover);
    } catch (const DiscoveryStalled& e) {
      if (!recover) throw;
      spdlog::warn("{}; creating the DDS participant again ({} of {})", e.what(), restarts + 1,
                   kMaxDiscoveryRestarts);
    }
  }
}

}  // namespace skein::dds
