// The simulated Crazyflie's protocol side: the connect sequence cflib runs, log blocks, params,
// memory, malformed input. Expected bytes come from Python's struct with cflib's formats (noted
// next to each), never from the C++ encoders.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "skein/crtp/log_protocol.h"
#include "skein/crtp/param_protocol.h"
#include "skein/crtp/toc.h"
#include "tests/cfsim/cfsim_test_util.h"

namespace skein::cfsim {
namespace {

using testing::SimFixture;

class ConnectTest : public SimFixture {};

// cflib's order (crazyflie/__init__.py): link source, protocol version, log reset + TOC, mem,
// param TOC, then every param's value.
TEST_F(ConnectTest, CflibConnectSequence) {
  // Given a fresh drone. When cflib asks for the link source (FD00):
  // Then it answers 'Bitcraze Crazyflie' padded to 30 bytes.
  EXPECT_EQ(ReplyHex("FD00"), "FD4269746372617A65204372617A79666C6965000000000000000000000000");
  // Protocol version: struct.pack('<Bi', 0, 12) after header DD.
  EXPECT_EQ(ReplyHex("DD00"), "DD000C000000");
  // Log reset (5D05): reply [5][0][status 0].
  EXPECT_EQ(ReplyHex("5D05"), "5D050000");
  // Log TOC info v2: [3][<HI count, crc][16][128].
  const auto info = SendHex("5C03");
  ASSERT_EQ(info.size(), 1u);
  const auto log_info = crtp::DecodeTocInfoReply(info[0]);
  EXPECT_EQ(log_info.count, dut_.log_toc().size());
  EXPECT_EQ(info[0].payload_size(), 9u);
  EXPECT_EQ(info[0].payload()[7], 16);
  EXPECT_EQ(info[0].payload()[8], 128);
  EXPECT_EQ(log_info.crc, crtp::CalcTocCrc(dut_.log_toc()));
  // Every item, by v2 index, parses as cflib's LogTocElement does.
  bool have_x = false, have_vbat = false;
  for (std::uint16_t i = 0; i < log_info.count; ++i) {
    const auto reply = Send(crtp::EncodeTocItemRequest(crtp::Port::kLog, i));
    ASSERT_EQ(reply.size(), 1u);
    const auto [index, item] = crtp::DecodeTocItemReply(reply[0]);
    EXPECT_EQ(index, i);
    EXPECT_TRUE(crtp::IsLogType(item.type));
    have_x |= item.group == "stateEstimate" && item.name == "x";
    have_vbat |= item.group == "pm" && item.name == "vbat";
  }
  EXPECT_TRUE(have_x);
  EXPECT_TRUE(have_vbat);
  // Past the end: [2] alone.
  EXPECT_EQ(crtp::ToHex(Send(crtp::EncodeTocItemRequest(crtp::Port::kLog, 999))[0].ToWire()),
            "5C02");
  // Memory: count (4C01) -> [1][1]; info of id 0 -> [2][0][0x12][<I 4096][8 zero serial bytes].
  EXPECT_EQ(ReplyHex("4C01"), "4C0101");
  EXPECT_EQ(ReplyHex("4C0200"),
            "4C02001200100000"
            "0000000000000000");
  // Param TOC info: 7 bytes [3][<HI].
  const auto pinfo = SendHex("2C03");
  ASSERT_EQ(pinfo.size(), 1u);
  EXPECT_EQ(pinfo[0].payload_size(), 7u);
  const auto param_info = crtp::DecodeTocInfoReply(pinfo[0]);
  EXPECT_EQ(param_info.count, dut_.param_toc().size());
  for (std::uint16_t i = 0; i < param_info.count; ++i) {
    const auto [index, item] =
        crtp::DecodeTocItemReply(Send(crtp::EncodeTocItemRequest(crtp::Port::kParam, i))[0]);
    EXPECT_EQ(index, i);
    EXPECT_TRUE(crtp::IsParamType(item.type & 0x0F));
    EXPECT_EQ(item.type & crtp::kParamExtended, 0) << "no extended types to fetch";
    // Every value reads back with status 0.
    const auto value = crtp::DecodeParamReadReply(Send(crtp::EncodeParamReadRequest(i))[0]);
    EXPECT_EQ(value.id, i);
    EXPECT_EQ(value.status, 0);
    EXPECT_EQ(value.value.size(),
              crtp::ParamTypeSize(static_cast<crtp::ParamType>(item.type & 15)));
  }
  EXPECT_EQ(dut_.stats().malformed, 0u);
}

TEST_F(ConnectTest, TocCrcIsStable) {
  SimulatedCrazyflie other;
  EXPECT_EQ(crtp::CalcTocCrc(other.log_toc()), crtp::CalcTocCrc(dut_.log_toc()));
  EXPECT_EQ(crtp::DecodeTocInfoReply(SendHex("2C03")[0]).crc, crtp::CalcTocCrc(other.param_toc()));
}

TEST_F(ConnectTest, EchoAndNullPacket) {
  EXPECT_EQ(ReplyHex("FC0102"), "FC0102");  // link echo returns the packet
  EXPECT_EQ(ReplyHex("FF"), "FF");          // cflib's UDP scan probe gets a null packet
  EXPECT_TRUE(SendHex("FE0102").empty());   // sink
}

class LogBlockTest : public SimFixture {
 protected:
  std::uint16_t LogId(const std::string& group, const std::string& name) {
    for (std::size_t i = 0; i < dut_.log_toc().size(); ++i) {
      if (dut_.log_toc()[i].group == group && dut_.log_toc()[i].name == name) {
        return static_cast<std::uint16_t>(i);
      }
    }
    ADD_FAILURE() << group << "." << name << " not in the log TOC";
    return 0;
  }
};

TEST_F(LogBlockTest, PeriodicDataHasTheLayoutCflibUnpacks) {
  // Given a block of stateEstimate.x, .y, .z (floats) and pm.vbat, made as cflib does
  // (types byte fetch | stored << 4 = 0x77), started with period 100 ms (10 x 10 ms).
  const std::uint16_t ids[] = {LogId("stateEstimate", "x"), LogId("stateEstimate", "y"),
                               LogId("stateEstimate", "z"), LogId("pm", "vbat")};
  std::vector<crtp::LogBlockVariable> vars;
  for (const auto id : ids) vars.push_back({0x77, id});
  const auto created = Send(crtp::EncodeLogCreateBlockV2(1, vars));
  ASSERT_EQ(created.size(), 1u);
  EXPECT_EQ(crtp::ToHex(created[0].ToWire()), "5D060100");  // [6][block 1][status 0]
  EXPECT_EQ(ReplyHex("5D03010A"), "5D030100");              // start, 100 ms
  // When 1 s passes.
  const auto out = Fly(1.0);
  // Then 10 data packets arrive, 100 ms apart: [1][u24 ms][<ffff].
  std::vector<crtp::LogData> data;
  for (const auto& p : out) {
    if (p.port() == crtp::Port::kLog && p.channel() == crtp::kLogDataChannel) {
      data.push_back(crtp::DecodeLogData(p));
    }
  }
  ASSERT_EQ(data.size(), 10u);
  for (std::size_t i = 0; i < data.size(); ++i) {
    EXPECT_EQ(data[i].block_id, 1);
    EXPECT_EQ(data[i].timestamp_ms, 100u * (i + 1));
    ASSERT_EQ(data[i].values.size(), 16u);
  }
  // The values are the pose and battery as little-endian floats (struct.unpack('<ffff')).
  float v[4];
  std::memcpy(v, data.back().values.data(), sizeof(v));
  EXPECT_FLOAT_EQ(v[0], static_cast<float>(X()));
  EXPECT_FLOAT_EQ(v[2], 0.0f);
  EXPECT_NEAR(v[3], 4.15f, 1e-6);

  // Stop: no more data. Start v2 with 20 ms: 5 packets in 100 ms. Delete: gone.
  EXPECT_EQ(ReplyHex("5D0401"), "5D040100");
  EXPECT_TRUE(Fly(0.5).empty());
  Send(crtp::EncodeLogStartBlockV2(1, 20));
  EXPECT_EQ(Fly(0.1).size(), 5u);
  EXPECT_EQ(ReplyHex("5D0201"), "5D020100");
  EXPECT_TRUE(Fly(0.2).empty());
  EXPECT_EQ(ReplyHex("5D0201"), "5D020102");  // ENOENT
}

TEST_F(LogBlockTest, ErrorsAsTheFirmware) {
  const crtp::LogBlockVariable x{0x77, LogId("stateEstimate", "x")};
  Send(crtp::EncodeLogCreateBlockV2(3, std::vector{x}));
  // EEXIST (17) for the same id; ENOENT (2) for an unknown variable or block; E2BIG (7) past 26.
  EXPECT_EQ(
      crtp::DecodeLogControlReply(Send(crtp::EncodeLogCreateBlockV2(3, std::vector{x}))[0]).status,
      17);
  EXPECT_EQ(crtp::DecodeLogControlReply(Send(crtp::EncodeLogCreateBlockV2(
                                            4, std::vector{crtp::LogBlockVariable{0x77, 9999}}))[0])
                .status,
            2);
  EXPECT_EQ(
      crtp::DecodeLogControlReply(Send(crtp::EncodeLogAppendBlockV2(9, std::vector{x}))[0]).status,
      2);
  const std::vector<crtp::LogBlockVariable> six(6, x);  // 1 + 6 floats = 28 bytes > 26
  EXPECT_EQ(crtp::DecodeLogControlReply(Send(crtp::EncodeLogAppendBlockV2(3, six))[0]).status, 7);
  // Reset removes every block.
  SendHex("5D05");
  EXPECT_EQ(ReplyHex("5D03030A"), "5D030302");
}

TEST_F(LogBlockTest, FetchAsAnotherType) {
  // stateEstimate.x fetched as int16 (fetch 5, stored 7: 0x75) -> truncated value.
  const crtp::LogBlockVariable x{0x75, LogId("stateEstimateZ", "z")};
  Send(crtp::EncodeLogCreateBlockV2(2, std::vector{x}));
  SendHex("5D03020A");
  const auto out = Fly(0.1);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(crtp::DecodeLogData(out[0]).values.size(), 2u);
}

class ParamTest : public SimFixture {
 protected:
  std::uint16_t ParamId(const std::string& complete) {
    for (std::size_t i = 0; i < dut_.param_toc().size(); ++i) {
      const auto& it = dut_.param_toc()[i];
      if (it.group + "." + it.name == complete) return static_cast<std::uint16_t>(i);
    }
    ADD_FAILURE() << complete << " not in the param TOC";
    return 0;
  }
};

TEST_F(ParamTest, ReadWriteAsCflib) {
  const auto id = ParamId("stabilizer.estimator");
  // Read: struct.pack('<H', id) -> reply [<H id][0][<B 2].
  const auto read = crtp::DecodeParamReadReply(Send(crtp::EncodeParamReadRequest(id))[0]);
  EXPECT_EQ(read.status, 0);
  EXPECT_EQ(read.value, std::vector<std::uint8_t>{2});
  // Write 1 (uint8): the request is echoed, and the value reads back.
  const std::uint8_t one[] = {1};
  const auto write = crtp::EncodeParamWriteRequest(id, one);
  const auto echoed = Send(write);
  ASSERT_EQ(echoed.size(), 1u);
  EXPECT_EQ(echoed[0], write);
  EXPECT_EQ(dut_.param("stabilizer.estimator"), 1.0);
  // A float param: hlCommander.vtoff = 0.75, struct.pack('<f', 0.75) = 0000403F.
  Send(crtp::EncodeParamWriteRequest(ParamId("hlCommander.vtoff"), crtp::FromHex("0000403F")));
  EXPECT_DOUBLE_EQ(*dut_.param("hlCommander.vtoff"), 0.75);
  // kalman.resetEstimation: accepted, and the flag clears (firmware).
  Send(crtp::EncodeParamWriteRequest(ParamId("kalman.resetEstimation"), one));
  EXPECT_EQ(dut_.param("kalman.resetEstimation"), 0.0);
}

TEST_F(ParamTest, UnknownAndReadOnly) {
  // Unknown id 0x7FFF: read -> [FF7F][ENOENT 2]; write -> [FF7F][2].
  EXPECT_EQ(ReplyHex("2DFF7F"), "2DFF7F02");
  EXPECT_EQ(ReplyHex("2EFF7F01"), "2EFF7F02");
  // Read-only deck.bcFlow2: no reply and no change.
  const auto id = ParamId("deck.bcFlow2");
  const std::uint8_t one[] = {1};
  EXPECT_TRUE(Send(crtp::EncodeParamWriteRequest(id, one)).empty());
  EXPECT_EQ(dut_.param("deck.bcFlow2"), 0.0);
}

TEST(MemoryTest, WriteReadBackAndBound) {
  SimulatedCrazyflie dut;
  std::vector<crtp::Packet> out;
  // struct.pack('<BI', 0, 4090) + bytes(range(1, 7)): ends exactly at 4096 -> status 0.
  dut.HandleWire(crtp::FromHex("4E00FA0F0000010203040506"), &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(crtp::ToHex(out[0].ToWire()), "4E00FA0F000000");  // '<BIB' (0, 4090, 0)
  // Read back: struct.pack('<BIB', 0, 4090, 6) -> [0][4090][0][data].
  out.clear();
  dut.HandleWire(crtp::FromHex("4D00FA0F000006"), &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(crtp::ToHex(out[0].ToWire()), "4D00FA0F000000010203040506");
  // Offset 4091 + 6 > 4096: EIO (5), memory unchanged.
  out.clear();
  dut.HandleWire(crtp::FromHex("4E00FB0F0000010203040506"), &out);
  EXPECT_EQ(crtp::ToHex(out[0].ToWire()), "4E00FB0F000005");
  EXPECT_EQ(dut.trajectory_memory()[4091], 2);
  out.clear();
  dut.HandleWire(crtp::FromHex("4D00FB0F000006"), &out);
  EXPECT_EQ(crtp::ToHex(out[0].ToWire()), "4D00FB0F000005");
  EXPECT_EQ(dut.stats().mem_writes, 1u);
}

TEST(MalformedTest, CountedAndIgnored) {
  SimulatedCrazyflie dut;
  std::vector<crtp::Packet> out;
  const std::vector<std::string> bad = {
      "",                    // empty datagram
      std::string(64, 'A'),  // 32 bytes: oversize
      "8C07000000803F",      // truncated TAKEOFF_2
      "8C0C00",              // truncated GO_TO_2
      "7C070000003F",        // truncated position setpoint
      "7D00",                // truncated notifySetpointsStop
      "5D06017700",          // partial log variable
  };
  std::size_t malformed = 0;
  for (const auto& hex : bad) {
    std::vector<std::uint8_t> bytes;
    try {
      bytes = crtp::FromHex(hex);
    } catch (const crtp::MalformedPacket&) {
      continue;
    }
    dut.HandleWire(bytes, &out);
    ++malformed;
  }
  EXPECT_EQ(dut.stats().malformed, malformed);
  EXPECT_TRUE(out.empty());
  // Unknown port 1, and a log TOC v1 command: ignored; unknown-port counts as unsupported.
  dut.HandleWire(crtp::FromHex("1C0102"), &out);
  EXPECT_EQ(dut.stats().unsupported, 1u);
  dut.HandleWire(crtp::FromHex("5C01"), &out);
  EXPECT_EQ(dut.stats().malformed, malformed + 1);
  EXPECT_TRUE(out.empty());
  // Still working: the link source answers, nothing moved.
  dut.HandleWire(crtp::FromHex("FD00"), &out);
  EXPECT_EQ(out.size(), 1u);
  dut.Advance(1.0, &out);
  EXPECT_EQ(dut.state().p_W[2], 0.0);
  EXPECT_EQ(dut.stats().packets, malformed + 3);
}

}  // namespace
}  // namespace skein::cfsim
