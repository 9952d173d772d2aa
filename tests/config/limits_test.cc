// The loader's input limits (config/README.md, "Limits"): each hostile value that once slipped
// through (tau_m overflowing to 0, a spectral radius of -1, std::bad_alloc, a disk filled by
// steps = 1e15, positions that netem rejected at run time) is now a ConfigError at load time that
// names the file, line, column, key and the limit; values at the limits still load.

#include <climits>
#include <cmath>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "config_test_util.h"
#include "skein/config/load.h"
#include "skein/core/sample_check.h"
#include "skein/core/swarm_spec.h"

namespace skein::config {
namespace {

using testing::kDataDir;

// A valid scenario with one line replaced: `key: value` at the top level or under a section.
std::string Scenario(const std::string& extra_top = "", const std::string& t_m = "0.4",
                     const std::string& sigma = "0.2", const std::string& initial = "") {
  return "num_agents: 4\n"
         "sigma: " +
         sigma +
         "\n"
         "edges: [[1, 2], [2, 3], [3, 4], [4, 1]]\n"
         "delays:\n"
         "  t_m: " +
         t_m +
         "\n"
         "  internal: {default: {kind: uniform}}\n" +
         (initial.empty() ? "" : "initial: " + initial + "\n") + extra_top;
}

// The ConfigError of `yaml`, which must name `key` at a position and contain `text`.
void ExpectRefused(const std::string& yaml, const std::string& key, const std::string& text) {
  try {
    const core::SwarmSpec spec = ParseSwarmSpec(yaml, "s.yaml");
    ADD_FAILURE() << "accepted; tau_m = " << spec.tau_m() << ", steps = " << spec.steps << "\n"
                  << yaml;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key_path(), key) << e.what();
    EXPECT_GT(e.line(), 0) << e.what();
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("^s\\.yaml:[0-9]+:[0-9]+: "))) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos)
        << "expected '" << text << "' in: " << e.what();
  }
}

TEST(Limits, HugeDelayBoundIsRefusedInsteadOfOverflowingToZero) {
  ExpectRefused(Scenario("", "1e9"), "delays.t_m", "exceeds 32");
  ExpectRefused(Scenario("", "1e300"), "delays.t_m", "exceeds 32");
  ExpectRefused(Scenario("", "6.6"), "delays.t_m", "tau_m = ceil(t_m / sigma) = 33 steps");
}

TEST(Limits, TauMSaturatesInsteadOfOverflowing) {
  core::SwarmSpec spec;
  spec.sigma_s = 0.2;
  spec.delays.t_m_s = 1e300;
  EXPECT_EQ(spec.tau_m(), INT_MAX);
  spec.delays.t_m_s = 1e9;
  EXPECT_EQ(spec.tau_m(), INT_MAX);
  spec.delays.t_m_s = 0.4;
  spec.sigma_s = 1e-300;
  EXPECT_EQ(spec.tau_m(), INT_MAX);
  spec.sigma_s = 0.2;
  EXPECT_EQ(spec.tau_m(), 2);
}

TEST(Limits, DelayBoundAtTheLimitLoads) {
  const core::SwarmSpec spec = ParseSwarmSpec(Scenario("", "6.4"), "s.yaml");
  EXPECT_EQ(spec.tau_m(), core::kMaxTauMSteps);
}

TEST(Limits, SigmaOutsideItsRangeIsRefused) {
  ExpectRefused(Scenario("", "0", "1e-300"), "sigma", "must be >= 0.0001");
  ExpectRefused(Scenario("", "0", "1e308"), "sigma", "must be <= 10");
  ExpectRefused(Scenario("", "0", "0"), "sigma", "must be > 0");
  EXPECT_NO_THROW(ParseSwarmSpec(Scenario("", "0", "0.0001"), "s.yaml"));
  EXPECT_NO_THROW(ParseSwarmSpec(Scenario("", "0", "10"), "s.yaml"));
}

TEST(Limits, TooManyAgentsAreRefused) {
  ExpectRefused("num_agents: 30000\nsigma: 0.2\ntopology: {kind: ring}\n", "num_agents",
                "must be <= 8192");
  const core::SwarmSpec spec =
      ParseSwarmSpec("num_agents: 8192\nsigma: 0.2\ntopology: {kind: ring}\n", "s.yaml");
  EXPECT_EQ(spec.num_agents, core::kMaxAgents);
}

TEST(Limits, StepsAndOutputSizeAreBounded) {
  ExpectRefused(Scenario("steps: 1000000000000000\n"), "steps", "must be <= 100000000");
  // 4096 agents x 20000 steps: about 52 GB of CSV, over the 16 GiB cap.
  ExpectRefused("num_agents: 4096\nsigma: 0.2\ntopology: {kind: ring}\nsteps: 20000\n", "steps",
                "the cap is 16 GiB, so at most 6553 steps");
  // Without `steps` the default 1000 counts: a complete graph of 4000 agents (8 million links)
  // writes about 1 GB per step.
  ExpectRefused("num_agents: 4000\nsigma: 0.2\ntopology: {kind: complete}\n", "steps",
                "1000 steps of 4000 agents and 7998000 links");
  // The shipped 4096-agent ring (2000 steps) fits.
  EXPECT_NO_THROW(LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/scale_ring_4096.yaml"));
  core::SwarmSpec spec = ParseSwarmSpec(Scenario("steps: 10\n"), "s.yaml");
  EXPECT_EQ(core::OutputBytesPerStep(spec), 4 * 512 + 2 * 4 * 64);
  EXPECT_EQ(core::MaxSteps(spec), core::kMaxOutputBytes / 2560);
  EXPECT_LE(static_cast<double>(core::MaxSteps(spec)) *
                static_cast<double>(core::OutputBytesPerStep(spec)),
            static_cast<double>(core::kMaxOutputBytes));
}

// skein-sim --steps and skein-ground --steps replaced steps after loading, past both limits.
TEST(Limits, AStepsOptionHasTheFilesLimits) {
  core::SwarmSpec spec =
      ParseSwarmSpec("num_agents: 4096\nsigma: 0.2\ntopology: {kind: ring}\nsteps: 10\n", "s.yaml");
  OverrideSteps(6553, "--steps", &spec);
  EXPECT_EQ(spec.steps, 6553);
  for (const std::int64_t bad :
       {std::int64_t{0}, std::int64_t{6554}, std::int64_t{1000000000000000}}) {
    try {
      OverrideSteps(bad, "--steps", &spec);
      ADD_FAILURE() << bad << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.source(), "--steps");
      EXPECT_NE(e.reason().find("outside 1..6553"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(spec.steps, 6553);  // a refused value changes nothing
}

TEST(Limits, PositionsAndVelocitiesAreBounded) {
  ExpectRefused(Scenario("", "0", "0.2", "{kind: random, position_range: 2e6}"),
                "initial.position_range", "must be <= 100000");
  ExpectRefused(Scenario("", "0", "0.2", "{kind: random, velocity_range: 1e300}"),
                "initial.velocity_range", "must be <= 1000");
  ExpectRefused(Scenario("", "0", "0.2",
                         "{kind: explicit, positions: [[0, 0, 0], [1, 0, 0], [2e5, 0, 0], [3, 0, "
                         "0]]}"),
                "initial.positions[2][0]", "positions are limited to 100000 m");
  ExpectRefused(Scenario("formation: {kind: offsets, offsets: [[0, 0, 0], [0, 0, 0], [0, 0, 0], "
                         "[0, -1e300, 0]]}\n"),
                "formation.offsets[3][1]", "must be >= -100000");
  ExpectRefused(Scenario("formation: {kind: circle_consistent, radius: 1e6}\n"), "formation.radius",
                "must be <= 100000");
  ExpectRefused(Scenario("formation: {kind: line, spacing: 1e5}\n"), "formation.spacing", "m long");
  ExpectRefused(Scenario("deployment:\n"
                         "  - {start: [0, 0, 0], target: [1e6, 0, 0], velocity: [1, 0, 0]}\n"
                         "  - {start: [0, 0, 0], target: [0, 0, 0], velocity: [0, 0, 0]}\n"
                         "  - {start: [0, 0, 0], target: [0, 0, 0], velocity: [0, 0, 0]}\n"
                         "  - {start: [0, 0, 0], target: [0, 0, 0], velocity: [0, 0, 0]}\n"),
                "deployment[0].target[0]", "must be <= 100000");
  ExpectRefused(Scenario("deployment:\n"
                         "  - {start: [0, 0, 0], target: [1e4, 0, 0], velocity: [1e-6, 0, 0]}\n"
                         "  - {start: [0, 0, 0], target: [0, 0, 0], velocity: [0, 0, 0]}\n"
                         "  - {start: [0, 0, 0], target: [0, 0, 0], velocity: [0, 0, 0]}\n"
                         "  - {start: [0, 0, 0], target: [0, 0, 0], velocity: [0, 0, 0]}\n"),
                "deployment[0].velocity", "a deployment may take at most");
  ExpectRefused(Scenario("divergence_threshold: 1e9\n"), "divergence_threshold",
                "must be <= 100000");
  ExpectRefused(Scenario("gains: {k1: 1e300, k2: 0.13}\n"), "gains.k1", "gains are limited");
}

TEST(Limits, DeploymentPlanInputsAreBounded) {
  const std::string targets = "  targets: [[1, 0, 0], [2, 0, 0], [3, 0, 0], [4, 0, 0]]\n";
  ExpectRefused(Scenario("deployment_plan:\n  case: independent\n  assign: false\n" + targets +
                         "  speed: 1e6\n"),
                "deployment_plan.speed", "velocities are limited to 1000 m/s");
  ExpectRefused(Scenario("deployment_plan:\n  case: independent\n  assign: false\n" + targets +
                         "  duration: 1e300\n"),
                "deployment_plan.duration", "must be <= 1e+07");
  ExpectRefused(Scenario("deployment_plan:\n  case: independent\n  assign: false\n" + targets +
                         "  profile: {kind: trapezoid, a_max: 1e300}\n"),
                "deployment_plan.profile.a_max", "accelerations are limited");
  ExpectRefused(Scenario("deployment_plan:\n  case: independent\n  assign: false\n"
                         "  targets: [[1, 0, 0], [2, 0, 0], [3, 0, 0], [4e9, 0, 0]]\n"
                         "  speed: 1\n"),
                "deployment_plan.targets[3][0]", "must be <= 100000");
}

// What the loader accepts, every process's sample check accepts: the initial states of the edge
// case (position_range at its limit) pass CheckSample with the default limits and with
// SampleLimitsFor(spec).
TEST(Limits, InitialStatesAtThePositionLimitPassTheSampleCheck) {
  const core::SwarmSpec spec = LoadSwarmSpec(kDataDir + "/limits_good_edge.yaml");
  EXPECT_DOUBLE_EQ(spec.initial.position_range_m, core::kMaxCoordinateM);
  EXPECT_EQ(spec.tau_m(), core::kMaxTauMSteps);
  const core::SampleLimits derived = core::SampleLimitsFor(spec);
  EXPECT_EQ(derived.num_agents, spec.num_agents);
  EXPECT_EQ(derived.tau_m, spec.tau_m());
  EXPECT_GE(derived.max_abs_position_m, core::SampleLimits{}.max_abs_position_m);
  EXPECT_GE(derived.max_abs_velocity_mps, core::SampleLimits{}.max_abs_velocity_mps);
  core::AgentState worst;
  worst.pos = {core::kMaxCoordinateM, -core::kMaxCoordinateM, core::kMaxCoordinateM};
  worst.vel = {core::kMaxSpeedMps, 0, 0};
  for (const core::SampleLimits& limits : {derived, [&] {
                                             core::SampleLimits d;
                                             d.num_agents = spec.num_agents;
                                             d.tau_m = spec.tau_m();
                                             return d;
                                           }()}) {
    EXPECT_EQ(core::CheckSample(limits, 1, 1, 0, 0, worst), core::SampleVerdict::kAccepted);
  }
}

TEST(Limits, EveryBadLimitsFileInTestDataIsRefused) {
  for (const char* f : {"limits_bad_t_m_huge", "limits_bad_tau_m_33", "limits_bad_sigma_tiny",
                        "limits_bad_sigma_huge", "limits_bad_num_agents", "limits_bad_steps",
                        "limits_bad_output_size", "limits_bad_position_range"}) {
    EXPECT_THROW(LoadSwarmSpec(kDataDir + "/" + f + ".yaml"), ConfigError) << f;
  }
}

// yaml-cpp 0.7's LoadAll never returned on a stray ',' (found by tests/fuzz): every loader hung,
// allocating without bound. Now a refusal, at once.
TEST(Limits, AStrayCommaIsRefusedNotAHang) {
  for (const char* text : {",", "# comment\n,#)\n", "name: x\n,\n"}) {
    EXPECT_THROW(ParseSwarmSpec(text, "s.yaml"), ConfigError) << text;
  }
}

}  // namespace
}  // namespace skein::config
