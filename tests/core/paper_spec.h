#pragma once
// The paper's Section IV settings built in code (independent of the YAML loader), for tests.

#include "skein/core/swarm_spec.h"

namespace skein::core::testing {

/// N = 4, sigma = 0.2 s, K = [0.08, 0.13], ring 1-2-3-4-1, consistent circle of radius 1 m and
/// period 48 steps, initial positions uniform in [-5, 5] m.
inline SwarmSpec PaperSpec(double p = 1.0, double t_m_s = 0.0) {
  SwarmSpec s;
  s.name = "paper";
  s.num_agents = 4;
  s.sigma_s = 0.2;
  s.gains = {0.08, 0.13};
  s.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  s.link.p = p;
  s.delays.t_m_s = t_m_s;
  if (t_m_s > 0) {
    s.delays.internal_default.kind = DelaySpec::Kind::kUniform;
    s.delays.channel_default.kind = DelaySpec::Kind::kUniform;
  }
  s.formation.kind = FormationSpec::Kind::kCircleConsistent;
  s.formation.radius_m = 1.0;
  s.formation.period_steps = 48;
  s.seed = 20240601;
  s.steps = 3000;
  return s;
}

}  // namespace skein::core::testing
