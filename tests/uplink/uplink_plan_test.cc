// The uplink's flight plan: take-off, go-to, then the swarm's predicted flight in the room; and
// its refusals naming the UAVs and the first violating time.
#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include "ground_station/setpoint_source.h"
#include "ground_station/uplink_plan.h"
#include "skein/config/crazyflies.h"
#include "skein/config/load.h"
#include "skein/core/simulator.h"
#include "tests/uplink/circle_scenario.h"

namespace skein::ground {
namespace {

const std::string kPlanScenario = testing_support::CircleScenario(0.0, 300);

config::Fleet Fleet4(double scale) {
  config::Fleet f;
  for (int i = 1; i <= 4; ++i) {
    f.robots.push_back({"cf" + std::to_string(i),
                        "sim://cf" + std::to_string(i),
                        {-0.6 + 0.4 * (i - 1), -0.9, 0.0},
                        i});
  }
  f.uplink.scale = scale;
  f.uplink.offset_m = {0, 0, 1.0};
  f.uplink.min_separation_m = 0.15;  // the transient from the corners brings UAVs to ~0.2 m
  return f;
}

TEST(UplinkPlan, SmoothStep7IsRestToRestWithItsPeakSpeedAtTheMiddle) {
  EXPECT_DOUBLE_EQ(SmoothStep7(0.0), 0.0);
  EXPECT_DOUBLE_EQ(SmoothStep7(1.0), 1.0);
  EXPECT_DOUBLE_EQ(SmoothStep7(0.5), 0.5);  // symmetric: s(1 - tau) = 1 - s(tau)
  EXPECT_NEAR(SmoothStep7(0.3) + SmoothStep7(0.7), 1.0, 1e-15);
  const double h = 1e-6;
  // ds/dtau = 140 tau^3 (1 - tau)^3, whose maximum at 1/2 is 140/64 = 35/16.
  EXPECT_NEAR((SmoothStep7(0.5 + h) - SmoothStep7(0.5 - h)) / (2 * h), 35.0 / 16.0, 1e-8);
  EXPECT_NEAR((SmoothStep7(h) - SmoothStep7(0.0)) / h, 0.0, 1e-12);
}

// Each UAV placed on the floor below where its agent starts (as an operator would place them).
void PlaceBelowStarts(const core::SwarmSpec& spec, config::Fleet* fleet) {
  const auto x0 = core::MakeInitialStates(spec);
  for (auto& r : fleet->robots) {
    const core::Vec3 p = ToRoom(fleet->uplink, x0[r.agent_id - 1].pos);
    r.initial_position_m = {p[0], p[1], 0.0};
  }
}

TEST(UplinkPlan, FollowsTakeOffGoToAndThePredictedSwarmInTheRoom) {
  const core::SwarmSpec spec = config::ParseSwarmSpec(kPlanScenario, "s.yaml");
  config::Fleet fleet = Fleet4(0.3);
  PlaceBelowStarts(spec, &fleet);
  const UplinkPlan plan = PlanUplink(spec, fleet);
  ASSERT_EQ(plan.paths.size(), 4u);
  const auto x0 = core::MakeInitialStates(spec);
  const double t0 = plan.timeline.mission_start_s();
  EXPECT_DOUBLE_EQ(plan.timeline.takeoff_s, fleet.uplink.takeoff_duration_s);
  for (int r = 0; r < 4; ++r) {
    const auto& s = plan.paths[r].samples;
    EXPECT_EQ(plan.paths[r].uav_id, r + 1);
    // On the floor at its initial position at t = 0.
    EXPECT_DOUBLE_EQ(s.front().pos_m[0], fleet.robots[r].initial_position_m[0]);
    EXPECT_DOUBLE_EQ(s.front().pos_m[2], 0.0);
    // The mission starts at the room image of the agent's first state: 0.3 x0 + (0, 0, 1).
    const core::Vec3 start = plan.mission_start_R[r];
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(start[k], (k == 2 ? 1.0 : 0.0) + 0.3 * x0[r].pos[k]);
    }
    const auto first =
        std::find_if(s.begin(), s.end(), [&](const auto& p) { return p.time_s >= t0 - 1e-9; });
    ASSERT_NE(first, s.end());
    EXPECT_NEAR(first->time_s, t0, 1e-12);
    EXPECT_EQ(first->pos_m, start);
    // One sample per step from there: steps + 1 states.
    EXPECT_EQ(s.end() - first, spec.steps + 1);
    EXPECT_NEAR(s.back().time_s - t0, spec.sigma_s * static_cast<double>(spec.steps), 1e-9);
  }
  // The go-to's peak speed 35/16 D/T stays within half of v_max.
  double longest = 0;
  for (int r = 0; r < 4; ++r) {
    core::Vec3 hover = fleet.robots[r].initial_position_m;
    hover[2] += fleet.uplink.takeoff_height_m;
    const auto& p = plan.mission_start_R[r];
    longest = std::max(longest, std::hypot(p[0] - hover[0], p[1] - hover[1], p[2] - hover[2]));
  }
  EXPECT_LE(35.0 / 16.0 * longest / plan.timeline.go_to_s, 0.5 * fleet.uplink.v_max_mps + 1e-12);
  const auto violation = CheckUplinkPlan(plan, fleet.uplink);
  EXPECT_FALSE(violation.has_value()) << violation->message;
}

TEST(UplinkPlan, RefusesAPlanThatLeavesTheRoomOrBringsUavsTooClose) {
  const core::SwarmSpec spec = config::ParseSwarmSpec(kPlanScenario, "s.yaml");
  // At the paper's 1/20 the 1 m circle is 5 cm across: UAVs would touch.
  config::Fleet fleet = Fleet4(0.05);
  PlaceBelowStarts(spec, &fleet);
  auto v = CheckUplinkPlan(PlanUplink(spec, fleet), fleet.uplink);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, core::FlightViolation::Kind::kSeparation);
  EXPECT_NE(v->message.find("UAVs"), std::string::npos) << v->message;

  // At scale 1 the initial states (x = +-2 m) leave the 2 m room.
  fleet = Fleet4(1.0);
  PlaceBelowStarts(spec, &fleet);
  fleet.uplink.min_separation_m = 0;
  v = CheckUplinkPlan(PlanUplink(spec, fleet), fleet.uplink);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, core::FlightViolation::Kind::kGeofence);
  EXPECT_NE(v->message.find("geofence"), std::string::npos) << v->message;

  // Crossing go-to paths from a row of UAVs come too close (a 0.25 m minimum).
  fleet = Fleet4(0.3);
  fleet.uplink.min_separation_m = 0.25;
  v = CheckUplinkPlan(PlanUplink(spec, fleet), fleet.uplink);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, core::FlightViolation::Kind::kSeparation);
  EXPECT_GT(v->time_s, fleet.uplink.takeoff_duration_s);  // during the go-to
  EXPECT_LT(v->time_s, PlanUplink(spec, fleet).timeline.mission_start_s());

  // Two UAVs placed on the same spot are refused at t = 0.
  PlaceBelowStarts(spec, &fleet);
  fleet.robots[1].initial_position_m = fleet.robots[0].initial_position_m;
  v = CheckUplinkPlan(PlanUplink(spec, fleet), fleet.uplink);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, core::FlightViolation::Kind::kSeparation);
  EXPECT_EQ(v->uav_id, 1);
  EXPECT_EQ(v->other_uav_id, 2);
  EXPECT_DOUBLE_EQ(v->time_s, 0.0);

  fleet.robots[1].agent_id = 7;
  EXPECT_THROW(PlanUplink(spec, fleet), std::invalid_argument);
}

}  // namespace
}  // namespace skein::ground
