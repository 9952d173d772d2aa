#include "skein/dds/convert.h"

#include <stdexcept>
#include <string>

namespace skein::dds {

msg::Vec3 ToMsg(const core::Vec3& v) {
  msg::Vec3 m;
  m.x(v[0]);
  m.y(v[1]);
  m.z(v[2]);
  return m;
}

core::Vec3 FromMsg(const msg::Vec3& v) { return {v.x(), v.y(), v.z()}; }

msg::AgentState ToMsg(int agent, std::int64_t step, const core::AgentState& s) {
  msg::AgentState m;
  m.id(static_cast<std::uint32_t>(agent + 1));
  m.step(step);
  m.pos(ToMsg(s.pos));
  m.vel(ToMsg(s.vel));
  m.internal_delay(-1);
  return m;
}

core::AgentState FromMsg(const msg::AgentState& m) {
  core::AgentState s;
  s.pos = FromMsg(m.pos());
  s.vel = FromMsg(m.vel());
  return s;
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
    m.trajectories().push_back(mt);
  }
  m.delay_compensated(spec.delay_compensated);
  m.start_step(0);
  m.num_steps(spec.steps);
  m.start_time_ns(start_time_ns);
  return m;
}

void ApplyMission(const msg::Mission& m, core::SwarmSpec* spec) {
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
  spec->formation.kind = kind;
  spec->formation.radius_m = m.radius_m();
  spec->formation.period_steps = m.period_steps();
  spec->formation.spacing_m = m.spacing_m();
  spec->formation.direction = FromMsg(m.direction());
  spec->formation.offsets.clear();
  for (const auto& o : m.offsets()) spec->formation.offsets.push_back(FromMsg(o));
  spec->deployment.clear();
  for (const auto& t : m.trajectories()) {
    spec->deployment.push_back({FromMsg(t.start()), FromMsg(t.target()), FromMsg(t.velocity())});
  }
  spec->delay_compensated = m.delay_compensated();
  spec->steps = m.num_steps();
}

msg::LinkStatus MakeLinkStatus(const core::Topology& topology, const core::NetworkRealization& r) {
  msg::LinkStatus s;
  s.step(r.step);
  for (int e = 0; e < topology.num_edges(); ++e) {
    const core::Edge& ed = topology.edges()[e];
    msg::LinkState l;
    l.i(static_cast<std::uint32_t>(ed.i + 1));
    l.j(static_cast<std::uint32_t>(ed.j + 1));
    const bool alive = r.link_alive[e] != 0;
    l.alive(alive);
    l.delay_ij(alive ? r.channel_delay[core::Topology::ChannelId(e, ed.i, ed.j)] : -1);
    l.delay_ji(alive ? r.channel_delay[core::Topology::ChannelId(e, ed.j, ed.i)] : -1);
    s.links().push_back(l);
  }
  return s;
}

}  // namespace skein::dds
