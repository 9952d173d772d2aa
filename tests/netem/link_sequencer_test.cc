// LinkSequencer: the same draws as a fresh core::NetworkProcess would give, with Bernoulli links
// drawn by absolute step and Gilbert–Elliott chains restarting at a rebuild.
#include "netem/link_sequencer.h"

#include <gtest/gtest.h>

#include "skein/config/load.h"

namespace skein::netem {
namespace {

core::SwarmSpec Paper() {
  return config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/paper_switching_tau2.yaml");
}
core::SwarmSpec GilbertElliott() {
  core::SwarmSpec s = Paper();
  s.link = {core::LinkModelSpec::Kind::kGilbertElliott, 1.0, 0.95, 0.2, 0.1, 0.3};
  return s;
}

void ExpectSame(const core::NetworkRealization& a, const core::NetworkRealization& b,
                std::int64_t step) {
  EXPECT_EQ(a.link_alive, b.link_alive) << "step " << step;
  EXPECT_EQ(a.channel_delay, b.channel_delay) << "step " << step;
  EXPECT_EQ(a.internal_delay, b.internal_delay) << "step " << step;
}

TEST(LinkSequencerTest, BernoulliDrawsByAbsoluteStepAcrossARebuild) {
  core::SwarmSpec spec = Paper();
  LinkSequencer seq(spec);
  const core::Topology topo(spec.num_agents, spec.edges);
  core::NetworkProcess reference(spec, topo);
  core::NetworkRealization got, want;
  for (std::int64_t t = 0; t < 40; ++t) {
    seq.Draw(t, &got);
    reference.Draw(t, &want);
    ExpectSame(got, want, t);
    EXPECT_EQ(got.step, t);
  }
  core::SwarmSpec changed = spec;
  changed.link.p = 0.3;
  seq.Rebuild(changed, 40);
  core::NetworkProcess reference2(changed, topo);
  int alive = 0, total = 0;
  for (std::int64_t t = 40; t < 400; ++t) {
    seq.Draw(t, &got);
    reference2.Draw(t, &want);  // counter-based: step t, not t - 40
    ExpectSame(got, want, t);
    for (auto a : got.link_alive) alive += a;
    total += static_cast<int>(got.link_alive.size());
  }
  EXPECT_NEAR(static_cast<double>(alive) / total, 0.3, 0.06);  // the change took effect
}

TEST(LinkSequencerTest, GilbertElliottChainsStepInOrderAndRestartAtARebuild) {
  const core::SwarmSpec spec = GilbertElliott();
  LinkSequencer seq(spec);
  const core::Topology topo(spec.num_agents, spec.edges);
  core::NetworkProcess reference(spec, topo);
  core::NetworkRealization got, want;
  for (std::int64_t t = 0; t < 10; ++t) {
    seq.Draw(t, &got);
    reference.Draw(t, &want);
    ExpectSame(got, want, t);
  }
  // Steps 10..14 skipped: the chain is stepped through them, so step 15 is the chain's step 15.
  seq.Draw(15, &got);
  for (std::int64_t t = 10; t <= 15; ++t) reference.Draw(t, &want);
  ExpectSame(got, want, 15);
  EXPECT_EQ(got.step, 15);
  // A rebuild at step 16 starts new chains: step 16 + k is the new chain's step k.
  seq.Rebuild(spec, 16);
  core::NetworkProcess fresh(spec, topo);
  for (std::int64_t k = 0; k < 20; ++k) {
    seq.Draw(16 + k, &got);
    fresh.Draw(k, &want);
    ExpectSame(got, want, 16 + k);
    EXPECT_EQ(got.step, 16 + k);
  }
}

TEST(LinkSequencerTest, ABadGraphIsRefusedAndTheOldOneKept) {
  const core::SwarmSpec spec = Paper();
  LinkSequencer seq(spec);
  core::SwarmSpec bad = spec;
  bad.edges.push_back({0, 0});
  EXPECT_THROW(seq.Rebuild(bad, 5), std::invalid_argument);
  EXPECT_EQ(seq.topology().num_edges(), 4);
  core::NetworkRealization got;
  seq.Draw(5, &got);
  EXPECT_EQ(got.link_alive.size(), 4u);
}

}  // namespace
}  // namespace skein::netem
