#pragma once
/// @file
/// Rest-to-rest motion along a straight line of length D in the path coordinate s in [0, D]:
/// minimum jerk and trapezoidal velocity, their closed-form peaks and the shortest durations that
/// respect a speed and an acceleration limit. The deployment trajectories h_i use them.

#include <limits>

namespace skein::core {

/// Limits on |ds/dt| and |d^2s/dt^2|; infinity means none.
struct MotionLimits {
  double v_max_mps = std::numeric_limits<double>::infinity();
  double a_max_mps2 = std::numeric_limits<double>::infinity();
};

/// Peak speed of the minimum-jerk profile, 15/8 D/T = 1.875 D/T, at tau = 1/2.
inline constexpr double kMinJerkPeakSpeedFactor = 1.875;
/// Peak |acceleration| of the minimum-jerk profile, 10/sqrt(3) D/T^2 = 5.7735 D/T^2, at
/// tau = 1/2 -+ sqrt(3)/6.
inline constexpr double kMinJerkPeakAccelFactor = 5.773502691896258;

/// Minimum-jerk rest-to-rest motion (Flash and Hogan 1985): with tau = t/T clamped to [0, 1],
/// @f[ s(t) = D (10 \tau^3 - 15 \tau^4 + 6 \tau^5) @f]
/// so s, ds/dt and d^2s/dt^2 are 0 at t = 0, and D, 0, 0 at t = T.
/// @throws std::invalid_argument unless D >= 0 and T > 0 (both finite).
class MinJerkProfile {
 public:
  MinJerkProfile(double distance_m, double duration_s);

  double Position(double t_s) const;      ///< s(t) [m]
  double Velocity(double t_s) const;      ///< ds/dt [m/s]
  double Acceleration(double t_s) const;  ///< d^2s/dt^2 [m/s^2]
  double peak_speed_mps() const { return kMinJerkPeakSpeedFactor * distance_m_ / duration_s_; }
  double peak_accel_mps2() const {
    return kMinJerkPeakAccelFactor * distance_m_ / (duration_s_ * duration_s_);
  }
  double distance_m() const { return distance_m_; }
  double duration_s() const { return duration_s_; }

  /// The shortest T with peak speed <= v_max and peak acceleration <= a_max:
  /// max(1.875 D / v_max, sqrt(5.7735 D / a_max)); 0 for D = 0.
  /// @throws std::invalid_argument if D > 0 and both limits are infinite, or a limit is <= 0.
  static double MinDuration(double distance_m, const MotionLimits& limits);

 private:
  double distance_m_;
  double duration_s_;
};

/// Trapezoidal velocity rest-to-rest: accelerate at a for t_a, cruise at v_c = a t_a, decelerate
/// at a for t_a; D = v_c (T - t_a). For a given T and a the cruise speed is the smaller root of
/// v_c^2 / a - v_c T + D = 0, v_c = (a T - sqrt(a^2 T^2 - 4 a D)) / 2, which exists when
/// T >= 2 sqrt(D / a) (the triangular profile, t_a = T/2).
class TrapezoidProfile {
 public:
  /// @throws std::invalid_argument unless D >= 0, T > 0, a > 0 (finite) and T >= 2 sqrt(D/a)
  /// (up to a relative 1e-12).
  TrapezoidProfile(double distance_m, double duration_s, double accel_mps2);

  double Position(double t_s) const;      ///< s(t) [m]
  double Velocity(double t_s) const;      ///< ds/dt [m/s]
  double Acceleration(double t_s) const;  ///< d^2s/dt^2 [m/s^2] (0 at the joins' right sides)
  double cruise_mps() const { return cruise_mps_; }
  double ramp_s() const { return ramp_s_; }
  double accel_mps2() const { return accel_mps2_; }
  double distance_m() const { return distance_m_; }
  double duration_s() const { return duration_s_; }

  /// The shortest T under the limits: D / v_max + v_max / a_max when D >= v_max^2 / a_max (it
  /// reaches v_max), else 2 sqrt(D / a_max) (triangular); 0 for D = 0.
  /// @throws std::invalid_argument unless a_max is finite and > 0 and v_max > 0.
  static double MinDuration(double distance_m, const MotionLimits& limits);

 private:
  double distance_m_;
  double duration_s_;
  double accel_mps2_;
  double cruise_mps_ = 0.0;
  double ramp_s_ = 0.0;
};

}  // namespace skein::core
