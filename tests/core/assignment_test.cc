// Hungarian assignment against brute force over all permutations.

#include "skein/core/assignment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace skein::core {
namespace {

// The minimum total cost over all n! permutations.
double BruteForceMinimum(const Eigen::MatrixXd& c) {
  std::vector<int> perm(static_cast<std::size_t>(c.rows()));
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double total = 0.0;
    for (std::size_t i = 0; i < perm.size(); ++i) total += c(Eigen::Index(i), perm[i]);
    best = std::min(best, total);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

void ExpectValidPermutation(const Assignment& a, const Eigen::MatrixXd& c) {
  ASSERT_EQ(a.target_of.size(), static_cast<std::size_t>(c.rows()));
  std::vector<int> sorted = a.target_of;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], int(i));
  double total = 0.0;
  for (std::size_t i = 0; i < a.target_of.size(); ++i) {
    EXPECT_EQ(a.cost[i], c(Eigen::Index(i), a.target_of[i]));
    total += a.cost[i];
  }
  EXPECT_EQ(a.total_cost, total);
}

TEST(AssignmentTest, MatchesBruteForceOnRandomInstancesUpToEight) {
  // Given seeded random cost matrices for every N <= 8 (uniform, integer-valued with many ties,
  // and Euclidean), when solved, then the total equals the brute-force minimum.
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> uniform(0.0, 100.0);
  std::uniform_int_distribution<int> small(0, 3);
  for (int n = 1; n <= 8; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::MatrixXd c(n, n);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) c(i, j) = trial % 2 == 0 ? uniform(rng) : double(small(rng));
      }
      const Assignment a = SolveAssignment(c);
      ExpectValidPermutation(a, c);
      EXPECT_NEAR(a.total_cost, BruteForceMinimum(c), 1e-9) << "n = " << n << " trial " << trial;
    }
    // Euclidean instances through AssignTargets.
    for (int trial = 0; trial < 10; ++trial) {
      std::vector<Vec3> starts(static_cast<std::size_t>(n)), targets(static_cast<std::size_t>(n));
      for (auto& s : starts) s = {uniform(rng), uniform(rng), uniform(rng) / 10};
      for (auto& t : targets) t = {uniform(rng), uniform(rng), uniform(rng) / 10};
      const Assignment a = AssignTargets(starts, targets);
      Eigen::MatrixXd c(n, n);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const Vec3& s = starts[std::size_t(i)];
          const Vec3& t = targets[std::size_t(j)];
          c(i, j) = std::hypot(t[0] - s[0], t[1] - s[1], t[2] - s[2]);
        }
      }
      EXPECT_NEAR(a.total_cost, BruteForceMinimum(c), 1e-9) << "n = " << n;
    }
  }
}

TEST(AssignmentTest, AllTiesGiveAValidPermutationDeterministically) {
  // Given equal costs everywhere (every UAV at the same start), any permutation is optimal.
  for (int n = 1; n <= 8; ++n) {
    const Eigen::MatrixXd c = Eigen::MatrixXd::Constant(n, n, 2.5);
    const Assignment a = SolveAssignment(c);
    ExpectValidPermutation(a, c);
    EXPECT_DOUBLE_EQ(a.total_cost, 2.5 * n);
    EXPECT_EQ(SolveAssignment(c).target_of, a.target_of);  // same answer every time
  }
}

TEST(AssignmentTest, KnownInstance) {
  // The classic 3x3 example: rows pick columns 1, 0, 2 for 1 + 2 + 2 = 5.
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3, 2, 0, 5, 3, 2, 2;
  const Assignment a = SolveAssignment(c);
  EXPECT_EQ(a.target_of, (std::vector<int>{1, 0, 2}));
  EXPECT_DOUBLE_EQ(a.total_cost, 5.0);
}

TEST(AssignmentTest, CrossedTargetsAreUncrossed) {
  // Two UAVs at x = 0 and x = 10, targets listed the other way round.
  const Assignment a = AssignTargets({{0, 0, 0}, {10, 0, 0}}, {{10, 1, 0}, {0, 1, 0}});
  EXPECT_EQ(a.target_of, (std::vector<int>{1, 0}));
  EXPECT_DOUBLE_EQ(a.total_cost, 2.0);
  EXPECT_NE(a.Describe().find("UAV 1 -> target 2: 1.00 m"), std::string::npos) << a.Describe();
  EXPECT_NE(a.Describe().find("total 2.00 m over 2 UAVs"), std::string::npos) << a.Describe();
}

TEST(AssignmentTest, EmptyProblemIsEmpty) {
  const Assignment a = SolveAssignment(Eigen::MatrixXd(0, 0));
  EXPECT_TRUE(a.target_of.empty());
  EXPECT_EQ(a.total_cost, 0.0);
}

TEST(AssignmentTest, RefusesRectangularMismatchedAndNonFinite) {
  EXPECT_THROW(SolveAssignment(Eigen::MatrixXd::Zero(3, 4)), std::invalid_argument);
  EXPECT_THROW(SolveAssignment(Eigen::MatrixXd::Zero(4, 3)), std::invalid_argument);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2, 2);
  c(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SolveAssignment(c), std::invalid_argument);
  c(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(SolveAssignment(c), std::invalid_argument);
  try {
    AssignTargets({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}});
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "AssignTargets: 2 UAVs and 1 targets; every UAV needs exactly one target");
  }
}

}  // namespace
}  // namespace skein::core
