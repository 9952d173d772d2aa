#include "skein/core/ring_delay_radius.h"

#include <algorithm>
#include <complex>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "graphs.h"

namespace skein::core {
namespace {

// The test's own companion of Eq. 12 with velocities eliminated, state [x(t+1); x(t); ...;
// x(t-L)]: x_i(t+2) = 2 x_i(t+1) - x_i(t) + sigma sum_a c_a [(sigma k1 - k2) x_j(t-l) +
// k2 x_j(t-l+1)], c = -3 at (i, i, tau_ii), c = 1 at (i, j, tau_ji).
double DenseRingRho(int n, const std::vector<int>& self, const std::vector<int>& from_prev,
                    const std::vector<int>& from_next, double k1, double k2, double sigma) {
  int big_l = 0;
  for (int i = 0; i < n; ++i) big_l = std::max({big_l, self[i], from_prev[i], from_next[i]});
  const int dim = n * (big_l + 2);
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(dim, dim);
  const double lag = sigma * (sigma * k1 - k2), lead = sigma * k2;
  for (int i = 0; i < n; ++i) {
    auto atom = [&](int j, int l, double c) {
      f(i, n * l + j) += c * lead;
      f(i, n * (l + 1) + j) += c * lag;
    };
    f(i, i) += 2.0;
    f(i, n + i) -= 1.0;
    atom(i, self[i], -3.0);
    atom((i + n - 1) % n, from_prev[i], 1.0);
    atom((i + 1) % n, from_next[i], 1.0);
  }
  for (int m = 0; m <= big_l; ++m) f.block(n * (m + 1), n * m, n, n).setIdentity();
  return Eigen::EigenSolver<Eigen::MatrixXd>(f, false).eigenvalues().cwiseAbs().maxCoeff();
}

// Random assignments on rings 3..16 (internal, channel, both) against the test's dense companion.
TEST(RingDelayRadiusTest, MatchesDenseEigenvaluesOnSmallRings) {
  const Gains gains{0.08, 0.13};
  const double sigma = 0.2;
  std::mt19937 rng(20261217);
  int stable = 0, unstable = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const int n = 3 + trial % 14, tau = 1 + (trial / 14) % 6, cls = trial % 3;
    const Topology ring = testing::RingTopology(n);
    ConstantDelays d = ConstantDelays::Zero(ring);
    std::uniform_int_distribution<int> u(0, tau);
    if (cls != 1) {
      for (int& x : d.internal) x = u(rng);
    }
    if (cls != 0) {
      for (int& x : d.channel) x = u(rng);
    }
    std::vector<int> from_prev(n), from_next(n);
    for (int i = 0; i < n; ++i) {
      const int p = (i + n - 1) % n, x = (i + 1) % n;
      from_prev[i] = d.channel[Topology::ChannelId(p, p, i)];  // edge p = {p, i}
      from_next[i] = d.channel[Topology::ChannelId(i, x, i)];  // edge i = {i, x}
    }
    const double dense =
        DenseRingRho(n, d.internal, from_prev, from_next, gains.k1, gains.k2, sigma);
    const RingDelayRadiusSolver solver(ring, gains, sigma);
    ASSERT_TRUE(solver.ok());
    const RingDelayRadius r = solver.Radius(d, 1e-9);
    ASSERT_TRUE(r.converged) << "trial " << trial;
    EXPECT_NEAR(r.rho, dense, 1e-8 * dense) << "trial " << trial << " n " << n;
    EXPECT_LE(r.rho, r.upper);
    EXPECT_EQ(solver.CountOutside(d, 1.0) == 0, dense < 1.0) << "trial " << trial;
    (dense < 1.0 ? stable : unstable) += 1;
  }
  EXPECT_GT(stable, 20);  // both kinds of case occur
  EXPECT_GT(unstable, 10);
}

// Just stable and just unstable: every internal delay 2 or 3 (the paper's internal margin 2;
// rho = 1.00447 at 3 on the 4-ring), and the same with one agent left undelayed.
TEST(RingDelayRadiusTest, JustStableAndJustUnstable) {
  const Gains gains{0.08, 0.13};
  for (const int n : {4, 8, 13}) {
    const Topology ring = testing::RingTopology(n);
    const RingDelayRadiusSolver solver(ring, gains, 0.2);
    for (const int tau : {2, 3}) {
      for (const bool all : {true, false}) {
        ConstantDelays d = ConstantDelays::Zero(ring);
        std::fill(d.internal.begin(), d.internal.end(), tau);
        if (!all) d.internal[0] = 0;
        const std::vector<int> zero(n, 0);
        const double dense = DenseRingRho(n, d.internal, zero, zero, gains.k1, gains.k2, 0.2);
        const RingDelayRadius r = solver.Radius(d, 1e-9);
        ASSERT_TRUE(r.converged);
        EXPECT_NEAR(r.rho, dense, 1e-8) << n << " " << tau << " " << all;
        EXPECT_EQ(solver.CountOutside(d, 1.0) == 0, dense < 1.0);
        if (all) {
          EXPECT_EQ(dense < 1.0, tau == 2);
        }
      }
    }
  }
}

TEST(RingDelayRadiusTest, RejectsNonRings) {
  const Topology path(4, {{0, 1}, {1, 2}, {2, 3}});
  EXPECT_FALSE(RingDelayRadiusSolver(path, Gains{0.08, 0.13}, 0.2).ok());
}

}  // namespace
}  // namespace skein::core
