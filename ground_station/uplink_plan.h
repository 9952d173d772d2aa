#pragma once
/// @file
/// The uplink's flight plan, checked before anything is sent: each Crazyflie takes off from its
/// initial position, goes to the room image of its agent's first state, then follows the swarm's
/// predicted flight (the simulator's run of the scenario, which the lockstep swarm equals bit for
/// bit) scaled into the room.

#include <optional>
#include <vector>

#include "skein/config/crazyflies.h"
#include "skein/core/flight_plan_check.h"
#include "skein/core/swarm_spec.h"

namespace skein::ground {

/// The high-level commander's rest-to-rest 7th-order polynomial in tau = t / T, with zero
/// velocity, acceleration and jerk at both ends (firmware planner.c, the go-to and take-off
/// pieces): s = 35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7, peak speed 35/16 D/T.
double SmoothStep7(double tau);
inline constexpr double kSmoothStep7PeakSpeedFactor = 35.0 / 16.0;

/// Times of the phases before the mission [s], the same for every UAV.
struct UplinkTimeline {
  double takeoff_s = 0;   ///< take-off from the floor to takeoff_height
  double go_to_s = 0;     ///< from above the initial position to the mission's first state
  double sample_s = 0.1;  ///< sampling of these two phases in the plan
  double mission_start_s() const { return takeoff_s + go_to_s; }
};

/// The plan of every UAV in the fleet: its FlightPath (uav_id = agent id) on a common time grid.
struct UplinkPlan {
  UplinkTimeline timeline;
  std::vector<core::FlightPath> paths;  ///< in fleet order
  /// Room image of each UAV's first mission state (where the go-to ends), in fleet order.
  std::vector<core::Vec3> mission_start_R;
};

/// Builds the plan. The go-to lasts long enough that its peak speed stays within half of v_max
/// (at least 1 s). @throws std::invalid_argument if a robot's agent is not in the scenario.
UplinkPlan PlanUplink(const core::SwarmSpec& spec, const config::Fleet& fleet);

/// Geofence, speed, acceleration and separation over the whole plan.
core::FlightLimits UplinkLimits(const config::UplinkSettings& uplink);

/// The plan's first violation, or nullopt.
std::optional<core::FlightViolation> CheckUplinkPlan(const UplinkPlan& plan,
                                                     const config::UplinkSettings& uplink);

}  // namespace skein::ground
