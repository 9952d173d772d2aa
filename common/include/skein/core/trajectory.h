#pragma once
/// @file
/// Deployment trajectories h_i(t) (paper Section III-C, Eq. 21/22): a straight line from a start
/// point at constant velocity that reaches its target and then holds there.

#include <cstdint>

#include "skein/core/formation.h"
#include "skein/core/swarm_spec.h"

namespace skein::core {

/// h(t) sampled on the step grid. The printed h_i(t) = v t_s with t_s = 0 after arrival would
/// jump back to the start; the intent (NOTES.md) is a line that holds at the target. The arrival
/// step is K = round(|target - start| / (|v| sigma)) and the velocity is rescaled to
/// (target - start) / (K sigma), so that h_x(t+1) = h_x(t) + sigma h_v(t) holds exactly and the
/// line ends exactly on the target.
class Trajectory {
 public:
  Trajectory() = default;
  Trajectory(const TrajectorySpec& spec, double sigma_s);

  Reference At(std::int64_t step) const;
  std::int64_t arrival_step() const { return arrival_step_; }

 private:
  Vec3 start_{};
  Vec3 target_{};
  Vec3 velocity_{};
  double sigma_s_ = 1.0;
  std::int64_t arrival_step_ = 0;
};

}  // namespace skein::core
