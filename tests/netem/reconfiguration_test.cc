// netem's runtime reconfiguration: each kind of change, out-of-range values refused (never
// capped), and refusals that change nothing and leave later changes working.
#include "netem/reconfiguration.h"

#include <gtest/gtest.h>

#include <cmath>

#include "skein/config/load.h"

namespace skein::netem {
namespace {

class ReconfigurationTest : public ::testing::Test {
 protected:
  ReconfigurationTest()
      : settings_{
            config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/paper_switching_tau2.yaml"),
            0.4} {}
  ReconfigurationResult Apply(const config::NetemChange& c) {
    return ApplyNetemChange(c, &settings_);
  }
  void ExpectUnchanged() const {
    const NetworkSettings fresh{
        config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/paper_switching_tau2.yaml"), 0.4};
    EXPECT_EQ(settings_.spec.link.p, fresh.spec.link.p);
    EXPECT_EQ(settings_.spec.edges.size(), fresh.spec.edges.size());
    EXPECT_EQ(settings_.spec.delays.t_m_s, fresh.spec.delays.t_m_s);
    EXPECT_EQ(settings_.drop_above_s, fresh.drop_above_s);
  }
  NetworkSettings settings_;
};

TEST_F(ReconfigurationTest, LinkSurvival) {
  config::NetemChange c;
  c.p = 0.25;
  const ReconfigurationResult r = Apply(c);
  EXPECT_TRUE(r.applied) << r.refusal;
  EXPECT_EQ(settings_.spec.link.kind, core::LinkModelSpec::Kind::kBernoulli);
  EXPECT_EQ(settings_.spec.link.p, 0.25);
  EXPECT_NE(r.description.find("p = 0.25"), std::string::npos) << r.description;
}

TEST_F(ReconfigurationTest, DelayLawAndItsBound) {
  config::NetemChange c;
  c.tau_max_steps = 3;
  ASSERT_TRUE(Apply(c).applied);
  EXPECT_EQ(settings_.spec.delays.internal_default.kind, core::DelaySpec::Kind::kUniform);
  EXPECT_EQ(settings_.spec.delays.channel_default.kind, core::DelaySpec::Kind::kUniform);
  EXPECT_DOUBLE_EQ(settings_.spec.delays.t_m_s, 3 * 0.2);
  EXPECT_EQ(settings_.spec.tau_m(), 3);
  EXPECT_EQ(RunningConfig(settings_).tau_max_steps, 3);
  c.tau_max_steps = 32;  // netem's whole history
  ASSERT_TRUE(Apply(c).applied);
  // Beyond the history: refused, not capped (it was silently capped to 32).
  c.tau_max_steps = 1000;
  const ReconfigurationResult r = Apply(c);
  EXPECT_FALSE(r.applied);
  EXPECT_NE(r.refusal.find("tau_max"), std::string::npos) << r.refusal;
  EXPECT_EQ(settings_.spec.tau_m(), 32);
}

TEST_F(ReconfigurationTest, DropBoundAndLinks) {
  config::NetemChange c;
  c.t_m_s = 1.0;
  c.links = std::vector<core::Edge>{{0, 1}, {1, 2}};
  ASSERT_TRUE(Apply(c).applied);
  EXPECT_EQ(settings_.drop_above_s, 1.0);
  ASSERT_EQ(settings_.spec.edges.size(), 2u);
  EXPECT_EQ(settings_.spec.edges[1].j, 2);
}

TEST_F(ReconfigurationTest, RefusalsChangeNothing) {
  for (const double p : {-0.1, 2.0, std::nan("")}) {
    config::NetemChange c;
    c.p = p;
    EXPECT_FALSE(Apply(c).applied) << p;
  }
  config::NetemChange c;
  c.t_m_s = -1;
  EXPECT_FALSE(Apply(c).applied);
  c.t_m_s = INFINITY;
  EXPECT_FALSE(Apply(c).applied);
  c = {};
  c.tau_max_steps = -2;
  EXPECT_FALSE(Apply(c).applied);
  // A valid p together with links outside the swarm: refused as a whole.
  c = {};
  c.p = 0.1;
  c.links = std::vector<core::Edge>{{0, 998}};
  const ReconfigurationResult r = Apply(c);
  EXPECT_FALSE(r.applied);
  EXPECT_NE(r.refusal.find("links"), std::string::npos) << r.refusal;
  c.links = std::vector<core::Edge>{{0, 1}, {1, 0}};  // duplicate
  EXPECT_FALSE(Apply(c).applied);
  c.links = std::vector<core::Edge>{{2, 2}};  // self-loop
  EXPECT_FALSE(Apply(c).applied);
  ExpectUnchanged();
}

// A refused link list must not stick: every later change was refused too, and the swarm stayed
// partitioned.
TEST_F(ReconfigurationTest, ARefusedChangeLeavesLaterChangesWorking) {
  config::NetemChange bad;
  bad.links = std::vector<core::Edge>{{0, 998}};
  const ReconfigurationResult r = Apply(bad);
  EXPECT_FALSE(r.applied);
  EXPECT_NE(r.refusal.find("not in the swarm of 4"), std::string::npos) << r.refusal;
  ExpectUnchanged();
  config::NetemChange good;
  good.p = 0.7;
  EXPECT_TRUE(Apply(good).applied);
  EXPECT_EQ(RunningConfig(settings_).p, 0.7);
  EXPECT_EQ(RunningConfig(settings_).links.size(), 4u);
}

}  // namespace
}  // namespace skein::netem
