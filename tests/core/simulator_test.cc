#include "skein/core/simulator.h"

#include <gtest/gtest.h>

#include "paper_spec.h"

namespace skein::core {
namespace {

std::vector<AgentState> RunStates(const SwarmSpec& spec) {
  Simulator sim(spec);
  for (std::int64_t t = 0; t < spec.steps; ++t) sim.Step();
  return sim.states();
}

TEST(SimulatorTest, SameSeedSameTrajectoryBitForBit) {
  SwarmSpec spec = testing::PaperSpec(0.7, 0.4);
  spec.steps = 500;
  const auto a = RunStates(spec), b = RunStates(spec);
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a[i].pos[k], b[i].pos[k]);
      EXPECT_EQ(a[i].vel[k], b[i].vel[k]);
    }
  }
  spec.seed += 1;
  const auto c = RunStates(spec);
  EXPECT_NE(a[0].pos[0], c[0].pos[0]);
}

TEST(SimulatorTest, LinkSurvivalMatchesP) {
  SwarmSpec spec = testing::PaperSpec(0.7);
  spec.steps = 20000;
  const SimulationSummary s = RunSimulation(spec);
  // 80000 Bernoulli(0.7) draws: standard error 0.0016.
  EXPECT_NEAR(s.links_alive_fraction, 0.7, 0.008);
}

TEST(SimulatorTest, DelaysAreUsedAsDrawn) {
  // Given one link with a fixed channel delay of 2 and internal delay 1, when we record xi(t),
  // then agent 1's input at step t is u = -s(xi_1(t-1)) + (s(xi_0(t-2)) - s(xi_1(t-1))) with
  // s = k1 x + k2 v (static formation at 0), and xi(t < 0) = xi(0).
  SwarmSpec spec;
  spec.num_agents = 2;
  spec.sigma_s = 0.2;
  spec.edges = {{0, 1}};
  spec.delays.t_m_s = 0.4;
  spec.delays.channel_default = {DelaySpec::Kind::kFixed, 2};
  spec.delays.internal_default = {DelaySpec::Kind::kFixed, 1};
  spec.formation.kind = FormationSpec::Kind::kOffsets;
  spec.formation.offsets = {{0, 0, 0}, {0, 0, 0}};
  spec.initial.kind = InitialStateSpec::Kind::kExplicit;
  spec.initial.positions = {{1, 0, 0}, {0, -2, 0}};
  spec.steps = 8;
  Simulator sim(spec);
  std::vector<AgentState> x0, x1;
  std::vector<Vec3> u1;
  for (int t = 0; t < 8; ++t) {
    const StepView& v = sim.Step();
    x0.push_back(v.states[0]);
    x1.push_back(v.states[1]);
    u1.push_back(v.inputs[1]);
  }
  const auto s = [&](const AgentState& a, int k) { return 0.08 * a.pos[k] + 0.13 * a.vel[k]; };
  for (int t = 0; t < 8; ++t) {
    const AgentState& self = x1[std::max(0, t - 1)];
    const AgentState& nb = x0[std::max(0, t - 2)];
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(u1[t][k], -s(self, k) + (s(nb, k) - s(self, k)), 1e-15) << "t " << t;
    }
  }
}

TEST(SimulatorTest, DivergenceIsDetected) {
  SwarmSpec spec = testing::PaperSpec(1.0);
  spec.gains = {0.08, 3.0};  // outside the Jury region: k2 > 2/(sigma lambda) + sigma k1 / 2
  spec.steps = 2000;
  const SimulationSummary s = RunSimulation(spec);
  EXPECT_TRUE(s.diverged);
  EXPECT_GE(s.divergence_step, 0);
}

}  // namespace
}  // namespace skein::core
