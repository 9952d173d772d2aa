#include "skein/core/motion_profile.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skein::core {
namespace {

bool FiniteNonNegative(double x) { return std::isfinite(x) && x >= 0.0; }
bool FinitePositive(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

MinJerkProfile::MinJerkProfile(double distance_m, double duration_s)
    : distance_m_(distance_m), duration_s_(duration_s) {
  if (!FiniteNonNegative(distance_m) || !FinitePositive(duration_s)) {
    throw std::invalid_argument("MinJerkProfile: needs distance >= 0 and duration > 0");
  }
}

double MinJerkProfile::Position(double t_s) const {
  const double tau = std::clamp(t_s / duration_s_, 0.0, 1.0);
  const double tau3 = tau * tau * tau;
  return distance_m_ * tau3 * (10.0 + tau * (-15.0 + 6.0 * tau));
}

double MinJerkProfile::Velocity(double t_s) const {
  const double tau = std::clamp(t_s / duration_s_, 0.0, 1.0);
  // 30 tau^2 (1 - tau)^2 D / T
  const double u = tau * (1.0 - tau);
  return 30.0 * u * u * distance_m_ / duration_s_;
}

double MinJerkProfile::Acceleration(double t_s) const {
  const double tau = std::clamp(t_s / duration_s_, 0.0, 1.0);
  // 60 tau (1 - tau) (1 - 2 tau) D / T^2
  return 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) * distance_m_ / (duration_s_ * duration_s_);
}

double MinJerkProfile::MinDuration(double distance_m, const MotionLimits& limits) {
  if (!FiniteNonNegative(distance_m) || !(limits.v_max_mps > 0.0) || !(limits.a_max_mps2 > 0.0)) {
    throw std::invalid_argument("MinJerkProfile::MinDuration: needs D >= 0 and limits > 0");
  }
  if (distance_m == 0.0) return 0.0;
  if (std::isinf(limits.v_max_mps) && std::isinf(limits.a_max_mps2)) {
    throw std::invalid_argument(
        "min_jerk: give v_max, a_max or a duration (without limits there is no shortest time)");
  }
  double t = 0.0;
  if (std::isfinite(limits.v_max_mps)) t = kMinJerkPeakSpeedFactor * distance_m / limits.v_max_mps;
  if (std::isfinite(limits.a_max_mps2)) {
    t = std::max(t, std::sqrt(kMinJerkPeakAccelFactor * distance_m / limits.a_max_mps2));
  }
  return t;
}

TrapezoidProfile::TrapezoidProfile(double distance_m, double duration_s, double accel_mps2)
    : distance_m_(distance_m), duration_s_(duration_s), accel_mps2_(accel_mps2) {
  if (!FiniteNonNegative(distance_m) || !FinitePositive(duration_s) ||
      !FinitePositive(accel_mps2)) {
    throw std::invalid_argument(
        "TrapezoidProfile: needs distance >= 0, duration > 0 and acceleration > 0");
  }
  const double a = accel_mps2, t = duration_s, d = distance_m;
  const double disc = a * a * t * t - 4.0 * a * d;
  if (disc < -1e-12 * a * a * t * t) {
    throw std::invalid_argument(
        "TrapezoidProfile: duration " + std::to_string(t) +
        " s is shorter than 2 sqrt(D / a) = " + std::to_string(2.0 * std::sqrt(d / a)) + " s");
  }
  cruise_mps_ = 0.5 * (a * t - std::sqrt(std::max(0.0, disc)));
  ramp_s_ = cruise_mps_ / a;
}

double TrapezoidProfile::Position(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  const double a = accel_mps2_;
  if (t <= ramp_s_) return 0.5 * a * t * t;
  const double t_end = duration_s_ - t;
  if (t_end <= ramp_s_) return distance_m_ - 0.5 * a * t_end * t_end;
  return 0.5 * a * ramp_s_ * ramp_s_ + cruise_mps_ * (t - ramp_s_);
}

double TrapezoidProfile::Velocity(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  if (t <= ramp_s_) return accel_mps2_ * t;
  const double t_end = duration_s_ - t;
  if (t_end <= ramp_s_) return accel_mps2_ * t_end;
  return cruise_mps_;
}

double TrapezoidProfile::Acceleration(double t_s) const {
  if (t_s < 0.0 || t_s >= duration_s_) return 0.0;
  if (t_s < ramp_s_) return accel_mps2_;
  if (duration_s_ - t_s <= ramp_s_) return -accel_mps2_;
  return 0.0;
}

double TrapezoidProfile::MinDuration(double distance_m, const MotionLimits& limits) {
  if (!FiniteNonNegative(distance_m) || !(limits.v_max_mps > 0.0) ||
      !FinitePositive(limits.a_max_mps2)) {
    throw std::invalid_argument("trapezoid: needs D >= 0, v_max > 0 and a finite a_max > 0");
  }
  if (distance_m == 0.0) return 0.0;
  const double v = limits.v_max_mps, a = limits.a_max_mps2;
  if (std::isfinite(v) && distance_m >= v * v / a) return distance_m / v + v / a;
  return 2.0 * std::sqrt(distance_m / a);
}

}  // namespace skein::core
