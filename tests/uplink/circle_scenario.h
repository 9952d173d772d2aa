#pragma once
// The uplink tests' scenario: four agents on a ring from the corners of a 4 m x 3 m box to the
// paper's 1 m time-varying circle (sigma 0.2 s, the paper's gains, every link alive).
#include <string>

namespace skein::ground::testing_support {

inline std::string CircleScenario(double t_m_s, int steps) {
  return "num_agents: 4\nsigma: 0.2\ngains: {k1: 0.08, k2: 0.13}\n"
         "edges: [[1, 2], [2, 3], [3, 4], [4, 1]]\nlink_model: {kind: bernoulli, p: 1.0}\n"
         "delays: {t_m: " +
         std::to_string(t_m_s) +
         "}\n"
         "formation: {kind: circle_consistent, radius: 1.0, period_steps: 48}\n"
         "initial: {kind: explicit, positions: [[2, 1.5, 0], [-2, 1.5, 0], [-2, -1.5, 0], "
         "[2, -1.5, 0]]}\nseed: 7\nsteps: " +
         std::to_string(steps) + "\n";
}

}  // namespace skein::ground::testing_support
