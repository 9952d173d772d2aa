// The fleet file (crazyswarm2-style crazyflies.yaml with skein's `skein:` section).
#include <gtest/gtest.h>

#include "skein/config/crazyflies.h"
#include "skein/config/load.h"

namespace skein::config {
namespace {

constexpr const char* kCrazyswarm2Style = R"(
fileversion: 3
robots:
  cf231:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E7E7
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf5:
    enabled: false
    uri: radio://0/80/2M/E7E7E7E705
    initial_position: [0.5, 0.0, 0.0]
    type: cf21
  cf6:
    enabled: true
    uri: udp://127.0.0.1:19851
    initial_position: [-0.5, 0.5, 0.0]
    type: cf21
robot_types:
  cf21:
    motion_capture: {enabled: true}
all:
  firmware_params: {commander: {enHighLevel: 1}}
)";

TEST(FleetConfig, ACrazyswarm2FileMapsEnabledRobotsInOrder) {
  const Fleet f = ParseFleet(kCrazyswarm2Style, "crazyflies.yaml");
  ASSERT_EQ(f.robots.size(), 2u);
  EXPECT_EQ(f.robots[0].name, "cf231");
  EXPECT_EQ(f.robots[0].agent_id, 1);
  EXPECT_EQ(f.robots[1].name, "cf6");
  EXPECT_EQ(f.robots[1].agent_id, 2);  // cf5 is disabled and takes no agent
  EXPECT_EQ(f.robots[1].uri, "udp://127.0.0.1:19851");
  EXPECT_DOUBLE_EQ(f.robots[1].initial_position_m[1], 0.5);
  EXPECT_DOUBLE_EQ(f.uplink.scale, 0.05);  // the default: the paper's 1/20
}

TEST(FleetConfig, ExplicitAgentsAndUplinkSettings) {
  const Fleet f = ParseFleet(R"(
robots:
  a: {uri: sim://a, skein_agent: 3}
  b: {uri: sim://b, skein_agent: 1}
skein:
  scale: 0.1
  offset: [0, 0, 0.8]
  rate_hz: 50
  geofence: {min: [-2, -2, 0], max: [2, 2, 2.5]}
  tracking_bound: 0.1
)",
                             "f.yaml");
  ASSERT_EQ(f.robots.size(), 2u);
  EXPECT_EQ(f.robots[0].name, "b");  // sorted by agent id
  EXPECT_EQ(f.robots[1].agent_id, 3);
  EXPECT_DOUBLE_EQ(f.uplink.scale, 0.1);
  EXPECT_DOUBLE_EQ(f.uplink.offset_m[2], 0.8);
  EXPECT_DOUBLE_EQ(f.uplink.rate_hz, 50);
  EXPECT_DOUBLE_EQ(f.uplink.geofence.max_m[2], 2.5);
  EXPECT_DOUBLE_EQ(f.uplink.tracking_bound_m, 0.1);
}

void ExpectError(const char* yaml, const char* pattern) {
  try {
    ParseFleet(yaml, "f.yaml");
    ADD_FAILURE() << "accepted: " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_TRUE(testing::internal::RE::PartialMatch(e.what(), pattern))
        << e.what() << "\n  does not match " << pattern;
  }
}

TEST(FleetConfig, RefusesWhatWouldFlyTheWrongDrone) {
  ExpectError("robots:\n  a: {uri: sim://a, skein_agent: 1}\n  b: {uri: sim://b, skein_agent: 1}\n",
              "f.yaml:3:.*robots.b: robots 'a' and 'b' both fly agent 1");
  ExpectError("robots:\n  a: {uri: sim://x}\n  b: {uri: sim://x}\n",
              "robots.b.uri: robots 'a' and 'b' share the uri sim://x");
  ExpectError("robots:\n  a: {uri: sim://a, enabled: false}\n", "robots: no enabled robot");
  ExpectError("robots:\n  a: {uri: sim://a, initial_position: [1, 2]}\n",
              "robots.a.initial_position: expected 3 numbers");
  ExpectError("robots:\n  a: {uri: sim://a, colour: red}\n", "robots.a.*colour");
  ExpectError("robots:\n  a: {uri: sim://a}\n  a: {uri: sim://b}\n", "listed twice");
  ExpectError("robots:\n  a: {uri: sim://a}\nskein: {scale: -1}\n", "skein.scale: .*> 0");
  ExpectError("robots:\n  a: {uri: sim://a}\nskein: {rate_hz: 5000}\n",
              "skein.rate_hz: must be <= 500");
  ExpectError("robots:\n  a: {uri: sim://a}\nskein: {geofence: {min: [0, 0, 0], max: [1, 0, 1]}}\n",
              "skein.geofence: min must be below max on every axis \\(axis y\\)");
  ExpectError("skein: {scale: 1}\n", "required key 'robots' is missing");
}

}  // namespace
}  // namespace skein::config
