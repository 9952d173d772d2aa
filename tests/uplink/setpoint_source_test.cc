// Setpoints from the agents' states: the room mapping and the interpolation of Eq. 1.
#include <gtest/gtest.h>

#include "ground_station/setpoint_source.h"

namespace skein::ground {
namespace {

constexpr std::int64_t kStartNs = 1'000'000'000'000;
constexpr double kSigmaS = 0.2;

std::int64_t At(double t_s) { return kStartNs + static_cast<std::int64_t>(t_s * 1e9); }

TEST(SetpointSource, MapsThePaperScaleIntoTheRoom) {
  config::UplinkSettings u;  // scale 1/20, offset (0, 0, 1)
  const core::Vec3 p = ToRoom(u, {20.0, -10.0, 4.0});
  EXPECT_DOUBLE_EQ(p[0], 1.0);
  EXPECT_DOUBLE_EQ(p[1], -0.5);
  EXPECT_DOUBLE_EQ(p[2], 1.2);
}

TEST(SetpointSource, InterpolatesBetweenConsecutiveStatesAndExtrapolatesAfter) {
  config::UplinkSettings u;
  u.scale = 1.0;
  u.offset_m = {0, 0, 0};
  SetpointSource s(2, kSigmaS, kStartNs, u);
  EXPECT_FALSE(s.At(1, At(0)).has_value());
  // x(4) = 1, v(4) = 2 -> x(5) = x(4) + sigma v(4) = 1.4 (Eq. 1); v(5) = -1.
  s.Update(1, 4, {{1.0, 0, 0}, {2.0, 0, 0}}, 77);
  s.Update(1, 5, {{1.4, 0, 0}, {-1.0, 0, 0}}, 78);
  // Half way from t_4 = 0.8 s to t_5 = 1.0 s: the model's position x(4) + 0.1 v(4).
  auto sp = s.At(1, At(0.9));
  ASSERT_TRUE(sp);
  EXPECT_NEAR(sp->p_R[0], 1.2, 1e-9);
  EXPECT_NEAR(sp->data_age_s, -0.1, 1e-9);
  EXPECT_EQ(sp->source_time_ns, 78);
  EXPECT_EQ(sp->step, 5);
  // After t_5 without xi(6): continue with v(5).
  sp = s.At(1, At(1.3));
  EXPECT_NEAR(sp->p_R[0], 1.4 - 0.3, 1e-9);
  EXPECT_NEAR(sp->data_age_s, 0.3, 1e-9);
  // A stale (older) state changes nothing.
  s.Update(1, 3, {{99, 0, 0}, {0, 0, 0}}, 1);
  EXPECT_NEAR(s.At(1, At(1.3))->p_R[0], 1.1, 1e-9);
  EXPECT_FALSE(s.At(2, At(1.3)).has_value());
  EXPECT_FALSE(s.At(3, At(1.3)).has_value());
  EXPECT_THROW(s.Update(3, 1, {}, 0), std::out_of_range);
}

TEST(SetpointSource, AGapHoldsNoStaleInterpolation) {
  config::UplinkSettings u;
  u.scale = 1.0;
  u.offset_m = {0, 0, 0};
  SetpointSource s(1, kSigmaS, kStartNs, u);
  s.Update(1, 2, {{0.0, 0, 0}, {0.0, 0, 0}}, 0);
  s.Update(1, 7, {{5.0, 0, 0}, {0.0, 0, 0}}, 0);  // steps 3..6 lost
  // Before t_7 = 1.4 s there is no xi(6) to interpolate from: hold xi(7).
  EXPECT_NEAR(s.At(1, At(1.3))->p_R[0], 5.0, 1e-12);
}

}  // namespace
}  // namespace skein::ground
