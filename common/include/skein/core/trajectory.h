#pragma once
/// @file
/// Deployment trajectories h_i(t) (paper Section III-C, Eq. 21/22): a straight line from a start
/// point that reaches its target and then holds there, at constant velocity (the paper's) or with
/// a smooth rest-to-rest profile (minimum jerk, trapezoidal velocity).

#include <cstdint>
#include <optional>

#include "skein/core/formation.h"
#include "skein/core/motion_profile.h"
#include "skein/core/swarm_spec.h"

namespace skein::core {

/// h(t) sampled on the step grid, with the design rule h_x(t+1) = h_x(t) + sigma h_v(t) exact at
/// every step, so that Eq. 21's feed-forward kappa (h_v(t+1) - h_v(t)) leaves no tracking error.
///
/// - kConstantVelocity: the printed h_i(t) = v t_s with t_s = 0 after arrival would jump back to
///   the start; the intent (NOTES.md) is a line that holds at the target. The arrival step is
///   K = round(|target - start| / (|v| sigma)) and the velocity is rescaled to
///   (target - start) / (K sigma), so that the line ends exactly on the target.
/// - kMinJerk, kTrapezoid: h_x(k) = start + u s(k sigma) for k < K = duration_steps, with u the
///   unit vector to the target and s the profile (skein/core/motion_profile.h) of duration
///   K sigma; h_x(k) = target for k >= K. The velocity is the forward difference
///   h_v(k) = (h_x(k+1) - h_x(k)) / sigma, and the feed-forward is the second difference over
///   sigma^2. By the mean value theorem each equals ds/dt, d^2s/dt^2 at some instant, so neither
///   exceeds the continuous profile's peak (the limits it was planned for).
/// Before step 0, h holds at the start with zero velocity.
class Trajectory {
 public:
  Trajectory() = default;
  /// @throws std::invalid_argument if a smooth profile has duration_steps < 1, or a trapezoid a
  /// non-positive acceleration or one too small to cover the distance in the duration.
  Trajectory(const TrajectorySpec& spec, double sigma_s);

  Reference At(std::int64_t step) const;
  std::int64_t arrival_step() const { return arrival_step_; }
  MotionProfileKind profile() const { return profile_; }

 private:
  Vec3 SmoothPosition(std::int64_t step) const;

  Vec3 start_{};
  Vec3 target_{};
  Vec3 velocity_{};
  double sigma_s_ = 1.0;
  std::int64_t arrival_step_ = 0;
  MotionProfileKind profile_ = MotionProfileKind::kConstantVelocity;
  Vec3 unit_{};  // smooth: (target - start) / |target - start|
  std::optional<MinJerkProfile> min_jerk_;
  std::optional<TrapezoidProfile> trapezoid_;
};

}  // namespace skein::core
