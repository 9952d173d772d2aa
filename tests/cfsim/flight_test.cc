// The simulated Crazyflie in flight: high-level take-off, go-to, land; an uploaded poly4d
// trajectory; streamed setpoints with the watchdog; notifySetpointsStop; group masks. Commands
// are built from hex computed with Python's struct in cflib's formats.

#include <gtest/gtest.h>

#include <cmath>

#include "skein/crtp/generic_commander.h"
#include "skein/crtp/high_level_commander.h"
#include "skein/crtp/memory.h"
#include "skein/crtp/poly4d.h"
#include "tests/cfsim/cfsim_test_util.h"

namespace skein::cfsim {
namespace {

using testing::SimFixture;

constexpr double kTolM = 0.05;  // tracking bound at the end of a manoeuvre (after settling)

class FlightTest : public SimFixture {
 protected:
  void Takeoff1m2s() {
    // bytes([0x8C]) + struct.pack('<BBff?f', 7, 0, 1.0, 0.0, False, 2.0)
    EXPECT_EQ(ReplyHex("8C07000000803F000000000000000040"),
              "8C07000000");  // [7][group 0][height byte 0][result 0]
  }
  // struct.pack('<Bffff', 7, x, y, z, yaw_deg) after header 0x7C, through the codec.
  void StreamPosition(double x, double y, double z, double seconds) {
    const int n = static_cast<int>(seconds / 0.01 + 0.5);
    for (int i = 0; i < n; ++i) {
      Send(crtp::EncodeGenericCommand(crtp::PositionSetpoint{
          static_cast<float>(x), static_cast<float>(y), static_cast<float>(z), 0.0f}));
      Fly(0.01);
    }
  }
};

TEST_F(FlightTest, TakeoffGoToLandReachTargets) {
  // Given a drone on the ground. When it takes off to 1 m in 2 s:
  Takeoff1m2s();
  Fly(1.0);
  EXPECT_GT(Z(), 0.2);
  EXPECT_LT(Z(), 0.8);  // on its way, not teleported
  Fly(1.5);
  // Then it hovers at 1 m.
  EXPECT_NEAR(Z(), 1.0, kTolM);
  EXPECT_NEAR(X(), 0.0, 1e-6);
  // GO_TO_2 (1, -0.5, 1) in 2 s: struct.pack('<BBBBfffff', 12, 0, 0, 0, 1.0, -0.5, 1.0, 0.0, 2.0)
  EXPECT_EQ(ReplyHex("8C0C0000000000803F000000BF0000803F0000000000000040"), "8C0C000000");
  Fly(2.5);
  EXPECT_NEAR(X(), 1.0, kTolM);
  EXPECT_NEAR(Y(), -0.5, kTolM);
  EXPECT_NEAR(Z(), 1.0, kTolM);
  // LAND_2 to 0 in 2 s: struct.pack('<BBff?f', 8, 0, 0.0, 0.0, False, 2.0)
  EXPECT_EQ(ReplyHex("8C080000000000000000000000000040"), "8C08000000");
  Fly(3.0);
  EXPECT_NEAR(Z(), 0.0, 1e-3);
  EXPECT_TRUE(dut_.state().on_ground);
  EXPECT_EQ(dut_.planner_state(), HighLevelPlanner::State::kIdle);  // motors off after landing
  EXPECT_NEAR(X(), 1.0, kTolM);
  EXPECT_EQ(dut_.stats().hl_commands, 3u);
}

TEST_F(FlightTest, SecondTakeoffIsRefused) {
  Takeoff1m2s();
  Fly(0.5);
  // plan_takeoff returns 1 when the planner is not idle.
  EXPECT_EQ(ReplyHex("8C07000000803F000000000000000040"), "8C07000001");
}

TEST_F(FlightTest, GroupMask) {
  // SET_GROUP_MASK 2 (struct.pack('<BB', 0, 2)); a take-off for group 1 is ignored, for group 2
  // (or all, 0) obeyed.
  EXPECT_EQ(ReplyHex("8C0002"), "8C00020000");
  Send(crtp::EncodeHighLevelCommand(crtp::Takeoff2{1, 1.0f, 0.0f, false, 1.0f}));
  Fly(1.0);
  EXPECT_EQ(Z(), 0.0);
  Send(crtp::EncodeHighLevelCommand(crtp::Takeoff2{2, 1.0f, 0.0f, false, 1.0f}));
  Fly(2.0);
  EXPECT_NEAR(Z(), 1.0, kTolM);
  EXPECT_EQ(dut_.param("hlCommander.groupmask"), 2.0);
}

TEST_F(FlightTest, UploadedPoly4dTrajectoryIsFlown) {
  // Given a 2-piece trajectory: x(t) = 0.5 t over 2 s at z = 1, then hold x = 1 for 1 s, uploaded
  // in cflib's 24-byte chunks, defined as trajectory 1 and started after take-off.
  crtp::Poly4dPiece a, b;
  a.x = {0, 0.5f, 0, 0, 0, 0, 0, 0};
  a.z = {1, 0, 0, 0, 0, 0, 0, 0};
  a.duration_s = 2.0f;
  b.x = {1, 0, 0, 0, 0, 0, 0, 0};
  b.z = {1, 0, 0, 0, 0, 0, 0, 0};
  b.duration_s = 1.0f;
  const auto bytes = crtp::SerializePoly4d(std::vector{a, b});
  for (const auto& chunk : crtp::SplitMemWrite(0, 0, bytes)) {
    const auto reply = crtp::DecodeMemReply(Send(crtp::EncodeMemRequest(chunk))[0]);
    EXPECT_EQ(std::get<crtp::MemWriteReply>(reply).status, crtp::kMemStatusOk);
  }
  // DEFINE_TRAJECTORY id 1, mem, poly4d, offset 0, 2 pieces: struct.pack('<BBBBIB', 6,1,1,0,0,2)
  EXPECT_EQ(ReplyHex("8C060101000000000002"), "8C06010100");
  Takeoff1m2s();
  Fly(3.0);
  // START_TRAJECTORY_2 group 0, absolute, id 1, scale 1: struct.pack('<BBBBBBf', 13,0,0,0,0,1,1.0)
  EXPECT_EQ(ReplyHex("8C0D00000000010000803F"), "8C0D000000");
  // Then x follows 0.5 t (lagging a little: no feed-forward on a ramp start), reaching 1 m.
  Fly(1.0);
  EXPECT_NEAR(X(), 0.5, 0.1);
  EXPECT_NEAR(Z(), 1.0, kTolM);
  Fly(2.5);
  EXPECT_NEAR(X(), 1.0, kTolM);
  EXPECT_NEAR(Z(), 1.0, kTolM);
}

TEST_F(FlightTest, RelativeAndTimeScaledTrajectory) {
  crtp::Poly4dPiece a;
  a.x = {0, 0.5f, 0, 0, 0, 0, 0, 0};
  a.z = {0, 0, 0, 0, 0, 0, 0, 0};
  a.duration_s = 2.0f;
  const auto bytes = crtp::SerializePoly4d(std::vector{a});
  for (const auto& chunk : crtp::SplitMemWrite(0, 264, bytes)) Send(crtp::EncodeMemRequest(chunk));
  Send(crtp::EncodeHighLevelCommand(crtp::DefineTrajectory{3, crtp::TrajectoryLocation::kMemory,
                                                           crtp::TrajectoryType::kPoly4d, 264, 1}));
  Takeoff1m2s();
  Fly(3.0);
  // Relative to the hover point (0, 0, 1), twice as slow: 1 m in 4 s.
  Send(crtp::EncodeHighLevelCommand(crtp::StartTrajectory2{0, true, false, false, 3, 2.0f}));
  Fly(2.0);
  EXPECT_NEAR(X(), 0.5, 0.1);
  Fly(3.0);
  EXPECT_NEAR(X(), 1.0, kTolM);
  EXPECT_NEAR(Z(), 1.0, kTolM);
}

TEST_F(FlightTest, StreamedPositionSetpoints) {
  // send_position_setpoint(0.5, 0.5, 1.0, 0) at 100 Hz for 3 s:
  // struct.pack('<Bffff', 7, 0.5, 0.5, 1.0, 0.0) after 0x7C.
  for (int i = 0; i < 300; ++i) {
    SendHex("7C070000003F0000003F0000803F00000000");
    Fly(0.01);
  }
  EXPECT_NEAR(X(), 0.5, kTolM);
  EXPECT_NEAR(Y(), 0.5, kTolM);
  EXPECT_NEAR(Z(), 1.0, kTolM);
  EXPECT_EQ(dut_.commander_mode(), CommanderMode::kStreaming);
  EXPECT_EQ(dut_.stats().setpoints, 300u);
}

TEST_F(FlightTest, WatchdogLevelsOutThenCutsMotors) {
  // Given a drone hovering on streamed setpoints at 1 m.
  StreamPosition(0, 0, 1, 3.0);
  ASSERT_NEAR(Z(), 1.0, kTolM);
  // When the setpoints stop: up to 500 ms nothing changes,
  Fly(0.45);
  EXPECT_EQ(dut_.commander_mode(), CommanderMode::kStreaming);
  EXPECT_NEAR(Z(), 1.0, kTolM);
  // then it levels out (still in the air),
  Fly(0.2);
  EXPECT_EQ(dut_.commander_mode(), CommanderMode::kLevelOut);
  EXPECT_EQ(dut_.stats().watchdog_level_outs, 1u);
  EXPECT_GT(Z(), 0.8);
  Fly(1.2);  // t = 1.85 s
  EXPECT_EQ(dut_.commander_mode(), CommanderMode::kLevelOut);
  EXPECT_GT(Z(), 0.8);
  // and after 2 s the motors stop: it falls and is locked.
  Fly(0.3);
  EXPECT_EQ(dut_.commander_mode(), CommanderMode::kLocked);
  EXPECT_EQ(dut_.stats().watchdog_shutdowns, 1u);
  Fly(1.0);
  EXPECT_EQ(Z(), 0.0);
  // Locked: high-level commands are refused with EBUSY (16) until crash recovery (port 9).
  EXPECT_EQ(ReplyHex("8C07000000803F000000000000000040"), "8C07000010");
  EXPECT_EQ(ReplyHex("9D02"), "9D020101");
  EXPECT_EQ(ReplyHex("8C07000000803F000000000000000040"), "8C07000000");
}

TEST_F(FlightTest, NotifySetpointsStopHandsBackToHighLevel) {
  StreamPosition(0.3, 0, 0.8, 3.0);
  // notifySetpointsStop: struct.pack('<BI', 0, 0) on channel 1 (header 0x7D).
  EXPECT_TRUE(SendHex("7D0000000000").empty());
  // The planner starts from the current state: a go-to from here is flown smoothly.
  Send(crtp::EncodeHighLevelCommand(crtp::GoTo2{0, false, false, 0.3f, 0.0f, 1.2f, 0.0f, 2.0f}));
  Fly(0.2);
  EXPECT_EQ(dut_.commander_mode(), CommanderMode::kHighLevel);
  EXPECT_GT(Z(), 0.7);  // no drop: the high-level setpoints keep it up
  Fly(2.5);
  EXPECT_NEAR(Z(), 1.2, kTolM);
  EXPECT_NEAR(X(), 0.3, kTolM);
  // And the watchdog stays quiet while the planner holds the hover.
  Fly(3.0);
  EXPECT_EQ(dut_.commander_mode(), CommanderMode::kHighLevel);
  EXPECT_EQ(dut_.stats().watchdog_level_outs, 0u);
}

TEST_F(FlightTest, StreamingStopsThePlanner) {
  Takeoff1m2s();
  Fly(1.0);
  StreamPosition(0, 0, 0.5, 2.0);
  EXPECT_EQ(dut_.planner_state(), HighLevelPlanner::State::kIdle);
  EXPECT_NEAR(Z(), 0.5, kTolM);
}

TEST_F(FlightTest, FullStateSetpoint) {
  crtp::FullStateSetpoint fs;
  fs.p_m = {0.2f, -0.2f, 0.6f};
  for (int i = 0; i < 300; ++i) {
    Send(crtp::EncodeGenericCommand(fs));
    Fly(0.01);
  }
  EXPECT_NEAR(X(), 0.2, kTolM);
  EXPECT_NEAR(Y(), -0.2, kTolM);
  EXPECT_NEAR(Z(), 0.6, kTolM);
}

TEST_F(FlightTest, ExternalPositionIsRecorded) {
  // struct.pack('<fff', 1.0, 2.0, 3.0) on port 6 channel 0 (header 0x6C).
  EXPECT_TRUE(SendHex("6C0000803F0000004000004040").empty());
  ASSERT_TRUE(dut_.external_position().has_value());
  EXPECT_EQ((*dut_.external_position())[1], 2.0);
  EXPECT_EQ(dut_.log_value("locSrv.z"), 3.0);
  EXPECT_EQ(dut_.stats().external_positions, 1u);
}

TEST_F(FlightTest, LegacyZeroSetpointStopsMotors) {
  Takeoff1m2s();
  Fly(3.0);
  // cflib close_link: commander.send_setpoint(0, 0, 0, 0) = struct.pack('<fffH', 0, 0, 0, 0).
  SendHex("3C0000000000000000000000000000");
  Fly(1.0);
  EXPECT_EQ(Z(), 0.0);
}

TEST_F(FlightTest, PoseInTheLog) {
  Takeoff1m2s();
  Fly(3.0);
  EXPECT_DOUBLE_EQ(*dut_.log_value("stateEstimate.z"), Z());
  EXPECT_NEAR(*dut_.log_value("stateEstimateZ.z"), Z() * 1000.0, 1e-9);
  EXPECT_LT(*dut_.log_value("pm.vbat"), 4.15);  // drains while the motors run
  EXPECT_GT(*dut_.log_value("pm.vbat"), 4.0);
  EXPECT_LT(*dut_.log_value("kalman.varPX"), 0.001);
}

}  // namespace
}  // namespace skein::cfsim
