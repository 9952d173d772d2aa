#pragma once
/// @file
/// Minimum-total-cost assignment of UAVs to targets (the linear assignment problem) by the
/// Hungarian algorithm in O(n^3), and its report.

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "skein/core/swarm_spec.h"

namespace skein::core {

/// A one-to-one assignment of agents (rows) to targets (columns).
struct Assignment {
  std::vector<int> target_of;  ///< target_of[i]: the 0-based target of agent i (a permutation)
  std::vector<double> cost;    ///< cost[i] = C(i, target_of[i]); for distances, metres
  double total_cost = 0.0;     ///< sum of cost, the minimum over all permutations

  /// One line per agent and a total, ids 1-based, e.g.
  /// `UAV 1 -> target 3: 12.35 m` ... `total 40.12 m over 4 UAVs`.
  std::string Describe() const;
};

/// The permutation pi minimising sum_i C(i, pi(i)), by the Hungarian algorithm (Kuhn-Munkres with
/// potentials, shortest augmenting paths; O(n^3) time, O(n^2) memory). Among equal-cost optima the
/// choice is deterministic (it depends only on C). total_cost is summed in agent order.
/// @throws std::invalid_argument if C is not square (a rectangular problem is refused: every UAV
/// needs exactly one target) or holds a value that is not finite.
Assignment SolveAssignment(const Eigen::MatrixXd& cost);

/// SolveAssignment on the Euclidean distances C(i, j) = |targets[j] - starts[i]| [m]: the
/// assignment of minimum total straight-line flight distance.
/// @throws std::invalid_argument if the two lists differ in size, or a coordinate is not finite.
Assignment AssignTargets(const std::vector<Vec3>& starts, const std::vector<Vec3>& targets);

}  // namespace skein::core
