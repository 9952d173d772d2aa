#include "ground_station/setpoint_source.h"

#include <stdexcept>
#include <string>

namespace skein::ground {

core::Vec3 ToRoom(const config::UplinkSettings& uplink, const core::Vec3& p_W) {
  core::Vec3 p_R{};
  for (int k = 0; k < 3; ++k) p_R[k] = uplink.offset_m[k] + uplink.scale * p_W[k];
  return p_R;
}

core::Vec3 ScaleToRoom(const config::UplinkSettings& uplink, const core::Vec3& v_W) {
  return {uplink.scale * v_W[0], uplink.scale * v_W[1], uplink.scale * v_W[2]};
}

SetpointSource::SetpointSource(int num_agents, double sigma_s, std::int64_t start_time_ns,
                               const config::UplinkSettings& uplink)
    : sigma_s_(sigma_s), start_time_ns_(start_time_ns), uplink_(uplink), latest_(num_agents) {
  if (num_agents <= 0 || !(sigma_s > 0)) {
    throw std::invalid_argument("SetpointSource needs agents and sigma > 0");
  }
}

void SetpointSource::set_start_time_ns(std::int64_t start_time_ns) {
  std::lock_guard lock(mutex_);
  start_time_ns_ = start_time_ns;
}

std::int64_t SetpointSource::start_time_ns() const {
  std::lock_guard lock(mutex_);
  return start_time_ns_;
}

void SetpointSource::Update(int agent_id, std::int64_t step, const core::AgentState& xi,
                            std::int64_t source_time_ns) {
  if (agent_id < 1 || agent_id > static_cast<int>(latest_.size())) {
    throw std::out_of_range("agent id " + std::to_string(agent_id) + " out of range");
  }
  std::lock_guard lock(mutex_);
  Latest& l = latest_[agent_id - 1];
  if (step <= l.step) return;
  l.has_previous = l.step >= 0 && step == l.step + 1;
  l.previous = l.xi;
  l.xi = xi;
  l.step = step;
  l.source_time_ns = source_time_ns;
  ++updates_;
  updated_.notify_all();
}

std::uint64_t SetpointSource::WaitForUpdate(std::uint64_t seen,
                                            std::chrono::steady_clock::time_point deadline) const {
  std::unique_lock lock(mutex_);
  updated_.wait_until(lock, deadline, [&] { return updates_ != seen; });
  return updates_;
}

std::optional<RoomSetpoint> SetpointSource::At(int agent_id, std::int64_t now_ns) const {
  if (agent_id < 1 || agent_id > static_cast<int>(latest_.size())) return std::nullopt;
  std::lock_guard lock(mutex_);
  const Latest& l = latest_[agent_id - 1];
  if (l.step < 0) return std::nullopt;
  const double t_s = static_cast<double>(now_ns - start_time_ns_) * 1e-9;
  const double t_k = static_cast<double>(l.step) * sigma_s_;
  core::Vec3 p_W{};
  core::Vec3 v_W{};
  core::Vec3 a_W{};
  if (t_s < t_k && l.has_previous) {
    // Between xi(k-1) and xi(k): w in [0, 1) of the way (clamped before t_{k-1}); the velocity
    // over the step is v(k-1) and its change u(k-1) = (v(k) - v(k-1)) / sigma.
    const double w = std::max(0.0, 1.0 - (t_k - t_s) / sigma_s_);
    for (int a = 0; a < 3; ++a) {
      p_W[a] = l.previous.pos[a] + w * (l.xi.pos[a] - l.previous.pos[a]);
      v_W[a] = (l.xi.pos[a] - l.previous.pos[a]) / sigma_s_;
      a_W[a] = (l.xi.vel[a] - l.previous.vel[a]) / sigma_s_;
    }
  } else if (t_s < t_k) {
    p_W = l.xi.pos;  // the first state, before its instant: hold it
  } else {
    for (int a = 0; a < 3; ++a) p_W[a] = l.xi.pos[a] + (t_s - t_k) * l.xi.vel[a];
    v_W = l.xi.vel;
  }
  return RoomSetpoint{ToRoom(uplink_, p_W),      ScaleToRoom(uplink_, v_W),
                      ScaleToRoom(uplink_, a_W), t_s - t_k,
                      l.source_time_ns,          l.step};
}

}  // namespace skein::ground
