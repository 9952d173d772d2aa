#include "common/tools/cfsim/high_level_planner.h"

#include <cmath>
#include <utility>

namespace skein::cfsim {

Poly7 CalcPoly7NoJerk(double duration_s, double p0, double v0, double a0, double p1, double v1,
                      double a1) {
  const double T = duration_s;
  // With c0..c3 fixed by the start (jerk 0 there), the end conditions on p, p', p'', p''' are
  // linear in d_k = c_k T^k, k = 4..7, with a constant matrix.
  double m[4][5] = {
      {1, 1, 1, 1, p1 - p0 - v0 * T - 0.5 * a0 * T * T},
      {4, 5, 6, 7, (v1 - v0 - a0 * T) * T},
      {12, 20, 30, 42, (a1 - a0) * T * T},
      {24, 60, 120, 210, 0.0},
  };
  for (int col = 0; col < 4; ++col) {  // Gauss-Jordan; the matrix is well conditioned
    int pivot = col;
    for (int r = col + 1; r < 4; ++r) {
      if (std::fabs(m[r][col]) > std::fabs(m[pivot][col])) pivot = r;
    }
    for (int c = 0; c < 5; ++c) std::swap(m[col][c], m[pivot][c]);
    for (int r = 0; r < 4; ++r) {
      if (r == col) continue;
      const double f = m[r][col] / m[col][col];
      for (int c = col; c < 5; ++c) m[r][c] -= f * m[col][c];
    }
  }
  Poly7 poly{p0, v0, 0.5 * a0, 0.0, 0, 0, 0, 0};
  for (int k = 0; k < 4; ++k) poly[4 + k] = m[k][4] / m[k][k] / std::pow(T, 4 + k);
  return poly;
}

std::array<double, 3> EvalPoly7(const Poly7& poly, double t_s) {
  double p = 0, v = 0, a = 0;
  for (int k = 7; k >= 0; --k) {  // Horner for p, p', p''
    a = a * t_s + 2.0 * v;
    v = v * t_s + p;
    p = p * t_s + poly[k];
  }
  return {p, v, a};
}

void HighLevelPlanner::TellState(const DroneState& state) {
  last_.p_W = state.p_W;
  last_.v_W = state.v_W;
  last_.a_W = {0, 0, 0};
  last_.yaw_rad = state.yaw_rad;
}

void HighLevelPlanner::PlanSegment(const TrajectoryGoal& from, const Vec3& to_p_W,
                                   double to_yaw_rad, const Vec3& to_v_W, double duration_s,
                                   double t_s) {
  const double T = std::max(duration_s, 1e-3);
  for (int i = 0; i < 3; ++i) {
    segment_[i] =
        CalcPoly7NoJerk(T, from.p_W[i], from.v_W[i], from.a_W[i], to_p_W[i], to_v_W[i], 0.0);
  }
  // Shortest rotation (planner.c plan_go_to_from).
  const double yaw0 = WrapAngle(from.yaw_rad);
  const double goal_yaw = yaw0 + WrapAngle(WrapAngle(to_yaw_rad) - yaw0);
  segment_[3] = CalcPoly7NoJerk(T, yaw0, 0.0, 0.0, goal_yaw, 0.0, 0.0);
  segment_duration_s_ = T;
  uploaded_ = false;
  trajectory_ = nullptr;
  t_begin_s_ = t_s;
}

int HighLevelPlanner::Takeoff(double height_m, double hover_yaw_rad, bool use_current_yaw,
                              double duration_s, double t_s) {
  if (state_ != State::kIdle) return 1;  // plan_takeoff
  TrajectoryGoal from = last_;
  from.v_W = {0, 0, 0};  // plan_takeoff_or_landing plans from rest
  from.a_W = {0, 0, 0};
  const double yaw = use_current_yaw ? last_.yaw_rad : hover_yaw_rad;
  PlanSegment(from, {last_.p_W[0], last_.p_W[1], height_m}, yaw, {0, 0, 0}, duration_s, t_s);
  state_ = State::kFlying;
  return 0;
}

int HighLevelPlanner::Land(double height_m, double hover_yaw_rad, bool use_current_yaw,
                           double duration_s, double t_s) {
  if (state_ == State::kLanding) return 1;  // plan_land
  if (state_ == State::kFlying) {
    if (const auto goal = Eval(t_s)) last_ = *goal;
  }
  TrajectoryGoal from = last_;
  from.v_W = {0, 0, 0};
  from.a_W = {0, 0, 0};
  const double yaw = use_current_yaw ? last_.yaw_rad : hover_yaw_rad;
  PlanSegment(from, {last_.p_W[0], last_.p_W[1], height_m}, yaw, {0, 0, 0}, duration_s, t_s);
  state_ = State::kLanding;
  return 0;
}

int HighLevelPlanner::GoTo(bool relative, bool linear, const Vec3& p_W, double yaw_rad,
                           double duration_s, double t_s) {
  TrajectoryGoal from = last_;
  if (state_ == State::kFlying || state_ == State::kLanding) {
    if (const auto goal = Eval(t_s)) from = *goal;
  } else {
    from.a_W = {0, 0, 0};
  }
  Vec3 target = p_W;
  double yaw = yaw_rad;
  if (relative) {
    for (int i = 0; i < 3; ++i) target[i] += from.p_W[i];
    yaw += from.yaw_rad;
  }
  if (linear) {  // constant velocity from start to end
    Vec3 v{};
    const double T = std::max(duration_s, 1e-3);
    for (int i = 0; i < 3; ++i) v[i] = (target[i] - from.p_W[i]) / T;
    TrajectoryGoal start = from;
    start.v_W = v;
    start.a_W = {0, 0, 0};
    PlanSegment(start, target, yaw, v, duration_s, t_s);
  } else {
    PlanSegment(from, target, yaw, {0, 0, 0}, duration_s, t_s);
  }
  state_ = State::kFlying;
  return 0;
}

int HighLevelPlanner::StartTrajectory(TrajectoryEvaluator evaluate, double total_duration_s,
                                      bool relative_position, bool relative_yaw, double t_s) {
  trajectory_ = std::move(evaluate);
  trajectory_duration_s_ = total_duration_s;
  uploaded_ = true;
  shift_W_ = {0, 0, 0};
  shift_yaw_rad_ = 0.0;
  t_begin_s_ = t_s;
  state_ = State::kFlying;
  if (relative_position) {  // planner.c plan_start_trajectory
    const auto init = trajectory_(0.0);
    if (init) {
      for (int i = 0; i < 3; ++i) shift_W_[i] = last_.p_W[i] - init->p_W[i];
      if (relative_yaw) {
        shift_yaw_rad_ = WrapAngle(WrapAngle(last_.yaw_rad) - WrapAngle(init->yaw_rad));
      }
    }
  }
  return 0;
}

std::optional<TrajectoryGoal> HighLevelPlanner::Eval(double t_s) const {
  const double t = std::max(0.0, t_s - t_begin_s_);
  if (uploaded_) {
    if (!trajectory_) return std::nullopt;
    auto goal = trajectory_(std::min(t, trajectory_duration_s_));
    if (!goal) return std::nullopt;
    for (int i = 0; i < 3; ++i) goal->p_W[i] += shift_W_[i];
    goal->yaw_rad += shift_yaw_rad_;
    if (t >= trajectory_duration_s_) {  // piecewise_eval: hold the end point
      goal->v_W = {0, 0, 0};
      goal->a_W = {0, 0, 0};
    }
    return goal;
  }
  const double tc = std::min(t, segment_duration_s_);
  TrajectoryGoal goal;
  for (int i = 0; i < 3; ++i) {
    const auto e = EvalPoly7(segment_[i], tc);
    goal.p_W[i] = e[0];
    goal.v_W[i] = t >= segment_duration_s_ ? 0.0 : e[1];
    goal.a_W[i] = t >= segment_duration_s_ ? 0.0 : e[2];
  }
  goal.yaw_rad = EvalPoly7(segment_[3], tc)[0];
  return goal;
}

std::optional<TrajectoryGoal> HighLevelPlanner::CurrentGoal(double t_s) {
  if (state_ == State::kIdle || state_ == State::kDisabled) return std::nullopt;
  const bool finished =
      t_s - t_begin_s_ >= (uploaded_ ? trajectory_duration_s_ : segment_duration_s_);
  auto goal = Eval(t_s);
  if (!goal) {  // an invalid evaluation disables the planner (firmware)
    state_ = State::kDisabled;
    return std::nullopt;
  }
  last_ = *goal;
  if (state_ == State::kLanding && finished) state_ = State::kIdle;
  return goal;
}

}  // namespace skein::cfsim
