#pragma once
/// @file
/// Where the streamed setpoints come from: the newest accepted state of each agent, turned into a
/// room-frame position at any instant (pure; thread-safe between the receiving and the uplink
/// thread).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

#include "skein/config/crazyflies.h"
#include "skein/core/controller.h"

namespace skein::ground {

/// p_R = offset + scale * p_W (skein/config/crazyflies.h).
core::Vec3 ToRoom(const config::UplinkSettings& uplink, const core::Vec3& p_W);
/// A velocity or acceleration: scale * v_W.
core::Vec3 ScaleToRoom(const config::UplinkSettings& uplink, const core::Vec3& v_W);

/// A setpoint for one UAV at one instant.
struct RoomSetpoint {
  core::Vec3 p_R{};       ///< room frame [m]
  core::Vec3 v_R{};       ///< its rate of change [m/s] (feed-forward for the position loop)
  core::Vec3 a_R{};       ///< [m/s^2]: u(k-1) between states, 0 past the newest
  double data_age_s = 0;  ///< now - nominal time of the newest state used (negative: ahead)
  std::int64_t source_time_ns = 0;  ///< when the agent produced that state (CLOCK_REALTIME)
  std::int64_t step = 0;            ///< its step
};

/// Between two consecutive states xi(k-1), xi(k) the swarm's position is interpolated linearly,
/// which is exact for the model of Eq. 1 (x(k) = x(k-1) + sigma v(k-1)); past the newest state
/// it continues at that state's velocity. Step k's nominal instant is start + k sigma
/// (CLOCK_REALTIME, the mission's start_time_ns).
class SetpointSource {
 public:
  SetpointSource(int num_agents, double sigma_s, std::int64_t start_time_ns,
                 const config::UplinkSettings& uplink);

  /// An accepted state of agent `agent_id` (1-based). Older or repeated steps are ignored.
  void Update(int agent_id, std::int64_t step, const core::AgentState& xi,
              std::int64_t source_time_ns);

  /// The setpoint of agent `agent_id` at `now_ns`; nullopt before its first state.
  std::optional<RoomSetpoint> At(int agent_id, std::int64_t now_ns) const;

  void set_start_time_ns(std::int64_t start_time_ns);
  std::int64_t start_time_ns() const;

  /// Blocks until an Update() newer than `seen` or `deadline`; returns the update count, so that
  /// the uplink can send a setpoint as soon as a state arrives instead of at its next tick.
  std::uint64_t WaitForUpdate(std::uint64_t seen,
                              std::chrono::steady_clock::time_point deadline) const;

 private:
  struct Latest {
    bool has_previous = false;
    std::int64_t step = -1;
    core::AgentState xi{};
    core::AgentState previous{};
    std::int64_t source_time_ns = 0;
  };
  mutable std::mutex mutex_;
  mutable std::condition_variable updated_;
  std::uint64_t updates_ = 0;
  double sigma_s_;
  std::int64_t start_time_ns_;
  config::UplinkSettings uplink_;
  std::vector<Latest> latest_;
};

}  // namespace skein::ground
