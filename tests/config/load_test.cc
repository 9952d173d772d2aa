// Tests of the scenario loader: the shipped paper scenarios carry the paper's numbers, and every
// kind of bad input gives a ConfigError naming the source, the position, the key path and why.

#include "skein/config/load.h"

#include <cmath>
#include <cstddef>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "config_test_util.h"
#include "skein/core/vec3.h"

namespace skein::config {
namespace {

using core::DelaySpec;
using core::FormationSpec;
using core::LinkModelSpec;
using core::Norm;
using core::SwarmSpec;
using core::Vec3;
using testing::ExpectScenarioError;
using testing::kConfigDir;
using testing::kDataDir;
using testing::kScenarioSource;
using testing::LoadShippedScenario;

// The paper's experiment settings (Section IV).
constexpr int kN = 4;
constexpr double kSigma = 0.2;
constexpr double kK1 = 0.08;
constexpr double kK2 = 0.13;

void ExpectVec(const Vec3& actual, double x, double y, double z, double tol = 1e-12) {
  EXPECT_NEAR(actual[0], x, tol);
  EXPECT_NEAR(actual[1], y, tol);
  EXPECT_NEAR(actual[2], z, tol);
}

void ExpectPaperCommon(const SwarmSpec& spec) {
  EXPECT_EQ(spec.num_agents, kN);
  EXPECT_DOUBLE_EQ(spec.sigma_s, kSigma);
  EXPECT_DOUBLE_EQ(spec.gains.k1, kK1);
  EXPECT_DOUBLE_EQ(spec.gains.k2, kK2);
  EXPECT_EQ(spec.steps, 2000);
  EXPECT_EQ(spec.initial.kind, core::InitialStateSpec::Kind::kRandom);
  EXPECT_DOUBLE_EQ(spec.initial.position_range_m, 5.0);
  EXPECT_DOUBLE_EQ(spec.initial.velocity_range_mps, 0.0);
}

// The ring 1-2, 2-3, 3-4, 4-1 of Fig. 1, 0-based.
void ExpectRing(const SwarmSpec& spec) {
  ASSERT_EQ(spec.edges.size(), 4u);
  const int expected[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(spec.edges[k].i, expected[k][0]) << "edge " << k;
    EXPECT_EQ(spec.edges[k].j, expected[k][1]) << "edge " << k;
  }
}

// The paper's circle: amplitude 5 sigma = 1 m, omega = pi/24 per step (48 steps per revolution).
void ExpectPaperCircle(const SwarmSpec& spec, FormationSpec::Kind kind) {
  EXPECT_EQ(spec.formation.kind, kind);
  EXPECT_DOUBLE_EQ(spec.formation.radius_m, 5 * kSigma);
  EXPECT_EQ(spec.formation.period_steps, 48);
}

void ExpectUniformDelays(const SwarmSpec& spec, int tau_m) {
  EXPECT_EQ(spec.tau_m(), tau_m);
  EXPECT_EQ(spec.delays.internal_default.kind, DelaySpec::Kind::kUniform);
  EXPECT_EQ(spec.delays.channel_default.kind, DelaySpec::Kind::kUniform);
  EXPECT_TRUE(spec.delays.internal_per_agent.empty());
  EXPECT_TRUE(spec.delays.channel_per_link.empty());
}

void ExpectNoDelays(const SwarmSpec& spec) {
  EXPECT_EQ(spec.tau_m(), 0);
  EXPECT_EQ(spec.delays.internal_default.kind, DelaySpec::Kind::kFixed);
  EXPECT_EQ(spec.delays.internal_default.steps, 0);
  EXPECT_EQ(spec.delays.channel_default.kind, DelaySpec::Kind::kFixed);
  EXPECT_EQ(spec.delays.channel_default.steps, 0);
}

TEST(ShippedScenarios, PaperFixed) {
  const SwarmSpec spec = LoadShippedScenario("paper_fixed.yaml");
  ExpectPaperCommon(spec);
  ExpectRing(spec);
  EXPECT_EQ(spec.link.kind, LinkModelSpec::Kind::kBernoulli);
  EXPECT_DOUBLE_EQ(spec.link.p, 1.0);
  ExpectNoDelays(spec);
  ExpectPaperCircle(spec, FormationSpec::Kind::kCircleConsistent);
  EXPECT_TRUE(spec.deployment.empty());
  EXPECT_EQ(spec.name, "paper_fixed");
}

TEST(ShippedScenarios, PaperFixedPrinted) {
  const SwarmSpec spec = LoadShippedScenario("paper_fixed_printed.yaml");
  ExpectPaperCommon(spec);
  ExpectRing(spec);
  EXPECT_DOUBLE_EQ(spec.link.p, 1.0);
  ExpectNoDelays(spec);
  ExpectPaperCircle(spec, FormationSpec::Kind::kCirclePrinted);
}

TEST(ShippedScenarios, PaperSwitching) {
  const SwarmSpec spec = LoadShippedScenario("paper_switching.yaml");
  ExpectPaperCommon(spec);
  ExpectRing(spec);
  EXPECT_EQ(spec.link.kind, LinkModelSpec::Kind::kBernoulli);
  EXPECT_DOUBLE_EQ(spec.link.p, 0.7);
  ExpectNoDelays(spec);
  ExpectPaperCircle(spec, FormationSpec::Kind::kCircleConsistent);
}

TEST(ShippedScenarios, PaperSwitchingTau2) {
  const SwarmSpec spec = LoadShippedScenario("paper_switching_tau2.yaml");
  ExpectPaperCommon(spec);
  ExpectRing(spec);
  EXPECT_DOUBLE_EQ(spec.link.p, 0.7);
  EXPECT_DOUBLE_EQ(spec.delays.t_m_s, 0.4);
  ExpectUniformDelays(spec, 2);
  EXPECT_FALSE(spec.delay_compensated);
  ExpectPaperCircle(spec, FormationSpec::Kind::kCircleConsistent);
}

TEST(ShippedScenarios, PaperSwitchingTau3) {
  const SwarmSpec spec = LoadShippedScenario("paper_switching_tau3.yaml");
  ExpectPaperCommon(spec);
  ExpectRing(spec);
  EXPECT_DOUBLE_EQ(spec.link.p, 0.7);
  EXPECT_DOUBLE_EQ(spec.delays.t_m_s, 0.6);
  ExpectUniformDelays(spec, 3);
  ExpectPaperCircle(spec, FormationSpec::Kind::kCircleConsistent);
}

TEST(ShippedScenarios, PaperDeploymentCase1) {
  const SwarmSpec spec = LoadShippedScenario("paper_deployment_case1.yaml");
  ExpectPaperCommon(spec);
  EXPECT_TRUE(spec.edges.empty());  // each UAV flies alone
  ExpectUniformDelays(spec, 2);
  EXPECT_EQ(spec.formation.kind, FormationSpec::Kind::kOffsets);
  ASSERT_EQ(spec.formation.offsets.size(), 4u);
  for (const Vec3& f : spec.formation.offsets) ExpectVec(f, 0, 0, 0);  // f_i = 0
  ASSERT_EQ(spec.deployment.size(), 4u);
  // Targets O1..O4 and velocities v1..v4 of Section IV-C.
  ExpectVec(spec.deployment[0].target, 10, 0, 0);
  ExpectVec(spec.deployment[1].target, 25, 8.66, 0);
  ExpectVec(spec.deployment[2].target, 25, -8.66, 0);
  ExpectVec(spec.deployment[3].target, 0, 0, 0);
  ExpectVec(spec.deployment[0].velocity, 0.2, 0, 0);
  ExpectVec(spec.deployment[1].velocity, 0.5, 0.1732, 0);
  ExpectVec(spec.deployment[2].velocity, 0.5, -0.1732, 0);
  ExpectVec(spec.deployment[3].velocity, 0, 0, 0);
  // Each moving UAV reaches its target after 50 s.
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& t = spec.deployment[i];
    ExpectVec(t.start, 0, 0, 0);
    EXPECT_NEAR(Norm(t.target) / Norm(t.velocity), 50.0, 1e-3) << "agent " << i + 1;
  }
}

TEST(ShippedScenarios, PaperDeploymentCase2) {
  const SwarmSpec spec = LoadShippedScenario("paper_deployment_case2.yaml");
  ExpectPaperCommon(spec);
  ASSERT_EQ(spec.edges.size(), 2u);  // only (1,2) and (3,4)
  EXPECT_EQ(spec.edges[0].i, 0);
  EXPECT_EQ(spec.edges[0].j, 1);
  EXPECT_EQ(spec.edges[1].i, 2);
  EXPECT_EQ(spec.edges[1].j, 3);
  EXPECT_DOUBLE_EQ(spec.link.p, 0.7);
  ExpectUniformDelays(spec, 2);
  EXPECT_EQ(spec.formation.kind, FormationSpec::Kind::kOffsets);
  ASSERT_EQ(spec.formation.offsets.size(), 4u);
  ASSERT_EQ(spec.deployment.size(), 4u);
  // h_1 = h_2 and h_3 = h_4 (each pair shares one trajectory).
  for (std::size_t k : {0u, 2u}) {
    for (std::size_t a = 0; a < 3; ++a) {
      EXPECT_EQ(spec.deployment[k].target[a], spec.deployment[k + 1].target[a]);
      EXPECT_EQ(spec.deployment[k].velocity[a], spec.deployment[k + 1].velocity[a]);
    }
  }
  // Final positions h_i(end) + f_i are the paper's targets O1..O4.
  const double paper_targets[4][2] = {
      {25, 8.66}, {20.5278, 10.8961}, {25, -8.66}, {20.5278, -10.8961}};
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec3& h = spec.deployment[i].target;
    const Vec3& f = spec.formation.offsets[i];
    EXPECT_NEAR(h[0] + f[0], paper_targets[i][0], 1e-9) << "agent " << i + 1;
    EXPECT_NEAR(h[1] + f[1], paper_targets[i][1], 1e-9) << "agent " << i + 1;
    EXPECT_NEAR(h[2] + f[2], 0.0, 1e-12) << "agent " << i + 1;
  }
  // The line offsets are 5 m (sqrt(4.4722^2 + 2.2361^2)) behind the leader.
  EXPECT_NEAR(Norm(spec.formation.offsets[1]), 5.0, 1e-4);
  EXPECT_NEAR(Norm(spec.formation.offsets[3]), 5.0, 1e-4);
}

TEST(ShippedScenarios, BadSigmaDataFileIsRejected) {
  const std::string path = kDataDir + "/bad_sigma.yaml";
  try {
    LoadSwarmSpec(path);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), path);
    EXPECT_EQ(e.key_path(), "sigma");
  }
}

// ---- Bad input ---------------------------------------------------------------------------------

constexpr char kHead[] = "num_agents: 4\nsigma: 0.2\n";  // lines 1-2
constexpr char kRing[] = "edges: [[1, 2], [2, 3], [3, 4], [4, 1]]\n";

// A minimal valid scenario followed by `extra` (which starts on line 4).
std::string WithRing(const std::string& extra) { return std::string(kHead) + kRing + extra; }

TEST(ParseSwarmSpec, MinimalScenarioGetsDefaults) {
  const SwarmSpec spec = ParseSwarmSpec(WithRing(""), kScenarioSource);
  const SwarmSpec defaults;
  EXPECT_EQ(spec.num_agents, 4);
  EXPECT_EQ(spec.link.kind, LinkModelSpec::Kind::kBernoulli);
  EXPECT_EQ(spec.link.p, 1.0);
  EXPECT_EQ(spec.delays.t_m_s, 0.0);
  EXPECT_EQ(spec.formation.kind, FormationSpec::Kind::kCircleConsistent);
  EXPECT_EQ(spec.gains.k1, defaults.gains.k1);
  EXPECT_EQ(spec.seed, defaults.seed);
  EXPECT_EQ(spec.steps, defaults.steps);
}

TEST(ParseSwarmSpec, OverridesAndOptionalSections) {
  const SwarmSpec spec = ParseSwarmSpec(WithRing(R"(link_model:
  kind: gilbert_elliott
  p_good: 0.9
  p_bad: 0.1
  good_to_bad: 0.05
  bad_to_good: 0.2
delays:
  t_m: 0.4
  internal:
    default: {kind: fixed, steps: 2}
    per_agent: {2: {kind: uniform}}
  channel:
    default: {kind: uniform}
    per_link: [{from: 2, to: 1, kind: fixed, steps: 1}]
formation: {kind: line, spacing: 2.0, direction: [0, 3, 4]}
initial:
  kind: explicit
  positions: [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]
delay_compensated: true
seed: 18446744073709551615
)"),
                                        kScenarioSource);
  EXPECT_EQ(spec.link.kind, LinkModelSpec::Kind::kGilbertElliott);
  EXPECT_EQ(spec.link.p_good, 0.9);
  EXPECT_EQ(spec.link.bad_to_good, 0.2);
  EXPECT_EQ(spec.delays.internal_default.kind, DelaySpec::Kind::kFixed);
  EXPECT_EQ(spec.delays.internal_default.steps, 2);
  ASSERT_EQ(spec.delays.internal_per_agent.size(), 4u);
  EXPECT_FALSE(spec.delays.internal_per_agent[0].has_value());
  ASSERT_TRUE(spec.delays.internal_per_agent[1].has_value());
  EXPECT_EQ(spec.delays.internal_per_agent[1]->kind, DelaySpec::Kind::kUniform);
  ASSERT_EQ(spec.delays.channel_per_link.size(), 1u);
  EXPECT_EQ(spec.delays.channel_per_link[0].from, 1);
  EXPECT_EQ(spec.delays.channel_per_link[0].to, 0);
  EXPECT_EQ(spec.delays.channel_per_link[0].delay.steps, 1);
  EXPECT_EQ(spec.formation.kind, FormationSpec::Kind::kLine);
  ExpectVec(spec.formation.direction, 0, 0.6, 0.8);
  EXPECT_EQ(spec.initial.kind, core::InitialStateSpec::Kind::kExplicit);
  ASSERT_EQ(spec.initial.positions.size(), 4u);
  EXPECT_TRUE(spec.initial.velocities.empty());
  EXPECT_TRUE(spec.delay_compensated);
  EXPECT_EQ(spec.seed, 18446744073709551615u);
}

TEST(BadInput, UnknownTopLevelKey) {
  ExpectScenarioError(
      WithRing("sigmaa: 0.3\n"),
      R"(^scenario\.yaml:4:1: sigmaa: unknown key 'sigmaa' \(allowed: name, num_agents, )"
      R"(sigma, .*\))");
}

TEST(BadInput, UnknownNestedKey) {
  ExpectScenarioError(
      WithRing("delays:\n  t_m: 0.4\n  internal:\n    default: {kind: uniform, steps: 1}\n"),
      R"(^scenario\.yaml:7:30: delays\.internal\.default\.steps: unknown key 'steps' )"
      R"(for delay kind 'uniform'.*\(allowed: kind\))");
  ExpectScenarioError(WithRing("gains: {k1: 0.1, k3: 0.2}\n"),
                      R"(^scenario\.yaml:4:18: gains\.k3: unknown key 'k3' \(allowed: k1, k2\))");
  ExpectScenarioError(
      WithRing("formation: {kind: circle_consistent, spacing: 2}\n"),
      R"(^scenario\.yaml:4:38: formation\.spacing: unknown key 'spacing' for formation )"
      R"(kind 'circle_consistent' \(allowed: kind, radius, period_steps\))");
}

TEST(BadInput, DuplicateKey) {
  ExpectScenarioError(WithRing("sigma: 0.3\n"),
                      R"(^scenario\.yaml:4:1: sigma: duplicate key 'sigma')");
}

TEST(BadInput, WrongTypeNumber) {
  ExpectScenarioError(
      "num_agents: 4\nsigma: \"abc\"\n" + std::string(kRing),
      R"(^scenario\.yaml:2:8: sigma: expected a number, found the quoted string "abc")");
  ExpectScenarioError("num_agents: 4\nsigma: abc\n" + std::string(kRing),
                      R"(^scenario\.yaml:2:8: sigma: expected a number, found 'abc')");
  ExpectScenarioError("num_agents: 4\nsigma: [0.2]\n" + std::string(kRing),
                      R"(^scenario\.yaml:2:8: sigma: expected a number, found a sequence)");
  ExpectScenarioError("num_agents: 4\nsigma: .inf\n" + std::string(kRing),
                      R"(^scenario\.yaml:2:8: sigma: expected a finite number, found '\.inf')");
  ExpectScenarioError("num_agents: 4\nsigma:\n" + std::string(kRing),
                      R"(^scenario\.yaml:2:1: sigma: expected a number, found null)");
}

TEST(BadInput, WrongTypeSequence) {
  ExpectScenarioError(
      std::string(kHead) + "edges: 5\n",
      R"(^scenario\.yaml:3:8: edges: expected a sequence of edges \[i, j\], found '5')");
  ExpectScenarioError(WithRing("delays: 0.4\n"),
                      R"(^scenario\.yaml:4:9: delays: expected a map, found '0\.4')");
}

TEST(BadInput, WrongTypeInteger) {
  ExpectScenarioError("num_agents: 4.5\nsigma: 0.2\nedges: []\n",
                      R"(^scenario\.yaml:1:13: num_agents: expected an integer, found '4\.5')");
  ExpectScenarioError(WithRing("seed: -1\n"),
                      R"(^scenario\.yaml:4:7: seed: expected a non-negative integer, found '-1')");
  ExpectScenarioError(
      WithRing("delay_compensated: maybe\n"),
      R"(^scenario\.yaml:4:20: delay_compensated: expected true or false, found 'maybe')");
}

TEST(BadInput, SigmaNotPositive) {
  ExpectScenarioError("num_agents: 4\nsigma: 0\n" + std::string(kRing),
                      R"(^scenario\.yaml:2:8: sigma: must be > 0, got 0$)");
  ExpectScenarioError("num_agents: 4\nsigma: -0.2\n" + std::string(kRing),
                      R"(^scenario\.yaml:2:8: sigma: must be > 0, got -0\.2$)");
}

TEST(BadInput, BernoulliProbabilityOutOfRange) {
  ExpectScenarioError(
      WithRing("link_model: {kind: bernoulli, p: 1.5}\n"),
      R"(^scenario\.yaml:4:34: link_model\.p: a probability must be in \[0, 1\], got 1\.5)");
  ExpectScenarioError(
      WithRing("link_model: {p: -0.1}\n"),
      R"(^scenario\.yaml:4:17: link_model\.p: a probability must be in \[0, 1\], got -0\.1)");
}

TEST(BadInput, GilbertElliottProbabilityOutOfRange) {
  for (const std::string key : {"p_good", "p_bad", "good_to_bad", "bad_to_good"}) {
    ExpectScenarioError(WithRing("link_model:\n  kind: gilbert_elliott\n  " + key + ": 1.01\n"),
                        "^scenario\\.yaml:6:[0-9]+: link_model\\." + key +
                            R"(: a probability must be in \[0, 1\], got 1\.01)");
    ExpectScenarioError(WithRing("link_model:\n  kind: gilbert_elliott\n  " + key + ": -1\n"),
                        "^scenario\\.yaml:6:[0-9]+: link_model\\." + key +
                            R"(: a probability must be in \[0, 1\], got -1)");
  }
}

TEST(BadInput, UnknownKind) {
  ExpectScenarioError(WithRing("link_model: {kind: markov}\n"),
                      R"(^scenario\.yaml:4:20: link_model\.kind: unknown kind 'markov' \(allowed: )"
                      R"(bernoulli, gilbert_elliott\))");
  ExpectScenarioError(
      WithRing("delays:\n  internal:\n    default: {steps: 1}\n"),
      R"(^scenario\.yaml:6:14: delays\.internal\.default\.kind: required key 'kind' )"
      R"(is missing)");
}

TEST(BadInput, EdgeToUnknownAgent) {
  ExpectScenarioError(
      std::string(kHead) + "edges: [[1, 2], [1, 5]]\n",
      R"(^scenario\.yaml:3:21: edges\[1\]\[1\]: agent 5 does not exist \(agent ids are )"
      R"(1\.\.4\))");
  ExpectScenarioError(std::string(kHead) + "edges: [[0, 1]]\n",
                      R"(^scenario\.yaml:3:10: edges\[0\]\[0\]: agent 0 does not exist)");
  ExpectScenarioError(
      std::string(kHead) + "edges: [[1, 2, 3]]\n",
      R"(^scenario\.yaml:3:9: edges\[0\]: an edge must be 2 agent ids \[i, j\], found 3)");
}

TEST(BadInput, SelfLoopEdge) {
  ExpectScenarioError(std::string(kHead) + "edges: [[1, 2], [3, 3]]\n",
                      R"(^scenario\.yaml:3:17: edges\[1\]: self-loop)");
}

TEST(BadInput, DuplicateEdge) {
  ExpectScenarioError(std::string(kHead) + "edges:\n  - [1, 2]\n  - [2, 3]\n  - [2, 1]\n",
                      R"(^scenario\.yaml:6:5: edges\[2\]: duplicate edge between agents 2 and 1 )"
                      R"(\(edges are undirected\))");
}

TEST(BadInput, NegativeFixedDelay) {
  ExpectScenarioError(
      WithRing("delays:\n  t_m: 0.4\n  channel:\n    default: {kind: fixed, steps: -1}\n"),
      R"(^scenario\.yaml:7:35: delays\.channel\.default\.steps: must be >= 0, got -1)");
}

TEST(BadInput, NegativeDelayBound) {
  ExpectScenarioError(WithRing("delays:\n  t_m: -0.1\n"),
                      R"(^scenario\.yaml:5:8: delays\.t_m: must be >= 0, got -0\.1)");
}

TEST(BadInput, FixedDelayAboveTauM) {
  ExpectScenarioError(
      WithRing("delays:\n  t_m: 0.4\n  internal:\n    default: {kind: fixed, steps: 3}\n"),
      R"(^scenario\.yaml:7:35: delays\.internal\.default\.steps: fixed delay of 3 steps )"
      R"(exceeds tau_m = 2)");
  ExpectScenarioError(
      WithRing("delays:\n  internal:\n    per_agent: {3: {kind: fixed, steps: 1}}\n"),
      R"(^scenario\.yaml:6:41: delays\.internal\.per_agent\.3\.steps: fixed delay of 1 )"
      R"(steps exceeds tau_m = 0)");
}

TEST(BadInput, ChannelOverrideNotInBaseGraph) {
  ExpectScenarioError(
      WithRing("delays:\n  t_m: 0.4\n  channel:\n    per_link:\n      - {from: 1, to: 3, kind: "
               "uniform}\n"),
      R"(^scenario\.yaml:8:9: delays\.channel\.per_link\[0\]: channel 1 -> 3 is not a link of )"
      R"(the base graph)");
  ExpectScenarioError(
      WithRing("delays:\n  internal:\n    per_agent: {7: {kind: uniform}}\n"),
      R"(^scenario\.yaml:6:17: delays\.internal\.per_agent\.7: agent 7 does not exist)");
}

TEST(BadInput, FormationOffsetsCount) {
  ExpectScenarioError(
      WithRing("formation:\n  kind: offsets\n  offsets: [[0, 0, 0], [1, 0, 0], [2, 0, 0]]\n"),
      R"(^scenario\.yaml:6:12: formation\.offsets: expected 4 entries \(one per agent, )"
      R"(num_agents = 4\), found 3)");
  ExpectScenarioError(
      WithRing("formation: {kind: offsets}\n"),
      R"(^scenario\.yaml:4:12: formation\.offsets: required key 'offsets' is missing)");
}

TEST(BadInput, FormationOffsetWithTwoNumbers) {
  ExpectScenarioError(
      WithRing("formation:\n  kind: offsets\n  offsets:\n    - [0, 0, 0]\n    - [0, 0, 0]\n"
               "    - [1, 2]\n    - [0, 0, 0]\n"),
      R"(^scenario\.yaml:9:7: formation\.offsets\[2\]: expected 3 numbers \[x, y, z\], )"
      R"(found 2)");
  ExpectScenarioError(
      WithRing("formation: {kind: line, direction: [0, 0, 0]}\n"),
      R"(^scenario\.yaml:4:36: formation\.direction: the line direction must be non-zero)");
}

constexpr char kDeployment[] =
    "deployment:\n"
    "  - {start: [0, 0, 0], target: [10, 0, 0], velocity: [0.2, 0, 0]}\n"
    "  - {start: [0, 0, 0], target: [25, 8.66, 0], velocity: [0.5, 0.1732, 0]}\n"
    "  - {start: [0, 0, 0], target: [25, -8.66, 0], velocity: [0.5, -0.1732, 0]}\n";

TEST(BadInput, DeploymentCount) {
  ExpectScenarioError(WithRing(kDeployment),
                      R"(^scenario\.yaml:5:3: deployment: expected 4 entries \(one per agent, )"
                      R"(num_agents = 4\), found 3)");
}

TEST(BadInput, DeploymentVelocityNotTowardTarget) {
  const std::string head = WithRing(kDeployment);
  // Perpendicular to target - start.
  ExpectScenarioError(
      head + "  - {start: [0, 0, 0], target: [0, 5, 0], velocity: [0.1, 0, 0]}\n",
      R"(^scenario\.yaml:8:53: deployment\[3\]\.velocity: the velocity must point from )"
      R"(start towards target)");
  // Parallel but pointing away.
  ExpectScenarioError(
      head + "  - {start: [1, 1, 0], target: [0, 0, 0], velocity: [0.1, 0.1, 0]}\n",
      R"(deployment\[3\]\.velocity: the velocity must point from start towards target)");
  // Zero velocity with target != start, and vice versa.
  ExpectScenarioError(head + "  - {start: [0, 0, 0], target: [1, 0, 0], velocity: [0, 0, 0]}\n",
                      R"(deployment\[3\]\.velocity: a zero velocity never reaches the target)");
  ExpectScenarioError(
      head + "  - {start: [2, 0, 0], target: [2, 0, 0], velocity: [1, 0, 0]}\n",
      R"(deployment\[3\]\.velocity: target == start, so the velocity must be zero)");
  // Within the 1e-3 relative tolerance is accepted (0.1732 vs 8.66 / 50 = 0.1732 exactly, and
  // 0.17321 is 3e-5 off).
  EXPECT_NO_THROW(ParseSwarmSpec(
      head + "  - {start: [0, 0, 0], target: [25, 8.66, 0], velocity: [0.5, 0.17321, 0]}\n",
      kScenarioSource));
}

TEST(BadInput, MissingRequiredKey) {
  ExpectScenarioError("sigma: 0.2\n" + std::string(kRing),
                      R"(^scenario\.yaml:1:1: num_agents: required key 'num_agents' is missing$)");
  ExpectScenarioError(
      kHead, R"(^scenario\.yaml:1:1: edges: required key 'edges' \(or 'topology'\) is missing$)");
  ExpectScenarioError(
      "", R"(^scenario\.yaml: the document must be a map of scenario keys, found null$)");
}

// ---- Topology generators (topology: instead of edges:) ---------------------------------------

// A scenario of `num_agents` agents whose graph is `topology` (on line 3).
std::string WithTopology(int num_agents, const std::string& topology) {
  return "num_agents: " + std::to_string(num_agents) + "\nsigma: 0.2\ntopology: " + topology + "\n";
}

std::vector<int> Degrees(const SwarmSpec& spec) {
  std::vector<int> degree(static_cast<std::size_t>(spec.num_agents), 0);
  for (const core::Edge& e : spec.edges) {
    ++degree[static_cast<std::size_t>(e.i)];
    ++degree[static_cast<std::size_t>(e.j)];
  }
  return degree;
}

TEST(TopologyInScenario, RingIsThePaperRing) {
  // Given the paper's 4 agents with `topology: {kind: ring}`, then the edges are those that
  // paper_fixed.yaml lists, in its order.
  ExpectRing(ParseSwarmSpec(WithTopology(4, "{kind: ring}"), kScenarioSource));
  EXPECT_EQ(ParseSwarmSpec(WithTopology(4096, "{kind: ring}"), kScenarioSource).edges.size(),
            4096u);
}

TEST(TopologyInScenario, EachKindParses) {
  EXPECT_EQ(ParseSwarmSpec(WithTopology(6, "{kind: complete}"), kScenarioSource).edges.size(), 15u);
  // 3 x 4: 3 rows of 3 edges + 2 x 4 vertical = 17; wrapped, every row and column is a ring: 24.
  EXPECT_EQ(ParseSwarmSpec(WithTopology(12, "{kind: grid, rows: 3, cols: 4}"), kScenarioSource)
                .edges.size(),
            17u);
  EXPECT_EQ(ParseSwarmSpec(WithTopology(12, "{kind: grid, rows: 3, cols: 4, wrap: false}"),
                           kScenarioSource)
                .edges.size(),
            17u);
  EXPECT_EQ(ParseSwarmSpec(WithTopology(12, "{kind: grid, rows: 3, cols: 4, wrap: true}"),
                           kScenarioSource)
                .edges.size(),
            24u);
  const SwarmSpec regular =
      ParseSwarmSpec(WithTopology(256, "{kind: random_regular, degree: 6}"), kScenarioSource);
  EXPECT_EQ(regular.edges.size(), 768u);
  for (int d : Degrees(regular)) EXPECT_EQ(d, 6);
}

TEST(TopologyInScenario, RandomRegularSeed) {
  const auto edges_of = [](const std::string& topology) {
    std::vector<std::pair<int, int>> out;
    for (const core::Edge& e : ParseSwarmSpec(WithTopology(64, topology), kScenarioSource).edges) {
      out.emplace_back(e.i, e.j);
    }
    return out;
  };
  // The default is the benchmarks' graph seed 0x5eed0006 = 1592590342, not the scenario's seed.
  const auto by_default = edges_of("{kind: random_regular, degree: 4}");
  EXPECT_EQ(by_default, edges_of("{kind: random_regular, degree: 4, seed: 1592590342}"));
  EXPECT_NE(by_default, edges_of("{kind: random_regular, degree: 4, seed: 7}"));
  EXPECT_EQ(by_default, edges_of("{kind: random_regular, degree: 4}\nseed: 7"));
}

TEST(TopologyInScenario, ChannelOverridesSeeTheGeneratedEdges) {
  const std::string delays = "delays:\n  t_m: 0.4\n  channel:\n    per_link:\n      - ";
  const SwarmSpec spec = ParseSwarmSpec(
      WithTopology(4, "{kind: ring}") + delays + "{from: 1, to: 4, kind: fixed, steps: 1}\n",
      kScenarioSource);
  ASSERT_EQ(spec.delays.channel_per_link.size(), 1u);
  EXPECT_EQ(spec.delays.channel_per_link[0].to, 3);
  ExpectScenarioError(
      WithTopology(4, "{kind: ring}") + delays + "{from: 1, to: 3, kind: uniform}\n",
      R"(^scenario\.yaml:8:9: delays\.channel\.per_link\[0\]: channel 1 -> 3 is not a )"
      R"(link of the base graph)");
}

TEST(TopologyInScenario, ShippedScaleScenarios) {
  const SwarmSpec ring = LoadShippedScenario("scale_ring_4096.yaml");
  EXPECT_EQ(ring.num_agents, 4096);
  EXPECT_EQ(ring.edges.size(), 4096u);
  for (int d : Degrees(ring)) EXPECT_EQ(d, 2);
  const SwarmSpec regular = LoadShippedScenario("scale_random_regular_256.yaml");
  EXPECT_EQ(regular.num_agents, 256);
  EXPECT_EQ(regular.edges.size(), 768u);
  for (int d : Degrees(regular)) EXPECT_EQ(d, 6);
}

TEST(TopologyInScenario, ShippedAnalyzeBenchmarkRings) {
  // config/scale_ring_{64,256}.yaml: paper_switching.yaml on a longer ring.
  const SwarmSpec paper = LoadShippedScenario("paper_switching.yaml");
  for (const int n : {64, 256}) {
    const SwarmSpec ring = LoadShippedScenario("scale_ring_" + std::to_string(n) + ".yaml");
    EXPECT_EQ(ring.num_agents, n);
    ASSERT_EQ(ring.edges.size(), static_cast<std::size_t>(n));
    for (int d : Degrees(ring)) EXPECT_EQ(d, 2);
    EXPECT_EQ(ring.gains.k1, paper.gains.k1);
    EXPECT_EQ(ring.gains.k2, paper.gains.k2);
    EXPECT_EQ(ring.sigma_s, paper.sigma_s);
    EXPECT_EQ(ring.link.p, paper.link.p);
    EXPECT_EQ(ring.tau_m(), 0);
  }
}

TEST(TopologyInScenario, EdgesAndTopologyBothRefused) {
  ExpectScenarioError(
      WithRing("topology: {kind: ring}\n"),
      R"(^scenario\.yaml:4:11: topology: give either 'edges' or 'topology', not both$)");
}

TEST(TopologyInScenario, BadKindOrKeysRefused) {
  ExpectScenarioError(WithTopology(4, "5"),
                      R"(^scenario\.yaml:3:11: topology: expected a map, found '5')");
  ExpectScenarioError(
      WithTopology(4, "{kind: star}"),
      R"(^scenario\.yaml:3:18: topology\.kind: unknown kind 'star' \(allowed: ring, )"
      R"(complete, grid, random_regular\))");
  ExpectScenarioError(WithTopology(4, "{degree: 3}"),
                      R"(^scenario\.yaml:3:11: topology\.kind: required key 'kind' is missing$)");
  ExpectScenarioError(
      WithTopology(4, "{kind: ring, degree: 3}"),
      R"(^scenario\.yaml:3:24: topology\.degree: unknown key 'degree' for topology kind )"
      R"('ring' \(allowed: kind\))");
  ExpectScenarioError(
      WithTopology(4, "{kind: grid, rows: 2, cols: 2, seed: 1}"),
      R"(^scenario\.yaml:3:42: topology\.seed: unknown key 'seed' for topology kind 'grid' )"
      R"(\(allowed: kind, rows, cols, wrap\))");
}

TEST(TopologyInScenario, BadGridRefused) {
  ExpectScenarioError(WithTopology(4, "{kind: grid, cols: 2}"),
                      R"(^scenario\.yaml:3:11: topology\.rows: required key 'rows' is missing$)");
  ExpectScenarioError(WithTopology(4, "{kind: grid, rows: 0, cols: 2}"),
                      R"(^scenario\.yaml:3:30: topology\.rows: must be >= 1, got 0$)");
  ExpectScenarioError(
      WithTopology(4, "{kind: grid, rows: 2, cols: 2.5}"),
      R"(^scenario\.yaml:3:39: topology\.cols: expected an integer, found '2\.5'$)");
  ExpectScenarioError(
      WithTopology(4, "{kind: grid, rows: 2, cols: 2, wrap: maybe}"),
      R"(^scenario\.yaml:3:48: topology\.wrap: expected true or false, found 'maybe'$)");
  ExpectScenarioError(WithTopology(10, "{kind: grid, rows: 3, cols: 3}"),
                      R"(^scenario\.yaml:3:11: topology: grid: rows x cols = 3 x 3 = 9, but )"
                      R"(num_agents = 10$)");
}

TEST(TopologyInScenario, BadRandomRegularRefused) {
  ExpectScenarioError(
      WithTopology(64, "{kind: random_regular}"),
      R"(^scenario\.yaml:3:11: topology\.degree: required key 'degree' is missing$)");
  ExpectScenarioError(WithTopology(64, "{kind: random_regular, degree: 0}"),
                      R"(^scenario\.yaml:3:42: topology\.degree: must be >= 1, got 0$)");
  ExpectScenarioError(WithTopology(64, "{kind: random_regular, degree: 17}"),
                      R"(^scenario\.yaml:3:42: topology\.degree: must be <= 16, got 17$)");
  ExpectScenarioError(WithTopology(64, "{kind: random_regular, degree: 6, seed: -3}"),
                      R"(^scenario\.yaml:3:51: topology\.seed: expected a non-negative integer, )"
                      R"(found '-3'$)");
  ExpectScenarioError(
      WithTopology(65, "{kind: random_regular, degree: 6}"),
      R"(^scenario\.yaml:3:11: topology: random_regular: num_agents must be even \(a )"
      R"(union of perfect matchings\), got 65$)");
  ExpectScenarioError(
      WithTopology(18, "{kind: random_regular, degree: 16}"),
      R"(^scenario\.yaml:3:11: topology: random_regular: no perfect matching without a )"
      R"(repeated edge in 100000 shuffles)");
  // The complete generator's own cap (8192) equals the loader's num_agents limit, which comes
  // first.
  ExpectScenarioError(
      WithTopology(10000, "{kind: complete}"),
      R"(^scenario\.yaml:1:13: num_agents: must be <= 8192, got 10000 \(the largest )"
      R"(swarm skein supports\)$)");
}

TEST(BadInput, YamlSyntaxError) {
  ExpectScenarioError(WithRing("formation:\n  kind: offsets\n  offsets: [[0, 0, 0], [1, 0, 0]\n"),
                      R"(^scenario\.yaml:7:1: YAML syntax error: end of sequence flow not found$)");
  ExpectScenarioError("num_agents: 4\nsigma: 0.2\n  edges: []\n",
                      R"(^scenario\.yaml:3:[0-9]+: YAML syntax error: .+)");
}

TEST(BadInput, MissingFile) {
  const std::string path = kDataDir + "/does_not_exist.yaml";
  try {
    LoadSwarmSpec(path);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open scenario file: no such file");
    EXPECT_EQ(e.line(), 0);
  }
  try {
    LoadSwarmSpec(kDataDir);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("is a directory$"))) << e.what();
  }
}

TEST(ConfigErrorTest, Accessors) {
  try {
    ParseSwarmSpec("num_agents: 4\nsigma: 0.2\nedges: [[1, 9]]\n", "x.yaml");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), "x.yaml");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.column(), 13);
    EXPECT_EQ(e.key_path(), "edges[0][1]");
    EXPECT_EQ(e.reason(), "agent 9 does not exist (agent ids are 1..4)");
  }
}

}  // namespace
}  // namespace skein::config
