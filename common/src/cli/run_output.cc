#include "skein/cli/run_output.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace skein::cli {
namespace {

std::ofstream OpenOrThrow(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot create '" + path + "'");
  out.precision(17);
  return out;
}

}  // namespace

StatesCsvWriter::StatesCsvWriter(const std::string& path, double sigma_s)
    : out_(OpenOrThrow(path)), sigma_s_(sigma_s) {
  out_ << "step,t_s,agent,x,y,z,vx,vy,vz,rx,ry,rz,rvx,rvy,rvz,ex,ey,ez,ux,uy,uz,internal_delay\n";
}

void StatesCsvWriter::Write(const core::StepView& v) {
  StateRow row;
  row.step = v.step;
  for (std::size_t i = 0; i < v.states.size(); ++i) {
    row.agent_id = static_cast<int>(i) + 1;
    row.state = v.states[i];
    row.ref = v.refs[i];
    row.input = v.inputs[i];
    row.internal_delay = v.network->internal_delay[i];
    WriteRow(row);
  }
}

void StatesCsvWriter::WriteRow(const StateRow& row) {
  const auto& s = row.state;
  const auto& r = row.ref;
  out_ << row.step << ',' << static_cast<double>(row.step) * sigma_s_ << ',' << row.agent_id;
  for (int a = 0; a < 3; ++a) out_ << ',' << s.pos[a];
  for (int a = 0; a < 3; ++a) out_ << ',' << s.vel[a];
  for (int a = 0; a < 3; ++a) out_ << ',' << r.pos[a];
  for (int a = 0; a < 3; ++a) out_ << ',' << r.vel[a];
  for (int a = 0; a < 3; ++a) out_ << ',' << s.pos[a] - r.pos[a];
  for (int a = 0; a < 3; ++a) {
    out_ << ',';
    if (row.input) out_ << (*row.input)[a];
  }
  out_ << ',';
  if (row.internal_delay) out_ << *row.internal_delay;
  out_ << '\n';
}

LinksCsvWriter::LinksCsvWriter(const std::string& path) : out_(OpenOrThrow(path)) {
  out_ << "step,i,j,alive,delay_ij,delay_ji\n";
}

void LinksCsvWriter::Write(const core::StepView& v) {
  const auto& edges = v.topology->edges();
  LinkRow row;
  row.step = v.step;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const int i = edges[e].i, j = edges[e].j;
    const int ei = static_cast<int>(e);
    row.i = i + 1;
    row.j = j + 1;
    row.alive = v.network->link_alive[e] != 0;
    row.delay_ij = v.network->channel_delay[core::Topology::ChannelId(ei, i, j)];
    row.delay_ji = v.network->channel_delay[core::Topology::ChannelId(ei, j, i)];
    WriteRow(row);
  }
}

void LinksCsvWriter::WriteRow(const LinkRow& row) {
  out_ << row.step << ',' << row.i << ',' << row.j << ',' << (row.alive ? 1 : 0) << ',';
  if (row.alive) {
    out_ << row.delay_ij << ',' << row.delay_ji;
  } else {
    out_ << ',';
  }
  out_ << '\n';
}

nlohmann::json SummaryToJson(const core::SimulationSummary& s) {
  return {{"steps", s.steps},
          {"num_agents", s.num_agents},
          {"tail_start_step", s.tail_start_step},
          {"rms_error_tail_m", s.rms_error_tail_m},
          {"max_error_tail_m", s.max_error_tail_m},
          {"max_error_m", s.max_error_m},
          {"final_rms_error_m", s.final_rms_error_m},
          {"tail_growth_per_step", s.tail_growth_per_step},
          {"diverged", s.diverged},
          {"divergence_step", s.divergence_step},
          {"links_alive_fraction", s.links_alive_fraction}};
}

nlohmann::json VerdictsToJson(const core::SampleCounters& c) {
  nlohmann::json out = nlohmann::json::object();
  for (int k = 0; k < core::kNumSampleVerdicts; ++k) {
    const auto v = static_cast<core::SampleVerdict>(k);
    out[std::string(core::VerdictName(v))] = c[v];
  }
  return out;
}

void WriteJsonFile(const std::string& path, const nlohmann::json& value) {
  std::ofstream out(path);
  out << value.dump(2) << '\n';
  if (!out.flush()) throw std::runtime_error("cannot write '" + path + "'");
}

std::string FormatSummary(const core::SimulationSummary& s) {
  std::ostringstream os;
  // Large enough for any %f of a double (about 310 characters), so nothing is ever truncated.
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "steps %lld, agents %d, links alive %.1f%%\n"
                "RMS formation error over the last 20%% (steps %lld..%lld): %.6g m\n"
                "max error in that window: %.6g m; over the run: %.6g m; final RMS: %.6g m\n"
                "tail growth: %.3g per step; ",
                static_cast<long long>(s.steps), s.num_agents, 100.0 * s.links_alive_fraction,
                static_cast<long long>(s.tail_start_step), static_cast<long long>(s.steps - 1),
                s.rms_error_tail_m, s.max_error_tail_m, s.max_error_m, s.final_rms_error_m,
                s.tail_growth_per_step);
  os << buf;
  if (s.diverged) {
    os << "DIVERGED at step " << s.divergence_step << '\n';
  } else {
    os << "no divergence\n";
  }
  return os.str();
}

}  // namespace skein::cli
