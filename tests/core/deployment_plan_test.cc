// Deployment planning (paper Section III-C and IV-C): the plan form reproduces the printed case 1
// and case 2 targets, assigns targets, times smooth profiles, and refuses inconsistent plans.

#include "skein/core/deployment_plan.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skein/config/load.h"
#include "skein/core/simulator.h"
#include "skein/core/trajectory.h"

namespace skein::core {
namespace {

void ExpectNearVec(const Vec3& got, const Vec3& want, double tol, const std::string& what) {
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[a], want[a], tol) << what << " axis " << a;
}

// The paper's case 2 (Section IV-C): pairs (1,2) and (3,4); area centres O1, O3 and f2, f4.
DeploymentPlanSpec PaperCase2() {
  DeploymentPlanSpec plan;
  plan.kind = DeploymentPlanSpec::Case::kSubFormations;
  plan.groups = {{{0, 1}, {25, 8.66, 0}, {{0, 0, 0}, {-4.4722, 2.2361, 0}}, std::nullopt},
                 {{2, 3}, {25, -8.66, 0}, {{0, 0, 0}, {-4.4722, -2.2361, 0}}, std::nullopt}};
  plan.duration_s = 50.0;
  return plan;
}

TEST(DeploymentPlanTest, Case1InOrderGivesThePaperVelocities) {
  // Given the paper's case 1 targets in id order from the origin, all arriving after 50 s:
  // v_i = O_i / 50 s, i.e. v1 = (0.2, 0, 0), v2 = (0.5, 0.1732, 0), v3 = (0.5, -0.1732, 0), v4 = 0.
  DeploymentPlanSpec spec;
  spec.targets = {{10, 0, 0}, {25, 8.66, 0}, {25, -8.66, 0}, {0, 0, 0}};
  spec.assign = false;
  spec.duration_s = 50.0;
  const DeploymentPlan plan = PlanDeployment(spec, 4, 0.2);
  EXPECT_FALSE(plan.assignment);
  const Vec3 v[4] = {{0.2, 0, 0}, {0.5, 0.1732, 0}, {0.5, -0.1732, 0}, {0, 0, 0}};
  for (std::size_t i = 0; i < 4; ++i) {
    ExpectNearVec(plan.trajectories[i].velocity, v[i], 1e-12, "velocity");
    ExpectNearVec(plan.targets[i], spec.targets[i], 0.0, "target");
    ExpectNearVec(plan.offsets[i], {0, 0, 0}, 0.0, "f_i = 0");
    EXPECT_EQ(plan.trajectories[i].profile, MotionProfileKind::kConstantVelocity);
    EXPECT_EQ(Trajectory(plan.trajectories[i], 0.2).arrival_step(), i == 3 ? 0 : 250);
  }
}

TEST(DeploymentPlanTest, Case2GroupsGiveThePrintedTargets) {
  // O_i = area + f_i: O2 = (25 - 4.4722, 8.66 + 2.2361) = (20.5278, 10.8961), O4 likewise.
  const DeploymentPlan plan = PlanDeployment(PaperCase2(), 4, 0.2);
  const Vec3 want[4] = {
      {25, 8.66, 0}, {20.5278, 10.8961, 0}, {25, -8.66, 0}, {20.5278, -10.8961, 0}};
  for (std::size_t i = 0; i < 4; ++i) ExpectNearVec(plan.targets[i], want[i], 1e-12, "O_i");
  // h_1 = h_2 and h_3 = h_4, bit for bit; h ends on the area centre; f_i are the group offsets.
  for (std::size_t k : {0u, 2u}) {
    EXPECT_EQ(plan.trajectories[k].target, plan.trajectories[k + 1].target);
    EXPECT_EQ(plan.trajectories[k].velocity, plan.trajectories[k + 1].velocity);
    EXPECT_EQ(plan.trajectories[k].start, plan.trajectories[k + 1].start);
  }
  ExpectNearVec(plan.trajectories[1].target, {25, 8.66, 0}, 0.0, "h_2 end");
  ExpectNearVec(plan.offsets[3], {-4.4722, -2.2361, 0}, 0.0, "f_4");
  ExpectNearVec(plan.trajectories[0].start, {0, 0, 0}, 0.0, "paper h(0) = 0");
  EXPECT_EQ(plan.group_of, (std::vector<int>{0, 0, 1, 1}));
  const std::string report = plan.Describe();
  EXPECT_NE(report.find("UAV 2: (-4.47, 2.24, 0.00) -> (20.53, 10.90, 0.00) m, group 1"),
            std::string::npos)
      << report;
}

TEST(DeploymentPlanTest, Case2GroupStartFitsTheMembersStarts) {
  // Without a group start, h starts at the mean of S_i - f_i: here (1,0,0) - 0 and
  // (-2,3,0) - (-4,2,0) = (2,1,0), mean (1.5, 0.5, 0).
  DeploymentPlanSpec spec;
  spec.kind = DeploymentPlanSpec::Case::kSubFormations;
  spec.starts = {{1, 0, 0}, {-2, 3, 0}, {7, 7, 7}};
  spec.groups = {{{0, 1}, {10, 0, 0}, {{0, 0, 0}, {-4, 2, 0}}, std::nullopt},
                 {{2}, {5, 5, 5}, {{0, 0, 0}}, Vec3{1, 1, 1}}};
  spec.speed_mps = 1.0;
  const DeploymentPlan plan = PlanDeployment(spec, 3, 0.2);
  ExpectNearVec(plan.trajectories[0].start, {1.5, 0.5, 0}, 1e-15, "group 1 start");
  ExpectNearVec(plan.trajectories[2].start, {1, 1, 1}, 0.0, "group 2 start as given");
  ExpectNearVec(plan.targets[2], {5, 5, 5}, 0.0, "lone UAV");
}

TEST(DeploymentPlanTest, AssignsTargetsByMinimumTotalDistance) {
  // UAVs at x = 0, 10, 20; targets listed in reverse: the assignment maps each to the one ahead.
  DeploymentPlanSpec spec;
  spec.starts = {{0, 0, 0}, {10, 0, 0}, {20, 0, 0}};
  spec.targets = {{20, 5, 0}, {10, 5, 0}, {0, 5, 0}};
  spec.speed_mps = 0.5;
  const DeploymentPlan plan = PlanDeployment(spec, 3, 0.2);
  ASSERT_TRUE(plan.assignment);
  EXPECT_EQ(plan.assignment->target_of, (std::vector<int>{2, 1, 0}));
  EXPECT_DOUBLE_EQ(plan.assignment->total_cost, 15.0);
  ExpectNearVec(plan.targets[0], {0, 5, 0}, 0.0, "UAV 1");
  ExpectNearVec(plan.trajectories[2].start, {20, 0, 0}, 0.0, "starts at its UAV");
  // 5 m at 0.5 m/s: 10 s = 50 steps.
  EXPECT_DOUBLE_EQ(plan.duration_s[0], 10.0);
  EXPECT_EQ(Trajectory(plan.trajectories[0], 0.2).arrival_step(), 50);
  EXPECT_NE(plan.Describe().find("UAV 1 -> target 3: 5.00 m"), std::string::npos);
}

TEST(DeploymentPlanTest, SmoothProfilesTakeTheShortestDurationTheLimitsAllow) {
  DeploymentPlanSpec spec;
  spec.targets = {{30, 40, 0}, {10, 0, 0}};  // 50 m and 10 m
  spec.assign = false;
  spec.profile = {MotionProfileKind::kMinJerk, 1.0, 0.0};
  // min jerk, v_max = 1: T = 1.875 D / v = 93.75 s -> ceil(468.75) = 469 steps = 93.8 s.
  DeploymentPlan plan = PlanDeployment(spec, 2, 0.2);
  EXPECT_EQ(plan.trajectories[0].duration_steps, 469);
  EXPECT_NEAR(plan.duration_s[0], 93.8, 1e-9);
  EXPECT_NEAR(plan.peak_speed_mps[0], 1.875 * 50 / 93.8, 1e-12);
  EXPECT_LE(plan.peak_speed_mps[0], 1.0);
  EXPECT_EQ(plan.trajectories[1].duration_steps, 94);  // 18.75 s
  // trapezoid, v_max = 2, a_max = 1 on 10 m: T = 10/2 + 2/1 = 7 s = 35 steps, cruise 2 m/s.
  spec.profile = {MotionProfileKind::kTrapezoid, 2.0, 1.0};
  plan = PlanDeployment(spec, 2, 0.2);
  EXPECT_EQ(plan.trajectories[1].duration_steps, 35);
  EXPECT_EQ(plan.trajectories[1].accel_mps2, 1.0);
  EXPECT_NEAR(plan.peak_speed_mps[1], 2.0, 1e-9);
  // 50 m: T = 25 + 2 = 27 s = 135 steps.
  EXPECT_EQ(plan.trajectories[0].duration_steps, 135);
  // A common duration longer than needed: cruise 5 - sqrt(15) m/s on 10 m in 10 s at a = 1.
  spec.duration_s = 30.0;
  spec.targets = {{0, 0, 0}, {10, 0, 0}};
  spec.profile = {MotionProfileKind::kTrapezoid, 0.0, 1.0};
  plan = PlanDeployment(spec, 2, 0.2);
  EXPECT_EQ(plan.trajectories[1].duration_steps, 150);
}

TEST(DeploymentPlanTest, RefusesWhatBreaksTheLimitsOrThePartition) {
  DeploymentPlanSpec spec;
  spec.targets = {{10, 0, 0}, {0, 0, 0}};
  spec.assign = false;
  spec.speed_mps = 2.0;
  spec.profile.v_max_mps = 1.0;
  EXPECT_THROW(PlanDeployment(spec, 2, 0.2), std::invalid_argument);  // speed > v_max
  spec.speed_mps = 0.0;
  spec.duration_s = 5.0;  // 10 m in 5 s is 2 m/s
  EXPECT_THROW(PlanDeployment(spec, 2, 0.2), std::invalid_argument);
  spec.profile = {MotionProfileKind::kMinJerk, 0.0, 0.0};
  spec.duration_s = 0.0;
  EXPECT_THROW(PlanDeployment(spec, 2, 0.2), std::invalid_argument);  // no timing at all
  spec.profile = {MotionProfileKind::kTrapezoid, 1.0, 0.0};
  EXPECT_THROW(PlanDeployment(spec, 2, 0.2), std::invalid_argument);  // trapezoid needs a_max
  spec.profile = {};
  spec.speed_mps = 1.0;
  EXPECT_THROW(PlanDeployment(spec, 3, 0.2), std::invalid_argument);  // 2 targets, 3 UAVs

  DeploymentPlanSpec groups = PaperCase2();
  groups.groups[1].agents = {1, 3};  // UAV 2 twice, UAV 3 nowhere
  try {
    PlanDeployment(groups, 4, 0.2);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "UAV 2 is in group 1 and in group 2");
  }
  groups.groups[1].agents = {2};
  EXPECT_THROW(PlanDeployment(groups, 4, 0.2), std::invalid_argument);  // offsets size
  groups.groups[1].offsets = {{0, 0, 0}};
  try {
    PlanDeployment(groups, 4, 0.2);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "UAV 4 is in no group");
  }
  groups.groups[1].agents = {2, 7};
  groups.groups[1].offsets = {{0, 0, 0}, {0, 0, 0}};
  EXPECT_THROW(PlanDeployment(groups, 4, 0.2), std::invalid_argument);  // UAV 8
}

// ---- The shipped planning scenarios, flown by the simulator ----------------------------------

double FinalDistance(const SwarmSpec& spec, const std::vector<Vec3>& targets, double* worst) {
  Simulator sim(spec);
  for (std::int64_t t = 0; t < spec.steps; ++t) sim.Step();
  *worst = 0.0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const Vec3& p = sim.states()[i].pos;
    *worst = std::max(*worst,
                      std::hypot(p[0] - targets[i][0], p[1] - targets[i][1], p[2] - targets[i][2]));
  }
  return *worst;
}

TEST(ShippedPlanScenarios, Case2GroupsReachThePrintedTargetsInTheSimulator) {
  const SwarmSpec spec =
      config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/deploy_case2_groups.yaml");
  const std::vector<Vec3> paper = {
      {25, 8.66, 0}, {20.5278, 10.8961, 0}, {25, -8.66, 0}, {20.5278, -10.8961, 0}};
  double worst = 0.0;
  FinalDistance(spec, paper, &worst);
  EXPECT_LT(worst, 1e-3);
  std::printf("deploy_case2_groups: worst final distance to O_i %.3g m\n", worst);
}

TEST(ShippedPlanScenarios, Case1AssignReachesTheAssignedTargetsInTheSimulator) {
  const SwarmSpec spec =
      config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/deploy_case1_assign.yaml");
  ASSERT_TRUE(spec.deployment_plan);
  const DeploymentPlan plan = PlanDeployment(*spec.deployment_plan, spec.num_agents, spec.sigma_s);
  double worst = 0.0;
  FinalDistance(spec, plan.targets, &worst);
  EXPECT_LT(worst, 1e-3);
  std::printf("deploy_case1_assign: worst final distance to O_i %.3g m\n", worst);
}

}  // namespace
}  // namespace skein::core
