#include "skein/dds/mission_wait.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "skein/cli/clock.h"
#include "skein/cli/log.h"
#include "skein/cli/stop.h"
#include "skein/dds/convert.h"
#include "skein/dds/discovery_stall.h"
#include "skein/dds/participant.h"

namespace skein::dds {

MissionVerdict AcceptMission(std::string_view writer, const msg::Mission& mission,
                             core::SwarmSpec* spec) {
  if (writer != kGroundParticipantName) {
    return {std::nullopt, "written by '" + std::string(writer) + "', not the ground station"};
  }
  core::SwarmSpec candidate = *spec;
  try {
    const MissionInfo info = ApplyMission(mission, &candidate);
    *spec = std::move(candidate);
    return {info, ""};
  } catch (const std::invalid_argument& e) {
    return {std::nullopt, e.what()};
  }
}

std::optional<MissionInfo> WaitForMission(MissionReader& reader, core::SwarmSpec* spec,
                                          double timeout_s, const Participant* stall_check) {
  const std::int64_t deadline = cli::NowMonotonicNs() + cli::SecondsToNs(timeout_s);
  cli::LogThrottle refusals;
  spdlog::info("waiting for the mission");
  const std::int64_t start_ns = cli::NowMonotonicNs();
  std::int64_t next_status_ns = start_ns + cli::SecondsToNs(kMissionWaitStatusPeriodS);
  std::optional<MissionInfo> accepted;
  while (!accepted && !cli::StopRequested() && cli::NowMonotonicNs() < deadline) {
    reader.Wait(std::chrono::milliseconds(100));
    if (const std::int64_t now_ns = cli::NowMonotonicNs(); now_ns >= next_status_ns) {
      next_status_ns += cli::SecondsToNs(kMissionWaitStatusPeriodS);
      const std::vector<std::string> peers = reader.participant().PeerNames();
      const bool ground =
          std::find(peers.begin(), peers.end(), kGroundParticipantName) != peers.end();
      spdlog::info(
          "still waiting for the mission after {:.0f} s: {} mission writer(s) matched, {} "
          "participants discovered, {}",
          cli::NsToSeconds(now_ns - start_ns), reader.matched(), peers.size(),
          ground ? "the ground station among them" : "not the ground station");
    }
    if (stall_check != nullptr) ThrowIfDiscoveryStalled(*stall_check);
    reader.TakeEach([&](const Received<msg::Mission>& m) {
      if (accepted) return;
      MissionVerdict v = AcceptMission(m.writer, m.data, spec);
      if (!v.info) {
        cli::LogThrottled(refusals, cli::LogLevel::warn, "ignoring a mission: {}", v.refusal);
        return;
      }
      accepted = v.info;
      spdlog::info("mission revision {}: {} steps", accepted->revision, accepted->num_steps);
    });
  }
  if (!accepted && !cli::StopRequested()) {
    spdlog::error("no mission within {} s; giving up", timeout_s);
  }
  return accepted;
}

}  // namespace skein::dds
