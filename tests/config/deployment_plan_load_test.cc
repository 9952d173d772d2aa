// The `deployment_plan:` section: the shipped plan scenarios reproduce the paper's case 1 and
// case 2 targets, and bad plans give a ConfigError with the position and key path.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "config_test_util.h"
#include "skein/config/load.h"
#include "skein/core/deployment_plan.h"
#include "skein/core/reference.h"
#include "skein/core/vec3.h"

namespace skein::config {
namespace {

using core::Distance;
using core::SwarmSpec;
using core::Vec3;

TEST(DeploymentPlanLoad, Case2GroupsEqualsTheHandWrittenCase2BitForBit) {
  // Given the paper's case 2 as a plan and as hand-written trajectories + offsets, the references
  // r_i(t) = f_i(t) + h_i(t) agree bit for bit at every step (so skein-sim and every process fly
  // the same mission from either file), and h_i + f_i ends on the printed O_i.
  const SwarmSpec plan = testing::LoadShippedScenario("deploy_case2_groups.yaml");
  const SwarmSpec hand = testing::LoadShippedScenario("paper_deployment_case2.yaml");
  ASSERT_TRUE(plan.deployment_plan);
  EXPECT_FALSE(hand.deployment_plan);
  EXPECT_EQ(plan.formation.kind, core::FormationSpec::Kind::kOffsets);
  ASSERT_EQ(plan.formation.offsets, hand.formation.offsets);
  const core::ReferenceModel a(plan), b(hand);
  for (std::int64_t t = -3; t < 400; ++t) {
    for (int i = 0; i < 4; ++i) {
      ASSERT_EQ(a.At(i, t).pos, b.At(i, t).pos) << "agent " << i + 1 << " step " << t;
      ASSERT_EQ(a.At(i, t).vel, b.At(i, t).vel) << "agent " << i + 1 << " step " << t;
    }
  }
  const double printed[4][2] = {{25, 8.66}, {20.5278, 10.8961}, {25, -8.66}, {20.5278, -10.8961}};
  for (int i = 0; i < 4; ++i) {
    const Vec3 end = a.At(i, 10000).pos;
    EXPECT_NEAR(end[0], printed[i][0], 1e-12) << "O" << i + 1;
    EXPECT_NEAR(end[1], printed[i][1], 1e-12) << "O" << i + 1;
    EXPECT_EQ(end[2], 0.0);
  }
}

TEST(DeploymentPlanLoad, Case1AssignTakesTheShortestTotalDistance) {
  // Given the paper's four case-1 targets, unordered, and the UAVs' positions: the plan's targets
  // are a permutation of them whose total distance is the minimum over all 24 (brute force here).
  const SwarmSpec spec = testing::LoadShippedScenario("deploy_case1_assign.yaml");
  ASSERT_TRUE(spec.deployment_plan);
  const std::vector<Vec3> paper = {{10, 0, 0}, {25, 8.66, 0}, {25, -8.66, 0}, {0, 0, 0}};
  const std::vector<Vec3>& starts = spec.initial.positions;
  std::vector<int> perm = {0, 1, 2, 3};
  double best = std::numeric_limits<double>::infinity();
  do {
    double total = 0;
    for (std::size_t i = 0; i < 4; ++i) total += Distance(starts[i], paper[perm[i]]);
    best = std::min(best, total);
  } while (std::next_permutation(perm.begin(), perm.end()));
  double total = 0;
  std::vector<Vec3> ends;
  for (std::size_t i = 0; i < 4; ++i) {
    const core::TrajectorySpec& h = spec.deployment[i];
    EXPECT_EQ(h.start, starts[i]) << "h_i starts where UAV i stands";
    EXPECT_EQ(h.profile, core::MotionProfileKind::kMinJerk);
    EXPECT_EQ(spec.formation.offsets[i], (Vec3{0, 0, 0}));  // f_i = 0
    total += Distance(h.start, h.target);
    ends.push_back(h.target);
  }
  EXPECT_NEAR(total, best, 1e-9);
  for (const Vec3& o : paper) EXPECT_EQ(std::count(ends.begin(), ends.end(), o), 1);
  // The limits hold: min jerk duration >= max(1.875 D / v_max, sqrt(5.7735 D / a_max)).
  const core::DeploymentPlan plan =
      core::PlanDeployment(*spec.deployment_plan, spec.num_agents, spec.sigma_s);
  for (std::size_t i = 0; i < 4; ++i) {
    const double d = Distance(spec.deployment[i].start, spec.deployment[i].target);
    if (d == 0) continue;
    const double t = static_cast<double>(spec.deployment[i].duration_steps) * spec.sigma_s;
    EXPECT_LE(1.875 * d / t, 0.6) << "UAV " << i + 1;
    EXPECT_LE(5.7735 * d / (t * t), 0.1 + 1e-6) << "UAV " << i + 1;
    EXPECT_LT(t - std::max(1.875 * d / 0.6, std::sqrt(5.7735 * d / 0.1)), 0.2 + 1e-9);
    EXPECT_EQ(plan.targets[i], spec.deployment[i].target);
  }
  ASSERT_TRUE(plan.assignment);
  EXPECT_NEAR(plan.assignment->total_cost, best, 1e-9);
}

// ---- Bad plans -----------------------------------------------------------------------------

constexpr char kPlanHead[] = "num_agents: 4\nsigma: 0.2\nedges: []\n";  // lines 1-3

void ExpectPlanError(const std::string& plan, const std::string& pattern) {
  testing::ExpectScenarioError(std::string(kPlanHead) + plan, pattern);
}

constexpr char kTargets[] =
    "  targets: [[10, 0, 0], [25, 8.66, 0], [25, -8.66, 0], [0, 0, 0]]\n"
    "  assign: false\n";

constexpr char kGroups[] =
    "deployment_plan:\n"        // 4
    "  case: sub_formations\n"  // 5
    "  duration: 50\n"          // 6
    "  groups:\n"               // 7
    "    - {uavs: [1, 2], area: [25, 8.66, 0], offsets: [[0, 0, 0], [-4.4722, 2.2361, 0]]}\n";

TEST(DeploymentPlanLoad, MinimalIndependentPlan) {
  const SwarmSpec spec = ParseSwarmSpec(
      std::string(kPlanHead) + "deployment_plan:\n  case: independent\n  speed: 0.5\n" + kTargets,
      testing::kScenarioSource);
  ASSERT_EQ(spec.deployment.size(), 4u);
  EXPECT_EQ(spec.deployment[1].target, (Vec3{25, 8.66, 0}));
  // 26.457 m at 0.5 m/s: 52.9 s, rounded up to 265 steps; v = d / 53 s.
  EXPECT_NEAR(spec.deployment[1].velocity[0], 25 / 53.0, 1e-12);
  EXPECT_EQ(spec.formation.kind, core::FormationSpec::Kind::kOffsets);
}

TEST(DeploymentPlanLoad, NegativeSpeed) {
  ExpectPlanError(std::string("deployment_plan:\n  case: independent\n  speed: -0.5\n") + kTargets,
                  R"(^scenario\.yaml:6:10: deployment_plan\.speed: must be > 0, got -0.5)");
}

TEST(DeploymentPlanLoad, TargetCountMismatch) {
  ExpectPlanError(
      "deployment_plan:\n  case: independent\n  speed: 0.5\n  assign: false\n"
      "  targets: [[10, 0, 0], [25, 8.66, 0], [25, -8.66, 0]]\n",
      R"(^scenario\.yaml:8:12: deployment_plan\.targets: expected 4 entries \(one per )"
      R"(agent, num_agents = 4\), found 3)");
}

TEST(DeploymentPlanLoad, UnknownProfileKind) {
  ExpectPlanError(std::string("deployment_plan:\n  case: independent\n  duration: 50\n"
                              "  profile: {kind: cubic}\n") +
                      kTargets,
                  R"(^scenario\.yaml:7:19: deployment_plan\.profile\.kind: unknown kind 'cubic' )"
                  R"(\(allowed: constant_velocity, min_jerk, trapezoid\))");
  ExpectPlanError(std::string("deployment_plan:\n  case: formation\n") + kTargets,
                  R"(^scenario\.yaml:5:9: deployment_plan\.case: unknown case 'formation' )"
                  R"(\(allowed: independent, sub_formations\))");
}

TEST(DeploymentPlanLoad, GroupWithAnUnknownUav) {
  ExpectPlanError(
      std::string(kGroups) + "    - {uavs: [3, 7], area: [25, -8.66, 0]}\n",
      R"(^scenario\.yaml:9:18: deployment_plan\.groups\[1\]\.uavs\[1\]: agent 7 does not )"
      R"(exist \(agent ids are 1\.\.4\))");
}

TEST(DeploymentPlanLoad, UavInTwoGroups) {
  ExpectPlanError(
      std::string(kGroups) + "    - {uavs: [2, 3, 4], area: [25, -8.66, 0]}\n",
      R"(^scenario\.yaml:9:15: deployment_plan\.groups\[1\]\.uavs\[0\]: UAV 2 is already )"
      R"(in deployment_plan\.groups\[0\] \(a UAV belongs to exactly one group\))");
}

TEST(DeploymentPlanLoad, UavInNoGroupAndOffsetCount) {
  ExpectPlanError(std::string(kGroups) + "    - {uavs: [3], area: [25, -8.66, 0]}\n",
                  R"(^scenario\.yaml:8:5: deployment_plan\.groups: UAV 4 is in no group)");
  ExpectPlanError(
      std::string(kGroups) + "    - {uavs: [3, 4], area: [25, -8.66, 0], offsets: [[0, 0, 0]]}\n",
      R"(^scenario\.yaml:9:53: deployment_plan\.groups\[1\]\.offsets: expected 2 offsets)");
}

TEST(DeploymentPlanLoad, TimingAndProfileErrors) {
  const std::string head = "deployment_plan:\n  case: independent\n";  // lines 4-5
  ExpectPlanError(
      head + "  speed: 0.5\n  profile: {kind: min_jerk, v_max: 1}\n" + kTargets,
      R"(^scenario\.yaml:6:10: deployment_plan\.speed: 'speed' applies to profile kind )"
      R"('constant_velocity' only)");
  ExpectPlanError(head + "  speed: 0.5\n  duration: 50\n" + kTargets,
                  R"(^scenario\.yaml:7:13: deployment_plan\.duration: give either 'speed' or )"
                  R"('duration', not both)");
  ExpectPlanError(
      head + "  duration: 10\n  profile: {kind: min_jerk, v_max: 1}\n" + kTargets,
      R"(^scenario\.yaml:6:13: deployment_plan\.duration: UAV 1: duration 10 s is too )"
      R"(short \(10 m under v_max = 1 m/s, a_max = inf m/s\^2 takes at least 18\.75 s\))");
  ExpectPlanError(head + "  speed: 2\n  profile: {kind: constant_velocity, v_max: 1}\n" + kTargets,
                  R"(^scenario\.yaml:6:10: deployment_plan\.speed: UAV 1: speed 2 m/s exceeds )"
                  R"(v_max = 1 m/s)");
  ExpectPlanError(
      head + "  profile: {kind: trapezoid, v_max: 1}\n" + kTargets,
      R"(^scenario\.yaml:6:12: deployment_plan\.profile\.a_max: required key 'a_max' is )"
      R"(missing)");
  ExpectPlanError(
      head + "  profile: {kind: constant_velocity, a_max: 1}\n" + kTargets,
      R"(^scenario\.yaml:6:38: deployment_plan\.profile\.a_max: unknown key 'a_max' for )"
      R"(profile kind 'constant_velocity'; it starts with a velocity step)");
  ExpectPlanError(
      head + "  profile: {kind: min_jerk}\n" + kTargets,
      R"(^scenario\.yaml:5:3: deployment_plan: UAV 1: min_jerk needs a duration, v_max )"
      R"(or a_max)");
}

TEST(DeploymentPlanLoad, AssignNeedsStartsAndSectionsExcludeEachOther) {
  ExpectPlanError(
      "deployment_plan:\n  case: independent\n  speed: 1\n"
      "  targets: [[10, 0, 0], [25, 8.66, 0], [25, -8.66, 0], [0, 0, 0]]\n",
      R"(^scenario\.yaml:5:3: deployment_plan: assigning targets needs the UAVs' start )"
      R"(positions)");
  // With starts it assigns.
  const SwarmSpec spec =
      ParseSwarmSpec(std::string(kPlanHead) +
                         "deployment_plan:\n  case: independent\n  speed: 1\n"
                         "  starts: [[24, 8, 0], [1, 0, 0], [9, 0, 0], [24, -8, 0]]\n"
                         "  targets: [[10, 0, 0], [25, 8.66, 0], [25, -8.66, 0], [0, 0, 0]]\n",
                     testing::kScenarioSource);
  EXPECT_EQ(spec.deployment[0].target, (Vec3{25, 8.66, 0}));
  EXPECT_EQ(spec.deployment[1].target, (Vec3{0, 0, 0}));
  EXPECT_EQ(spec.deployment[2].target, (Vec3{10, 0, 0}));
  EXPECT_EQ(spec.deployment[3].target, (Vec3{25, -8.66, 0}));
  ExpectPlanError(
      std::string("formation: {kind: line}\ndeployment_plan:\n  case: independent\n"
                  "  speed: 1\n") +
          kTargets,
      R"(^scenario\.yaml:4:12: formation: give either 'formation' or 'deployment_plan', )"
      R"(not both)");
  ExpectPlanError(std::string("deployment_plan:\n  case: independent\n  groups: []\n") + kTargets,
                  R"(^scenario\.yaml:6:3: deployment_plan\.groups: unknown key 'groups' for case )"
                  R"('independent')");
}

}  // namespace
}  // namespace skein::config
