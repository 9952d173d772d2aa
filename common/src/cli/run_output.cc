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
  for (std::size_t i = 0; i < v.states.size(); ++i) {
    const auto& s = v.states[i];
    const auto& r = v.refs[i];
    const auto& u = v.inputs[i];
    out_ << v.step << ',' << static_cast<double>(v.step) * sigma_s_ << ',' << i + 1;
    for (int a = 0; a < 3; ++a) out_ << ',' << s.pos[a];
    for (int a = 0; a < 3; ++a) out_ << ',' << s.vel[a];
    for (int a = 0; a < 3; ++a) out_ << ',' << r.pos[a];
    for (int a = 0; a < 3; ++a) out_ << ',' << r.vel[a];
    for (int a = 0; a < 3; ++a) out_ << ',' << s.pos[a] - r.pos[a];
    for (int a = 0; a < 3; ++a) out_ << ',' << u[a];
    out_ << ',' << v.network->internal_delay[i] << '\n';
  }
}

LinksCsvWriter::LinksCsvWriter(const std::string& path) : out_(OpenOrThrow(path)) {
  out_ << "step,i,j,alive,delay_ij,delay_ji\n";
}

void LinksCsvWriter::Write(const core::StepView& v) {
  const auto& edges = v.topology->edges();
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const int i = edges[e].i, j = edges[e].j;
    const bool alive = v.network->link_alive[e] != 0;
    const int ei = static_cast<int>(e);
    out_ << v.step << ',' << i + 1 << ',' << j + 1 << ',' << (alive ? 1 : 0) << ',';
    if (alive) {
      out_ << v.network->channel_delay[core::Topology::ChannelId(ei, i, j)] << ','
           << v.network->channel_delay[core::Topology::ChannelId(ei, j, i)];
    } else {
      out_ << ',';
    }
    out_ << '\n';
  }
}

void WriteSummaryJson(JsonWriter& w, const core::SimulationSummary& s) {
  w.BeginObject();
  w.Key("steps");
  w.Integer(s.steps);
  w.Key("num_agents");
  w.Integer(s.num_agents);
  w.Key("tail_start_step");
  w.Integer(s.tail_start_step);
  w.Key("rms_error_tail_m");
  w.Number(s.rms_error_tail_m);
  w.Key("max_error_tail_m");
  w.Number(s.max_error_tail_m);
  w.Key("max_error_m");
  w.Number(s.max_error_m);
  w.Key("final_rms_error_m");
  w.Number(s.final_rms_error_m);
  w.Key("tail_growth_per_step");
  w.Number(s.tail_growth_per_step);
  w.Key("diverged");
  w.Bool(s.diverged);
  w.Key("divergence_step");
  w.Integer(s.divergence_step);
  w.Key("links_alive_fraction");
  w.Number(s.links_alive_fraction);
  w.EndObject();
}

std::string FormatSummary(const core::SimulationSummary& s) {
  std::ostringstream os;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "steps %lld, agents %d, links alive %.1f%%\n"
                "RMS formation error over the last 20%% (steps %lld..%lld): %.6g m\n"
                "max error in that window: %.6g m; over the run: %.6g m; final RMS: %.6g m\n"
                "tail growth: %.3g per step; %s\n",
                static_cast<long long>(s.steps), s.num_agents, 100.0 * s.links_alive_fraction,
                static_cast<long long>(s.tail_start_step), static_cast<long long>(s.steps - 1),
                s.rms_error_tail_m, s.max_error_tail_m, s.max_error_m, s.final_rms_error_m,
                s.tail_growth_per_step,
                s.diverged ? ("DIVERGED at step " + std::to_string(s.divergence_step)).c_str()
                           : "no divergence");
  os << buf;
  return os.str();
}

}  // namespace skein::cli
