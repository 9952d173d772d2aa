#pragma once
/// @file
/// The simulated Crazyflie's high-level commander: the firmware planner's states (disabled, idle,
/// flying, landing) and its plans (take-off, land, go-to, uploaded poly4d trajectories), evaluated
/// into position/velocity/acceleration/yaw goals.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>

#include "common/tools/cfsim/dynamics.h"
#include "skein/crtp/high_level_commander.h"

namespace skein::cfsim {

/// A goal of the planner at one instant (firmware struct traj_eval, reduced).
struct TrajectoryGoal {
  Vec3 p_W{};
  Vec3 v_W{};
  Vec3 a_W{};
  double yaw_rad = 0.0;
};

/// One axis of a 7th-order polynomial in time (seconds from the piece's start), coefficient 0 is
/// the constant term.
using Poly7 = std::array<double, 8>;

/// The 7th-order polynomial with zero jerk at both ends that joins (p0, v0, a0) at t = 0 to
/// (p1, v1, a1) at t = T (the boundary conditions of firmware pptraj.c poly7_nojerk).
/// @pre duration_s > 0.
Poly7 CalcPoly7NoJerk(double duration_s, double p0, double v0, double a0, double p1, double v1,
                      double a1);
/// Value and first two derivatives at t.
std::array<double, 3> EvalPoly7(const Poly7& poly, double t_s);

/// Evaluates an uploaded trajectory (poly4d pieces in trajectory memory) at time t_s from its
/// start, already time-scaled and reversed as requested; nullopt if the pieces are invalid.
using TrajectoryEvaluator = std::function<std::optional<TrajectoryGoal>(double t_s)>;

/// Firmware planner.c / crtp_commander_high_level.c, without the compressed trajectories and
/// spirals. Times are the simulation clock (s).
class HighLevelPlanner {
 public:
  enum class State { kDisabled, kIdle, kFlying, kLanding };

  HighLevelPlanner() = default;

  State state() const { return state_; }
  /// The drone's own group mask (hlCommander.groupmask, SET_GROUP_MASK).
  std::uint8_t group_mask() const { return group_mask_; }
  void set_group_mask(std::uint8_t mask) { group_mask_ = mask; }
  /// ALL_GROUPS (0) or a shared bit (crtp_commander_high_level.c isInGroup).
  bool IsInGroup(std::uint8_t mask) const { return mask == 0 || (mask & group_mask_) != 0; }

  /// While idle or disabled the planner starts its plans from the measured state
  /// (crtpCommanderHighLevelTellState).
  void TellState(const DroneState& state);

  /// Each returns the firmware's result code (0, or 1 = planner refused: take-off when not idle,
  /// land while landing). Take-off and land plan from rest, at the current x, y, to `height_m`.
  int Takeoff(double height_m, double hover_yaw_rad, bool use_current_yaw, double duration_s,
              double t_s);
  int Land(double height_m, double hover_yaw_rad, bool use_current_yaw, double duration_s,
           double t_s);
  /// plan_stop: idle (the commander then sends the null setpoint, motors off). Also what a
  /// higher-priority streamed setpoint does "so it will forget its current state"
  /// (commander.c commanderSetSetpoint).
  void Stop() { state_ = State::kIdle; }
  /// From the current goal if flying, else from the measured state; `linear` plans constant
  /// velocity (planner.c plan_go_to_from).
  int GoTo(bool relative, bool linear, const Vec3& p_W, double yaw_rad, double duration_s,
           double t_s);
  /// Starts `trajectory` (t from 0 to total_duration_s, evaluated by `evaluate`); relative shifts
  /// it so it starts at the current position (and yaw, if relative_yaw).
  int StartTrajectory(TrajectoryEvaluator evaluate, double total_duration_s, bool relative_position,
                      bool relative_yaw, double t_s);

  /// The goal at t_s, or nullopt when idle/disabled. A finished landing turns idle (the caller
  /// then sends the null setpoint: motors off).
  std::optional<TrajectoryGoal> CurrentGoal(double t_s);

 private:
  void PlanSegment(const TrajectoryGoal& from, const Vec3& to_p_W, double to_yaw_rad,
                   const Vec3& to_v_W, double duration_s, double t_s);
  std::optional<TrajectoryGoal> Eval(double t_s) const;

  State state_ = State::kIdle;  // plan_init: TRAJECTORY_STATE_IDLE
  std::uint8_t group_mask_ = 0;
  TrajectoryGoal last_{};  // pos, vel, yaw the next plan starts from
  // The current plan: either one planned segment or an uploaded trajectory.
  bool uploaded_ = false;
  std::array<Poly7, 4> segment_{};  // x, y, z, yaw
  double segment_duration_s_ = 0.0;
  TrajectoryEvaluator trajectory_;
  double trajectory_duration_s_ = 0.0;
  Vec3 shift_W_{};
  double shift_yaw_rad_ = 0.0;
  double t_begin_s_ = 0.0;
};

}  // namespace skein::cfsim
