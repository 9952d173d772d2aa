#include "skein/crtp/log_protocol.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "cfsim_codec_impl.h"

namespace skein::crtp {

namespace {

// Single-precision to IEEE half (round to nearest even), and back.
std::uint16_t FloatToHalf(float value) {
  const auto bits = std::bit_cast<std::uint32_t>(value);
  const auto sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000u);
  const std::uint32_t exponent = (bits >> 23) & 0xFFu;
  std::uint32_t mantissa = bits & 0x7FFFFFu;
  if (exponent == 0xFF) {  // inf or NaN
    return static_cast<std::uint16_t>(sign | 0x7C00u | (mantissa != 0 ? 0x200u : 0u));
  }
  const int e = static_cast<int>(exponent) - 127 + 15;
  if (e >= 0x1F) return static_cast<std::uint16_t>(sign | 0x7C00u);  // overflow -> inf
  if (e <= 0) {                                                      // subnormal or zero
    if (e < -10) return sign;
    mantissa |= 0x800000u;
    const int shift = 14 - e;
    std::uint32_t half = mantissa >> shift;
    const std::uint32_t rest = mantissa & ((1u << shift) - 1u);
    const std::uint32_t halfway = 1u << (shift - 1);
    if (rest > halfway || (rest == halfway && (half & 1u))) ++half;
    return static_cast<std::uint16_t>(sign | half);
  }
  std::uint32_t half = (static_cast<std::uint32_t>(e) << 10) | (mantissa >> 13);
  const std::uint32_t rest = mantissa & 0x1FFFu;
  if (rest > 0x1000u || (rest == 0x1000u && (half & 1u))) ++half;  // may carry into exponent
  return static_cast<std::uint16_t>(sign | half);
}

float HalfToFloat(std::uint16_t half) {
  const int exponent = (half >> 10) & 0x1F;
  const int mantissa = half & 0x3FF;
  float value = 0.0f;
  if (exponent == 0) {
    value = std::ldexp(static_cast<float>(mantissa), -24);
  } else if (exponent == 0x1F) {
    value = mantissa != 0 ? std::numeric_limits<float>::quiet_NaN()
                          : std::numeric_limits<float>::infinity();
  } else {
    value = std::ldexp(static_cast<float>(mantissa | 0x400), exponent - 25);
  }
  return (half & 0x8000) ? -value : value;
}

template <class T>
void PutLe(T value, std::vector<std::uint8_t>* out) {
  std::uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // the host is little-endian (x86-64, ARM)
  out->insert(out->end(), bytes, bytes + sizeof(T));
}

template <class T>
T GetLe(std::span<const std::uint8_t> bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

Packet Control(std::span<const std::uint8_t> data) {
  return Packet(Port::kLog, kLogControlChannel, data);
}

Packet BlockCommand(LogCommand command, std::uint8_t block_id,
                    std::span<const LogBlockVariable> variables) {
  std::vector<std::uint8_t> data{static_cast<std::uint8_t>(command), block_id};
  for (const auto& v : variables) {
    data.push_back(v.types);
    internal::PutU16(data, v.toc_id);
    if (v.toc_id == kLogMemoryVariableId) internal::PutU32(data, v.address);
  }
  if (data.size() > kMaxPayloadBytes) {
    throw MalformedPacket("log block command: " + std::to_string(variables.size()) +
                          " variables do not fit in one packet");
  }
  return Control(data);
}

}  // namespace

bool IsLogType(std::uint8_t id) { return id >= 1 && id <= 8; }

std::size_t LogTypeSize(LogType type) {
  switch (type) {
    case LogType::kUint8:
    case LogType::kInt8:
      return 1;
    case LogType::kUint16:
    case LogType::kInt16:
    case LogType::kFp16:
      return 2;
    case LogType::kUint32:
    case LogType::kInt32:
    case LogType::kFloat:
      return 4;
  }
  throw MalformedPacket("unknown log type " + std::to_string(static_cast<int>(type)));
}

void AppendLogValue(LogType type, double value, std::vector<std::uint8_t>* out) {
  switch (type) {
    case LogType::kUint8:
      return PutLe(internal::Saturate<std::uint8_t>(value), out);
    case LogType::kUint16:
      return PutLe(internal::Saturate<std::uint16_t>(value), out);
    case LogType::kUint32:
      return PutLe(internal::Saturate<std::uint32_t>(value), out);
    case LogType::kInt8:
      return PutLe(internal::Saturate<std::int8_t>(value), out);
    case LogType::kInt16:
      return PutLe(internal::Saturate<std::int16_t>(value), out);
    case LogType::kInt32:
      return PutLe(internal::Saturate<std::int32_t>(value), out);
    case LogType::kFloat:
      return PutLe(static_cast<float>(value), out);
    case LogType::kFp16:
      return PutLe(FloatToHalf(static_cast<float>(value)), out);
  }
  throw MalformedPacket("unknown log type " + std::to_string(static_cast<int>(type)));
}

double ReadLogValue(LogType type, std::span<const std::uint8_t> bytes, std::size_t offset) {
  if (offset + LogTypeSize(type) > bytes.size()) {
    throw MalformedPacket("log value at " + std::to_string(offset) + " runs past the data");
  }
  switch (type) {
    case LogType::kUint8:
      return GetLe<std::uint8_t>(bytes, offset);
    case LogType::kUint16:
      return GetLe<std::uint16_t>(bytes, offset);
    case LogType::kUint32:
      return GetLe<std::uint32_t>(bytes, offset);
    case LogType::kInt8:
      return GetLe<std::int8_t>(bytes, offset);
    case LogType::kInt16:
      return GetLe<std::int16_t>(bytes, offset);
    case LogType::kInt32:
      return GetLe<std::int32_t>(bytes, offset);
    case LogType::kFloat:
      return GetLe<float>(bytes, offset);
    case LogType::kFp16:
      return HalfToFloat(GetLe<std::uint16_t>(bytes, offset));
  }
  throw MalformedPacket("unknown log type");
}

Packet EncodeLogCreateBlockV2(std::uint8_t block_id, std::span<const LogBlockVariable> variables) {
  return BlockCommand(LogCommand::kCreateBlockV2, block_id, variables);
}

Packet EncodeLogAppendBlockV2(std::uint8_t block_id, std::span<const LogBlockVariable> variables) {
  return BlockCommand(LogCommand::kAppendBlockV2, block_id, variables);
}

Packet EncodeLogStartBlock(std::uint8_t block_id, std::uint8_t period_10ms) {
  const std::uint8_t data[] = {static_cast<std::uint8_t>(LogCommand::kStartBlock), block_id,
                               period_10ms};
  return Control(data);
}

Packet EncodeLogStartBlockV2(std::uint8_t block_id, std::uint16_t period_ms) {
  std::vector<std::uint8_t> data{static_cast<std::uint8_t>(LogCommand::kStartBlockV2), block_id};
  internal::PutU16(data, period_ms);
  return Control(data);
}

Packet EncodeLogStopBlock(std::uint8_t block_id) {
  const std::uint8_t data[] = {static_cast<std::uint8_t>(LogCommand::kStopBlock), block_id};
  return Control(data);
}

Packet EncodeLogDeleteBlock(std::uint8_t block_id) {
  const std::uint8_t data[] = {static_cast<std::uint8_t>(LogCommand::kDeleteBlock), block_id};
  return Control(data);
}

Packet EncodeLogReset() {
  const std::uint8_t data[] = {static_cast<std::uint8_t>(LogCommand::kReset)};
  return Control(data);
}

LogControlRequest DecodeLogControlRequest(const Packet& packet) {
  internal::Expect(packet, Port::kLog, kLogControlChannel, "log control");
  internal::Need(packet, 1, "log control");
  const auto p = packet.payload();
  LogControlRequest request;
  switch (p[0]) {
    case static_cast<std::uint8_t>(LogCommand::kReset):
      request.command = LogCommand::kReset;
      return request;
    case static_cast<std::uint8_t>(LogCommand::kDeleteBlock):
    case static_cast<std::uint8_t>(LogCommand::kStopBlock):
      internal::Need(packet, 2, "log delete/stop");
      request.command = static_cast<LogCommand>(p[0]);
      request.block_id = p[1];
      return request;
    case static_cast<std::uint8_t>(LogCommand::kStartBlock):
      internal::Need(packet, 3, "log start");
      request.command = LogCommand::kStartBlock;
      request.block_id = p[1];
      request.period_ms = static_cast<std::uint16_t>(p[2] * 10);
      return request;
    case static_cast<std::uint8_t>(LogCommand::kStartBlockV2):
      internal::Need(packet, 4, "log start v2");
      request.command = LogCommand::kStartBlockV2;
      request.block_id = p[1];
      request.period_ms = internal::GetU16(p, 2);
      return request;
    case static_cast<std::uint8_t>(LogCommand::kCreateBlockV2):
    case static_cast<std::uint8_t>(LogCommand::kAppendBlockV2): {
      internal::Need(packet, 2, "log create/append v2");
      request.command = static_cast<LogCommand>(p[0]);
      request.block_id = p[1];
      std::size_t at = 2;
      while (at < p.size()) {
        if (at + 3 > p.size()) throw MalformedPacket("log create/append v2: partial variable");
        LogBlockVariable v;
        v.types = p[at];
        v.toc_id = internal::GetU16(p, at + 1);
        at += 3;
        if (v.toc_id == kLogMemoryVariableId) {
          if (at + 4 > p.size()) throw MalformedPacket("log memory variable: partial address");
          v.address = internal::GetU32(p, at);
          at += 4;
        }
        request.variables.push_back(v);
      }
      return request;
    }
    default:
      throw MalformedPacket("unsupported log control command " + std::to_string(p[0]));
  }
}

Packet EncodeLogControlReply(const LogControlReply& reply) {
  const std::uint8_t data[] = {reply.command, reply.block_id, reply.status};
  return Control(data);
}

LogControlReply DecodeLogControlReply(const Packet& packet) {
  internal::Expect(packet, Port::kLog, kLogControlChannel, "log control reply");
  internal::Need(packet, 3, "log control reply");
  const auto p = packet.payload();
  return LogControlReply{p[0], p[1], p[2]};
}

Packet EncodeLogData(std::uint8_t block_id, std::uint32_t timestamp_ms,
                     std::span<const std::uint8_t> values) {
  if (values.size() > kLogMaxValueBytes) {
    throw MalformedPacket("log data of " + std::to_string(values.size()) + " bytes exceeds " +
                          std::to_string(kLogMaxValueBytes));
  }
  std::vector<std::uint8_t> data{block_id, static_cast<std::uint8_t>(timestamp_ms & 0xFF),
                                 static_cast<std::uint8_t>((timestamp_ms >> 8) & 0xFF),
                                 static_cast<std::uint8_t>((timestamp_ms >> 16) & 0xFF)};
  data.insert(data.end(), values.begin(), values.end());
  return Packet(Port::kLog, kLogDataChannel, data);
}

LogData DecodeLogData(const Packet& packet) {
  internal::Expect(packet, Port::kLog, kLogDataChannel, "log data");
  internal::Need(packet, 4, "log data");
  const auto p = packet.payload();
  LogData data;
  data.block_id = p[0];
  data.timestamp_ms = static_cast<std::uint32_t>(p[1] | (p[2] << 8) | (p[3] << 16));
  data.values.assign(p.begin() + 4, p.end());
  return data;
}

}  // namespace skein::crtp
