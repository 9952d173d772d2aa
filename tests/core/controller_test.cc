#include "skein/core/controller.h"

#include <vector>

#include <gtest/gtest.h>

namespace skein::core {
namespace {

ControlSample Sample(double x, double v, double rx, double rv) {
  ControlSample s;
  s.state.pos = {x, 0, 0};
  s.state.vel = {v, 0, 0};
  s.ref.pos = {rx, 0, 0};
  s.ref.vel = {rv, 0, 0};
  return s;
}

TEST(ControllerTest, MatchesEq12ByHand) {
  // Given k1 = 0.5, k2 = 0.25, self error (dx, dv) = (1, 2) -> s_i = 0.5 + 0.5 = 1;
  // neighbours with s_j = 0.5*(3-1) + 0.25*(0-0) = 1 and 0.5*(-2) + 0.25*(4) = 0,
  // feedforward 0.1. Then u = 0.1 - s_i + (s_1 - s_i) + (s_2 - s_i) = 0.1 - 1 + 0 - 1 = -1.9.
  const Gains k{0.5, 0.25};
  const ControlSample self = Sample(1, 2, 0, 0);
  const std::vector<ControlSample> nb = {Sample(3, 0, 1, 0), Sample(-2, 4, 0, 0)};
  const Vec3 u = CalcControlInput(k, self, nb, {0.1, 0, 0});
  EXPECT_DOUBLE_EQ(u[0], -1.9);
  EXPECT_EQ(u[1], 0.0);
  EXPECT_EQ(u[2], 0.0);
}

TEST(ControllerTest, PerfectTrackingGivesTheFeedforward) {
  const Gains k{0.08, 0.13};
  const ControlSample self = Sample(2, 1, 2, 1);
  const std::vector<ControlSample> nb = {Sample(5, -1, 5, -1)};
  const Vec3 u = CalcControlInput(k, self, nb, {0.3, -0.2, 0.0});
  EXPECT_DOUBLE_EQ(u[0], 0.3);
  EXPECT_DOUBLE_EQ(u[1], -0.2);
}

TEST(ControllerTest, ModelIsADoubleIntegrator) {
  AgentState s;
  s.pos = {1, 2, 3};
  s.vel = {0.5, -1, 0};
  const AgentState n = StepModel(s, {1, 0, -2}, 0.2);
  EXPECT_DOUBLE_EQ(n.pos[0], 1.1);
  EXPECT_DOUBLE_EQ(n.pos[1], 1.8);
  EXPECT_DOUBLE_EQ(n.vel[0], 0.7);
  EXPECT_DOUBLE_EQ(n.vel[2], -0.4);
}

}  // namespace
}  // namespace skein::core
