// The client session against a simulated Crazyflie on sim:// (the same packets as over UDP or a
// radio): connect, params, the pose log, high-level replies, memory, and a peer that is silent.
#include <gtest/gtest.h>

#include <thread>

#include "common/tools/cfsim/sim_link_server.h"
#include "skein/crtp/crazyflie_client.h"
#include "skein/crtp/link.h"
#include "skein/crtp/link_service.h"
#include "skein/crtp/memory.h"
#include "skein/crtp/sim_link.h"

namespace skein::crtp {
namespace {

class CrazyflieClientTest : public testing::Test {
 protected:
  void SetUp() override {
    cfsim::CrazyflieConfig config;
    config.initial_p_W = {0.3, -0.2, 0.0};
    server_ = std::make_unique<cfsim::SimLinkServer>(name_, config);
    server_->Start();
    dut_ = std::make_unique<CrazyflieClient>(OpenLink("sim://" + name_));
  }
  std::string name_ =
      "client_test_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->name());
  std::unique_ptr<cfsim::SimLinkServer> server_;
  std::unique_ptr<CrazyflieClient> dut_;
};

TEST_F(CrazyflieClientTest, ConnectsReadsTheTocsAndLogsThePose) {
  dut_->Connect();
  EXPECT_EQ(dut_->protocol_version(), kCrtpProtocolVersion);
  EXPECT_NO_THROW(dut_->FindLogVariable("stateEstimate.x"));
  EXPECT_NO_THROW(dut_->FindLogVariable("pm.vbat"));
  EXPECT_THROW(dut_->FindLogVariable("no.such"), std::out_of_range);
  EXPECT_NE(dut_->log_toc_crc(), 0u);
  dut_->SetParam("commander.enHighLevel", 1);
  dut_->StartPoseLog();
  for (int i = 0; i < 100 && !dut_->pose(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    dut_->Poll();
  }
  ASSERT_TRUE(dut_->pose().has_value());
  EXPECT_NEAR(dut_->pose()->p_m[0], 0.3, 1e-6);
  EXPECT_NEAR(dut_->pose()->p_m[1], -0.2, 1e-6);
  EXPECT_GT(dut_->pose()->vbat_v, 3.0);
}

TEST_F(CrazyflieClientTest, WritesMemoryAcknowledgedAndReadsItBack) {
  dut_->Connect();
  const std::uint8_t mem = dut_->FindTrajectoryMemory();
  std::vector<std::uint8_t> data(200);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 7 + 3);
  dut_->WriteMemory(mem, 100, data);
  EXPECT_EQ(dut_->ReadMemory(mem, 100, data.size()), data);
  // The firmware refuses offset + length > 4096: the error names the address.
  try {
    dut_->WriteMemory(mem, kTrajectoryMemoryBytes - 10, data);
    FAIL() << "a write past the trajectory memory was accepted";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("at 4086"), std::string::npos) << e.what();
  }
}

TEST_F(CrazyflieClientTest, HighLevelCommandsGetTheirReply) {
  dut_->Connect();
  EXPECT_EQ(dut_->SendHighLevel(Takeoff2{kAllGroups, 0.5f, 0.0f, false, 1.0f}), kHighLevelOk);
  // Defining a trajectory id beyond the firmware's 31 definitions is refused with ENOEXEC
  // (crtp_commander_high_level.c define_trajectory; starting one is silently ignored).
  EXPECT_EQ(dut_->SendHighLevel(
                DefineTrajectory{40, TrajectoryLocation::kMemory, TrajectoryType::kPoly4d, 0, 1}),
            kHighLevelENOEXEC);
}

TEST(CrazyflieClientSilent, APeerThatNeverAnswersIsALinkErrorNamingTheRequest) {
  SimEndpoint silent("client_test_silent");  // served, but nothing reads or answers
  ClientOptions options;
  options.reply_timeout = std::chrono::milliseconds(20);
  options.attempts = 2;
  CrazyflieClient client(OpenLink("sim://client_test_silent"), options);
  try {
    client.Connect();
    FAIL() << "connected to a silent peer";
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("no reply to link source after 2 attempts"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(client.stats().resends, 1u);
}

}  // namespace
}  // namespace skein::crtp
