#include "skein/crtp/param_protocol.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "cfsim_codec_impl.h"
#include "skein/crtp/log_protocol.h"

namespace skein::crtp {

namespace {

template <class T>
std::vector<std::uint8_t> Bytes(T value) {
  std::vector<std::uint8_t> out(sizeof(T));
  std::memcpy(out.data(), &value, sizeof(T));  // little-endian host
  return out;
}

template <class T>
double Read(std::span<const std::uint8_t> bytes) {
  T value;
  std::memcpy(&value, bytes.data(), sizeof(T));
  return static_cast<double>(value);
}

}  // namespace

bool IsParamType(std::uint8_t id) { return id <= 0x0B && id != 0x04; }

std::size_t ParamTypeSize(ParamType type) {
  switch (type) {
    case ParamType::kInt8:
    case ParamType::kUint8:
      return 1;
    case ParamType::kInt16:
    case ParamType::kUint16:
    case ParamType::kFp16:
      return 2;
    case ParamType::kInt32:
    case ParamType::kUint32:
    case ParamType::kFloat:
      return 4;
    case ParamType::kInt64:
    case ParamType::kUint64:
    case ParamType::kDouble:
      return 8;
  }
  throw MalformedPacket("unknown param type " + std::to_string(static_cast<int>(type)));
}

std::vector<std::uint8_t> EncodeParamValue(ParamType type, double value) {
  switch (type) {
    case ParamType::kInt8:
      return Bytes(internal::Saturate<std::int8_t>(value));
    case ParamType::kInt16:
      return Bytes(internal::Saturate<std::int16_t>(value));
    case ParamType::kInt32:
      return Bytes(internal::Saturate<std::int32_t>(value));
    case ParamType::kInt64:
      return Bytes(internal::Saturate<std::int64_t>(value));
    case ParamType::kUint8:
      return Bytes(internal::Saturate<std::uint8_t>(value));
    case ParamType::kUint16:
      return Bytes(internal::Saturate<std::uint16_t>(value));
    case ParamType::kUint32:
      return Bytes(internal::Saturate<std::uint32_t>(value));
    case ParamType::kUint64:
      return Bytes(internal::Saturate<std::uint64_t>(value));
    case ParamType::kFloat:
      return Bytes(static_cast<float>(value));
    case ParamType::kDouble:
      return Bytes(value);
    case ParamType::kFp16: {
      std::vector<std::uint8_t> out;
      AppendLogValue(LogType::kFp16, value, &out);  // the same IEEE half as the log codec
      return out;
    }
  }
  throw MalformedPacket("unknown param type " + std::to_string(static_cast<int>(type)));
}

double DecodeParamValue(ParamType type, std::span<const std::uint8_t> bytes) {
  if (bytes.size() != ParamTypeSize(type)) {
    throw MalformedPacket("param value of " + std::to_string(bytes.size()) +
                          " bytes for a type of " + std::to_string(ParamTypeSize(type)));
  }
  switch (type) {
    case ParamType::kInt8:
      return Read<std::int8_t>(bytes);
    case ParamType::kInt16:
      return Read<std::int16_t>(bytes);
    case ParamType::kInt32:
      return Read<std::int32_t>(bytes);
    case ParamType::kInt64:
      return Read<std::int64_t>(bytes);
    case ParamType::kUint8:
      return Read<std::uint8_t>(bytes);
    case ParamType::kUint16:
      return Read<std::uint16_t>(bytes);
    case ParamType::kUint32:
      return Read<std::uint32_t>(bytes);
    case ParamType::kUint64:
      return Read<std::uint64_t>(bytes);
    case ParamType::kFloat:
      return Read<float>(bytes);
    case ParamType::kDouble:
      return Read<double>(bytes);
    case ParamType::kFp16:
      return ReadLogValue(LogType::kFp16, bytes, 0);
  }
  throw MalformedPacket("unknown param type");
}

Packet EncodeParamReadRequest(std::uint16_t id) {
  std::vector<std::uint8_t> data;
  internal::PutU16(data, id);
  return Packet(Port::kParam, kParamReadChannel, data);
}

std::uint16_t DecodeParamReadRequest(const Packet& packet) {
  internal::Expect(packet, Port::kParam, kParamReadChannel, "param read");
  internal::Need(packet, 2, "param read");
  return internal::GetU16(packet.payload(), 0);
}

Packet EncodeParamWriteRequest(std::uint16_t id, std::span<const std::uint8_t> value) {
  std::vector<std::uint8_t> data;
  internal::PutU16(data, id);
  data.insert(data.end(), value.begin(), value.end());
  return Packet(Port::kParam, kParamWriteChannel, data);
}

ParamValue DecodeParamWriteRequest(const Packet& packet) {
  internal::Expect(packet, Port::kParam, kParamWriteChannel, "param write");
  internal::Need(packet, 3, "param write");
  const auto p = packet.payload();
  return ParamValue{internal::GetU16(p, 0), {p.begin() + 2, p.end()}};
}

Packet EncodeParamReadReply(const ParamReadReply& reply) {
  std::vector<std::uint8_t> data;
  internal::PutU16(data, reply.id);
  data.push_back(reply.status);
  data.insert(data.end(), reply.value.begin(), reply.value.end());
  return Packet(Port::kParam, kParamReadChannel, data);
}

ParamReadReply DecodeParamReadReply(const Packet& packet) {
  internal::Expect(packet, Port::kParam, kParamReadChannel, "param read reply");
  internal::Need(packet, 3, "param read reply");
  const auto p = packet.payload();
  return ParamReadReply{internal::GetU16(p, 0), p[2], {p.begin() + 3, p.end()}};
}

Packet EncodeParamWriteReply(const ParamValue& written) {
  return Packet(Port::kParam, kParamWriteChannel, [&] {
    std::vector<std::uint8_t> data;
    internal::PutU16(data, written.id);
    data.insert(data.end(), written.value.begin(), written.value.end());
    return data;
  }());
}

Packet EncodeParamWriteNotFound(std::uint16_t id) {
  std::vector<std::uint8_t> data;
  internal::PutU16(data, id);
  data.push_back(kParamNotFound);
  return Packet(Port::kParam, kParamWriteChannel, data);
}

ParamValue DecodeParamWriteReply(const Packet& packet) {
  internal::Expect(packet, Port::kParam, kParamWriteChannel, "param write reply");
  internal::Need(packet, 3, "param write reply");
  const auto p = packet.payload();
  return ParamValue{internal::GetU16(p, 0), {p.begin() + 2, p.end()}};
}

}  // namespace skein::crtp
