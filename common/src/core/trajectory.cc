#include "skein/core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "skein/core/vec3.h"

namespace skein::core {

Trajectory::Trajectory(const TrajectorySpec& spec, double sigma_s)
    : start_(spec.start), target_(spec.target), sigma_s_(sigma_s), profile_(spec.profile) {
  const Vec3 d = {target_[0] - start_[0], target_[1] - start_[1], target_[2] - start_[2]};
  if (profile_ != MotionProfileKind::kConstantVelocity) {
    if (spec.duration_steps < 1) {
      throw std::invalid_argument("Trajectory: a smooth profile needs duration_steps >= 1");
    }
    const double distance = Norm(d);
    const double duration = static_cast<double>(spec.duration_steps) * sigma_s;
    if (profile_ == MotionProfileKind::kMinJerk) {
      min_jerk_.emplace(distance, duration);
    } else {
      trapezoid_.emplace(distance, duration, spec.accel_mps2);
    }
    if (distance == 0.0) return;  // holds at the start (== target)
    for (int a = 0; a < 3; ++a) unit_[a] = d[a] / distance;
    arrival_step_ = spec.duration_steps;
    return;
  }
  const double speed = Norm(spec.velocity);
  if (speed <= 0.0 || Norm(d) == 0.0) return;  // holds at the start (== target)
  arrival_step_ = std::max<std::int64_t>(1, std::llround(Norm(d) / (speed * sigma_s)));
  const double duration = static_cast<double>(arrival_step_) * sigma_s;
  for (int a = 0; a < 3; ++a) velocity_[a] = d[a] / duration;
}

Vec3 Trajectory::SmoothPosition(std::int64_t step) const {
  if (step <= 0) return start_;
  if (step >= arrival_step_) return target_;
  const double t = static_cast<double>(step) * sigma_s_;
  const double s = min_jerk_ ? min_jerk_->Position(t) : trapezoid_->Position(t);
  return {start_[0] + unit_[0] * s, start_[1] + unit_[1] * s, start_[2] + unit_[2] * s};
}

Reference Trajectory::At(std::int64_t step) const {
  Reference r;
  if (step >= arrival_step_) {
    r.pos = target_;
    return r;
  }
  if (profile_ != MotionProfileKind::kConstantVelocity) {
    r.pos = SmoothPosition(step);
    if (step < 0) return r;
    const Vec3 next = SmoothPosition(step + 1);
    for (int a = 0; a < 3; ++a) r.vel[a] = (next[a] - r.pos[a]) / sigma_s_;
    return r;
  }
  const double t = static_cast<double>(step < 0 ? 0 : step) * sigma_s_;
  for (int a = 0; a < 3; ++a) {
    r.pos[a] = start_[a] + velocity_[a] * t;
    r.vel[a] = step < 0 ? 0.0 : velocity_[a];
  }
  return r;
}

}  // namespace skein::core
