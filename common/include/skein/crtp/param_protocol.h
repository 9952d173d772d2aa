#pragma once
/// @file
/// The param subsystem's protocol (port 2), version 2 ids (u16): read and write requests, their
/// replies, and the value types. Layouts: firmware src/modules/src/param_logic.c, cflib
/// cflib/crazyflie/param.py.

#include <cstdint>
#include <span>
#include <vector>

#include "skein/crtp/packet.h"

namespace skein::crtp {

/// Param port channels (param.py TOC_CHANNEL, READ_CHANNEL, WRITE_CHANNEL, MISC_CHANNEL).
inline constexpr std::uint8_t kParamReadChannel = 1;
inline constexpr std::uint8_t kParamWriteChannel = 2;
inline constexpr std::uint8_t kParamMiscChannel = 3;

/// Param value types: the low nibble of the TOC type byte (firmware param.h PARAM_UINT8 etc.;
/// cflib ParamTocElement.types).
enum class ParamType : std::uint8_t {
  kInt8 = 0x00,
  kInt16 = 0x01,
  kInt32 = 0x02,
  kInt64 = 0x03,
  kFp16 = 0x05,
  kFloat = 0x06,
  kDouble = 0x07,
  kUint8 = 0x08,
  kUint16 = 0x09,
  kUint32 = 0x0A,
  kUint64 = 0x0B,
};
/// Flags in the TOC type byte above the value type (param.h PARAM_EXTENDED, PARAM_CORE,
/// PARAM_RONLY). cflib reads 0x40 as read-only and 0x10 as "ask for the extended type".
inline constexpr std::uint8_t kParamExtended = 0x10;
inline constexpr std::uint8_t kParamCore = 0x20;
inline constexpr std::uint8_t kParamReadOnly = 0x40;
/// The status byte of a read reply for an unknown id (param_logic.c: ENOENT).
inline constexpr std::uint8_t kParamNotFound = 2;

/// True for the type ids cflib knows.
bool IsParamType(std::uint8_t id);
/// Bytes of a value (1, 2, 4 or 8). @throws MalformedPacket if unknown.
std::size_t ParamTypeSize(ParamType type);
/// The value's little-endian bytes (integers truncate toward zero and saturate).
std::vector<std::uint8_t> EncodeParamValue(ParamType type, double value);
/// @throws MalformedPacket if `bytes` is not exactly ParamTypeSize(type) long.
double DecodeParamValue(ParamType type, std::span<const std::uint8_t> bytes);

/// A write request, or a read reply's / write reply's id and value.
struct ParamValue {
  std::uint16_t id = 0;
  std::vector<std::uint8_t> value;
};

// --- client -> Crazyflie --------------------------------------------------------------------
/// Read: `[u16 id]` on channel 1.
Packet EncodeParamReadRequest(std::uint16_t id);
/// @throws MalformedPacket unless on channel 1 with at least 2 bytes.
std::uint16_t DecodeParamReadRequest(const Packet& packet);
/// Write: `[u16 id][value]` on channel 2.
Packet EncodeParamWriteRequest(std::uint16_t id, std::span<const std::uint8_t> value);
/// @throws MalformedPacket unless on channel 2 with at least 3 bytes.
ParamValue DecodeParamWriteRequest(const Packet& packet);

// --- Crazyflie -> client --------------------------------------------------------------------
/// Read reply: `[u16 id][u8 status][value]`; status 0, or kParamNotFound with no value
/// (param_logic.c paramReadProcess).
struct ParamReadReply {
  std::uint16_t id = 0;
  std::uint8_t status = 0;
  std::vector<std::uint8_t> value;
};
Packet EncodeParamReadReply(const ParamReadReply& reply);
ParamReadReply DecodeParamReadReply(const Packet& packet);
/// Write reply: the request echoed, `[u16 id][value as written]` (param_logic.c
/// paramWriteProcess); for an unknown id, `[u16 id][kParamNotFound]`. A write to a read-only
/// param gets no reply.
Packet EncodeParamWriteReply(const ParamValue& written);
Packet EncodeParamWriteNotFound(std::uint16_t id);
ParamValue DecodeParamWriteReply(const Packet& packet);

}  // namespace skein::crtp
