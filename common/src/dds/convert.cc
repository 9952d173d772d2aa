#include "skein/dds/convert.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "skein/core/trajectory.h"

namespace skein::dds {

msg::Vec3 ToMsg(const core::Vec3& v) {
  msg::Vec3 m;
  m.x(v[0]);
  m.y(v[1]);
  m.z(v[2]);
  return m;
}

core::Vec3 FromMsg(const msg::Vec3& v) { return {v.x(), v.y(), v.z()}; }

msg::AgentState ToMsg(const StateReport& r) {
  msg::AgentState m;
  m.id(static_cast<std::uint32_t>(r.agent_id));
  m.step(r.step);
  m.source_time_ns(r.source_time_ns);
  m.pos(ToMsg(r.state.pos));
  m.vel(ToMsg(r.state.vel));
  m.input(ToMsg(r.input));
  m.internal_delay(r.internal_delay);
  m.flags(r.flags);
  m.revision(r.revision);
  return m;
}

StateReport FromMsg(const msg::AgentState& m) {
  StateReport r;
  r.agent_id = static_cast<int>(m.id());
  r.step = m.step();
  r.state.pos = FromMsg(m.pos());
  r.state.vel = FromMsg(m.vel());
  r.input = FromMsg(m.input());
  r.internal_delay = m.internal_delay();
  r.flags = m.flags();
  r.revision = m.revision();
  r.source_time_ns = m.source_time_ns();
  return r;
}

msg::LinkSample MakeLinkSample(const core::Delivery& d, std::int64_t for_step, double delay_s,
                               std::int64_t source_time_ns) {
  msg::LinkSample m;
  m.src(static_cast<std::uint32_t>(d.src + 1));
  m.dst(static_cast<std::uint32_t>(d.dst + 1));
  m.for_step(for_step);
  m.delay_steps(d.delay_steps);
  m.delay_s(delay_s);
  StateReport st;
  st.agent_id = d.src + 1;
  st.step = std::max<std::int64_t>(0, d.sample_step);  // before step 0: the initial state
  st.state = d.state;
  st.source_time_ns = source_time_ns;
  m.state(ToMsg(st));
  return m;
}

RelayedSample FromMsg(const msg::LinkSample& m) {
  RelayedSample r;
  r.src = static_cast<int>(m.src());
  r.dst = static_cast<int>(m.dst());
  r.for_step = m.for_step();
  r.delay_steps = m.delay_steps();
  r.delay_s = m.delay_s();
  r.state_id = static_cast<int>(m.state().id());
  r.state_step = m.state().step();
  r.state.pos = FromMsg(m.state().pos());
  r.state.vel = FromMsg(m.state().vel());
  r.source_time_ns = m.state().source_time_ns();
  return r;
}

LinkStatusReport FromMsg(const msg::LinkStatus& m) {
  LinkStatusReport r;
  FromMsg(m, &r);
  return r;
}

void FromMsg(const msg::LinkStatus& m, LinkStatusReport* out) {
  out->step = m.step();
  out->links.clear();  // keeps its capacity
  out->links.reserve(m.links().size());
  for (const msg::LinkState& l : m.links()) {
    out->links.push_back(
        {static_cast<int>(l.i()), static_cast<int>(l.j()), l.alive(), l.delay_ij(), l.delay_ji()});
  }
}

msg::ClockTick ToMsg(const ClockTickReport& t) {
  msg::ClockTick m;
  m.step(t.step);
  m.finished(t.finished);
  m.live_agents(t.live_agents);
  m.expected_samples(t.expected_samples);
  m.abort_reason(t.abort_reason);
  return m;
}

ClockTickReport FromMsg(const msg::ClockTick& m) {
  return {m.step(), m.finished(), m.live_agents(), m.expected_samples(), m.abort_reason()};
}

namespace {

// Ids 1-based on the wire, in int range.
std::vector<std::uint32_t> FlattenLinks(const std::vector<core::Edge>& edges) {
  std::vector<std::uint32_t> out;
  out.reserve(2 * edges.size());
  for (const core::Edge& e : edges) {
    out.push_back(static_cast<std::uint32_t>(e.i + 1));
    out.push_back(static_cast<std::uint32_t>(e.j + 1));
  }
  return out;
}

std::vector<core::Edge> UnflattenLinks(const std::vector<std::uint32_t>& ids) {
  if (ids.size() % 2 != 0) {
    throw std::invalid_argument("netem change: the link list has an odd number of ids");
  }
  std::vector<core::Edge> edges;
  edges.reserve(ids.size() / 2);
  for (std::size_t k = 0; k + 1 < ids.size(); k += 2) {
    for (const std::uint32_t id : {ids[k], ids[k + 1]}) {
      if (id < 1 || id > static_cast<std::uint32_t>(std::numeric_limits<int>::max())) {
        throw std::invalid_argument("netem change: agent id " + std::to_string(id) +
                                    " is outside 1.." +
                                    std::to_string(std::numeric_limits<int>::max()));
      }
    }
    edges.push_back({static_cast<int>(ids[k]) - 1, static_cast<int>(ids[k + 1]) - 1});
  }
  return edges;
}

constexpr double kAbsent = -1.0;  // "unchanged" on the wire, exactly

}  // namespace

msg::NetemChange ToMsg(const NetemChangeReport& c) {
  msg::NetemChange m;
  m.revision(c.revision);
  m.p(c.change.p.value_or(kAbsent));
  m.t_m_s(c.change.t_m_s.value_or(kAbsent));
  m.tau_max_steps(c.change.tau_max_steps.value_or(-1));
  if (c.change.links) m.links(FlattenLinks(*c.change.links));
  m.apply_at_step(c.change.apply_at_step);
  return m;
}

NetemChangeReport FromMsg(const msg::NetemChange& m) {
  NetemChangeReport r;
  r.revision = m.revision();
  // Only the exact sentinel means absent: p = -0.5 or NaN reaches the validator and is refused.
  if (!(m.p() == kAbsent)) r.change.p = m.p();
  if (!(m.t_m_s() == kAbsent)) r.change.t_m_s = m.t_m_s();
  if (m.tau_max_steps() != -1) r.change.tau_max_steps = m.tau_max_steps();
  if (!m.links().empty()) r.change.links = UnflattenLinks(m.links());
  r.change.apply_at_step = m.apply_at_step();
  return r;
}

msg::NetemConfig ToMsg(const NetemConfigReport& c) {
  msg::NetemConfig m;
  m.revision(c.revision);
  m.requester(c.requester);
  m.applied(c.applied);
  m.reason(c.reason);
  m.step(c.step);
  m.p(c.p.value_or(kAbsent));
  m.t_m_s(c.t_m_s);
  m.tau_max_steps(c.tau_max_steps.value_or(-1));
  m.links(FlattenLinks(c.links));
  return m;
}

NetemConfigReport FromMsg(const msg::NetemConfig& m) {
  NetemConfigReport r;
  r.revision = m.revision();
  r.requester = m.requester();
  r.applied = m.applied();
  r.reason = m.reason();
  r.step = m.step();
  if (m.p() >= 0.0) r.p = m.p();
  r.t_m_s = m.t_m_s();
  if (m.tau_max_steps() >= 0) r.tau_max_steps = m.tau_max_steps();
  r.links = UnflattenLinks(m.links());
  return r;
}

namespace {

msg::FormationKind ToMsg(core::FormationSpec::Kind k) {
  switch (k) {
    case core::FormationSpec::Kind::kCirclePrinted:
      return msg::FORMATION_CIRCLE_PRINTED;
    case core::FormationSpec::Kind::kCircleConsistent:
      return msg::FORMATION_CIRCLE_CONSISTENT;
    case core::FormationSpec::Kind::kLine:
      return msg::FORMATION_LINE;
    case core::FormationSpec::Kind::kOffsets:
      return msg::FORMATION_OFFSETS;
  }
  return msg::FORMATION_CIRCLE_CONSISTENT;
}

core::FormationSpec::Kind FromMsg(msg::FormationKind k) {
  switch (k) {
    case msg::FORMATION_CIRCLE_PRINTED:
      return core::FormationSpec::Kind::kCirclePrinted;
    case msg::FORMATION_CIRCLE_CONSISTENT:
      return core::FormationSpec::Kind::kCircleConsistent;
    case msg::FORMATION_LINE:
      return core::FormationSpec::Kind::kLine;
    case msg::FORMATION_OFFSETS:
      return core::FormationSpec::Kind::kOffsets;
  }
  throw std::invalid_argument("mission: unknown formation kind");
}

msg::TrajectoryProfile ToMsg(core::MotionProfileKind k) {
  switch (k) {
    case core::MotionProfileKind::kConstantVelocity:
      return msg::TRAJECTORY_CONSTANT_VELOCITY;
    case core::MotionProfileKind::kMinJerk:
      return msg::TRAJECTORY_MIN_JERK;
    case core::MotionProfileKind::kTrapezoid:
      return msg::TRAJECTORY_TRAPEZOID;
  }
  return msg::TRAJECTORY_CONSTANT_VELOCITY;
}

core::MotionProfileKind FromMsg(msg::TrajectoryProfile k) {
  switch (k) {
    case msg::TRAJECTORY_CONSTANT_VELOCITY:
      return core::MotionProfileKind::kConstantVelocity;
    case msg::TRAJECTORY_MIN_JERK:
      return core::MotionProfileKind::kMinJerk;
    case msg::TRAJECTORY_TRAPEZOID:
      return core::MotionProfileKind::kTrapezoid;
  }
  throw std::invalid_argument("mission: unknown trajectory profile");
}

}  // namespace

msg::Mission MakeMission(const core::SwarmSpec& spec, std::uint32_t revision,
                         std::int64_t start_time_ns) {
  msg::Mission m;
  m.revision(revision);
  m.num_agents(static_cast<std::uint32_t>(spec.num_agents));
  m.formation(ToMsg(spec.formation.kind));
  m.radius_m(spec.formation.radius_m);
  m.period_steps(spec.formation.period_steps);
  m.spacing_m(spec.formation.spacing_m);
  m.direction(ToMsg(spec.formation.direction));
  for (const auto& o : spec.formation.offsets) m.offsets().push_back(ToMsg(o));
  for (const auto& t : spec.deployment) {
    msg::Trajectory mt;
    mt.start(ToMsg(t.start));
    mt.target(ToMsg(t.target));
    mt.velocity(ToMsg(t.velocity));
    mt.profile(ToMsg(t.profile));
    mt.duration_steps(t.duration_steps);
    mt.accel_mps2(t.accel_mps2);
    m.trajectories().push_back(mt);
  }
  m.delay_compensated(spec.delay_compensated);
  m.start_step(0);
  m.num_steps(spec.steps);
  m.start_time_ns(start_time_ns);
  return m;
}

MissionInfo ApplyMission(const msg::Mission& m, core::SwarmSpec* spec) {
  const auto n = static_cast<std::size_t>(spec->num_agents);
  if (m.num_agents() != n) {
    throw std::invalid_argument("mission is for " + std::to_string(m.num_agents()) +
                                " agents, config has " + std::to_string(n));
  }
  const core::FormationSpec::Kind kind = FromMsg(m.formation());
  if (kind == core::FormationSpec::Kind::kOffsets && m.offsets().size() != n) {
    throw std::invalid_argument("mission: offsets formation needs one offset per agent");
  }
  if (!m.trajectories().empty() && m.trajectories().size() != n) {
    throw std::invalid_argument("mission: needs one trajectory per agent or none");
  }
  if (m.period_steps() < 2 || m.num_steps() < 1) {
    throw std::invalid_argument("mission: period_steps must be >= 2 and num_steps >= 1");
  }
  std::vector<core::TrajectorySpec> deployment;
  for (const auto& t : m.trajectories()) {
    core::TrajectorySpec h;
    h.start = FromMsg(t.start());
    h.target = FromMsg(t.target());
    h.velocity = FromMsg(t.velocity());
    h.profile = FromMsg(t.profile());
    h.duration_steps = t.duration_steps();
    h.accel_mps2 = t.accel_mps2();
    deployment.push_back(h);
  }
  // A smooth trajectory the agent could not fly (no duration, a trapezoid whose acceleration
  // cannot cover the distance in time) refuses the whole mission, before anything changes.
  for (const core::TrajectorySpec& h : deployment) {
    [[maybe_unused]] const core::Trajectory check(h, spec->sigma_s);  // throws if unflyable
  }
  spec->formation.kind = kind;
  spec->formation.radius_m = m.radius_m();
  spec->formation.period_steps = m.period_steps();
  spec->formation.spacing_m = m.spacing_m();
  spec->formation.direction = FromMsg(m.direction());
  spec->formation.offsets.clear();
  for (const auto& o : m.offsets()) spec->formation.offsets.push_back(FromMsg(o));
  spec->deployment = std::move(deployment);
  spec->delay_compensated = m.delay_compensated();
  spec->steps = m.num_steps();
  return {m.revision(), m.num_steps(), m.start_time_ns()};
}

void MakeLinkStatus(const core::Topology& topology, const core::NetworkRealization& r,
                    msg::LinkStatus* out) {
  out->step(r.step);
  auto& links = out->links();
  links.resize(static_cast<std::size_t>(topology.num_edges()));  // keeps its capacity
  for (int e = 0; e < topology.num_edges(); ++e) {
    const core::Edge& ed = topology.edges()[e];
    msg::LinkState& l = links[static_cast<std::size_t>(e)];
    l.i(static_cast<std::uint32_t>(ed.i + 1));
    l.j(static_cast<std::uint32_t>(ed.j + 1));
    const bool alive = r.link_alive[e] != 0;
    l.alive(alive);
    l.delay_ij(alive ? r.channel_delay[core::Topology::ChannelId(e, ed.i, ed.j)] : -1);
    l.delay_ji(alive ? r.channel_delay[core::Topology::ChannelId(e, ed.j, ed.i)] : -1);
  }
}

}  // namespace skein::dds
