// The realtime loops allocate nothing per tick. A global operator new that counts (this binary
// only) measures skein's per-tick work after a warm-up: the agent's (convert a relayed sample,
// accept it, age the table, step the controller, build the state to publish) and netem's (draw
// the step, publish its link status, store states, schedule and release relays). Fast DDS's own
// write and take are not part of it.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "agent/agent_core.h"
#include "netem/link_sequencer.h"
#include "netem/relay_schedule.h"
#include "skein/cli/latency_histogram.h"
#include "skein/config/load.h"
#include "skein/core/link_relay.h"
#include "skein/dds/convert.h"
#include "skein/dds/participant.h"

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace skein {
namespace {

constexpr std::int64_t kStart = 10'000'000'000;
constexpr int kWarmup = 50;
constexpr int kMeasured = 2000;

core::SwarmSpec Scenario() {
  core::SwarmSpec s =
      config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/paper_switching_tau2.yaml");
  s.steps = kWarmup + kMeasured + 10;
  return s;
}

TEST(RealtimeAllocationTest, AgentTickAllocatesNothing) {
  const core::SwarmSpec spec = Scenario();
  agent::AgentCore core(spec, 2);
  const auto sigma = static_cast<std::int64_t>(spec.sigma_s * 1e9);
  cli::LatencyHistogram lateness;
  core::Delivery d;
  d.dst = 1;
  d.state = {{1, 2, 3}, {0, 0, 0}};
  const auto tick = [&](std::int64_t k) {
    for (const int src : {0, 2}) {  // agent 2's neighbours, one sample each per tick
      d.src = src;
      d.delay_steps = static_cast<int>(k % 3);
      d.sample_step = k - d.delay_steps;
      msg::LinkSample wire = dds::MakeLinkSample(d, k, d.delay_steps * spec.sigma_s,
                                                 kStart + (d.sample_step - 1) * sigma);
      core.OfferRelayed(dds::kNetemParticipantName, dds::FromMsg(wire));
    }
    lateness.Add(1000 + k);
    const core::AgentStepResult res = core.TickRealtime(kStart + k * sigma);
    const msg::AgentState out = dds::ToMsg(core.Report(&res, 1, kStart + k * sigma));
    ASSERT_EQ(out.step(), k + 1);
  };
  for (std::int64_t k = 0; k < kWarmup; ++k) tick(k);
  const std::uint64_t before = g_allocations.load();
  for (std::int64_t k = kWarmup; k < kWarmup + kMeasured; ++k) tick(k);
  EXPECT_EQ(g_allocations.load() - before, 0u) << "allocations in " << kMeasured << " ticks";
  EXPECT_GT(core.counters().link_changes, 0u);  // the neighbour set changed: logging was exercised
}

TEST(RealtimeAllocationTest, NetemRelayAllocatesNothing) {
  const core::SwarmSpec spec = Scenario();
  netem::LinkSequencer sequencer(spec);
  core::LinkRelay relay(sequencer.topology(), 32);
  netem::SourceTimes source_times(spec.num_agents, 32);
  netem::RelayQueue queue(64);
  const netem::ScheduleParams params{spec.sigma_s, spec.delays.t_m_s, false, spec.seed,
                                     spec.tau_m()};
  const auto sigma = static_cast<std::int64_t>(spec.sigma_s * 1e9);
  std::vector<core::NetworkRealization> drawn(256);  // as netem's ring
  for (core::NetworkRealization& r : drawn) sequencer.Prepare(&r);
  msg::LinkStatus status;
  netem::ScheduledSample due;
  std::uint64_t relayed = 0;
  const auto step = [&](std::int64_t s) {
    core::NetworkRealization& r = drawn[static_cast<std::size_t>(s % 256)];
    sequencer.Draw(s, &r);
    dds::MakeLinkStatus(sequencer.topology(), r, &status);
    for (int j = 0; j < spec.num_agents; ++j) {
      dds::StateReport report;
      report.agent_id = j + 1;
      report.step = s;
      report.source_time_ns = kStart + (s - 1) * sigma;
      const dds::StateReport in = dds::FromMsg(dds::ToMsg(report));
      relay.Put(j, in.step, in.state);
      source_times.Put(j, in.step, in.source_time_ns);
      netem::ScheduleDeliveries(sequencer.topology(), r, j, s, in.state, source_times.Get(j, s),
                                params, &queue);
    }
    while (queue.PopDue(kStart + s * sigma, &due)) {
      const msg::LinkSample wire =
          dds::MakeLinkSample(due.delivery, due.for_step, due.delay_s, due.source_time_ns);
      relayed += wire.dst() > 0 ? 1 : 0;
    }
  };
  for (std::int64_t s = 0; s < kWarmup; ++s) step(s);
  const std::uint64_t before = g_allocations.load();
  for (std::int64_t s = kWarmup; s < kWarmup + kMeasured; ++s) step(s);
  EXPECT_EQ(g_allocations.load() - before, 0u) << "allocations in " << kMeasured << " steps";
  EXPECT_GT(relayed, static_cast<std::uint64_t>(kMeasured));  // relays really happened
}

TEST(RealtimeAllocationTest, TheCounterSeesAllocations) {
  const std::uint64_t before = g_allocations.load();
  std::vector<int>* v = new std::vector<int>(1000);
  EXPECT_GE(g_allocations.load() - before, 2u);
  delete v;
}

}  // namespace
}  // namespace skein
