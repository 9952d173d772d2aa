// skein-cfsim's options (positions, grid, validation), its stats JSON, and the sim:// adapter.

#include <gtest/gtest.h>

#include <algorithm>

#include <CLI/CLI.hpp>

#include "common/tools/cfsim/cfsim_options.h"
#include "common/tools/cfsim/sim_link_server.h"
#include "skein/cli/app.h"
#include "skein/crtp/link_service.h"
#include "skein/crtp/log_protocol.h"
#include "skein/crtp/sim_link.h"

namespace skein::cfsim {
namespace {

CfsimOptions Parse(std::vector<std::string> args) {
  CLI::App app;
  CfsimOptions o;
  AddCfsimOptions(app, &o);
  std::reverse(args.begin(), args.end());
  app.parse(args);
  return o;
}

TEST(CfsimOptionsTest, Defaults) {
  const auto o = Parse({});
  EXPECT_EQ(o.count, 1);
  EXPECT_EQ(o.base_port, 19850);
  EXPECT_EQ(o.host, "127.0.0.1");
  EXPECT_EQ(o.rate_hz, 500.0);
}

TEST(CfsimOptionsTest, GridOfFortyNine) {
  const auto o = Parse({"--count", "49", "--spacing", "0.6"});
  const auto p = CalcInitialPositions(o);
  ASSERT_EQ(p.size(), 49u);
  EXPECT_EQ(p[0], (Vec3{0, 0, 0}));
  EXPECT_DOUBLE_EQ(p[8][0], 0.6);  // 7 columns: index 8 is row 1, column 1
  EXPECT_DOUBLE_EQ(p[8][1], 0.6);
  EXPECT_DOUBLE_EQ(p[48][0], 3.6);
}

TEST(CfsimOptionsTest, ExplicitPositions) {
  const auto o = Parse({"--count", "2", "--initial-positions", "1,2,0;-1.5,0.25,0"});
  const auto p = CalcInitialPositions(o);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[1], (Vec3{-1.5, 0.25, 0}));
  EXPECT_THROW(CalcInitialPositions(Parse({"--count", "3", "--initial-positions", "1,2,0"})),
               cli::UsageError);
  EXPECT_THROW(CalcInitialPositions(Parse({"--initial-positions", "1,x,0"})), cli::UsageError);
  EXPECT_THROW(CalcInitialPositions(Parse({"--initial-positions", "1,2"})), cli::UsageError);
}

TEST(CfsimOptionsTest, RejectsBadValues) {
  EXPECT_THROW(Parse({"--rate-hz", "50"}), CLI::ValidationError);
  EXPECT_THROW(Parse({"--count", "0"}), CLI::ValidationError);
  CrazyflieConfig config;
  config.physics_rate_hz = 10;
  EXPECT_THROW(SimulatedCrazyflie{config}, std::invalid_argument);
}

TEST(CfsimOptionsTest, StatsJsonKeys) {
  SimulatedCrazyflie drone;
  const auto j = StatsToJson(drone, 19850);
  for (const char* key : {"port", "packets", "malformed", "setpoints", "hl_commands", "final_pose",
                          "commander_mode"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["final_pose"]["z_m"], 0.0);
}

TEST(SimLinkServerTest, ServesOverSimLink) {
  // Given a drone served as sim://cfsim-test-1 on a private bus, and a ground link to it.
  crtp::SimBus bus;
  SimLinkServer server("cfsim-test-1", {}, bus);
  auto link = bus.Connect("cfsim-test-1");
  // When the ground asks for the link source and starts a 10 ms log block of stateEstimate.z.
  link->Send(crtp::EncodeLinkSourceRequest());
  server.Pump(0.0);
  const auto reply = link->Receive(std::chrono::milliseconds(100));
  ASSERT_TRUE(reply.has_value());
  EXPECT_TRUE(crtp::IsCrazyflieSourceReply(*reply));
  link->Send(crtp::EncodeLogCreateBlockV2(1, std::vector{crtp::LogBlockVariable{0x77, 2}}));
  link->Send(crtp::EncodeLogStartBlock(1, 1));
  server.Pump(0.05);
  // Then the replies and five data packets arrive.
  int data = 0;
  while (const auto p = link->Receive(std::chrono::milliseconds(10))) {
    if (p->channel() == crtp::kLogDataChannel) ++data;
  }
  EXPECT_EQ(data, 5);
  EXPECT_EQ(server.drone().stats().packets, 3u);
}

TEST(SimLinkServerTest, RealTimeThread) {
  crtp::SimBus bus;
  SimLinkServer server("cfsim-test-2", {}, bus);
  auto link = bus.Connect("cfsim-test-2");
  server.Start();
  link->Send(crtp::EncodeVersionRequest(crtp::VersionCommand::kGetProtocol));
  const auto reply = link->Receive(std::chrono::milliseconds(500));
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(crtp::DecodeProtocolVersionReply(*reply), 12);
  server.Stop();
}

}  // namespace
}  // namespace skein::cfsim
