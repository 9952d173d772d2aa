// The agent's command line: defaults, the tick phase, and the checks against the scenario.
#include "agent/agent_options.h"

#include <gtest/gtest.h>

#include "skein/config/load.h"

namespace skein::agent {
namespace {

core::SwarmSpec Paper() {
  return config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/paper_switching_tau2.yaml");
}

AgentOptions Parse(std::vector<std::string> args) {
  CLI::App app{"t", "skein-agent"};
  AgentOptions o;
  AddAgentOptions(app, &o);
  std::reverse(args.begin(), args.end());  // CLI11 parses a reversed vector
  app.parse(args);
  return o;
}

TEST(AgentOptionsTest, DefaultsAndParsing) {
  const AgentOptions o = Parse({"--config", "x.yaml", "--id", "3"});
  EXPECT_EQ(o.id, 3);
  EXPECT_EQ(o.mode, cli::RunMode::kLockstep);
  EXPECT_EQ(o.mission_timeout_s, 60.0);
  EXPECT_EQ(o.tick_phase, "0");
  EXPECT_FALSE(o.no_netem);
  const AgentOptions r = Parse({"--config", "x.yaml", "--id", "1", "--mode", "realtime",
                                "--no-netem", "--tick-phase", "spread", "--rt-priority", "50"});
  EXPECT_EQ(r.mode, cli::RunMode::kRealtime);
  EXPECT_TRUE(r.no_netem);
  EXPECT_EQ(r.rt_priority, 50);
  EXPECT_THROW(Parse({"--id", "1"}), CLI::RequiredError);
  EXPECT_THROW(Parse({"--config", "x", "--id", "1", "--mode", "fast"}), CLI::ValidationError);
  EXPECT_THROW(Parse({"--config", "x", "--id", "1", "--mission-timeout", "-1"}),
               CLI::ValidationError);
}

TEST(AgentOptionsTest, TickPhase) {
  EXPECT_DOUBLE_EQ(ResolveTickPhase("spread", 1, 4), 0.0);
  EXPECT_DOUBLE_EQ(ResolveTickPhase("spread", 3, 4), 0.25);
  EXPECT_DOUBLE_EQ(ResolveTickPhase("spread", 64, 64), 0.5 * 63 / 64);
  EXPECT_DOUBLE_EQ(ResolveTickPhase("0.125", 1, 4), 0.125);
  for (const char* bad : {"0.5", "-0.1", "abc", "0.1x", ""}) {
    EXPECT_THROW(ResolveTickPhase(bad, 1, 4), cli::UsageError) << bad;
  }
}

TEST(AgentOptionsTest, ChecksAgainstTheScenario) {
  const core::SwarmSpec spec = Paper();
  AgentOptions o;
  o.id = 4;
  EXPECT_NO_THROW(CheckAgentOptions(o, spec));
  o.id = 5;
  EXPECT_THROW(CheckAgentOptions(o, spec), cli::UsageError);
  o.id = 0;
  EXPECT_THROW(CheckAgentOptions(o, spec), cli::UsageError);
  o.id = 1;
  o.no_netem = true;  // lockstep needs netem's clock
  EXPECT_THROW(CheckAgentOptions(o, spec), cli::UsageError);
  o.mode = cli::RunMode::kRealtime;
  EXPECT_NO_THROW(CheckAgentOptions(o, spec));
  core::SwarmSpec tight = spec;
  tight.delays.t_m_s = 0.5 * spec.sigma_s;  // a neighbour's newest sample is already too old
  EXPECT_THROW(CheckAgentOptions(o, tight), cli::UsageError);
}

}  // namespace
}  // namespace skein::agent
