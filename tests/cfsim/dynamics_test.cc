// The tracking model and the planner's polynomial, on their own.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/tools/cfsim/dynamics.h"
#include "common/tools/cfsim/high_level_planner.h"

namespace skein::cfsim {
namespace {

TEST(DynamicsTest, MotorsOffFallsToTheGroundAndStays) {
  DroneState s;
  s.p_W = {0.3, 0.0, 2.0};
  s.v_W = {1.0, 0.0, 0.0};
  s.on_ground = false;
  const DynamicsParams params;
  for (int i = 0; i < 2000; ++i) StepDynamics(params, ControlSetpoint{}, 0.002, &s);
  EXPECT_EQ(s.p_W[2], 0.0);
  EXPECT_TRUE(s.on_ground);
  EXPECT_EQ(s.v_W[0], 0.0);  // no sliding on the ground
  EXPECT_GT(s.p_W[0], 0.3);  // it kept its horizontal speed while falling
}

TEST(DynamicsTest, ThrustAndTiltAreLimited) {
  DroneState s;
  const DynamicsParams params;
  ControlSetpoint sp;
  sp.mode = ControlSetpoint::Mode::kTrack;
  sp.p_W = {100.0, 0.0, 100.0};  // far away: saturate
  StepDynamics(params, sp, 0.002, &s);
  EXPECT_NEAR(s.a_W[0], params.max_tilt_acc_m_s2, 1e-9);
  EXPECT_NEAR(s.a_W[2], params.max_thrust_acc_m_s2 - params.gravity_m_s2, 1e-9);
  // Downwards at most free fall (thrust >= 0).
  sp.p_W = {0.0, 0.0, -100.0};
  s.p_W = {0, 0, 50};
  s.v_W = {0, 0, 0};
  StepDynamics(params, sp, 0.002, &s);
  EXPECT_NEAR(s.a_W[2], -params.gravity_m_s2, 1e-9);
}

TEST(DynamicsTest, PdLoopSettlesWithoutOvershootBeyondTolerance) {
  DroneState s;
  const DynamicsParams params;
  ControlSetpoint sp;
  sp.mode = ControlSetpoint::Mode::kTrack;
  sp.p_W = {0.5, -0.5, 1.0};
  double max_z = 0.0;
  for (int i = 0; i < 1500; ++i) {  // 3 s at 500 Hz
    StepDynamics(params, sp, 0.002, &s);
    max_z = std::max(max_z, s.p_W[2]);
  }
  EXPECT_NEAR(s.p_W[0], 0.5, 1e-3);
  EXPECT_NEAR(s.p_W[2], 1.0, 1e-3);
  EXPECT_LT(max_z, 1.01);  // critically damped
}

TEST(DynamicsTest, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * std::numbers::pi / 2), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(0.1), 0.1, 1e-15);
}

TEST(PlannerPolyTest, NoJerkBoundaryConditions) {
  const double T = 2.5;
  const auto p = CalcPoly7NoJerk(T, 0.2, 0.5, -0.3, 1.7, -0.2, 0.1);
  const auto start = EvalPoly7(p, 0.0);
  const auto end = EvalPoly7(p, T);
  EXPECT_NEAR(start[0], 0.2, 1e-12);
  EXPECT_NEAR(start[1], 0.5, 1e-12);
  EXPECT_NEAR(start[2], -0.3, 1e-12);
  EXPECT_NEAR(end[0], 1.7, 1e-9);
  EXPECT_NEAR(end[1], -0.2, 1e-9);
  EXPECT_NEAR(end[2], 0.1, 1e-9);
  // Jerk at the end: 6 c3 + 24 c4 T + 60 c5 T^2 + 120 c6 T^3 + 210 c7 T^4 = 0.
  const double jerk = 6 * p[3] + 24 * p[4] * T + 60 * p[5] * T * T + 120 * p[6] * T * T * T +
                      210 * p[7] * T * T * T * T;
  EXPECT_NEAR(jerk, 0.0, 1e-9);
  EXPECT_EQ(p[3], 0.0);
}

TEST(PlannerPolyTest, RestToRestIsTheSmoothstep) {
  // From rest to rest the polynomial is 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7 (s = t / T).
  const auto p = CalcPoly7NoJerk(2.0, 0.0, 0, 0, 1.0, 0, 0);
  EXPECT_NEAR(EvalPoly7(p, 1.0)[0], 0.5, 1e-12);
  const double s = 0.25;
  EXPECT_NEAR(EvalPoly7(p, 0.5)[0],
              35 * std::pow(s, 4) - 84 * std::pow(s, 5) + 70 * std::pow(s, 6) - 20 * std::pow(s, 7),
              1e-12);
}

TEST(PlannerTest, StatesAsTheFirmware) {
  HighLevelPlanner planner;
  EXPECT_EQ(planner.state(), HighLevelPlanner::State::kIdle);
  EXPECT_FALSE(planner.CurrentGoal(0.0).has_value());
  EXPECT_EQ(planner.Takeoff(1.0, 0.0, true, 1.0, 0.0), 0);
  EXPECT_EQ(planner.Takeoff(1.0, 0.0, true, 1.0, 0.1), 1);  // not idle
  EXPECT_NEAR(planner.CurrentGoal(2.0)->p_W[2], 1.0, 1e-9);
  EXPECT_EQ(planner.Land(0.0, 0.0, true, 1.0, 2.0), 0);
  EXPECT_EQ(planner.Land(0.0, 0.0, true, 1.0, 2.1), 1);  // already landing
  EXPECT_TRUE(planner.CurrentGoal(2.5).has_value());
  planner.CurrentGoal(3.1);
  EXPECT_EQ(planner.state(), HighLevelPlanner::State::kIdle);  // landing finished
  EXPECT_TRUE(planner.IsInGroup(0));
  EXPECT_FALSE(planner.IsInGroup(4));
  planner.set_group_mask(6);
  EXPECT_TRUE(planner.IsInGroup(4));
}

}  // namespace
}  // namespace skein::cfsim
