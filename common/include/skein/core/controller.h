#pragma once
/// @file
/// The formation controller (paper Eq. 3, 12 and 21) as a pure function of the samples an agent
/// holds, and the model step (Eq. 1/2). The simulator and the agent processes call this same code.

#include <span>

#include "skein/core/formation.h"
#include "skein/core/swarm_spec.h"

namespace skein::core {

/// A UAV's state xi_i = [x_i, v_i] per axis, world frame [m, m/s].
struct AgentState {
  Vec3 pos{};
  Vec3 vel{};
};

/// What the controller knows of one agent (itself or a neighbour): a sample xi_j(t - tau) and the
/// reference it is compared with: r_j(t) as printed in Eq. 12, or r_j(t - tau) when delay
/// compensation is on (the sample's own step).
struct ControlSample {
  AgentState state;
  Reference ref;
};

/// Per-axis formation error term s = k1 (x - r_x) + k2 (v - r_v) of a state against a reference.
inline Vec3 CalcErrorTerm(const Gains& k, const AgentState& xi, const Reference& r) {
  Vec3 out;
#pragma GCC unroll 3
  for (int a = 0; a < 3; ++a) {
    out[a] = k.k1 * (xi.pos[a] - r.pos[a]) + k.k2 * (xi.vel[a] - r.vel[a]);
  }
  return out;
}
inline Vec3 CalcErrorTerm(const Gains& k, const ControlSample& s) {
  return CalcErrorTerm(k, s.state, s.ref);
}

/// The start of Eq. 12 before any neighbour: u = kappa Delta r_iv - s_i.
inline Vec3 StartControlInput(const Vec3& s_i, const Vec3& feedforward) {
  Vec3 u;
#pragma GCC unroll 3
  for (int a = 0; a < 3; ++a) u[a] = feedforward[a] - s_i[a];
  return u;
}

/// One neighbour's consensus term of Eq. 12, u += w_ij (s_j - s_i), with w_ij in {0, 1}. With
/// w_ij = 0, u is left exactly as it was (a select, not an addition of zero), so a caller that
/// visits every base link and one that visits only the alive ones get bit-identical inputs.
inline void AddConsensusTerm(const Vec3& s_i, const Vec3& s_j, bool w_ij, Vec3* u) {
#pragma GCC unroll 3
  for (int a = 0; a < 3; ++a) {
    const double sum = (*u)[a] + (s_j[a] - s_i[a]);
    (*u)[a] = w_ij ? sum : (*u)[a];
  }
}

/// Hybrid-delay formation protocol for agent i (paper Eq. 12; Eq. 21 when r includes h), with
/// K2 = K and K1 = -K:
/// @f[ u_i(t) = -K(\xi_i(t-\tau_{ii}) - r_i) + \kappa \Delta r_{iv}(t)
///      + K \sum_j w_{ij}(t)\,[(\xi_j(t-\tau_{ji}) - r_j) - (\xi_i(t-\tau_{ii}) - r_i)] @f]
/// `self` is agent i's own sample taken tau_ii steps late; `neighbours` holds one sample per alive
/// link (w_ij = 1) in ascending j, each tau_ji steps late. The degree term (1 + d_i) s_i goes with
/// the internal delay, as NOTES.md reads Eq. 12. `feedforward` is kappa * Delta r_iv(t) [m/s^2].
/// The consensus term compares errors xi - f - h; for agents that share h (the paper's use of
/// Eq. 21) this equals the printed (xi - f) difference.
/// @returns u_i(t) [m/s^2] per axis. Summation order is fixed (ascending j) so that every process
/// computes bit-identical inputs.
inline Vec3 CalcControlInput(const Gains& k, const ControlSample& self,
                             std::span<const ControlSample> neighbours, const Vec3& feedforward) {
  const Vec3 s_i = CalcErrorTerm(k, self);
  Vec3 u = StartControlInput(s_i, feedforward);
  for (const ControlSample& n : neighbours) AddConsensusTerm(s_i, CalcErrorTerm(k, n), true, &u);
  return u;
}

/// The double-integrator model of paper Eq. 1: x(t+1) = x + sigma v, v(t+1) = v + sigma u.
inline AgentState StepModel(const AgentState& xi, const Vec3& u, double sigma_s) {
  AgentState next;
#pragma GCC unroll 3
  for (int a = 0; a < 3; ++a) {
    next.pos[a] = xi.pos[a] + sigma_s * xi.vel[a];
    next.vel[a] = xi.vel[a] + sigma_s * u[a];
  }
  return next;
}

}  // namespace skein::core
