#include "skein/core/trajectory.h"

#include <cmath>

namespace skein::core {
namespace {

double Norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

}  // namespace

Trajectory::Trajectory(const TrajectorySpec& spec, double sigma_s)
    : start_(spec.start), target_(spec.target), sigma_s_(sigma_s) {
  const Vec3 d = {target_[0] - start_[0], target_[1] - start_[1], target_[2] - start_[2]};
  const double speed = Norm(spec.velocity);
  if (speed <= 0.0 || Norm(d) == 0.0) return;  // holds at the start (== target)
  arrival_step_ = std::max<std::int64_t>(1, std::llround(Norm(d) / (speed * sigma_s)));
  const double duration = static_cast<double>(arrival_step_) * sigma_s;
  for (int a = 0; a < 3; ++a) velocity_[a] = d[a] / duration;
}

Reference Trajectory::At(std::int64_t step) const {
  Reference r;
  if (step >= arrival_step_) {
    r.pos = target_;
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
