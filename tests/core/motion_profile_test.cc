// Motion profiles and the trajectories built on them, against closed forms derived here.

#include "skein/core/motion_profile.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "skein/core/trajectory.h"

namespace skein::core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(MinJerkProfileTest, ClosedFormPeaksAndEnds) {
  // Given D = 10 m over T = 8 s. s(tau) = D(10 tau^3 - 15 tau^4 + 6 tau^5):
  // s'(tau) = 30 D tau^2 (1 - tau)^2 / T, largest at tau = 1/2: 30/16 D/T = 1.875 D/T;
  // s''(tau) = 60 D tau (1 - tau)(1 - 2 tau) / T^2, largest at tau = 1/2 - sqrt(3)/6 where
  // tau (1 - tau) = 1/6 and 1 - 2 tau = 1/sqrt(3): 10/sqrt(3) D/T^2 = 5.7735 D/T^2.
  const MinJerkProfile p(10.0, 8.0);
  EXPECT_DOUBLE_EQ(p.Position(0.0), 0.0);
  EXPECT_NEAR(p.Position(4.0), 5.0, 1e-12);
  EXPECT_NEAR(p.Position(8.0), 10.0, 1e-12);
  EXPECT_EQ(p.Position(20.0), 10.0);  // holds
  EXPECT_EQ(p.Velocity(0.0), 0.0);
  EXPECT_EQ(p.Velocity(8.0), 0.0);
  EXPECT_NEAR(p.Velocity(4.0), 1.875 * 10 / 8, 1e-12);
  EXPECT_NEAR(p.peak_speed_mps(), 2.34375, 1e-12);
  EXPECT_NEAR(p.peak_accel_mps2(), 5.7735 * 10 / 64, 1e-5);
  const double tau_star = 0.5 - std::sqrt(3.0) / 6.0;
  EXPECT_NEAR(p.Acceleration(tau_star * 8), 10 / std::sqrt(3.0) * 10 / 64, 1e-12);
  EXPECT_NEAR(p.Acceleration((1 - tau_star) * 8), -10 / std::sqrt(3.0) * 10 / 64, 1e-12);
  // No sample exceeds the peaks, and the derivatives match central differences of s.
  double v_max = 0, a_max = 0;
  for (int k = 1; k < 8000; ++k) {
    const double t = k * 1e-3;
    v_max = std::max(v_max, std::abs(p.Velocity(t)));
    a_max = std::max(a_max, std::abs(p.Acceleration(t)));
    EXPECT_NEAR(p.Velocity(t), (p.Position(t + 1e-6) - p.Position(t - 1e-6)) / 2e-6, 1e-6);
  }
  EXPECT_LE(v_max, p.peak_speed_mps() + 1e-12);
  EXPECT_LE(a_max, p.peak_accel_mps2() + 1e-12);
  EXPECT_GT(a_max, p.peak_accel_mps2() - 1e-6);
}

TEST(MinJerkProfileTest, ShortestDurationUnderLimits) {
  // Speed-bound: T = 1.875 D / v = 18.75 s; acceleration-bound: T = sqrt(5.7735 D / a).
  EXPECT_NEAR(MinJerkProfile::MinDuration(10, {1.0, kInf}), 18.75, 1e-12);
  EXPECT_NEAR(MinJerkProfile::MinDuration(10, {kInf, 0.5}), std::sqrt(57.735 / 0.5), 1e-4);
  EXPECT_NEAR(MinJerkProfile::MinDuration(10, {1.0, 0.5}), 18.75, 1e-12);
  EXPECT_NEAR(MinJerkProfile::MinDuration(10, {10.0, 0.1}), std::sqrt(577.35), 1e-3);
  EXPECT_EQ(MinJerkProfile::MinDuration(0, {1.0, 1.0}), 0.0);
  EXPECT_THROW(MinJerkProfile::MinDuration(10, {}), std::invalid_argument);
  EXPECT_THROW(MinJerkProfile(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(MinJerkProfile(-1.0, 1.0), std::invalid_argument);
}

TEST(TrapezoidProfileTest, ReachesTheSpeedLimit) {
  // D = 10, v = 2, a = 1: D >= v^2/a = 4, so T = D/v + v/a = 7 s: 2 s ramps, 3 s cruise at 2 m/s.
  const double t = TrapezoidProfile::MinDuration(10, {2.0, 1.0});
  EXPECT_DOUBLE_EQ(t, 7.0);
  const TrapezoidProfile p(10, t, 1.0);
  EXPECT_NEAR(p.cruise_mps(), 2.0, 1e-12);
  EXPECT_NEAR(p.ramp_s(), 2.0, 1e-12);
  EXPECT_NEAR(p.Position(2.0), 2.0, 1e-12);  // a t^2 / 2
  EXPECT_NEAR(p.Position(5.0), 8.0, 1e-12);  // 2 + 2 * 3
  EXPECT_NEAR(p.Position(6.0), 9.5, 1e-12);  // 10 - 1^2 / 2
  EXPECT_NEAR(p.Position(7.0), 10.0, 1e-12);
  EXPECT_NEAR(p.Velocity(1.0), 1.0, 1e-12);
  EXPECT_NEAR(p.Velocity(3.5), 2.0, 1e-12);
  EXPECT_NEAR(p.Velocity(6.5), 0.5, 1e-12);
  EXPECT_EQ(p.Acceleration(1.0), 1.0);
  EXPECT_EQ(p.Acceleration(3.0), 0.0);
  EXPECT_EQ(p.Acceleration(6.0), -1.0);
}

TEST(TrapezoidProfileTest, TriangularWhenTooShortToCruise) {
  // D = 2 < v^2/a = 4: T = 2 sqrt(D/a) = 2 sqrt 2, peak a T / 2 = sqrt 2 < v_max.
  const double t = TrapezoidProfile::MinDuration(2, {2.0, 1.0});
  EXPECT_NEAR(t, 2 * std::sqrt(2.0), 1e-12);
  const TrapezoidProfile p(2, t, 1.0);
  EXPECT_NEAR(p.cruise_mps(), std::sqrt(2.0), 1e-7);
  EXPECT_NEAR(p.Position(t / 2), 1.0, 1e-7);
  EXPECT_NEAR(p.Position(t), 2.0, 1e-12);
  // No speed limit: also triangular.
  EXPECT_NEAR(TrapezoidProfile::MinDuration(2, {kInf, 1.0}), 2 * std::sqrt(2.0), 1e-12);
}

TEST(TrapezoidProfileTest, LongerDurationLowersTheCruise) {
  // D = 10, T = 10, a = 1: v_c solves v^2 - 10 v + 10 = 0, v_c = 5 - sqrt(15) = 1.12702;
  // check D = v_c (T - v_c / a) independently.
  const TrapezoidProfile p(10, 10, 1.0);
  EXPECT_NEAR(p.cruise_mps(), 5 - std::sqrt(15.0), 1e-12);
  EXPECT_NEAR(p.cruise_mps() * (10 - p.cruise_mps()), 10.0, 1e-12);
  EXPECT_NEAR(p.Position(10), 10.0, 1e-12);
  EXPECT_THROW(TrapezoidProfile(10, 6.0, 1.0), std::invalid_argument);  // < 2 sqrt(10)
  EXPECT_THROW(TrapezoidProfile::MinDuration(10, {1.0, kInf}), std::invalid_argument);
}

// ---- Trajectories on the step grid ---------------------------------------------------------

struct GridStats {
  double max_speed = 0.0;       // max |h_v(k)|
  double max_accel = 0.0;       // max |h_v(k+1) - h_v(k)| / sigma
  double max_rule_error = 0.0;  // max |h_x(k+1) - h_x(k) - sigma h_v(k)|
};

GridStats Walk(const Trajectory& h, double sigma, std::int64_t steps) {
  GridStats g;
  for (std::int64_t k = -2; k < steps; ++k) {
    const Reference a = h.At(k), b = h.At(k + 1);
    double v2 = 0, dv2 = 0;
    for (int i = 0; i < 3; ++i) {
      v2 += a.vel[i] * a.vel[i];
      dv2 += (b.vel[i] - a.vel[i]) * (b.vel[i] - a.vel[i]);
      if (k >= 0) {
        g.max_rule_error =
            std::max(g.max_rule_error, std::abs(b.pos[i] - a.pos[i] - sigma * a.vel[i]));
      }
    }
    g.max_speed = std::max(g.max_speed, std::sqrt(v2));
    g.max_accel = std::max(g.max_accel, std::sqrt(dv2) / sigma);
  }
  return g;
}

TEST(TrajectoryProfileTest, MinJerkOnTheGridKeepsTheDesignRuleAndTheLimits) {
  // Given (0,0,0) -> (30, 40, 0): D = 50 m over K = 250 steps of 0.2 s (T = 50 s).
  TrajectorySpec spec{{0, 0, 0}, {30, 40, 0}, {}};
  spec.profile = MotionProfileKind::kMinJerk;
  spec.duration_steps = 250;
  const Trajectory h(spec, 0.2);
  EXPECT_EQ(h.arrival_step(), 250);
  const GridStats g = Walk(h, 0.2, 400);
  EXPECT_LT(g.max_rule_error, 1e-12);
  // Peaks of the continuous profile: 1.875 * 50 / 50 = 1.875 m/s, 5.7735 * 50 / 2500 m/s^2.
  EXPECT_LE(g.max_speed, 1.875);
  EXPECT_GT(g.max_speed, 1.875 * 0.999);
  EXPECT_LE(g.max_accel, 5.7735 * 50 / 2500 + 1e-6);
  EXPECT_GT(g.max_accel, 5.7735 * 50 / 2500 * 0.99);
  // Midway it is halfway, on the line; then it holds at rest.
  EXPECT_NEAR(h.At(125).pos[0], 15.0, 1e-12);
  EXPECT_NEAR(h.At(125).pos[1], 20.0, 1e-12);
  EXPECT_EQ(h.At(250).pos[0], 30.0);
  EXPECT_EQ(h.At(251).pos[1], 40.0);
  EXPECT_EQ(h.At(251).vel[0], 0.0);
  EXPECT_EQ(h.At(-3).pos[0], 0.0);
  EXPECT_EQ(h.At(-3).vel[0], 0.0);
  // Starts at rest: the first velocity is u_x s(sigma) / sigma with tau = 0.2 / 50.
  const double tau = 0.2 / 50;
  EXPECT_NEAR(h.At(0).vel[0], 0.6 * 50 * std::pow(tau, 3) * (10 - 15 * tau + 6 * tau * tau) / 0.2,
              1e-15);
}

TEST(TrajectoryProfileTest, TrapezoidOnTheGridKeepsTheLimits) {
  // D = 10 along x, v_max = 2, a_max = 1: T = 7 s = 35 steps of 0.2 s.
  TrajectorySpec spec{{1, 2, 3}, {11, 2, 3}, {}};
  spec.profile = MotionProfileKind::kTrapezoid;
  spec.duration_steps = 35;
  spec.accel_mps2 = 1.0;
  const Trajectory h(spec, 0.2);
  const GridStats g = Walk(h, 0.2, 60);
  EXPECT_LT(g.max_rule_error, 1e-12);
  EXPECT_LE(g.max_speed, 2.0 + 1e-12);
  EXPECT_NEAR(g.max_speed, 2.0, 1e-9);  // cruise segments are exact
  EXPECT_LE(g.max_accel, 1.0 + 1e-9);
  EXPECT_NEAR(h.At(10).pos[0], 1 + 2.0, 1e-12);  // t = 2 s: a t^2 / 2 = 2
  EXPECT_EQ(h.At(35).pos[0], 11.0);
  spec.accel_mps2 = 0.5;  // 2 sqrt(10 / 0.5) = 8.9 s > 7 s
  EXPECT_THROW(Trajectory(spec, 0.2), std::invalid_argument);
  spec.duration_steps = 0;
  EXPECT_THROW(Trajectory(spec, 0.2), std::invalid_argument);
}

TEST(TrajectoryProfileTest, ConstantVelocityIsTheFormerStraightLineBitForBit) {
  // The straight line as it was before the profiles existed (start + v t, v rescaled to
  // d / (K sigma)), written out here: the default profile must give the same bits.
  const TrajectorySpec spec{{0.5, -1, 2}, {25, 8.66, 1}, {0.5, 0.1732, -0.02}};
  const double sigma = 0.2;
  const Trajectory h(spec, sigma);
  const double d[3] = {spec.target[0] - spec.start[0], spec.target[1] - spec.start[1],
                       spec.target[2] - spec.start[2]};
  const double dn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const Vec3& u = spec.velocity;
  const double vn = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  const std::int64_t k_arrive = std::llround(dn / (vn * sigma));
  EXPECT_EQ(h.arrival_step(), k_arrive);
  const double duration = static_cast<double>(k_arrive) * sigma;
  for (std::int64_t k = -2; k < k_arrive + 5; ++k) {
    const Reference r = h.At(k);
    for (int a = 0; a < 3; ++a) {
      const double v = d[a] / duration;
      const double want_pos =
          k >= k_arrive ? spec.target[a] : spec.start[a] + v * (double(k < 0 ? 0 : k) * sigma);
      const double want_vel = k >= k_arrive || k < 0 ? 0.0 : v;
      EXPECT_EQ(r.pos[a], want_pos) << "k = " << k;
      EXPECT_EQ(r.vel[a], want_vel) << "k = " << k;
    }
  }
}

}  // namespace
}  // namespace skein::core
