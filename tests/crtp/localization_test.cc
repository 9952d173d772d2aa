// Localization packets. Expected bytes from Python struct.pack: cflib
// cflib/crazyflie/localization.py send_extpos '<fff' and send_extpose '<Bfffffff'; the packed
// forms (which cflib does not send) follow the firmware's extPositionPackedItem '<Bhhh' and
// extPosePackedItem '<BhhhI' in src/modules/src/crtp_localization_service.c, with the quaternion
// from cflib/utils/encoding.py compress_quaternion. Header (6 << 4) | 0x0C | channel.

#include "skein/crtp/localization.h"

#include <gtest/gtest.h>

#include <string>

#include "expect_throw.h"
#include "wire_hex.h"

namespace skein::crtp {
namespace {

using testing::Hex;
using testing::Wire;

void ExpectRoundTrip(const LocalizationMessage& message, const std::string& hex) {
  EXPECT_EQ(Hex(EncodeLocalization(message)), hex);
  EXPECT_EQ(DecodeLocalization(Wire(hex)), message) << hex;
}

TEST(CrtpLocalizationTest, ExternalPositionAndPoseMatchCflib) {
  ExpectRoundTrip(ExternalPosition{1.5f, -0.25f, 2.0f}, "6C0000C03F000080BE00000040");
  ExpectRoundTrip(ExternalPose{1.0f, 2.0f, 3.0f, {0.0f, 0.0f, 0.70710677f, 0.70710677f}},
                  "6D080000803F00000040000040400000000000000000F304353FF304353F");
}

TEST(CrtpLocalizationTest, PackedFormsMatchFirmwareLayout) {
  // '<Bhhh', 7, 1000, -2500, 300 then '<Bhhh', 9, 0, 1, -1 on channel 2.
  ExpectRoundTrip(ExternalPositionPacked{{{7, {1.0f, -2.5f, 0.3f}}, {9, {0.0f, 0.001f, -0.001f}}}},
                  "6E07E8033CF62C010900000100FFFF");
  // '<B', 9 then '<BhhhI', 7, 1000, 2000, 500, compress_quaternion([0, 0, 0, 1]) on channel 1.
  ExpectRoundTrip(ExternalPosePacked{{{7, {1.0f, 2.0f, 0.5f}, {0, 0, 0, 1}}}},
                  "6D0907E803D007F401000000C0");
}

TEST(CrtpLocalizationTest, RefusesMalformedPackets) {
  EXPECT_THROW_MATCHING(DecodeLocalization(Wire("7C0000C03F000080BE00000040")), MalformedPacket,
                        "expected port 6");
  EXPECT_THROW_MATCHING(DecodeLocalization(Wire("6C0000C03F000080BE000000")), MalformedPacket,
                        "too short");
  EXPECT_THROW_MATCHING(DecodeLocalization(Wire("6C0000C03F000080BE0000004000")), MalformedPacket,
                        "expected 12");
  EXPECT_THROW_MATCHING(DecodeLocalization(Wire("6F00")), MalformedPacket, "unknown channel 3");
  EXPECT_THROW_MATCHING(DecodeLocalization(Wire("6D03")), MalformedPacket,
                        "unsupported generic type 3");
  EXPECT_THROW_MATCHING(DecodeLocalization(Wire("6E07E8033CF62C0109")), MalformedPacket,
                        "not a whole number of 7-byte items");
  EXPECT_THROW_MATCHING(DecodeLocalization(Wire("6E")), MalformedPacket, "0 items");
  EXPECT_THROW_MATCHING(
      EncodeLocalization(ExternalPositionPacked{{{1, {}}, {2, {}}, {3, {}}, {4, {}}, {5, {}}}}),
      MalformedPacket, "5 items, expected 1..4");
  EXPECT_THROW_MATCHING(EncodeLocalization(ExternalPositionPacked{{{1, {40.0f, 0.0f, 0.0f}}}}),
                        MalformedPacket, "int16");
}

}  // namespace
}  // namespace skein::crtp
