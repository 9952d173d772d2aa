// The log/param/TOC/link-service codec against byte layouts computed independently with Python's
// struct module from cflib's formats (the command in each comment), and against firmware rules.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "skein/crtp/link_service.h"
#include "skein/crtp/log_protocol.h"
#include "skein/crtp/param_protocol.h"
#include "skein/crtp/toc.h"
#include "tests/crtp/wire_hex.h"

namespace skein::crtp {
namespace {

std::string Hex(const Packet& p) { return ToHex(p.ToWire()); }
using testing::Wire;

// h = (port << 4) | 0x0C | channel (crtpstack.py).
TEST(LinkServiceTest, RequestsMatchCflib) {
  // bytes([h(15,1)]) + struct.pack('<B', 0)
  EXPECT_EQ(Hex(EncodeLinkSourceRequest()), "FD00");
  // bytes([h(13,1)]) + struct.pack('<B', 0)
  EXPECT_EQ(Hex(EncodeVersionRequest(VersionCommand::kGetProtocol)), "DD00");
  EXPECT_EQ(DecodeVersionRequest(Wire("DD00")), VersionCommand::kGetProtocol);
  EXPECT_FALSE(DecodeVersionRequest(Wire("DD")).has_value());
  EXPECT_FALSE(DecodeVersionRequest(Wire("DC00")).has_value());
}

TEST(LinkServiceTest, RepliesMatchFirmware) {
  // bytes([h(15,1)]) + b'Bitcraze Crazyflie'.ljust(30, b'\0')
  EXPECT_EQ(Hex(EncodeLinkSourceReply()),
            "FD4269746372617A65204372617A79666C6965000000000000000000000000");
  EXPECT_TRUE(IsCrazyflieSourceReply(EncodeLinkSourceReply()));
  EXPECT_FALSE(IsCrazyflieSourceReply(Wire("FD00")));
  // bytes([h(13,1)]) + struct.pack('<Bi', 0, 12)
  EXPECT_EQ(Hex(EncodeProtocolVersionReply()), "DD000C000000");
  EXPECT_EQ(DecodeProtocolVersionReply(Wire("DD000C000000")), 12);
  EXPECT_THROW(DecodeProtocolVersionReply(Wire("DD000C")), MalformedPacket);
}

TEST(TocTest, RequestsMatchCflib) {
  // bytes([h(5,0)]) + struct.pack('<B', 3)
  EXPECT_EQ(Hex(EncodeTocInfoRequest(Port::kLog)), "5C03");
  // bytes([h(5,0)]) + bytes((2, idx & 0xff, (idx >> 8) & 0xff)), idx = 0x0102
  EXPECT_EQ(Hex(EncodeTocItemRequest(Port::kLog, 0x0102)), "5C020201");
  const auto item = DecodeTocRequest(Wire("2C020201"));
  EXPECT_EQ(item.command, TocCommand::kItemV2);
  EXPECT_EQ(item.index, 0x0102);
  EXPECT_EQ(DecodeTocRequest(Wire("5C03")).command, TocCommand::kInfoV2);
}

TEST(TocTest, MalformedRequestsThrow) {
  EXPECT_THROW(DecodeTocRequest(Wire("5C")), MalformedPacket);      // empty
  EXPECT_THROW(DecodeTocRequest(Wire("5C0202")), MalformedPacket);  // truncated index
  EXPECT_THROW(DecodeTocRequest(Wire("5C01")), MalformedPacket);    // v1 info
  EXPECT_THROW(DecodeTocRequest(Wire("5D03")), MalformedPacket);    // wrong channel
  EXPECT_THROW(DecodeTocRequest(Wire("4C03")), MalformedPacket);    // wrong port
}

TEST(TocTest, RepliesMatchCflibLayout) {
  // bytes([h(5,0)]) + bytes([3]) + struct.pack('<HI', 3, 0xDEADBEEF) + bytes([16, 128])
  const std::uint8_t extra[] = {16, 128};
  EXPECT_EQ(Hex(EncodeTocInfoReply(Port::kLog, {3, 0xDEADBEEF}, extra)), "5C030300EFBEADDE1080");
  const auto info = DecodeTocInfoReply(Wire("5C030300EFBEADDE1080"));
  EXPECT_EQ(info.count, 3);
  EXPECT_EQ(info.crc, 0xDEADBEEFu);
  // bytes([h(5,0)]) + bytes([2]) + struct.pack('<H', 5) + bytes([7]) + b'stateEstimate\0x\0'
  const TocItem x{7, "stateEstimate", "x"};
  EXPECT_EQ(Hex(EncodeTocItemReply(Port::kLog, 5, x)),
            "5C020500077374617465457374696D617465007800");
  const auto [index, decoded] =
      DecodeTocItemReply(Wire("5C020500077374617465457374696D617465007800"));
  EXPECT_EQ(index, 5);
  EXPECT_EQ(decoded, x);
  EXPECT_EQ(Hex(EncodeTocItemNotFound(Port::kParam)), "2C02");
  EXPECT_THROW(EncodeTocItemReply(Port::kLog, 0, {7, std::string(20, 'g'), "name56"}),
               MalformedPacket);
}

TEST(TocTest, CrcIsTheFirmwareChain) {
  // zlib.crc32(b'123456789') = 0xcbf43926, the firmware's CHECK_VALUE (crc32.c).
  const std::string check = "123456789";
  EXPECT_EQ(CalcCrc32(std::vector<std::uint8_t>(check.begin(), check.end())), 0xCBF43926u);
  // Python: crc = 0; for (t, n) in [(0x81,'stateEstimate'), (7,'x'), (7,'y'),
  // (0x80,'stop_stateEstimate'), (0x81,'pm'), (7,'vbat'), (0x80,'stop_pm')]:
  //   crc = zlib.crc32(struct.pack('<I', crc) + bytes([t]) + n.encode())  -> 0xecf652e8
  const std::vector<TocItem> toc = {
      {7, "stateEstimate", "x"}, {7, "stateEstimate", "y"}, {7, "pm", "vbat"}};
  EXPECT_EQ(CalcTocCrc(toc), 0xECF652E8u);
  auto changed = toc;
  changed[2].type = 6;
  EXPECT_NE(CalcTocCrc(changed), CalcTocCrc(toc));
  EXPECT_EQ(CalcTocCrc(toc), CalcTocCrc(std::vector<TocItem>(toc)));  // stable
}

TEST(LogProtocolTest, TypeSizes) {
  const std::size_t sizes[] = {1, 2, 4, 1, 2, 4, 4, 2};  // log.c typeLength
  for (std::uint8_t id = 1; id <= 8; ++id) {
    EXPECT_TRUE(IsLogType(id));
    EXPECT_EQ(LogTypeSize(static_cast<LogType>(id)), sizes[id - 1]) << int{id};
  }
  EXPECT_FALSE(IsLogType(0));
  EXPECT_FALSE(IsLogType(9));
}

TEST(LogProtocolTest, ControlRequestsMatchCflib) {
  // bytes([h(5,1)]) + bytes((6, 1, 7 | (7 << 4), 0, 0, 7 | (7 << 4), 1, 0))
  const LogBlockVariable vars[] = {{0x77, 0}, {0x77, 1}};
  EXPECT_EQ(Hex(EncodeLogCreateBlockV2(1, vars)), "5D0601770000770100");
  const auto create = DecodeLogControlRequest(Wire("5D0601770000770100"));
  EXPECT_EQ(create.command, LogCommand::kCreateBlockV2);
  EXPECT_EQ(create.block_id, 1);
  ASSERT_EQ(create.variables.size(), 2u);
  EXPECT_EQ(create.variables[1].toc_id, 1);
  EXPECT_EQ(create.variables[1].fetch_type(), 7);
  // bytes([h(5,1)]) + bytes((3, 1, 10)): LogConfig.period = 100 ms / 10
  EXPECT_EQ(Hex(EncodeLogStartBlock(1, 10)), "5D03010A");
  EXPECT_EQ(DecodeLogControlRequest(Wire("5D03010A")).period_ms, 100);
  EXPECT_EQ(Hex(EncodeLogStopBlock(1)), "5D0401");
  EXPECT_EQ(Hex(EncodeLogDeleteBlock(1)), "5D0201");
  EXPECT_EQ(Hex(EncodeLogReset()), "5D05");
  EXPECT_EQ(DecodeLogControlRequest(EncodeLogStartBlockV2(2, 1000)).period_ms, 1000);
}

TEST(LogProtocolTest, MalformedControlThrows) {
  EXPECT_THROW(DecodeLogControlRequest(Wire("5D")), MalformedPacket);
  EXPECT_THROW(DecodeLogControlRequest(Wire("5D0301")), MalformedPacket);      // no period
  EXPECT_THROW(DecodeLogControlRequest(Wire("5D06017700")), MalformedPacket);  // partial
  EXPECT_THROW(DecodeLogControlRequest(Wire("5D0001")), MalformedPacket);      // v1 create
  EXPECT_THROW(DecodeLogControlRequest(Wire("5D09")), MalformedPacket);
}

TEST(LogProtocolTest, DataMatchesCflibUnpack) {
  // bytes([h(5,2)]) + bytes([1]) + bytes([0x56, 0x34, 0x12]) + struct.pack('<ff', 1.5, -2.25)
  std::vector<std::uint8_t> values;
  AppendLogValue(LogType::kFloat, 1.5, &values);
  AppendLogValue(LogType::kFloat, -2.25, &values);
  EXPECT_EQ(Hex(EncodeLogData(1, 0x123456, values)), "5E015634120000C03F000010C0");
  const auto data = DecodeLogData(Wire("5E015634120000C03F000010C0"));
  EXPECT_EQ(data.block_id, 1);
  EXPECT_EQ(data.timestamp_ms, 0x123456u);
  EXPECT_DOUBLE_EQ(ReadLogValue(LogType::kFloat, data.values, 4), -2.25);
  EXPECT_THROW(EncodeLogData(1, 0, std::vector<std::uint8_t>(27)), MalformedPacket);
}

TEST(LogProtocolTest, Fp16MatchesPythonHalf) {
  // struct.pack('<e', 1.5) = 003E, ('<e', -0.1) = 66AE, ('<e', 65504.0) = FF7B, ('<e', 1e-7) = 0200
  const auto half = [](double v) {
    std::vector<std::uint8_t> out;
    AppendLogValue(LogType::kFp16, v, &out);
    return ToHex(out);
  };
  EXPECT_EQ(half(1.5), "003E");
  EXPECT_EQ(half(-0.1), "66AE");
  EXPECT_EQ(half(65504.0), "FF7B");
  EXPECT_EQ(half(1e-7), "0200");
  EXPECT_NEAR(ReadLogValue(LogType::kFp16, FromHex("66AE"), 0), -0.1, 1e-4);
}

TEST(LogProtocolTest, IntegersSaturateAndTruncate) {
  std::vector<std::uint8_t> out;
  AppendLogValue(LogType::kInt16, 1234.9, &out);
  AppendLogValue(LogType::kInt16, -1e9, &out);
  AppendLogValue(LogType::kUint8, 300, &out);
  EXPECT_EQ(ReadLogValue(LogType::kInt16, out, 0), 1234);
  EXPECT_EQ(ReadLogValue(LogType::kInt16, out, 2), -32768);
  EXPECT_EQ(ReadLogValue(LogType::kUint8, out, 4), 255);
}

TEST(ParamProtocolTest, RequestsMatchCflib) {
  // bytes([h(2,1)]) + struct.pack('<H', 0x0203)
  EXPECT_EQ(Hex(EncodeParamReadRequest(0x0203)), "2D0302");
  EXPECT_EQ(DecodeParamReadRequest(Wire("2D0302")), 0x0203);
  // bytes([h(2,2)]) + struct.pack('<H', 0x0203) + struct.pack('<f', 0.5)
  EXPECT_EQ(Hex(EncodeParamWriteRequest(0x0203, EncodeParamValue(ParamType::kFloat, 0.5))),
            "2E03020000003F");
  const auto write = DecodeParamWriteRequest(Wire("2E03020000003F"));
  EXPECT_EQ(write.id, 0x0203);
  EXPECT_DOUBLE_EQ(DecodeParamValue(ParamType::kFloat, write.value), 0.5);
  EXPECT_THROW(DecodeParamReadRequest(Wire("2D03")), MalformedPacket);
  EXPECT_THROW(DecodeParamWriteRequest(Wire("2E0302")), MalformedPacket);
}

TEST(ParamProtocolTest, RepliesMatchFirmware) {
  // bytes([h(2,1)]) + struct.pack('<HB', 0x0203, 0) + struct.pack('<B', 2)
  EXPECT_EQ(Hex(EncodeParamReadReply({0x0203, 0, {2}})), "2D03020002");
  const auto reply = DecodeParamReadReply(Wire("2D03020002"));
  EXPECT_EQ(reply.status, 0);
  EXPECT_EQ(reply.value, std::vector<std::uint8_t>{2});
  EXPECT_EQ(Hex(EncodeParamWriteNotFound(0x0203)), "2E030202");
  EXPECT_EQ(Hex(EncodeParamWriteReply({0x0203, {1}})), "2E030201");
}

TEST(ParamProtocolTest, TypeSizesAndValues) {
  EXPECT_EQ(ParamTypeSize(ParamType::kUint8), 1u);
  EXPECT_EQ(ParamTypeSize(ParamType::kInt16), 2u);
  EXPECT_EQ(ParamTypeSize(ParamType::kFloat), 4u);
  EXPECT_EQ(ParamTypeSize(ParamType::kDouble), 8u);
  EXPECT_FALSE(IsParamType(0x04));
  EXPECT_EQ(DecodeParamValue(ParamType::kInt8, EncodeParamValue(ParamType::kInt8, -200)), -128);
  EXPECT_THROW(DecodeParamValue(ParamType::kFloat, std::vector<std::uint8_t>{1}), MalformedPacket);
}

}  // namespace
}  // namespace skein::crtp
