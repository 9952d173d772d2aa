// Memory port packets, both directions. Requests: bytes from Python struct.pack with cflib's
// format strings in cflib/crazyflie/mem/__init__.py ('<BIB' read, '<BI' + data write, (1,) and
// (2, id) info). Replies: struct.pack following the firmware's src/modules/src/crtp_mem.c
// (createNbrResponse, createInfoResponse, memReadProcess, memWriteProcess). Header bytes are
// (4 << 4) | 0x0C | channel.

#include "skein/crtp/memory.h"

#include <gtest/gtest.h>

#include <numeric>
#include <string>
#include <vector>

#include "expect_throw.h"
#include "wire_hex.h"

namespace skein::crtp {
namespace {

using testing::Hex;
using testing::Wire;

std::vector<std::uint8_t> Iota(std::size_t n, std::uint8_t first = 0) {
  std::vector<std::uint8_t> v(n);
  std::iota(v.begin(), v.end(), first);
  return v;
}

TEST(CrtpMemoryTest, ConstantsMatchFirmwareAndCflib) {
  EXPECT_EQ(kTrajectoryMemoryBytes, 4096u);
  EXPECT_EQ(kMemTypeTrajectory, 0x12);
  EXPECT_EQ(kMemChunkBytes, 24u);
}

TEST(CrtpMemoryTest, RequestsEncodeToCflibBytesAndDecodeBack) {
  struct Case {
    MemRequest request;
    std::string hex;
  };
  const std::vector<Case> cases = {
      {MemGetCountRequest{}, "4C01"},
      {MemGetInfoRequest{2}, "4C0202"},
      {MemReadRequest{3, 0x100, 24}, "4D030001000018"},  // '<BIB', 3, 0x100, 24
      // '<BI', 3, 48, then bytes 0..23
      {MemWriteRequest{3, 48, Iota(24)},
       "4E0330000000000102030405060708090A0B0C0D0E0F1011121314151617"},
  };
  for (const auto& [request, hex] : cases) {
    EXPECT_EQ(Hex(EncodeMemRequest(request)), hex);
    EXPECT_EQ(DecodeMemRequest(Wire(hex)), request) << hex;
  }
}

TEST(CrtpMemoryTest, RepliesEncodeToFirmwareBytesAndDecodeBack) {
  struct Case {
    MemReply reply;
    std::string hex;
  };
  const std::vector<Case> cases = {
      {MemGetCountReply{3}, "4C0103"},
      // '<BBBI', 2, 2, 0x12, 4096, then 8 zero serial bytes (the firmware pads to 8)
      {MemGetInfoReply{2, kMemTypeTrajectory, 4096, std::vector<std::uint8_t>(8)},
       "4C020212001000000000000000000000"},
      // '<BIB', 3, 0x100, 0, then AA BB CC: the status replaces the request's length byte
      {MemReadReply{3, 0x100, kMemStatusOk, {0xAA, 0xBB, 0xCC}}, "4D030001000000AABBCC"},
      // '<BIB', 3, 4090, 5 (EIO), no data
      {MemReadReply{3, 4090, kMemStatusIoError, {}}, "4D03FA0F000005"},
      {MemWriteReply{3, 48, kMemStatusOk}, "4E033000000000"},  // '<BIB', 3, 48, 0
  };
  for (const auto& [reply, hex] : cases) {
    EXPECT_EQ(Hex(EncodeMemReply(reply)), hex);
    EXPECT_EQ(DecodeMemReply(Wire(hex)), reply) << hex;
  }
}

TEST(CrtpMemoryTest, RefusesMalformedPackets) {
  EXPECT_THROW_MATCHING(DecodeMemRequest(Wire("5C01")), MalformedPacket, "expected port 4");
  EXPECT_THROW_MATCHING(DecodeMemRequest(Wire("4F0300")), MalformedPacket, "unknown channel 3");
  EXPECT_THROW_MATCHING(DecodeMemRequest(Wire("4C07")), MalformedPacket, "unknown command 7");
  EXPECT_THROW_MATCHING(DecodeMemRequest(Wire("4C0102")), MalformedPacket, "expected 1");
  EXPECT_THROW_MATCHING(DecodeMemRequest(Wire("4D0300010000")), MalformedPacket, "too short");
  EXPECT_THROW_MATCHING(DecodeMemRequest(Wire("4D030001000019")), MalformedPacket,
                        "read length: 25 bytes");
  EXPECT_THROW_MATCHING(DecodeMemRequest(Wire("4E0330000000")), MalformedPacket,
                        "write data: 0 bytes");
  // An info reply with 7 serial bytes; a failed read that carries data.
  EXPECT_THROW_MATCHING(DecodeMemReply(Wire("4C0202120010000000000000000000")), MalformedPacket,
                        "serial: 7 bytes");
  EXPECT_THROW_MATCHING(DecodeMemReply(Wire("4D03FA0F000005AA")), MalformedPacket, "failed read");
  EXPECT_THROW(DecodeMemReply(Wire("4E0330000000")), MalformedPacket);  // no status
}

TEST(CrtpMemoryTest, EncodeRefusesFieldsThatDoNotFit) {
  EXPECT_THROW(EncodeMemRequest(MemReadRequest{0, 0, 25}), MalformedPacket);
  EXPECT_THROW(EncodeMemRequest(MemWriteRequest{0, 0, Iota(26)}), MalformedPacket);
  EXPECT_NO_THROW(EncodeMemRequest(MemWriteRequest{0, 0, Iota(25)}));
  EXPECT_THROW(EncodeMemRequest(MemWriteRequest{0, 0, {}}), MalformedPacket);
  EXPECT_THROW(EncodeMemReply(MemReadReply{0, 0, kMemStatusOk, Iota(25)}), MalformedPacket);
  EXPECT_THROW(EncodeMemReply(MemGetInfoReply{0, 0, 0, Iota(13)}), MalformedPacket);
}

TEST(CrtpMemoryTest, SplitWriteChunksLikeCflib) {
  // Given 132 bytes (one poly4d piece) at address 264: cflib sends 24-byte chunks, the last 12.
  const auto data = Iota(132);
  const auto writes = SplitMemWrite(7, 264, data);
  ASSERT_EQ(writes.size(), 6u);
  for (std::size_t i = 0; i < writes.size(); ++i) {
    EXPECT_EQ(writes[i].mem_id, 7);
    EXPECT_EQ(writes[i].address, 264 + 24 * i);
    EXPECT_EQ(writes[i].data.size(), i < 5 ? 24u : 12u);
    EXPECT_EQ(writes[i].data.front(), 24 * i);
  }
  EXPECT_TRUE(SplitMemWrite(7, 0, {}).empty());
}

}  // namespace
}  // namespace skein::crtp
