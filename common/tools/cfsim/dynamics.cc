#include "common/tools/cfsim/dynamics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace skein::cfsim {

double WrapAngle(double angle_rad) {
  const double two_pi = 2.0 * std::numbers::pi;
  double a = std::fmod(angle_rad + std::numbers::pi, two_pi);
  if (a < 0) a += two_pi;
  return a - std::numbers::pi;
}

void StepDynamics(const DynamicsParams& params, const ControlSetpoint& setpoint, double dt_s,
                  DroneState* state) {
  Vec3 a_cmd{};
  double thrust = 0.0;
  const double g = params.gravity_m_s2;
  switch (setpoint.mode) {
    case ControlSetpoint::Mode::kMotorsOff:
      break;
    case ControlSetpoint::Mode::kLevelOut:
      for (int i = 0; i < 3; ++i) a_cmd[i] = -params.level_out_damping_1_s * state->v_W[i];
      thrust = std::clamp(a_cmd[2] + g, 0.0, params.max_thrust_acc_m_s2);
      break;
    case ControlSetpoint::Mode::kTrack:
      for (int i = 0; i < 3; ++i) {
        a_cmd[i] = setpoint.a_W[i] + params.kp_1_s2 * (setpoint.p_W[i] - state->p_W[i]) +
                   params.kd_1_s * (setpoint.v_W[i] - state->v_W[i]);
      }
      thrust = std::clamp(a_cmd[2] + g, 0.0, params.max_thrust_acc_m_s2);
      break;
  }
  const bool motors_on = setpoint.mode != ControlSetpoint::Mode::kMotorsOff;
  // Horizontal acceleration comes from tilting the thrust: none without it, and limited.
  double ax = motors_on ? a_cmd[0] : 0.0;
  double ay = motors_on ? a_cmd[1] : 0.0;
  const double a_xy = std::hypot(ax, ay);
  if (a_xy > params.max_tilt_acc_m_s2) {
    ax *= params.max_tilt_acc_m_s2 / a_xy;
    ay *= params.max_tilt_acc_m_s2 / a_xy;
  }
  const Vec3 a{ax, ay, thrust - g};
  state->thrust_acc_m_s2 = thrust;
  for (int i = 0; i < 3; ++i) {
    state->v_W[i] += a[i] * dt_s;
    state->p_W[i] += state->v_W[i] * dt_s;
  }
  state->a_W = a;
  // Ground contact.
  const bool lifting = thrust > g;
  if (state->p_W[2] <= 0.0) {
    state->p_W[2] = 0.0;
    if (state->v_W[2] < 0.0) state->v_W[2] = 0.0;
    if (!lifting) {
      state->v_W[0] = 0.0;
      state->v_W[1] = 0.0;
      state->a_W = {0.0, 0.0, 0.0};
    }
    state->on_ground = !lifting;
  } else {
    state->on_ground = false;
  }
  if (motors_on && setpoint.mode == ControlSetpoint::Mode::kTrack) {
    const double error = WrapAngle(setpoint.yaw_rad - state->yaw_rad);
    const double alpha = std::min(1.0, dt_s / params.yaw_time_constant_s);
    state->yaw_rad = WrapAngle(state->yaw_rad + alpha * error);
  }
}

}  // namespace skein::cfsim
