// High-level commander packets against bytes computed independently with Python's struct.pack
// and the format strings of cflib cflib/crazyflie/high_level_commander.py, header byte
// (8 << 4) | 0x0C | 0 = 0x8C first (crtpstack.py). E.g. the take-off vector:
//   /usr/bin/python3 -c "import struct; print((bytes([0x8C]) +
//     struct.pack('<BBff?f', 7, 3, 1.25, 0.5, False, 2.5)).hex().upper())"

#include "skein/crtp/high_level_commander.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "expect_throw.h"
#include "wire_hex.h"

namespace skein::crtp {
namespace {

using testing::Hex;
using testing::Wire;

struct Vector {
  HighLevelCommand command;
  std::string hex;
};

// Each: the command, then the hex of cflib's struct.pack (format in the comment).
const std::vector<Vector>& Vectors() {
  static const std::vector<Vector> v = {
      // '<BBff?f', 7, 3, 1.25, 0.5, False, 2.5
      {Takeoff2{3, 1.25f, 0.5f, false, 2.5f}, "8C07030000A03F0000003F0000002040"},
      // '<BBff?f', 8, 0, 0.0, 0.0, True, 3.0
      {Land2{0, 0.0f, 0.0f, true, 3.0f}, "8C080000000000000000000100004040"},
      // '<BB', 3, 5
      {Stop{5}, "8C0305"},
      // '<BBBBfffff', 12, 1, 1, 0, 1.5, -2.0, 0.75, -1.25, 4.0
      {GoTo2{1, true, false, 1.5f, -2.0f, 0.75f, -1.25f, 4.0f},
       "8C0C0101000000C03F000000C00000403F0000A0BF00008040"},
      // '<BBBBBBf', 13, 2, 1, 0, 1, 7, 0.5
      {StartTrajectory2{2, true, false, true, 7, 0.5f}, "8C0D02010001070000003F"},
      // '<BBBBIB', 6, 4, 1, 0, 264, 5
      {DefineTrajectory{4, TrajectoryLocation::kMemory, TrajectoryType::kPoly4d, 264, 5},
       "8C060401000801000005"},
  };
  return v;
}

TEST(CrtpHighLevelCommanderTest, EncodesCflibBytes) {
  for (const auto& [command, hex] : Vectors()) {
    EXPECT_EQ(Hex(EncodeHighLevelCommand(command)), hex);
  }
}

TEST(CrtpHighLevelCommanderTest, DecodesCflibBytesBackToTheCommand) {
  for (const auto& [command, hex] : Vectors()) {
    EXPECT_EQ(DecodeHighLevelCommand(Wire(hex)), command) << hex;
  }
}

TEST(CrtpHighLevelCommanderTest, TakeoffAndLandShareALayoutButNotAType) {
  const HighLevelCommand land = DecodeHighLevelCommand(Wire("8C080000000000000000000100004040"));
  EXPECT_TRUE(std::holds_alternative<Land2>(land));
  EXPECT_TRUE(std::get<Land2>(land).use_current_yaw);
}

TEST(CrtpHighLevelCommanderTest, RefusesWrongPortChannelIdAndLength) {
  // Port 7 with a take-off body; channel 1; deprecated GO_TO (4); unknown id 99.
  EXPECT_THROW_MATCHING(DecodeHighLevelCommand(Wire("7C07030000A03F0000003F0000002040")),
                        MalformedPacket, "expected port 8 channel 0, got port 7");
  EXPECT_THROW_MATCHING(DecodeHighLevelCommand(Wire("8D0305")), MalformedPacket, "channel 1");
  EXPECT_THROW_MATCHING(DecodeHighLevelCommand(Wire("8C0400")), MalformedPacket,
                        "unknown or deprecated command id 4");
  EXPECT_THROW_MATCHING(DecodeHighLevelCommand(Wire("8C63")), MalformedPacket, "id 99");
  EXPECT_THROW_MATCHING(DecodeHighLevelCommand(Wire("8C")), MalformedPacket, "empty");
  // One byte short and one byte over.
  EXPECT_THROW_MATCHING(DecodeHighLevelCommand(Wire("8C07030000A03F0000003F00000020")),
                        MalformedPacket, "TAKEOFF_2: payload too short");
  EXPECT_THROW_MATCHING(DecodeHighLevelCommand(Wire("8C030500")), MalformedPacket,
                        "STOP: 2 payload bytes, expected 1");
  // DEFINE_TRAJECTORY with trajectory type 2.
  EXPECT_THROW_MATCHING(DecodeHighLevelCommand(Wire("8C060401020801000005")), MalformedPacket,
                        "trajectory type 2");
}

TEST(CrtpHighLevelCommanderTest, ReplyKeepsThreeBytesAndTheResult) {
  // Given GO_TO_2 from the vectors (payload 0C 01 01 00 ...), answered with EBUSY (16): the
  // firmware task sets data[3] = ret and size = 4, so 8C 0C 01 01 10.
  const Packet request =
      EncodeHighLevelCommand(GoTo2{1, true, false, 1.5f, -2.0f, 0.75f, -1.25f, 4.0f});
  const HighLevelReply reply = MakeHighLevelReply(request, kHighLevelEBUSY);
  EXPECT_EQ(Hex(EncodeHighLevelReply(reply)), "8C0C010110");
  EXPECT_EQ(DecodeHighLevelReply(Wire("8C0C010110")), reply);
  // A 2-byte STOP leaves the missing echo byte zero here.
  EXPECT_EQ(Hex(EncodeHighLevelReply(MakeHighLevelReply(Wire("8C0305"), kHighLevelOk))),
            "8C03050000");
  EXPECT_THROW(DecodeHighLevelReply(Wire("8C0C0101")), MalformedPacket);
  EXPECT_THROW(DecodeHighLevelReply(Wire("8C0C01011000")), MalformedPacket);
}

}  // namespace
}  // namespace skein::crtp
