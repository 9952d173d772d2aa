#pragma once
/// @file
/// Deployment planning (paper Section III-C): turns a DeploymentPlanSpec (case 1, independent
/// targets, optionally assigned; case 2, sub-formations) into the per-agent trajectories h_i and
/// formation offsets f_i that the controller (Eq. 21) tracks, so that UAV i ends at O_i = h_i +
/// f_i.

#include <optional>
#include <string>
#include <vector>

#include "skein/core/assignment.h"
#include "skein/core/swarm_spec.h"

namespace skein::core {

/// The result of planning, one entry per agent (0-based).
struct DeploymentPlan {
  std::vector<TrajectorySpec> trajectories;  ///< h_i
  std::vector<Vec3> offsets;                 ///< f_i (0 in case 1; the group's offsets in case 2)
  std::vector<Vec3> targets;                 ///< O_i = h_i(end) + f_i [m]
  std::vector<double> duration_s;            ///< arrival time of h_i, a whole number of steps [s]
  std::vector<double> peak_speed_mps;        ///< largest |h_v| of the continuous profile [m/s]
  std::vector<int> group_of;                 ///< case 2: the agent's group index; case 1: -1
  std::optional<Assignment> assignment;      ///< case 1 with `assign`: UAV -> target index

  /// A report the ground station can log: the assignment (if any), then one line per UAV, e.g.
  /// `UAV 2: (0.00, 0.00, 0.00) -> (20.53, 10.90, 0.00) m, group 1, min_jerk, 50.00 s, peak 0.53
  /// m/s`.
  std::string Describe() const;
};

/// Plans the deployment:
/// - kIndependent (case 1): start S_i = starts[i] (origin if `starts` is empty), target
///   targets[pi(i)] with pi = AssignTargets(S, targets) if `assign`, else the identity; f_i = 0.
/// - kSubFormations (case 2): each group's members share one h from the group's start to its area
///   centre A_g (h_i = h_j), and f_i is the member's offset, so O_i = A_g + f_i. The group's start
///   is its `start` if set, else the mean of S_i - f_i over its members if `starts` is given (the
///   anchor that fits the members' starts best in least squares), else the origin.
/// Timing per trajectory of length D (a group's h counts once): the duration T is `duration_s` if
/// > 0, else the shortest the profile's limits allow (constant_velocity: D / speed, or D / v_max);
/// it is rounded up to K = ceil(T / sigma) steps, so the speed and acceleration can only drop.
/// @throws std::invalid_argument on an inconsistent spec (sizes, groups that do not partition the
/// agents, a speed or duration that breaks v_max/a_max, missing limits, D > 0 and no timing); the
/// message names the UAV or group (ids 1-based).
DeploymentPlan PlanDeployment(const DeploymentPlanSpec& spec, int num_agents, double sigma_s);

/// Writes a plan into a scenario: spec->deployment = plan.trajectories and spec->formation =
/// offsets with plan.offsets.
void ApplyDeploymentPlan(const DeploymentPlan& plan, SwarmSpec* spec);

}  // namespace skein::core
