// Writes the seed corpus of fuzz-wire: for each wire type, a typical sample serialised as a
// DataWriter would, prefixed by the type selector byte of tests/fuzz/wire.cc.
// Usage: fuzz-make-wire-seeds OUT_DIR (tests/fuzz/corpus/wire).
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "skein.h"
#include "skein/config/load.h"
#include "skein/dds/convert.h"
#include "skeinPubSubTypes.h"

namespace {

namespace msg = skein::msg;

bool Write(const std::string& dir, const std::string& name, std::uint8_t selector,
           eprosima::fastdds::dds::TopicDataType& type, void* sample) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(sample)());
  if (!type.serialize(sample, &payload)) return false;
  std::ofstream out(dir + "/" + name, std::ios::binary);
  out.put(static_cast<char>(selector));
  out.write(reinterpret_cast<const char*>(payload.data), payload.length);
  return static_cast<bool>(out);
}

msg::AgentState State(int id) {
  skein::dds::StateReport r;
  r.agent_id = id;
  r.step = 42;
  r.state.pos = {1.0, -2.0, 0.5};
  r.state.vel = {0.1, 0.0, -0.2};
  r.input = {0.0, 0.3, 0.0};
  r.internal_delay = 1;
  r.flags = skein::dds::kStateRunning;
  r.revision = 1;
  r.source_time_ns = 1700000000000000000;
  return skein::dds::ToMsg(r);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  bool ok = true;

  msg::Vec3 v = skein::dds::ToMsg(skein::core::Vec3{1.0, 2.0, 3.0});
  msg::Vec3PubSubType vt;
  ok &= Write(dir, "vec3", 0, vt, &v);

  msg::AgentState s = State(3);
  msg::AgentStatePubSubType st;
  ok &= Write(dir, "agent_state", 1, st, &s);

  msg::LinkSample ls;
  ls.src(3);
  ls.dst(4);
  ls.for_step(44);
  ls.delay_steps(2);
  ls.delay_s(0.2);
  ls.state(State(3));
  msg::LinkSamplePubSubType lst;
  ok &= Write(dir, "link_sample", 2, lst, &ls);

  msg::LinkState l;
  l.i(1);
  l.j(2);
  l.alive(true);
  l.delay_ij(1);
  l.delay_ji(0);
  msg::LinkStatePubSubType lt;
  ok &= Write(dir, "link_state", 3, lt, &l);

  msg::LinkStatus status;
  status.step(7);
  status.links().push_back(l);
  l.alive(false);
  l.delay_ij(-1);
  l.delay_ji(-1);
  status.links().push_back(l);
  msg::LinkStatusPubSubType statust;
  ok &= Write(dir, "link_status", 4, statust, &status);

  msg::Trajectory t;
  t.start(skein::dds::ToMsg(skein::core::Vec3{0.0, 0.0, 0.0}));
  t.target(skein::dds::ToMsg(skein::core::Vec3{1.0, 1.0, 1.0}));
  t.profile(msg::TRAJECTORY_MIN_JERK);
  t.duration_steps(50);
  msg::TrajectoryPubSubType tt;
  ok &= Write(dir, "trajectory", 5, tt, &t);

  // The missions of two shipped-style scenarios: a circle, and offsets with a deployment.
  const skein::core::SwarmSpec circle = skein::config::ParseSwarmSpec(
      "num_agents: 4\nsigma: 0.1\ntopology: {kind: ring}\nsteps: 100\n", "seed.yaml");
  msg::Mission m = skein::dds::MakeMission(circle, 1, 0);
  msg::MissionPubSubType mt;
  ok &= Write(dir, "mission_circle", 6, mt, &m);
  m.formation(msg::FORMATION_OFFSETS);
  for (int k = 0; k < 4; ++k) {
    m.offsets().push_back(skein::dds::ToMsg(skein::core::Vec3{1.0 * k, 0.0, 0.0}));
    m.trajectories().push_back(t);
  }
  m.delay_compensated(true);
  ok &= Write(dir, "mission_offsets", 6, mt, &m);

  skein::dds::ClockTickReport tick;
  tick.step = 12;
  tick.live_agents = {1, 2, 3, 4};
  tick.expected_samples = {2, 2, 2, 2};
  msg::ClockTick c = skein::dds::ToMsg(tick);
  msg::ClockTickPubSubType ct;
  ok &= Write(dir, "clock_tick", 7, ct, &c);
  tick.finished = true;
  tick.abort_reason = "agent 3 is gone";
  c = skein::dds::ToMsg(tick);
  ok &= Write(dir, "clock_tick_abort", 7, ct, &c);

  skein::dds::NetemChangeReport change;
  change.revision = 2;
  change.change.p = 0.5;
  change.change.links = std::vector<skein::core::Edge>{{0, 1}, {1, 2}};
  change.change.apply_at_step = 100;
  msg::NetemChange nch = skein::dds::ToMsg(change);
  msg::NetemChangePubSubType ncht;
  ok &= Write(dir, "netem_change", 9, ncht, &nch);

  skein::dds::NetemConfigReport config;
  config.revision = 2;
  config.requester = "skein_netem_set";
  config.applied = true;
  config.reason = "p 0.9 -> 0.5";
  config.step = 100;
  config.p = 0.5;
  config.t_m_s = 0.2;
  msg::NetemConfig nc = skein::dds::ToMsg(config);
  msg::NetemConfigPubSubType nct;
  ok &= Write(dir, "netem_config", 8, nct, &nc);

  if (!ok) {
    std::fprintf(stderr, "could not write the seeds to %s\n", dir.c_str());
    return 1;
  }
  return 0;
}
