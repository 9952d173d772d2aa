#pragma once
/// @file
/// The full reference r_i(t) = f_i(t) + h_i(t) of each agent (formation plus deployment
/// trajectory) and its feed-forward acceleration kappa * (r_iv(t+1) - r_iv(t)) (Eq. 3, 12, 21).

#include <cstdint>
#include <vector>

#include "skein/core/formation.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/trajectory.h"

namespace skein::core {

/// Reference of every agent at any step; a pure function of (spec, i, step).
class ReferenceModel {
 public:
  explicit ReferenceModel(const SwarmSpec& spec);

  int num_agents() const { return num_agents_; }
  /// r_i(t) = f_i(t) + h_i(t).
  Reference At(int i, std::int64_t step) const;
  /// r_j(t) for all agents at once (one sin/cos per step instead of one per agent);
  /// bit-identical to At().
  void FillAll(std::int64_t step, std::vector<Reference>* out) const;
  /// r_j(t) for agents j in [begin, end) into out[j] (out holds all N); bit-identical to At().
  void FillRange(std::int64_t step, int begin, int end, Reference* out) const;
  /// kappa * Delta r_iv(t) = (r_iv(t+1) - r_iv(t)) / sigma, from two references.
  Vec3 Feedforward(const Reference& now, const Reference& next) const {
    return {(next.vel[0] - now.vel[0]) / sigma_s_, (next.vel[1] - now.vel[1]) / sigma_s_,
            (next.vel[2] - now.vel[2]) / sigma_s_};
  }

 private:
  Reference Combine(int i, std::int64_t step, const Vec3& p_now, const Vec3& p_other) const;

  int num_agents_;
  double sigma_s_;
  bool printed_;
  Formation formation_;
  std::vector<Trajectory> trajectories_;  // empty: h = 0
};

}  // namespace skein::core
