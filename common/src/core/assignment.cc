#include "skein/core/assignment.h"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace skein::core {

std::string Assignment::Describe() const {
  std::string out;
  char line[96];
  for (std::size_t i = 0; i < target_of.size(); ++i) {
    std::snprintf(line, sizeof line, "UAV %zu -> target %d: %.2f m\n", i + 1, target_of[i] + 1,
                  cost[i]);
    out += line;
  }
  std::snprintf(line, sizeof line, "total %.2f m over %zu UAVs", total_cost, target_of.size());
  out += line;
  return out;
}

Assignment SolveAssignment(const Eigen::MatrixXd& cost) {
  if (cost.rows() != cost.cols()) {
    throw std::invalid_argument("SolveAssignment: the cost matrix is " +
                                std::to_string(cost.rows()) + " x " + std::to_string(cost.cols()) +
                                "; an assignment needs as many targets as UAVs (square)");
  }
  if (!cost.allFinite()) {
    throw std::invalid_argument("SolveAssignment: every cost must be finite");
  }
  const int n = static_cast<int>(cost.rows());
  // Shortest augmenting paths with potentials u (rows) and v (columns), 1-based with a virtual
  // column 0: for each new row, grow a Dijkstra tree over reduced costs C - u - v until it reaches
  // a free column, then flip the path. Every reduced cost stays >= 0, so the final matching is
  // optimal (LP duality). Each row costs O(n^2).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<int> row_of(n + 1, 0), way(n + 1, 0);  // row_of[j]: the row matched to column j
  for (int i = 1; i <= n; ++i) {
    row_of[0] = i;
    int j0 = 0;
    std::vector<double> min_v(n + 1, kInf);
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = row_of[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double reduced = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (reduced < min_v[j]) {
          min_v[j] = reduced;
          way[j] = j0;
        }
        if (min_v[j] < delta) {
          delta = min_v[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[row_of[j]] += delta;
          v[j] -= delta;
        } else {
          min_v[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of[j0] != 0);
    do {
      const int j1 = way[j0];
      row_of[j0] = row_of[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  Assignment out;
  out.target_of.assign(n, -1);
  for (int j = 1; j <= n; ++j) out.target_of[row_of[j] - 1] = j - 1;
  out.cost.resize(n);
  for (int i = 0; i < n; ++i) {
    out.cost[i] = cost(i, out.target_of[i]);
    out.total_cost += out.cost[i];
  }
  return out;
}

Assignment AssignTargets(const std::vector<Vec3>& starts, const std::vector<Vec3>& targets) {
  if (starts.size() != targets.size()) {
    throw std::invalid_argument("AssignTargets: " + std::to_string(starts.size()) + " UAVs and " +
                                std::to_string(targets.size()) +
                                " targets; every UAV needs exactly one target");
  }
  const auto n = static_cast<Eigen::Index>(starts.size());
  Eigen::MatrixXd c(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      const Vec3& s = starts[static_cast<std::size_t>(i)];
      const Vec3& t = targets[static_cast<std::size_t>(j)];
      c(i, j) = std::sqrt((t[0] - s[0]) * (t[0] - s[0]) + (t[1] - s[1]) * (t[1] - s[1]) +
                          (t[2] - s[2]) * (t[2] - s[2]));
    }
  }
  return SolveAssignment(c);
}

}  // namespace skein::core
