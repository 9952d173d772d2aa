// The wire conversions: every report survives the round trip through its generated type, the
// relay's sample carries the state netem relays, and malformed netem configs are refused.
#include "skein/dds/convert.h"

#include <gtest/gtest.h>

#include "skein/dds/participant.h"

namespace skein::dds {
namespace {

TEST(ConvertTest, StateReportRoundTrip) {
  StateReport r;
  r.agent_id = 3;
  r.step = 42;
  r.state = {{1.5, -2.25, 3e-300}, {-0.0, 4, 5}};
  r.input = {0.1, 0.2, 0.3};
  r.internal_delay = 2;
  r.flags = kStateRunning | kStateFinished;
  r.revision = 77;
  r.source_time_ns = 1'234'567'890'123;
  const StateReport back = FromMsg(ToMsg(r));
  EXPECT_EQ(back.agent_id, 3);
  EXPECT_EQ(back.step, 42);
  EXPECT_EQ(back.state.pos, r.state.pos);
  EXPECT_EQ(back.state.vel, r.state.vel);
  EXPECT_TRUE(std::signbit(back.state.vel[0]));
  EXPECT_EQ(back.input, r.input);
  EXPECT_EQ(back.internal_delay, 2);
  EXPECT_EQ(back.flags, r.flags);
  EXPECT_EQ(back.revision, 77u);
  EXPECT_EQ(back.source_time_ns, r.source_time_ns);
  // The flag values are the IDL's.
  EXPECT_EQ(kStateRunning, msg::kStateFlagRunning);
  EXPECT_EQ(kStateFinished, msg::kStateFlagFinished);
  EXPECT_EQ(kStateInitial, msg::kStateFlagInitial);
}

TEST(ConvertTest, LinkSampleCarriesTheRelayedState) {
  core::Delivery d;
  d.src = 1;  // agent 2
  d.dst = 3;  // agent 4
  d.delay_steps = 2;
  d.sample_step = 8;
  d.state = {{1, 2, 3}, {4, 5, 6}};
  const RelayedSample s = FromMsg(MakeLinkSample(d, 10, 0.4, 999));
  EXPECT_EQ(s.src, 2);
  EXPECT_EQ(s.dst, 4);
  EXPECT_EQ(s.for_step, 10);
  EXPECT_EQ(s.delay_steps, 2);
  EXPECT_EQ(s.delay_s, 0.4);
  EXPECT_EQ(s.state_id, 2);
  EXPECT_EQ(s.state_step, 8);
  EXPECT_EQ(s.state.vel[1], 5);
  EXPECT_EQ(s.source_time_ns, 999);
  d.sample_step = -1;  // before the start: the initial state, as step 0
  EXPECT_EQ(FromMsg(MakeLinkSample(d, 1, 0.4, 0)).state_step, 0);
}

TEST(ConvertTest, LinkStatusFromTheDraws) {
  const core::Topology topo(3, {{0, 1}, {1, 2}});
  core::NetworkRealization r;
  r.step = 5;
  r.link_alive = {1, 0};
  r.channel_delay = {2, 1, 7, 7};  // edge 0: 0->1 = 2, 1->0 = 1
  msg::LinkStatus m;
  MakeLinkStatus(topo, r, &m);
  const LinkStatusReport s = FromMsg(m);
  EXPECT_EQ(s.step, 5);
  ASSERT_EQ(s.links.size(), 2u);
  EXPECT_EQ(s.links[0].i, 1);
  EXPECT_EQ(s.links[0].j, 2);
  EXPECT_TRUE(s.links[0].alive);
  EXPECT_EQ(s.links[0].delay_ij, 2);
  EXPECT_EQ(s.links[0].delay_ji, 1);
  EXPECT_FALSE(s.links[1].alive);
  EXPECT_EQ(s.links[1].delay_ij, -1);  // down: no delay
  // The message is refilled in place, not appended to.
  MakeLinkStatus(topo, r, &m);
  EXPECT_EQ(m.links().size(), 2u);
}

TEST(ConvertTest, ClockTickRoundTrip) {
  const ClockTickReport t{12, false, {1, 2, 4}, {2, 0, 1, 3}, "agent 3 is gone"};
  const ClockTickReport back = FromMsg(ToMsg(t));
  EXPECT_EQ(back.step, 12);
  EXPECT_FALSE(back.finished);
  EXPECT_EQ(back.live_agents, t.live_agents);
  EXPECT_EQ(back.expected_samples, t.expected_samples);
  EXPECT_EQ(back.abort_reason, "agent 3 is gone");
}

TEST(ConvertTest, NetemChangeRoundTripAndMalformedLinks) {
  NetemChangeReport c;
  c.revision = 5;
  c.change.p = 0.5;
  c.change.tau_max_steps = 3;
  c.change.links = std::vector<core::Edge>{{0, 1}, {2, 3}};
  c.change.apply_at_step = 100;
  const NetemChangeReport back = FromMsg(ToMsg(c));
  EXPECT_EQ(back.revision, 5u);
  EXPECT_EQ(back.change.p, 0.5);
  EXPECT_FALSE(back.change.t_m_s.has_value());  // "unchanged" survives the trip
  EXPECT_EQ(back.change.tau_max_steps, 3);
  ASSERT_TRUE(back.change.links.has_value());
  EXPECT_EQ((*back.change.links)[1].i, 2);
  EXPECT_EQ((*back.change.links)[1].j, 3);
  EXPECT_EQ(back.change.apply_at_step, 100);
  msg::NetemChange odd = ToMsg(c);
  odd.links().push_back(9);
  EXPECT_THROW(FromMsg(odd), std::invalid_argument);
  msg::NetemChange zero = ToMsg(c);
  zero.links()[0] = 0;
  EXPECT_THROW(FromMsg(zero), std::invalid_argument);
  msg::NetemChange huge = ToMsg(c);
  huge.links()[0] = 0xffffffffu;  // would wrap to a negative int
  EXPECT_THROW(FromMsg(huge), std::invalid_argument);
  // An out-of-range value is kept for the validator, not read as "unchanged".
  msg::NetemChange tau = ToMsg(c);
  tau.tau_max_steps(-7);
  EXPECT_EQ(FromMsg(tau).change.tau_max_steps, -7);
}

TEST(ConvertTest, NetemConfigRoundTrip) {
  NetemConfigReport c;
  c.revision = 9;
  c.requester = "skein_netem_ctl";
  c.applied = false;
  c.reason = "invalid: p: 2 is not a probability in [0, 1]";
  c.step = 120;
  c.p = 0.8;
  c.t_m_s = 0.4;
  c.links = {{0, 1}, {1, 2}};
  const NetemConfigReport back = FromMsg(ToMsg(c));
  EXPECT_EQ(back.revision, 9u);
  EXPECT_EQ(back.requester, c.requester);
  EXPECT_FALSE(back.applied);
  EXPECT_EQ(back.reason, c.reason);
  EXPECT_EQ(back.step, 120);
  EXPECT_EQ(back.p, 0.8);
  EXPECT_EQ(back.t_m_s, 0.4);
  EXPECT_FALSE(back.tau_max_steps.has_value());  // the scenario's delay laws
  ASSERT_EQ(back.links.size(), 2u);
  EXPECT_EQ(back.links[1].j, 2);
  c.p.reset();  // Gilbert-Elliott links
  EXPECT_FALSE(FromMsg(ToMsg(c)).p.has_value());
}

TEST(ConvertTest, MissionRoundTripThroughASpec) {
  core::SwarmSpec spec;
  spec.num_agents = 2;
  spec.formation.kind = core::FormationSpec::Kind::kOffsets;
  spec.formation.offsets = {{1, 0, 0}, {0, 1, 0}};
  spec.deployment = {{{0, 0, 0}, {1, 1, 1}, {0.5, 0.5, 0.5}}, {{0, 0, 0}, {2, 0, 0}, {1, 0, 0}}};
  spec.delay_compensated = true;
  spec.steps = 321;
  core::SwarmSpec other;
  other.num_agents = 2;
  const MissionInfo info = ApplyMission(MakeMission(spec, 8, 555), &other);
  EXPECT_EQ(info.revision, 8u);
  EXPECT_EQ(info.num_steps, 321);
  EXPECT_EQ(info.start_time_ns, 555);
  EXPECT_EQ(other.formation.kind, core::FormationSpec::Kind::kOffsets);
  EXPECT_EQ(other.formation.offsets[1], (core::Vec3{0, 1, 0}));
  EXPECT_EQ(other.deployment[1].target, (core::Vec3{2, 0, 0}));
  EXPECT_TRUE(other.delay_compensated);
  EXPECT_EQ(other.steps, 321);
  core::SwarmSpec three;
  three.num_agents = 3;
  EXPECT_THROW(ApplyMission(MakeMission(spec, 8, 0), &three), std::invalid_argument);
  // The default (constant velocity) travels as before: profile 0, no duration, no acceleration.
  const msg::Mission plain = MakeMission(spec, 8, 0);
  EXPECT_EQ(plain.trajectories()[0].profile(), msg::TRAJECTORY_CONSTANT_VELOCITY);
  EXPECT_EQ(plain.trajectories()[0].duration_steps(), 0);
  EXPECT_EQ(plain.trajectories()[0].accel_mps2(), 0.0);
  EXPECT_EQ(other.deployment[0].profile, core::MotionProfileKind::kConstantVelocity);
}

TEST(ConvertTest, SmoothTrajectoriesReachTheAgents) {
  // A plan's min-jerk and trapezoid trajectories reach the agent's spec unchanged, so the agent
  // computes the same h_i(t) as the simulator.
  core::SwarmSpec spec;
  spec.num_agents = 2;
  spec.formation.kind = core::FormationSpec::Kind::kOffsets;
  spec.formation.offsets = {{0, 0, 0}, {0, 0, 0}};
  core::TrajectorySpec jerk{{0, 0, 0}, {3, 4, 0}, {0.6, 0.8, 0}};
  jerk.profile = core::MotionProfileKind::kMinJerk;
  jerk.duration_steps = 42;
  core::TrajectorySpec trap{{1, 0, 0}, {11, 0, 0}, {2, 0, 0}};
  trap.profile = core::MotionProfileKind::kTrapezoid;
  trap.duration_steps = 35;
  trap.accel_mps2 = 1.0;
  spec.deployment = {jerk, trap};
  core::SwarmSpec agent;
  agent.num_agents = 2;
  ApplyMission(MakeMission(spec, 1, 0), &agent);
  ASSERT_EQ(agent.deployment.size(), 2u);
  EXPECT_EQ(agent.deployment[0].profile, core::MotionProfileKind::kMinJerk);
  EXPECT_EQ(agent.deployment[0].duration_steps, 42);
  EXPECT_EQ(agent.deployment[1].profile, core::MotionProfileKind::kTrapezoid);
  EXPECT_EQ(agent.deployment[1].duration_steps, 35);
  EXPECT_EQ(agent.deployment[1].accel_mps2, 1.0);
  EXPECT_EQ(agent.deployment[1].target, (core::Vec3{11, 0, 0}));
  // A smooth trajectory without a duration, or a trapezoid without acceleration, is refused.
  msg::Mission bad = MakeMission(spec, 1, 0);
  bad.trajectories()[0].duration_steps(0);
  EXPECT_THROW(ApplyMission(bad, &agent), std::invalid_argument);
  bad = MakeMission(spec, 1, 0);
  bad.trajectories()[1].accel_mps2(0.0);
  EXPECT_THROW(ApplyMission(bad, &agent), std::invalid_argument);
  // 10 m at 0.1 m/s^2 needs 2 sqrt(10 / 0.1) = 20 s, more than 35 steps of 0.2 s.
  bad.trajectories()[1].accel_mps2(0.1);
  EXPECT_THROW(ApplyMission(bad, &agent), std::invalid_argument);
}

TEST(ParticipantNameTest, AgentNamesParseStrictly) {
  EXPECT_EQ(ParseAgentParticipantName(AgentParticipantName(1)), 1);
  EXPECT_EQ(ParseAgentParticipantName(AgentParticipantName(4096)), 4096);
  for (const char* bad :
       {"skein_agent_0", "skein_agent_01", "skein_agent_", "skein_agent_1x", "skein_agent_-1",
        "skein_agent_+1", "skein_agent_99999999999", "skein_netem", "xskein_agent_1", ""}) {
    EXPECT_EQ(ParseAgentParticipantName(bad), std::nullopt) << bad;
  }
}

}  // namespace
}  // namespace skein::dds
