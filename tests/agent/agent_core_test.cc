// AgentCore: a whole swarm of AgentCores fed through the wire conversions by a netem-like relay
// reproduces the reference simulator bit for bit (lockstep); samples it refuses are counted and
// never used, yet count as arrived; the realtime tick uses what the ageing rule allows.
#include "agent/agent_core.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <random>

#include "skein/config/load.h"
#include "skein/core/link_relay.h"
#include "skein/core/simulator.h"
#include "skein/dds/convert.h"
#include "skein/dds/participant.h"
#include "skeinPubSubTypes.h"

namespace skein::agent {
namespace {

core::SwarmSpec Paper(std::int64_t steps) {
  core::SwarmSpec spec =
      config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/paper_switching_tau2.yaml");
  spec.steps = steps;
  return spec;
}

// What a relayed delivery looks like after the round trip through the generated wire type.
dds::RelayedSample OverTheWire(const core::Delivery& d, std::int64_t t) {
  return dds::FromMsg(dds::MakeLinkSample(d, t, d.delay_steps * 0.2, 0));
}

TEST(AgentCoreTest, LockstepSwarmEqualsTheSimulatorBitForBit) {
  for (const bool compensated : {false, true}) {
    core::SwarmSpec spec = Paper(300);
    spec.delay_compensated = compensated;
    const core::Topology topo(spec.num_agents, spec.edges);
    core::NetworkProcess net(spec, topo);
    core::LinkRelay relay(topo, spec.tau_m());
    const std::vector<std::uint8_t> live(spec.num_agents, 1);
    std::deque<AgentCore> agents;  // not movable
    for (int i = 0; i < spec.num_agents; ++i) {
      agents.emplace_back(spec, i + 1);
      relay.Put(i, 0, agents.back().Report(nullptr, 1, 0).state);
    }
    core::Simulator sim(spec);
    core::NetworkRealization r;
    std::vector<core::Delivery> deliveries;
    for (std::int64_t t = 0; t < spec.steps; ++t) {
      net.Draw(t, &r);
      relay.Deliveries(t, r, live, &deliveries);
      for (const core::Delivery& d : deliveries) {
        agents[d.dst].OfferRelayedLockstep(dds::kNetemParticipantName, OverTheWire(d, t));
      }
      sim.Step();
      for (int i = 0; i < spec.num_agents; ++i) {
        const core::AgentStepResult res = agents[i].StepLockstep();
        const dds::StateReport rep = agents[i].Report(&res, 1, 0);
        relay.Put(i, t + 1, rep.state);
        for (int a = 0; a < 3; ++a) {
          ASSERT_EQ(rep.state.pos[a], sim.states()[i].pos[a]) << "t " << t << " agent " << i;
          ASSERT_EQ(rep.state.vel[a], sim.states()[i].vel[a]) << "t " << t << " agent " << i;
        }
      }
    }
    EXPECT_TRUE(agents[0].finished());
    EXPECT_EQ(agents[0].counters().verdicts.rejected(), 0u);
    EXPECT_GT(agents[0].counters().link_changes, 10u);  // p = 0.7: the links really switch
  }
}

class AgentCoreLockstepTest : public ::testing::Test {
 protected:
  AgentCoreLockstepTest() : spec_(Paper(5)), core_(spec_, 2) {}
  // Agent `src`'s state of step t - delay, for agent 2 at step t.
  dds::RelayedSample Sample(int src, std::int64_t t, int delay) const {
    core::Delivery d;
    d.src = src - 1;
    d.dst = 1;
    d.delay_steps = delay;
    d.sample_step = t - delay;
    d.state = {{static_cast<double>(src), 0, 0}, {0, 0, 0}};
    return OverTheWire(d, t);
  }
  core::SwarmSpec spec_;
  AgentCore core_;
};

TEST_F(AgentCoreLockstepTest, RefusedSamplesCountAsArrivedButAreNotUsed) {
  core_.OfferRelayedLockstep(dds::kNetemParticipantName, Sample(1, 0, 0));
  dds::RelayedSample nan = Sample(3, 0, 0);
  nan.state.pos[1] = std::numeric_limits<double>::quiet_NaN();
  core_.OfferRelayedLockstep(dds::kNetemParticipantName, nan);
  EXPECT_EQ(core_.arrived(), 2u);  // netem said 2: do not wait for a third
  // A forged relay neither counts as arrived nor is used.
  core_.OfferRelayedLockstep("skein_agent_1", Sample(3, 0, 0));
  EXPECT_EQ(core_.arrived(), 2u);
  const core::AgentStepResult res = core_.StepLockstep();
  EXPECT_EQ(res.neighbours_used, 1);
  EXPECT_EQ(core_.counters().verdicts[core::SampleVerdict::kNonFinite], 1u);
  EXPECT_EQ(core_.counters().verdicts[core::SampleVerdict::kSpoofed], 1u);
  EXPECT_EQ(core_.counters().neighbour_steps[0], 1u);
  EXPECT_EQ(core_.counters().neighbour_steps[2], 0u);
}

TEST_F(AgentCoreLockstepTest, OnlyThisStepAndTheNextAreKept) {
  core_.OfferRelayedLockstep(dds::kNetemParticipantName, Sample(1, 1, 0));  // next step: kept
  core_.OfferRelayedLockstep(dds::kNetemParticipantName, Sample(1, 7, 0));  // future
  EXPECT_EQ(core_.counters().verdicts[core::SampleVerdict::kFuture], 1u);
  EXPECT_EQ(core_.arrived(), 0u);
  EXPECT_EQ(core_.StepLockstep().neighbours_used, 0);
  EXPECT_EQ(core_.arrived(), 1u);  // the sample for step 1, offered early
  core_.OfferRelayedLockstep(dds::kNetemParticipantName, Sample(3, 0, 0));  // for a past step
  EXPECT_EQ(core_.counters().verdicts[core::SampleVerdict::kStale], 1u);
  EXPECT_EQ(core_.StepLockstep().neighbours_used, 1);
}

TEST_F(AgentCoreLockstepTest, ReportFlags) {
  const dds::StateReport first = core_.Report(nullptr, 9, 123);
  EXPECT_EQ(first.agent_id, 2);
  EXPECT_EQ(first.step, 0);
  EXPECT_EQ(first.flags, dds::kStateRunning | dds::kStateInitial);
  EXPECT_EQ(first.internal_delay, -1);
  EXPECT_EQ(first.revision, 9u);
  EXPECT_EQ(first.source_time_ns, 123);
  for (int t = 0; t < 5; ++t) {
    const core::AgentStepResult res = core_.StepLockstep();
    const dds::StateReport r = core_.Report(&res, 9, 0);
    EXPECT_EQ(r.step, t + 1);
    EXPECT_EQ(r.internal_delay, res.internal_delay);
    EXPECT_EQ(r.flags, dds::kStateRunning | (t == 4 ? dds::kStateFinished : 0u)) << t;
  }
}

TEST(AgentCoreRealtimeTest, TickUsesYoungSamplesAndDropsOldOnes) {
  core::SwarmSpec spec = Paper(10);  // sigma 0.2 s, t_m 0.4 s (tau_m = 2)
  AgentCore core(spec, 2);
  const std::int64_t start = 5'000'000'000;
  const std::int64_t sigma = 200'000'000;
  const auto sample = [&](int src, std::int64_t step) {
    dds::RelayedSample s;
    s.src = s.state_id = src;
    s.dst = 2;
    s.for_step = s.state_step = step;
    s.state = {{1, 1, 1}, {0, 0, 0}};
    s.source_time_ns = start + (step - 1) * sigma;  // published at tick step - 1
    return s;
  };
  core.OfferRelayed(dds::kNetemParticipantName, sample(1, 0));
  core.OfferRelayed(dds::kNetemParticipantName, sample(3, 0));
  EXPECT_EQ(core.TickRealtime(start).neighbours_used, 2);          // step 0
  EXPECT_EQ(core.TickRealtime(start + sigma).neighbours_used, 2);  // step 1: delay 1
  core.OfferRelayed(dds::kNetemParticipantName, sample(1, 2));
  EXPECT_EQ(core.TickRealtime(start + 2 * sigma).neighbours_used, 2);  // 3's delay 2 = t_m
  EXPECT_EQ(core.TickRealtime(start + 3 * sigma).neighbours_used, 1);  // 3's is 3 steps old
  EXPECT_EQ(core.counters().stale_drops, 1u);
  EXPECT_EQ(core.step(), 4);
}

// --relay realization against the relay of samples: the same neighbour states, the same draws and
// the same clock give the same control, bit for bit. The relay side is built here as netem's hold
// defines it (a state of step s from j, if link j-i is alive at s, is released at its source time
// + delay_ji(s) sigma, for use at s + delay).
TEST(AgentCoreRealtimeTest, RealizationEqualsTheRelayOfSamples) {
  core::SwarmSpec spec = Paper(400);  // ring of 4, sigma 0.2 s, tau_m 2
  const core::Topology topo(spec.num_agents, spec.edges);
  AgentCore relayed(spec, 2), realized(spec, 2);
  realized.UseRealization();
  const std::int64_t start = 5'000'000'000, sigma = 200'000'000;
  std::mt19937_64 rng(3);
  core::NetworkRealization r;
  r.link_alive.resize(static_cast<std::size_t>(topo.num_edges()));
  r.internal_delay.resize(4);
  r.channel_delay.resize(2 * static_cast<std::size_t>(topo.num_edges()));
  msg::LinkStatus wire;
  struct Relay {
    std::int64_t due;
    dds::RelayedSample s;
  };
  std::vector<Relay> in_flight;
  for (std::int64_t k = 0; k < spec.steps; ++k) {
    const std::int64_t due = start + k * sigma;
    // Neighbours 1 and 3 publish their state of step k + 1 at tick k, 0..3 ms late.
    const std::int64_t s = k + 1;
    r.step = s;
    for (auto& a : r.link_alive) a = rng() % 10 < 7;
    for (auto& d : r.channel_delay) d = static_cast<int>(rng() % 3);
    dds::MakeLinkStatus(topo, r, &wire);
    for (const int src : {1, 3}) {
      dds::StateReport st;
      st.agent_id = src;
      st.step = s;
      st.state = {{std::sin(0.1 * static_cast<double>(s) + src), 0.5 * src, 0},
                  {0.01 * static_cast<double>(k), 0, 0}};
      st.source_time_ns = due + static_cast<std::int64_t>(rng() % 3'000'000);
      st.flags = dds::kStateRunning;
      realized.OfferRealizedPeer(dds::AgentParticipantName(src), st);
      // An impostor's state claiming the same neighbour is refused (the writer is not agent src).
      dds::StateReport lie = st;
      lie.state.pos[0] += 1.0;
      realized.OfferRealizedPeer(dds::AgentParticipantName(4), lie);
      const int e = [&] {
        for (int x = 0; x < topo.degree(1); ++x) {
          if (topo.neighbours_begin(1)[x] == src - 1) return topo.neighbour_edges_begin(1)[x];
        }
        return -1;
      }();
      if (!r.link_alive[static_cast<std::size_t>(e)]) continue;
      const int d = r.channel_delay[core::Topology::ChannelId(e, src - 1, 1)];
      dds::RelayedSample rs;
      rs.src = rs.state_id = src;
      rs.dst = 2;
      rs.for_step = s + d;
      rs.delay_steps = d;
      rs.delay_s = d * 0.2;
      rs.state_step = s;
      rs.state = st.state;
      rs.source_time_ns = st.source_time_ns;
      in_flight.push_back({st.source_time_ns + d * sigma, rs});
    }
    // The draws arrive after the states half the time.
    if (rng() % 2 == 0) {
      realized.OfferLinkStatus(dds::kNetemParticipantName, dds::FromMsg(wire));
    } else {
      realized.OfferLinkStatus(dds::AgentParticipantName(3), dds::FromMsg(wire));  // refused
      realized.OfferLinkStatus(dds::kNetemParticipantName, dds::FromMsg(wire));
    }
    // Tick k + 1, woken 0.5 ms late: what is due by then is used.
    const std::int64_t next = due + sigma;
    const std::int64_t now = next + 500'000;
    std::sort(in_flight.begin(), in_flight.end(),
              [](const Relay& a, const Relay& b) { return a.due < b.due; });
    while (!in_flight.empty() && in_flight.front().due <= now) {
      relayed.OfferRelayed(dds::kNetemParticipantName, in_flight.front().s);
      in_flight.erase(in_flight.begin());
    }
    realized.ReleaseRealized(now);
    if (k == 0) {  // step 0 first, with nothing
      relayed.TickRealtime(due);
      realized.TickRealtime(due);
    }
    const core::AgentStepResult a = relayed.TickRealtime(next);
    const core::AgentStepResult b = realized.TickRealtime(next);
    ASSERT_EQ(a.neighbours_used, b.neighbours_used) << "step " << k + 1;
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(a.next.pos[c], b.next.pos[c]) << "step " << k + 1;
      ASSERT_EQ(a.next.vel[c], b.next.vel[c]) << "step " << k + 1;
    }
    if (realized.finished()) break;
  }
  EXPECT_EQ(realized.counters().delivered, relayed.counters().delivered);
  EXPECT_GT(realized.counters().delivered, 300u);
  EXPECT_GT(realized.gate()->link_down_drops(), 100u);
  EXPECT_GT(realized.counters().verdicts.rejected(), 300u);  // the impostor's states
  EXPECT_GT(realized.counters().statuses[static_cast<std::size_t>(StatusVerdict::kNotNetem)], 50u);
}

}  // namespace
}  // namespace skein::agent
