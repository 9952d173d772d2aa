// skein-crtp's command line: each encode command prints cflib's bytes (computed in Python with
// struct.pack and the format strings of cflib high_level_commander.py, commander.py and
// localization.py), decode prints the fields with units, and malformed input is an error.

#include "common/tools/crtp_command.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "expect_throw.h"
#include "skein/cli/app.h"

namespace skein::tools {
namespace {

// Parses `args` (after the program name) as skein-crtp would and runs; returns what was printed.
std::string RunSkeinCrtp(std::vector<std::string> args) {
  CLI::App app{"test", "skein-crtp"};
  CrtpOptions options;
  AddCrtpOptions(app, &options);
  args.insert(args.begin(), "skein-crtp");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  std::ostringstream out;
  EXPECT_EQ(RunCrtp(options, out), cli::kExitOk);
  return out.str();
}

TEST(CrtpCommandTest, EncodesTakeoffWithDefaults) {
  // '<BBff?f', 7, 0, 0.5, 0.0, False, 2.0 (the defaults --height 0.5 --duration 2).
  EXPECT_EQ(RunSkeinCrtp({"encode", "takeoff2"}), "8C07000000003F000000000000000040\n");
}

TEST(CrtpCommandTest, EncodesEachCommandAsCflib) {
  struct Case {
    std::vector<std::string> args;
    std::string hex;
  };
  const std::vector<Case> cases = {
      // '<BBff?f', 7, 3, 1.25, 0.5, False, 2.5
      {{"encode", "takeoff2", "--group", "3", "--height", "1.25", "--yaw", "0.5", "--duration",
        "2.5"},
       "8C07030000A03F0000003F0000002040"},
      // '<BBff?f', 8, 0, 0.0, 0.0, True, 3.0
      {{"encode", "land2", "--height", "0", "--duration", "3", "--use-current-yaw"},
       "8C080000000000000000000100004040"},
      // '<BBBBfffff', 12, 1, 1, 0, 1.5, -2.0, 0.75, -1.25, 4.0
      {{"encode", "goto2", "--group", "1", "--relative", "--x", "1.5", "--y", "-2", "--z", "0.75",
        "--yaw", "-1.25", "--duration", "4"},
       "8C0C0101000000C03F000000C00000403F0000A0BF00008040"},
      // '<BBBBBBf', 13, 2, 1, 0, 1, 7, 0.5
      {{"encode", "start-traj2", "--group", "2", "--relative-position", "--reversed", "--id", "7",
        "--time-scale", "0.5"},
       "8C0D02010001070000003F"},
      // '<BBBBIB', 6, 4, 1, 0, 264, 5
      {{"encode", "define-traj", "--id", "4", "--offset", "264", "--pieces", "5"},
       "8C060401000801000005"},
      {{"encode", "stop", "--group", "5"}, "8C0305"},  // '<BB', 3, 5
      // '<Bffff', 7, 1.0, -0.5, 0.25, 90.0
      {{"encode", "position-setpoint", "--x", "1", "--y", "-0.5", "--z", "0.25", "--yaw-deg", "90"},
       "7C070000803F000000BF0000803E0000B442"},
      {{"encode", "stop-setpoint"}, "7C00"},                                    // '<B', 0
      {{"encode", "notify-stop", "--remain-valid-ms", "100"}, "7D0064000000"},  // '<BI', 0, 100
      // '<fff', 1.5, -0.25, 2.0
      {{"encode", "extpos", "--x", "1.5", "--y", "-0.25", "--z", "2"},
       "6C0000C03F000080BE00000040"},
  };
  for (const auto& [args, hex] : cases) EXPECT_EQ(RunSkeinCrtp(args), hex + "\n") << args[1];
}

TEST(CrtpCommandTest, DecodesWithUnits) {
  EXPECT_EQ(RunSkeinCrtp({"decode", "8C07030000A03F0000003F0000002040"}),
            "port 8 (high-level commander), channel 0: TAKEOFF_2 group_mask=0x03 height=1.25 m "
            "yaw=0.5 rad use_current_yaw=false duration=2.5 s\n");
}

TEST(CrtpDescribeTest, DescribesEveryKnownPort) {
  const auto describe = [](const std::string& hex, bool from_cf = false) {
    return DescribePacket(crtp::Packet::FromWire(crtp::FromHex(hex)), from_cf);
  };
  EXPECT_EQ(describe("7C070000803F000000BF0000803E0000B442"),
            "port 7 (generic commander), channel 0: POSITION setpoint x=1 m y=-0.5 m z=0.25 m "
            "yaw=90 deg");
  EXPECT_EQ(describe("7D0064000000"),
            "port 7 (generic commander), channel 1: NOTIFY_SETPOINTS_STOP remain_valid=100 ms");
  EXPECT_EQ(describe("6C0000C03F000080BE00000040"),
            "port 6 (localization), channel 0: EXT_POSITION x=1.5 m y=-0.25 m z=2 m");
  EXPECT_EQ(describe("4D030001000018"),
            "port 4 (memory), channel 1: READ mem_id=3 address=256 length=24 B");
  EXPECT_EQ(describe("4C020212001000000000000000000000", true),
            "port 4 (memory), channel 0: GET_INFO reply mem_id=2 type=0x12 (trajectory) "
            "size=4096 B serial=0000000000000000");
  EXPECT_EQ(describe("8C0C010110", true),
            "port 8 (high-level commander), channel 0: reply to command 12 result=16 (EBUSY)");
  EXPECT_EQ(describe("2C0102"), "port 2, channel 0: payload 0102");
  EXPECT_EQ(describe("FF"), "port 15, channel 3: payload (empty)");
  // Localization from the Crazyflie is not decoded: the generic line.
  EXPECT_EQ(describe("6D0B01", true), "port 6 (localization), channel 1: payload 0B01");
}

TEST(CrtpCommandTest, MalformedPacketIsAnError) {
  EXPECT_THROW_MATCHING(RunSkeinCrtp({"decode", "8C0700"}), crtp::MalformedPacket, "TAKEOFF_2");
  EXPECT_THROW_MATCHING(RunSkeinCrtp({"decode", "8C07G"}), crtp::MalformedPacket, "hex digit");
}

TEST(CrtpMainTest, ExitCodes) {
  const auto run = [](std::vector<const char*> argv) {
    argv.insert(argv.begin(), "skein-crtp");
    return CrtpMain(static_cast<int>(argv.size()), argv.data());
  };
  EXPECT_EQ(run({"decode", "8C0305"}), cli::kExitOk);
  EXPECT_EQ(run({"decode", "8C0700"}), cli::kExitFailure);
  EXPECT_EQ(run({"encode"}), cli::kExitUsage);
  EXPECT_EQ(run({"encode", "takeoff2", "--group", "256"}), cli::kExitUsage);
}

}  // namespace
}  // namespace skein::tools
