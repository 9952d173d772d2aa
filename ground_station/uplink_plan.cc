#include "ground_station/uplink_plan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ground_station/setpoint_source.h"
#include "skein/core/simulator.h"
#include "skein/core/vec3.h"

namespace skein::ground {

double SmoothStep7(double tau) {
  const double t = std::clamp(tau, 0.0, 1.0);
  const double t4 = t * t * t * t;
  return t4 * (35.0 + t * (-84.0 + t * (70.0 - 20.0 * t)));
}

namespace {

core::Vec3 Lerp(const core::Vec3& a, const core::Vec3& b, double s) {
  return {a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])};
}

}  // namespace

UplinkPlan PlanUplink(const core::SwarmSpec& spec, const config::Fleet& fleet) {
  for (const auto& robot : fleet.robots) {
    if (robot.agent_id < 1 || robot.agent_id > spec.num_agents) {
      throw std::invalid_argument("robot '" + robot.name + "' flies agent " +
                                  std::to_string(robot.agent_id) + ", but the scenario has " +
                                  std::to_string(spec.num_agents) + " agents");
    }
  }
  const config::UplinkSettings& u = fleet.uplink;
  // The swarm's predicted states at every step, room frame.
  std::vector<std::vector<core::Vec3>> mission(fleet.robots.size());
  core::Simulator sim(spec);
  const auto record = [&] {
    for (std::size_t r = 0; r < fleet.robots.size(); ++r) {
      mission[r].push_back(ToRoom(u, sim.states()[fleet.robots[r].agent_id - 1].pos));
    }
  };
  record();
  for (std::int64_t k = 0; k < spec.steps; ++k) {
    sim.Step();
    record();
  }

  UplinkPlan plan;
  plan.timeline.takeoff_s = u.takeoff_duration_s;
  double longest_m = 0;
  for (std::size_t r = 0; r < fleet.robots.size(); ++r) {
    core::Vec3 hover = fleet.robots[r].initial_position_m;
    hover[2] += u.takeoff_height_m;
    longest_m = std::max(longest_m, core::Distance(hover, mission[r][0]));
    plan.mission_start_R.push_back(mission[r][0]);
  }
  plan.timeline.go_to_s =
      std::max(1.0, std::ceil(kSmoothStep7PeakSpeedFactor * longest_m / (0.5 * u.v_max_mps)));
  const UplinkTimeline& tl = plan.timeline;
  for (std::size_t r = 0; r < fleet.robots.size(); ++r) {
    core::FlightPath path;
    path.uav_id = fleet.robots[r].agent_id;
    const core::Vec3 floor = fleet.robots[r].initial_position_m;
    core::Vec3 hover = floor;
    hover[2] += u.takeoff_height_m;
    double t = 0;
    for (; t < tl.mission_start_s() - 1e-9; t += tl.sample_s) {
      const core::Vec3 p = t < tl.takeoff_s ? Lerp(floor, hover, SmoothStep7(t / tl.takeoff_s))
                                            : Lerp(hover, mission[r][0],
                                                   SmoothStep7((t - tl.takeoff_s) / tl.go_to_s));
      path.samples.push_back({t, p});
    }
    for (std::size_t k = 0; k < mission[r].size(); ++k) {
      path.samples.push_back(
          {tl.mission_start_s() + static_cast<double>(k) * spec.sigma_s, mission[r][k]});
    }
    plan.paths.push_back(std::move(path));
  }
  return plan;
}

core::FlightLimits UplinkLimits(const config::UplinkSettings& u) {
  core::FlightLimits limits;
  limits.geofence = core::RoomBox{u.geofence.min_m, u.geofence.max_m};
  limits.v_max_mps = u.v_max_mps;
  limits.a_max_mps2 = u.a_max_mps2;
  limits.min_separation_m = u.min_separation_m;
  return limits;
}

std::optional<core::FlightViolation> CheckUplinkPlan(const UplinkPlan& plan,
                                                     const config::UplinkSettings& uplink) {
  return core::FindFirstViolation(plan.paths, UplinkLimits(uplink));
}

}  // namespace skein::ground
