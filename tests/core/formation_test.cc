#include "skein/core/formation.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "paper_spec.h"
#include "skein/core/reference.h"
#include "skein/core/trajectory.h"

namespace skein::core {
namespace {

TEST(FormationTest, ConsistentCircleObeysTheDesignRule) {
  // f_x(t+1) = f_x(t) + sigma f_v(t) (Section III-A) must hold to rounding.
  const SwarmSpec spec = testing::PaperSpec();
  const ReferenceModel ref(spec);
  for (int i = 0; i < 4; ++i) {
    for (int t = -3; t < 200; ++t) {
      const Reference a = ref.At(i, t), b = ref.At(i, t + 1);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.pos[k], a.pos[k] + spec.sigma_s * a.vel[k], 1e-14);
    }
  }
}

TEST(FormationTest, CircleIsThePapersCircle) {
  // Paper Section IV: f_ix = 5 sigma sin(t pi/24 + (i-1) pi/2), f_iy = 5 sigma cos(...), z = 0.
  const SwarmSpec spec = testing::PaperSpec();
  const ReferenceModel ref(spec);
  for (int i = 0; i < 4; ++i) {
    for (int t = 0; t < 100; t += 7) {
      const double angle = t * std::numbers::pi / 24 + i * std::numbers::pi / 2;
      const Reference r = ref.At(i, t);
      EXPECT_NEAR(r.pos[0], 5 * 0.2 * std::sin(angle), 1e-14);
      EXPECT_NEAR(r.pos[1], 5 * 0.2 * std::cos(angle), 1e-14);
      EXPECT_EQ(r.pos[2], 0.0);
    }
  }
}

TEST(FormationTest, PrintedCircleUsesABackwardDifference) {
  // Paper: f_iv = 5 sin(t pi/24 + phi) - 5 sin((t-1) pi/24 + phi); the design rule then fails by
  // the second difference P(t+1) - 2P(t) + P(t-1) = -4 sin^2(w/2) P(t).
  SwarmSpec spec = testing::PaperSpec();
  spec.formation.kind = FormationSpec::Kind::kCirclePrinted;
  const ReferenceModel ref(spec);
  const double w = std::numbers::pi / 24;
  for (int t = 1; t < 60; ++t) {
    const double angle = t * w + std::numbers::pi / 2;  // agent 2
    const Reference r = ref.At(1, t);
    EXPECT_NEAR(r.vel[0], 5 * std::sin(angle) - 5 * std::sin(angle - w), 1e-12);
    const Reference next = ref.At(1, t + 1);
    const double rule_gap = next.pos[0] - (r.pos[0] + spec.sigma_s * r.vel[0]);
    EXPECT_NEAR(rule_gap, -4 * std::pow(std::sin(w / 2), 2) * r.pos[0], 1e-12);
  }
}

TEST(FormationTest, FillAllIsBitIdenticalToAt) {
  SwarmSpec spec = testing::PaperSpec();
  const ReferenceModel ref(spec);
  std::vector<Reference> all;
  for (int t = -2; t < 50; ++t) {
    ref.FillAll(t, &all);
    for (int i = 0; i < 4; ++i) {
      const Reference r = ref.At(i, t);
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(all[i].pos[k], r.pos[k]);
        EXPECT_EQ(all[i].vel[k], r.vel[k]);
      }
    }
  }
}

TEST(TrajectoryTest, StraightLineReachesTheTargetAndHolds) {
  // Deployment case 1, UAV 2: from the origin at v = (0.5, 0.1732, 0) to O2 = (25, 8.66):
  // 50 s = 250 steps of 0.2 s.
  const Trajectory h({{0, 0, 0}, {25, 8.66, 0}, {0.5, 0.1732, 0}}, 0.2);
  EXPECT_EQ(h.arrival_step(), 250);
  for (int t = 0; t < 300; ++t) {
    const Reference a = h.At(t), b = h.At(t + 1);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.pos[k], a.pos[k] + 0.2 * a.vel[k], 1e-12);
  }
  EXPECT_NEAR(h.At(125).pos[0], 12.5, 1e-12);
  EXPECT_NEAR(h.At(125).pos[1], 4.33, 1e-12);
  EXPECT_EQ(h.At(250).pos[0], 25.0);
  EXPECT_EQ(h.At(400).pos[1], 8.66);
  EXPECT_EQ(h.At(400).vel[0], 0.0);
}

}  // namespace
}  // namespace skein::core
