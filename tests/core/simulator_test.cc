#include "skein/core/simulator.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "paper_spec.h"
#include "skein/core/lyapunov.h"
#include "skein/core/topology_generator.h"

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

// ---- Threaded step, ensemble and the shared error terms: bit for bit.

// A scenario for the bit-exactness tests: N agents on `graph`, uniform or fixed delays, Bernoulli
// or Gilbert-Elliott failures, compensation on or off.
struct Scenario {
  std::string name;
  int n = 1200;
  TopologyGeneratorSpec::Kind graph = TopologyGeneratorSpec::Kind::kRing;
  bool uniform_delays = true;
  bool gilbert_elliott = false;
  bool compensated = false;
  double t_m_s = 0.4;
};

SwarmSpec MakeScenario(const Scenario& sc) {
  SwarmSpec s = testing::PaperSpec(0.7, sc.t_m_s);
  s.num_agents = sc.n;
  TopologyGeneratorSpec g;
  g.kind = sc.graph;
  if (sc.graph == TopologyGeneratorSpec::Kind::kGrid) {
    g.rows = 30;
    g.cols = sc.n / 30;
    g.wrap = true;
  }
  s.edges = GenerateEdges(sc.n, g);
  s.initial.kind = InitialStateSpec::Kind::kRandom;
  s.initial.position_range_m = 5.0;
  s.initial.velocity_range_mps = 1.0;
  if (!sc.uniform_delays) {
    s.delays.internal_default = {DelaySpec::Kind::kFixed, 1};
    s.delays.channel_default = {DelaySpec::Kind::kFixed, s.tau_m()};
    s.delays.channel_per_link = {{s.edges[3].i, s.edges[3].j, {DelaySpec::Kind::kUniform, 0}}};
  }
  if (sc.gilbert_elliott) {
    s.link.kind = LinkModelSpec::Kind::kGilbertElliott;
    s.link.p_good = 0.9;
    s.link.p_bad = 0.2;
    s.link.good_to_bad = 0.1;
    s.link.bad_to_good = 0.3;
  }
  s.delay_compensated = sc.compensated;
  return s;
}

// The bits of one step's view: every state, input, link, delay and reference.
std::string ViewBits(const StepView& v) {
  std::string out;
  const auto put = [&](const void* p, std::size_t bytes) {
    out.append(static_cast<const char*>(p), bytes);
  };
  put(v.states.data(), v.states.size_bytes());
  put(v.inputs.data(), v.inputs.size_bytes());
  put(v.refs.data(), v.refs.size_bytes());
  put(v.network->link_alive.data(), v.network->link_alive.size());
  put(v.network->internal_delay.data(), v.network->internal_delay.size() * sizeof(int));
  put(v.network->channel_delay.data(), v.network->channel_delay.size() * sizeof(int));
  return out;
}

class SimulatorBitExactTest : public ::testing::TestWithParam<Scenario> {};

TEST_P(SimulatorBitExactTest, ThreadedStepEqualsSerialStep) {
  const SwarmSpec spec = MakeScenario(GetParam());
  Simulator serial(spec);
  Simulator two(spec, {.threads = 2});
  Simulator three(spec, {.threads = 3});
  for (int t = 0; t < 40; ++t) {
    const std::string want = ViewBits(serial.Step());
    ASSERT_EQ(ViewBits(two.Step()), want) << "2 threads, step " << t;
    ASSERT_EQ(ViewBits(three.Step()), want) << "3 threads, step " << t;
  }
}

TEST_P(SimulatorBitExactTest, EnsembleReplicaEqualsItsOwnSimulator) {
  const SwarmSpec spec = MakeScenario(GetParam());
  const std::vector<std::uint64_t> seeds = {spec.seed, 7, 12345};
  EnsembleSimulator serial(spec, seeds);
  EnsembleSimulator threaded(spec, seeds, {.threads = 2});
  std::vector<std::unique_ptr<Simulator>> alone;
  for (const std::uint64_t seed : seeds) {
    SwarmSpec s = spec;
    s.seed = seed;
    alone.push_back(std::make_unique<Simulator>(s));
  }
  for (int t = 0; t < 25; ++t) {
    const std::span<const StepView> a = serial.Step();
    const std::span<const StepView> b = threaded.Step();
    ASSERT_EQ(a.size(), seeds.size());
    for (std::size_t r = 0; r < seeds.size(); ++r) {
      const std::string want = ViewBits(alone[r]->Step());
      ASSERT_EQ(ViewBits(a[r]), want) << "replica " << r << " step " << t;
      ASSERT_EQ(ViewBits(b[r]), want) << "replica " << r << " step " << t << " (2 threads)";
    }
  }
  EXPECT_NE(serial.states(0)[0].pos[0], serial.states(1)[0].pos[0]);  // the seeds differ
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios, SimulatorBitExactTest,
    ::testing::Values(Scenario{.name = "ring"},
                      Scenario{.name = "ring_compensated", .compensated = true},
                      Scenario{.name = "regular6",
                               .graph = TopologyGeneratorSpec::Kind::kRandomRegular},
                      Scenario{.name = "regular6_ge_compensated",
                               .graph = TopologyGeneratorSpec::Kind::kRandomRegular,
                               .gilbert_elliott = true,
                               .compensated = true},
                      Scenario{.name = "grid_fixed_delays",
                               .graph = TopologyGeneratorSpec::Kind::kGrid,
                               .uniform_delays = false},
                      Scenario{.name = "ring_long_delays", .n = 1030, .t_m_s = 2.4},
                      Scenario{.name = "ring_no_delay", .n = 2048, .t_m_s = 0.0},
                      Scenario{.name = "small", .n = 10, .compensated = true}),
    [](const ::testing::TestParamInfo<Scenario>& p) { return p.param.name; });

// An independent step written the plain way: full state history, the draws of NetworkProcess,
// CalcControlInput over the alive neighbours (controller.h, as the agents call it) and StepModel.
// The simulator shares error terms between neighbours; this one makes every term from its
// sample, so agreement checks that sharing changed no bit. Besides the 9-agent complete graph, a
// 600-agent random 6-regular one (neighbours far apart in index, and many steps' terms shared) and
// a 9-agent ring with tau_m = 12, which the simulator steps with terms made per neighbour.
TEST(SimulatorTest, EqualsAPlainStepBitForBit) {
  enum class Layout { kComplete, kScattered, kLongDelays };
  for (const Layout layout : {Layout::kComplete, Layout::kScattered, Layout::kLongDelays}) {
    for (const bool compensated : {false, true}) {
      for (const bool ge : {false, true}) {
        const int agents = layout == Layout::kScattered ? 600 : 9;
        Scenario sc{.name = "plain",
                    .n = agents,
                    .gilbert_elliott = ge,
                    .compensated = compensated,
                    .t_m_s = layout == Layout::kLongDelays ? 2.4 : 0.4};
        SwarmSpec spec = MakeScenario(sc);
        switch (layout) {
          case Layout::kComplete:
            spec.edges = GenerateEdges(agents, {.kind = TopologyGeneratorSpec::Kind::kComplete});
            break;
          case Layout::kScattered:
            spec.edges = GenerateEdges(
                agents, {.kind = TopologyGeneratorSpec::Kind::kRandomRegular, .degree = 6});
            break;
          case Layout::kLongDelays:
            spec.edges = GenerateEdges(agents, {.kind = TopologyGeneratorSpec::Kind::kRing});
            break;
        }
        const int n = spec.num_agents, tau_m = spec.tau_m();
        const Topology topo(n, spec.edges);
        NetworkProcess net(spec, topo);
        const ReferenceModel ref(spec);
        std::vector<std::vector<AgentState>> history{MakeInitialStates(spec)};  // history[t]
        const auto state_at = [&](std::int64_t s, int i) {
          return history[static_cast<std::size_t>(std::max<std::int64_t>(s, 0))][i];
        };
        Simulator sim(spec);
        NetworkRealization r;
        for (std::int64_t t = 0; t < 60; ++t) {
          net.Draw(t, &r);
          std::vector<AgentState> next(n);
          std::vector<Vec3> inputs(n);
          for (int i = 0; i < n; ++i) {
            const int tau_ii = r.internal_delay[i];
            const ControlSample self{state_at(t - tau_ii, i),
                                     ref.At(i, compensated ? t - tau_ii : t)};
            std::vector<ControlSample> nbs;
            for (int k = 0; k < topo.degree(i); ++k) {
              const int j = topo.neighbours_begin(i)[k];
              const int e = topo.neighbour_edges_begin(i)[k];
              if (!r.link_alive[e]) continue;
              const int tau_ji = r.channel_delay[Topology::ChannelId(e, j, i)];
              ASSERT_LE(tau_ji, tau_m);
              nbs.push_back({state_at(t - tau_ji, j), ref.At(j, compensated ? t - tau_ji : t)});
            }
            const Vec3 ff = ref.Feedforward(ref.At(i, t), ref.At(i, t + 1));
            inputs[i] = CalcControlInput(spec.gains, self, nbs, ff);
            next[i] = StepModel(history.back()[i], inputs[i], spec.sigma_s);
          }
          const StepView& v = sim.Step();
          for (int i = 0; i < n; ++i) {
            ASSERT_EQ(std::memcmp(&v.inputs[i], &inputs[i], sizeof(Vec3)), 0)
                << "t " << t << " agent " << i << " compensated " << compensated << " ge " << ge
                << ": " << v.inputs[i][0] << " vs " << inputs[i][0] << ", " << v.inputs[i][1]
                << " vs " << inputs[i][1] << ", " << v.inputs[i][2] << " vs " << inputs[i][2];
          }
          history.push_back(next);
          ASSERT_EQ(std::memcmp(sim.states().data(), next.data(), n * sizeof(AgentState)), 0);
        }
      }
    }
  }
}

// DrawPart over any number of parts gives Draw()'s bits, and Draw() gives the per-entity
// DelayModel values (uniform and fixed laws mixed).
TEST(SimulatorTest, NetworkDrawsInPartsEqualTheWholeDraw) {
  SwarmSpec spec = MakeScenario({.name = "parts", .n = 301, .uniform_delays = false});
  spec.delays.internal_per_agent.resize(301);
  spec.delays.internal_per_agent[5] = DelaySpec{DelaySpec::Kind::kUniform, 0};
  const Topology topo(spec.num_agents, spec.edges);
  NetworkProcess whole(spec, topo), parted(spec, topo);
  const DelayModel delays(spec.delays, topo, spec.tau_m());
  NetworkRealization a, b;
  for (std::int64_t t = 0; t < 5; ++t) {
    whole.Draw(t, &a);
    parted.BeginDraw(t, &b);
    for (int k = 4; k >= 0; --k) parted.DrawPart(k, 5, &b);
    EXPECT_EQ(a.link_alive, b.link_alive);
    EXPECT_EQ(a.internal_delay, b.internal_delay);
    EXPECT_EQ(a.channel_delay, b.channel_delay);
    const StepKey key = MakeStepKey(spec.seed, t);
    for (int i = 0; i < spec.num_agents; ++i) {
      ASSERT_EQ(a.internal_delay[i], delays.InternalDelay(key, i)) << i;
    }
    for (int e = 0; e < topo.num_edges(); ++e) {
      const Edge& ed = topo.edges()[e];
      const int c = Topology::ChannelId(e, ed.j, ed.i);
      ASSERT_EQ(a.channel_delay[c], delays.ChannelDelay(key, c, ed.j, ed.i)) << e;
      const double u = ToUnit(Draw(key, DrawStream::kLinkSurvival, LinkEntity(ed.i, ed.j)));
      ASSERT_EQ(a.link_alive[e] != 0, u < spec.link.p) << e;
    }
  }
}

TEST(LyapunovEnsembleTest, ExponentIsTheSameForAnyThreadCount) {
  SwarmSpec spec = testing::PaperSpec(0.7, 0.4);
  const Topology topo(spec.num_agents, spec.edges);
  const LyapunovEstimate one = EstimateLyapunovExponent(spec, topo, 5, 400, 3, {}, 1);
  const LyapunovEstimate two = EstimateLyapunovExponent(spec, topo, 5, 400, 3, {}, 2);
  const LyapunovEstimate three = EstimateLyapunovExponent(spec, topo, 5, 400, 3, {}, 3);
  EXPECT_EQ(std::memcmp(&one.exponent, &two.exponent, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&one.ci95, &two.ci95, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&one.exponent, &three.exponent, sizeof(double)), 0);
  EXPECT_GT(one.ci95, 0.0);  // the runs differ
}

}  // namespace
}  // namespace skein::core
