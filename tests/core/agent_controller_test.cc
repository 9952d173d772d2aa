// N independent AgentControllers fed by a netem-like relay (NetworkProcess + per-agent histories)
// must reproduce the reference simulator bit for bit: the in-process twin of the lockstep test.

#include "skein/core/agent_controller.h"

#include <gtest/gtest.h>

#include "paper_spec.h"
#include "skein/core/link_relay.h"
#include "skein/core/simulator.h"

namespace skein::core {
namespace {

std::vector<std::vector<AgentState>> RunDistributed(const SwarmSpec& spec) {
  const Topology topo(spec.num_agents, spec.edges);
  NetworkProcess net(spec, topo);
  std::vector<AgentController> agents;
  LinkRelay relay(topo, spec.tau_m());
  const std::vector<std::uint8_t> live(spec.num_agents, 1);
  for (int i = 0; i < spec.num_agents; ++i) {
    agents.emplace_back(spec, i);
    relay.Put(i, 0, agents[i].state());
  }
  std::vector<std::vector<AgentState>> out;
  NetworkRealization r;
  std::vector<Delivery> deliveries;
  for (std::int64_t t = 0; t < spec.steps; ++t) {
    net.Draw(t, &r);
    relay.Deliveries(t, r, live, &deliveries);
    std::vector<AgentState> now;
    for (int i = 0; i < spec.num_agents; ++i) {
      std::vector<NeighbourSample> samples;
      for (const Delivery& d : deliveries) {
        if (d.dst == i) samples.push_back({d.src, d.sample_step, d.state});
      }
      agents[i].Step(samples);
    }
    for (int i = 0; i < spec.num_agents; ++i) {
      relay.Put(i, t + 1, agents[i].state());
      now.push_back(agents[i].state());
    }
    out.push_back(now);
  }
  return out;
}

void ExpectBitIdentical(const SwarmSpec& spec) {
  const auto distributed = RunDistributed(spec);
  Simulator sim(spec);
  for (std::int64_t t = 0; t < spec.steps; ++t) {
    sim.Step();
    for (int i = 0; i < spec.num_agents; ++i) {
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(sim.states()[i].pos[a], distributed[t][i].pos[a]) << "t " << t << " agent " << i;
        ASSERT_EQ(sim.states()[i].vel[a], distributed[t][i].vel[a]) << "t " << t << " agent " << i;
      }
    }
  }
}

TEST(AgentControllerTest, ReproducesTheSimulatorBitForBit) {
  SwarmSpec spec = testing::PaperSpec(0.7, 0.4);
  spec.steps = 600;
  ExpectBitIdentical(spec);
}

TEST(AgentControllerTest, ReproducesTheSimulatorDelayCompensated) {
  SwarmSpec spec = testing::PaperSpec(0.7, 0.6);
  spec.delay_compensated = true;
  spec.steps = 600;
  ExpectBitIdentical(spec);
}

TEST(AgentControllerTest, RejectsABadIndex) {
  EXPECT_THROW(AgentController(testing::PaperSpec(), 4), std::invalid_argument);
}

}  // namespace
}  // namespace skein::core
