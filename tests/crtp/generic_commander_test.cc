// Generic commander packets and the compressed quaternion. Expected bytes come from Python:
// struct.pack with cflib/crazyflie/commander.py's format strings, and for fullState and the
// quaternion, cflib's own send_full_state_setpoint arithmetic and cflib/utils/encoding.py
// compress_quaternion / decompress_quaternion run on the same inputs (values chosen exact in mm so
// cflib's truncation and our rounding agree). Header (7 << 4) | 0x0C | channel.

#include "skein/crtp/generic_commander.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "expect_throw.h"
#include "wire_hex.h"

namespace skein::crtp {
namespace {

using testing::Hex;
using testing::Wire;

float Dot(const Quaternion& a, const Quaternion& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}

TEST(CrtpGenericCommanderTest, PositionStopAndNotifyMatchCflib) {
  // '<Bffff', 7, 1.0, -0.5, 0.25, 90.0 ; '<B', 0 ; channel 1 '<BI', 0, 100
  const PositionSetpoint position{1.0f, -0.5f, 0.25f, 90.0f};
  EXPECT_EQ(Hex(EncodeGenericCommand(position)), "7C070000803F000000BF0000803E0000B442");
  EXPECT_EQ(Hex(EncodeGenericCommand(StopSetpoint{})), "7C00");
  EXPECT_EQ(Hex(EncodeGenericCommand(NotifySetpointsStop{100})), "7D0064000000");
  EXPECT_EQ(DecodeGenericCommand(Wire("7C070000803F000000BF0000803E0000B442")),
            GenericCommand(position));
  EXPECT_EQ(DecodeGenericCommand(Wire("7C00")), GenericCommand(StopSetpoint{}));
  EXPECT_EQ(DecodeGenericCommand(Wire("7D0064000000")), GenericCommand(NotifySetpointsStop{100}));
}

TEST(CrtpGenericCommanderTest, FullStateMatchesCflib) {
  // cflib send_full_state_setpoint(pos=[1.0, -0.5, 0.25], vel=[0.125, 0.0, -0.25],
  // acc=[0.0, 0.0, 9.75], orientation=[0.1, -0.2, 0.3, 0.9], 0.5, -0.25, 1.0): '<BhhhhhhhhhIhhh'.
  FullStateSetpoint s;
  s.p_m = {1.0f, -0.5f, 0.25f};
  s.v_m_s = {0.125f, 0.0f, -0.25f};
  s.a_m_s2 = {0.0f, 0.0f, 9.75f};
  s.attitude = {0.1f, -0.2f, 0.3f, 0.9f};
  s.rate_rad_s = {0.5f, -0.25f, 1.0f};
  const std::string expected = "7C06E8030CFEFA007D00000006FF000000001626DE50AAC4F40106FFE803";
  EXPECT_EQ(Hex(EncodeGenericCommand(s)), expected);

  const auto decoded = std::get<FullStateSetpoint>(DecodeGenericCommand(Wire(expected)));
  EXPECT_EQ(decoded.p_m, s.p_m);
  EXPECT_EQ(decoded.v_m_s, s.v_m_s);
  EXPECT_EQ(decoded.a_m_s2, s.a_m_s2);
  EXPECT_EQ(decoded.rate_rad_s, s.rate_rad_s);
  // The attitude comes back normalised, within the compression error.
  const float n = std::sqrt(0.01f + 0.04f + 0.09f + 0.81f);
  EXPECT_GT(std::fabs(Dot(decoded.attitude, {0.1f / n, -0.2f / n, 0.3f / n, 0.9f / n})), 0.99999f);
}

TEST(CrtpGenericCommanderTest, FullStateRoundsAndRefusesOutOfRange) {
  FullStateSetpoint s;
  s.p_m = {0.0004f, -0.0006f, 4.35f};  // cflib's int() would give 0, 0 and 4349 mm
  const auto decoded = std::get<FullStateSetpoint>(DecodeGenericCommand(EncodeGenericCommand(s)));
  EXPECT_EQ(decoded.p_m[0], 0.0f);
  EXPECT_EQ(decoded.p_m[1], -0.001f);
  EXPECT_EQ(decoded.p_m[2], 4.35f);
  s.p_m[0] = 32.768f;
  EXPECT_THROW_MATCHING(EncodeGenericCommand(s), MalformedPacket, "position");
  s.p_m[0] = 0.0f;
  s.rate_rad_s[2] = NAN;
  EXPECT_THROW_MATCHING(EncodeGenericCommand(s), MalformedPacket, "body rate");
  s.rate_rad_s[2] = 0.0f;
  s.attitude = {0, 0, 0, 0};
  EXPECT_THROW_MATCHING(EncodeGenericCommand(s), MalformedPacket, "quaternion");
}

TEST(CrtpGenericCommanderTest, QuaternionBitsMatchCflib) {
  // compress_quaternion(q) from cflib/utils/encoding.py for each q.
  struct Case {
    Quaternion q;
    std::uint32_t packed;
  };
  const std::vector<Case> cases = {
      {{0, 0, 0, 1}, 0xC0000000u},
      {{1, 0, 0, 0}, 0x00000000u},
      {{0.5f, 0.5f, 0.5f, 0.5f}, 0x1695A569u},  // a tie: index 0 wins
      {{0.1f, -0.2f, 0.3f, 0.9f}, 0xC4AA50DEu},
      {{0.1f, 0.2f, -0.9f, 0.3f}, 0xA4AA52DEu},  // largest negative: signs flipped
      {{-0.3f, 0.1f, 0.2f, -0.9f}, 0xCDE92A94u},
      {{0.6f, -0.8f, 0, 0}, 0x7B280200u},
  };
  for (const auto& [q, packed] : cases) EXPECT_EQ(CompressQuaternion(q), packed);
  // decompress_quaternion(0x1695A569) = [0.50137391, 0.49954119, 0.49954119, 0.49954119].
  const Quaternion d = DecompressQuaternion(0x1695A569u);
  EXPECT_NEAR(d.x, 0.50137391, 1e-6);
  EXPECT_NEAR(d.y, 0.49954119, 1e-6);
  EXPECT_NEAR(d.z, 0.49954119, 1e-6);
  EXPECT_NEAR(d.w, 0.49954119, 1e-6);
  // decompress_quaternion(0xA4AA52DE) = [-0.10239903, -0.20479805, 0.92368943, -0.30719708].
  const Quaternion e = DecompressQuaternion(0xA4AA52DEu);
  EXPECT_NEAR(e.x, -0.10239903, 1e-6);
  EXPECT_NEAR(e.y, -0.20479805, 1e-6);
  EXPECT_NEAR(e.z, 0.92368943, 1e-6);
  EXPECT_NEAR(e.w, -0.30719708, 1e-6);
}

TEST(CrtpGenericCommanderTest, QuaternionRoundTripErrorIsBounded) {
  // Given random unit quaternions. Each small component is quantised to (1/sqrt 2)/511 steps, so
  // it comes back within half a step, 6.92e-4; the largest follows from the others (within 2e-3).
  // Signs are compared up to the sign of q (-q is the same rotation).
  std::mt19937 rng(12345);
  std::normal_distribution<float> normal;
  float worst_small = 0.0f;
  float worst_largest = 0.0f;
  for (int i = 0; i < 20000; ++i) {
    std::array<float, 4> q{normal(rng), normal(rng), normal(rng), normal(rng)};
    const float n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (float& c : q) c /= n;
    const Quaternion d = DecompressQuaternion(CompressQuaternion({q[0], q[1], q[2], q[3]}));
    const std::array<float, 4> back = {d.x, d.y, d.z, d.w};
    std::size_t largest = 0;
    for (std::size_t k = 1; k < 4; ++k) {
      if (std::fabs(q[k]) > std::fabs(q[largest])) largest = k;
    }
    const float sign = q[largest] < 0 ? -1.0f : 1.0f;
    for (std::size_t k = 0; k < 4; ++k) {
      float& worst = k == largest ? worst_largest : worst_small;
      worst = std::max(worst, std::fabs(back[k] - sign * q[k]));
    }
    EXPECT_NEAR(Dot(d, d), 1.0f, 1e-5f);
  }
  EXPECT_LE(worst_small, 0.5f * 0.70710678f / 511.0f + 1e-6f);
  EXPECT_LT(worst_largest, 2e-3f);
  EXPECT_GT(worst_small, 6e-4f);  // the test does reach the quantisation limit
}

TEST(CrtpGenericCommanderTest, RefusesMalformedPackets) {
  EXPECT_THROW_MATCHING(DecodeGenericCommand(Wire("6C00")), MalformedPacket, "expected port 7");
  EXPECT_THROW_MATCHING(DecodeGenericCommand(Wire("7E00")), MalformedPacket, "unknown channel 2");
  EXPECT_THROW_MATCHING(DecodeGenericCommand(Wire("7C08")), MalformedPacket, "unsupported type 8");
  EXPECT_THROW_MATCHING(DecodeGenericCommand(Wire("7C0000")), MalformedPacket,
                        "2 payload bytes, expected 1");
  EXPECT_THROW_MATCHING(DecodeGenericCommand(Wire("7C070000803F000000BF0000803E0000B4")),
                        MalformedPacket, "too short");
  EXPECT_THROW_MATCHING(DecodeGenericCommand(Wire("7D01")), MalformedPacket, "meta command 1");
  EXPECT_THROW_MATCHING(DecodeGenericCommand(Wire("7D00640000")), MalformedPacket, "too short");
  EXPECT_THROW(DecodeGenericCommand(Wire("7C")), MalformedPacket);
}

}  // namespace
}  // namespace skein::crtp
