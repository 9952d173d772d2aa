// The safety supervisor: every reason to land, in its order, naming the UAVs.
#include <gtest/gtest.h>

#include "ground_station/uplink_safety.h"

namespace skein::ground {
namespace {

std::vector<UavHealth> Healthy(int n) {
  std::vector<UavHealth> fleet;
  for (int i = 1; i <= n; ++i) fleet.push_back({i, 0.05, 0.02, 0.01, true});
  return fleet;
}

TEST(UplinkSafety, AHealthyFleetFlies) {
  const SafetyDecision d = Supervise(Healthy(4), {}, 0.4, false, false);
  EXPECT_FALSE(d.land());
  EXPECT_STREQ(LandReasonName(d.reason), "none");
}

TEST(UplinkSafety, EachReasonLandsAndNamesTheUavs) {
  config::UplinkSettings u;  // tracking bound 0.3 m, link timeout 1 s
  EXPECT_EQ(Supervise(Healthy(2), u, 0.4, true, false).reason, LandReason::kInterrupted);
  EXPECT_EQ(Supervise(Healthy(2), u, 0.4, false, true).reason, LandReason::kMissionEnd);

  auto fleet = Healthy(4);
  fleet[2].data_age_s = 0.41;  // just beyond t_m
  fleet[3].data_age_s = 0.9;
  SafetyDecision d = Supervise(fleet, u, 0.4, false, false);
  EXPECT_EQ(d.reason, LandReason::kDataLost);
  EXPECT_EQ(d.uavs, (std::vector<int>{3, 4}));
  EXPECT_NE(d.message.find("agent 3's newest state is 0.410 s old (t_m = 0.4 s)"),
            std::string::npos)
      << d.message;

  fleet = Healthy(3);
  fleet[1].tracking_error_m = 0.31;
  d = Supervise(fleet, u, 0.4, false, false);
  EXPECT_EQ(d.reason, LandReason::kTrackingError);
  EXPECT_EQ(d.uavs, std::vector<int>{2});

  fleet = Healthy(3);
  fleet[0].setpoint_in_geofence = false;
  EXPECT_EQ(Supervise(fleet, u, 0.4, false, false).reason, LandReason::kGeofence);

  fleet = Healthy(3);
  fleet[2].link_silent_s = 1.5;
  d = Supervise(fleet, u, 0.4, false, false);
  EXPECT_EQ(d.reason, LandReason::kUavLost);
  EXPECT_EQ(d.uavs, std::vector<int>{3});
}

TEST(UplinkSafety, NoDataYetIsNotALossAndBoundsAreInclusive) {
  config::UplinkSettings u;
  auto fleet = Healthy(2);
  fleet[0].data_age_s.reset();
  fleet[1].tracking_error_m = u.tracking_bound_m;  // at the bound: still flying
  fleet[1].data_age_s = 0.4;                       // at t_m: still flying
  EXPECT_FALSE(Supervise(fleet, u, 0.4, false, false).land());
}

}  // namespace
}  // namespace skein::ground
