#pragma once
/// @file
/// The simulated Crazyflie's flight dynamics: a point mass that tracks the current setpoint with a
/// PD position loop, limited thrust, and ground contact at z = 0.

#include <array>

namespace skein::cfsim {

using Vec3 = std::array<double, 3>;

/// What the commander hands the controller this step (firmware setpoint_t, reduced).
struct ControlSetpoint {
  enum class Mode {
    kMotorsOff,  ///< no thrust (null setpoint, stop, watchdog shutdown, locked)
    kLevelOut,   ///< watchdog warning: level attitude, hover thrust, horizontal and vertical speed
                 ///< damped to zero (firmware supervisor WarningLevelOut, reduced)
    kTrack,      ///< track p_W, v_W, a_W (feed-forward) and yaw
  };
  Mode mode = Mode::kMotorsOff;
  Vec3 p_W{};  ///< position [m], world frame (x forward, z up)
  Vec3 v_W{};  ///< velocity [m/s]
  Vec3 a_W{};  ///< feed-forward acceleration [m/s^2]
  double yaw_rad = 0.0;
};

/// Gains and limits of the tracking model. The defaults give a critically damped loop with a
/// 0.4 s time constant, a thrust-to-weight ratio of 2 and a 30 degree tilt limit.
struct DynamicsParams {
  double kp_1_s2 = 25.0;               ///< position gain [1/s^2] (omega_n = 5 rad/s)
  double kd_1_s = 10.0;                ///< velocity gain [1/s] (zeta = 1)
  double max_tilt_acc_m_s2 = 5.66;     ///< horizontal acceleration limit, g tan(30 deg)
  double max_thrust_acc_m_s2 = 19.62;  ///< thrust acceleration limit (2 g); never below 0
  double level_out_damping_1_s = 2.0;  ///< velocity decay rate in level-out [1/s]
  double yaw_time_constant_s = 0.2;    ///< first-order yaw tracking
  double gravity_m_s2 = 9.81;
};

/// The true state; the simulated estimator reports it unchanged (stateEstimate.*).
struct DroneState {
  Vec3 p_W{};
  Vec3 v_W{};
  Vec3 a_W{};  ///< last acceleration, gravity excluded from thrust (what the IMU integrates)
  double yaw_rad = 0.0;
  double thrust_acc_m_s2 = 0.0;  ///< commanded collective thrust / mass
  bool on_ground = true;
};

/// One integration step of dt_s (semi-implicit Euler):
///   a_cmd = a_ff + kp (p_sp - p) + kd (v_sp - v)                       (kTrack)
///   a_cmd = -c v                                                         (kLevelOut)
///   horizontal a_cmd clipped to |a_xy| <= max_tilt_acc; thrust T = a_cmd_z + g clipped to
///   [0, max_thrust_acc]; kMotorsOff: T = 0, a_xy = 0.
///   a = (a_xy, T - g); v += a dt; p += v dt.
/// Ground contact: below z = 0 the drone is put back on z = 0 with no downward speed; on the
/// ground and not lifting off (T <= g) it does not slide (v_xy = 0). Yaw follows its setpoint
/// with a first-order lag (motors on only).
void StepDynamics(const DynamicsParams& params, const ControlSetpoint& setpoint, double dt_s,
                  DroneState* state);

/// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

}  // namespace skein::cfsim
