// Flight plan checks: each kind of violation, its first time and message, and paths just inside
// the limits that pass.

#include "skein/core/flight_plan_check.h"

#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "skein/config/load.h"
#include "skein/core/deployment_plan.h"

namespace skein::core {
namespace {

using Kind = FlightViolation::Kind;

// A path sampled every dt from t = 0 by a position function.
template <typename F>
FlightPath Sampled(int id, int n, double dt, F pos) {
  FlightPath p;
  p.uav_id = id;
  for (int k = 0; k < n; ++k) p.samples.push_back({k * dt, pos(k * dt)});
  return p;
}

FlightLimits Room2m() {
  FlightLimits l;
  l.geofence = RoomBox{{-2, -2, 0}, {2, 2, 2}};
  return l;
}

TEST(FlightPlanCheckTest, GeofenceFirstExitWithTheCoordinate) {
  // UAV 3 moves along +x at 0.55 m/s, sampled every 0.2 s, in a room ending at x = 2.25 m: at
  // 4.0 s it is at 2.20 m (inside), at 4.2 s at 2.31 m, the first sample outside.
  FlightLimits l;
  l.geofence = RoomBox{{-2, -2, 0}, {2.25, 2, 2}};
  const std::vector<FlightPath> paths = {
      Sampled(1, 40, 0.2,
              [](double) {
                return Vec3{0, 0, 1};
              }),
      Sampled(3, 40, 0.2,
              [](double t) {
                return Vec3{0.55 * t, 0, 1};
              }),
  };
  const auto v = FindFirstViolation(paths, l);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->kind, Kind::kGeofence);
  EXPECT_EQ(v->uav_id, 3);
  EXPECT_EQ(v->axis, 0);
  EXPECT_NEAR(v->time_s, 4.2, 1e-12);
  EXPECT_NEAR(v->value, 2.31, 1e-12);
  EXPECT_EQ(v->limit, 2.25);
  EXPECT_EQ(v->message, "UAV 3 leaves the geofence at t = 4.20 s (x = 2.31 m > 2.25 m)");
  // Below the floor: z = 1 - 0.3 t, sampled every 0.5 s, is first negative at 3.5 s.
  const std::vector<FlightPath> low = {Sampled(2, 10, 0.5, [](double t) {
    return Vec3{0, 0, 1 - 0.3 * t};
  })};
  const auto w = FindFirstViolation(low, Room2m());
  ASSERT_TRUE(w);
  EXPECT_EQ(w->message, "UAV 2 leaves the geofence at t = 3.50 s (z = -0.05 m < 0.00 m)");
}

TEST(FlightPlanCheckTest, PathJustInsideEveryLimitPasses) {
  // A circle of radius 1.99 m in a 2 m room, one turn in 20 s: speed 2 pi 1.99 / 20 = 0.625 m/s,
  // centripetal acceleration v^2 / r = 0.196 m/s^2; a second UAV on the opposite side, 3.98 m
  // away. Limits set 1% above each (speed and acceleration from the chords, which are below the
  // continuous values).
  const double r = 1.99, w = 2 * std::numbers::pi / 20;
  auto circle = [&](double phase) {
    return [=](double t) {
      return Vec3{r * std::cos(w * t + phase), r * std::sin(w * t + phase), 1};
    };
  };
  const std::vector<FlightPath> paths = {Sampled(1, 201, 0.1, circle(0)),
                                         Sampled(2, 201, 0.1, circle(std::numbers::pi))};
  FlightLimits l = Room2m();
  l.v_max_mps = r * w * 1.01;
  l.a_max_mps2 = r * w * w * 1.01;
  l.min_separation_m = 2 * r * 0.99;
  EXPECT_TRUE(CheckFlightPlan(paths, l).empty());
  // Tighten each limit just below: each one alone fails.
  FlightLimits v = l;
  v.v_max_mps = r * w * 0.99;
  EXPECT_EQ(FindFirstViolation(paths, v)->kind, Kind::kVelocity);
  FlightLimits a = l;
  a.a_max_mps2 = r * w * w * 0.99;
  EXPECT_EQ(FindFirstViolation(paths, a)->kind, Kind::kAcceleration);
  FlightLimits g = l;
  g.geofence->max_m[0] = 1.98;
  EXPECT_EQ(FindFirstViolation(paths, g)->kind, Kind::kGeofence);
}

TEST(FlightPlanCheckTest, VelocityFromForwardDifferences) {
  // Rest for 1 s, then 1.5 m/s along y: segment k = 5 (t = 1.0 s) is the first at 1.5 m/s.
  const std::vector<FlightPath> paths = {Sampled(4, 30, 0.2, [](double t) {
    return Vec3{0, t < 1.0 + 1e-9 ? 0.0 : 1.5 * (t - 1.0), 1};
  })};
  FlightLimits l;
  l.v_max_mps = 1.0;
  const auto v = FindFirstViolation(paths, l);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->kind, Kind::kVelocity);
  EXPECT_NEAR(v->time_s, 1.0, 1e-12);
  EXPECT_NEAR(v->value, 1.5, 1e-9);
  EXPECT_EQ(v->message, "UAV 4 flies at 1.50 m/s at t = 1.00 s (maximum 1.00 m/s)");
}

TEST(FlightPlanCheckTest, AccelerationFromSecondDifferences) {
  // x = t^2 (a = 2 m/s^2 exactly: the second difference of a parabola is exact) from t = 2 s;
  // before that at rest. At t = 2.0 the difference sees (0.04 - 0) / 0.04 = 1 m/s^2, at 2.2 s
  // the full 2 m/s^2. With a_max = 1.5 the first violation is at 2.2 s.
  const std::vector<FlightPath> paths = {Sampled(1, 30, 0.2, [](double t) {
    const double u = t < 2.0 + 1e-9 ? 0.0 : t - 2.0;
    return Vec3{u * u, 0, 1};
  })};
  FlightLimits l;
  l.a_max_mps2 = 1.5;
  const auto v = FindFirstViolation(paths, l);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->kind, Kind::kAcceleration);
  EXPECT_NEAR(v->time_s, 2.2, 1e-12);
  EXPECT_NEAR(v->value, 2.0, 1e-9);
  EXPECT_EQ(v->message, "UAV 1 accelerates at 2.00 m/s^2 at t = 2.20 s (maximum 1.50 m/s^2)");
  l.a_max_mps2 = 2.0 + 1e-6;
  EXPECT_FALSE(FindFirstViolation(paths, l));
}

TEST(FlightPlanCheckTest, SeparationAtTheClosestApproachBetweenSamples) {
  // UAVs 2 and 4 fly head-on along x at y = 0 and y = 0.12, crossing x = 0 at t = 7.8 s, which
  // falls between samples 0.5 s apart: the exact closest approach is 0.12 m at t = 7.80 s.
  // UAV 1 hovers far away.
  const std::vector<FlightPath> paths = {
      Sampled(1, 30, 0.5,
              [](double) {
                return Vec3{0, 5, 1};
              }),
      Sampled(4, 30, 0.5,
              [](double t) {
                return Vec3{-(t - 7.8), 0.12, 1};
              }),
      Sampled(2, 30, 0.5,
              [](double t) {
                return Vec3{t - 7.8, 0, 1};
              }),
  };
  FlightLimits l;
  l.min_separation_m = 0.30;
  const auto v = FindFirstViolation(paths, l);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->kind, Kind::kSeparation);
  EXPECT_EQ(v->uav_id, 2);
  EXPECT_EQ(v->other_uav_id, 4);
  EXPECT_NEAR(v->time_s, 7.8, 1e-9);
  EXPECT_NEAR(v->value, 0.12, 1e-9);
  EXPECT_EQ(v->message, "UAVs 2 and 4 are 0.12 m apart at t = 7.80 s (minimum 0.30 m)");
  // Samples alone (7.5 s and 8.0 s) are 0.6 m and 0.41 m apart: the check sees between them.
  l.min_separation_m = 0.121;
  const auto close = FindFirstViolation(paths, l);
  ASSERT_TRUE(close);
  // A breach by less than a centimetre is printed with the digits that tell the two apart.
  EXPECT_EQ(close->message, "UAVs 2 and 4 are 0.120 m apart at t = 7.80 s (minimum 0.121 m)");
  l.min_separation_m = 0.119;
  EXPECT_FALSE(FindFirstViolation(paths, l));
}

TEST(FlightPlanCheckTest, AllKindsReportedInTimeOrder) {
  const std::vector<FlightPath> paths = {
      Sampled(1, 50, 0.2,
              [](double t) {
                return Vec3{0.5 * t, 0, 1};
              }),
      Sampled(2, 50, 0.2,
              [](double t) {
                return Vec3{0.5 * t, 0.1, 1};
              }),
  };
  FlightLimits l = Room2m();
  l.v_max_mps = 0.4;
  l.min_separation_m = 0.2;
  const auto all = CheckFlightPlan(paths, l);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].kind, Kind::kVelocity);  // t = 0, before separation at t = 0 (kind order)
  EXPECT_EQ(all[1].kind, Kind::kSeparation);
  EXPECT_EQ(all[2].kind, Kind::kGeofence);  // x = 2.1 m at t = 4.2 s
  EXPECT_NEAR(all[2].time_s, 4.2, 1e-12);
}

TEST(FlightPlanCheckTest, RefusesBadSampling) {
  FlightPath a = Sampled(1, 3, 0.2, [](double) { return Vec3{0, 0, 0}; });
  FlightPath b = Sampled(2, 3, 0.25, [](double) { return Vec3{1, 0, 0}; });
  EXPECT_THROW(CheckFlightPlan({a, b}, FlightLimits{}), std::invalid_argument);
  FlightPath c = a;
  c.samples[2].time_s = c.samples[1].time_s;
  EXPECT_THROW(CheckFlightPlan({c}, FlightLimits{}), std::invalid_argument);
  c = a;
  c.samples[1].pos_m[1] = std::nan("");
  EXPECT_THROW(CheckFlightPlan({c}, FlightLimits{}), std::invalid_argument);
}

TEST(FlightPlanCheckTest, PaperCase2ScaledIntoTheRoom) {
  // The ground station's use: case 2's references scaled by 1/20 (the paper's indoor scale) into
  // a 2 m x 2 m room. As printed, both groups' h start at the origin, so UAVs 1 and 3 share one
  // reference point at t = 0: the check says so.
  const SwarmSpec spec =
      config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/deploy_case2_groups.yaml");
  const Vec3 origin = {-0.5, 0, 1};
  auto paths = SampleReferencePaths(spec, 300, 1.0 / 20, origin);
  ASSERT_EQ(paths.size(), 4u);
  ASSERT_EQ(paths[0].samples.size(), 301u);
  // At t = 60 s UAV 2 holds at O2 = (20.5278, 10.8961), scaled and shifted.
  EXPECT_NEAR(paths[1].samples[300].pos_m[0], -0.5 + 20.5278 / 20, 1e-12);
  EXPECT_NEAR(paths[1].samples[300].pos_m[1], 10.8961 / 20, 1e-12);
  FlightLimits l;
  l.geofence = RoomBox{{-1, -1, 0}, {1, 1, 2}};
  l.v_max_mps = 0.05;  // h moves at 26.457 m / 50 s / 20 = 0.026 m/s
  l.min_separation_m = 0.2;
  auto v = FindFirstViolation(paths, l);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->message, "UAVs 1 and 3 are 0.00 m apart at t = 0.00 s (minimum 0.20 m)");
  // Starting the groups 5 m either side of the x axis keeps every pair at least 0.25 m apart
  // (each pair's own spacing, 5 m / 20): the plan passes.
  DeploymentPlanSpec plan = *spec.deployment_plan;
  plan.groups[0].start = Vec3{0, 5, 0};
  plan.groups[1].start = Vec3{0, -5, 0};
  SwarmSpec moved = spec;
  ApplyDeploymentPlan(PlanDeployment(plan, 4, spec.sigma_s), &moved);
  paths = SampleReferencePaths(moved, 300, 1.0 / 20, origin);
  EXPECT_TRUE(CheckFlightPlan(paths, l).empty());
  l.min_separation_m = 0.3;  // the pairs' 0.25 m spacing breaks this from t = 0
  v = FindFirstViolation(paths, l);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->kind, Kind::kSeparation);
  EXPECT_EQ(v->time_s, 0.0);
  EXPECT_NEAR(v->value, 0.25, 1e-4);
}

}  // namespace
}  // namespace skein::core
