#pragma once
/// @file
/// The log subsystem's protocol (port 5): block control commands a client sends (create v2,
/// append v2, start, start v2, stop, delete, reset), their replies, the periodic log data packet,
/// and the variable types with their sizes. Layouts: firmware src/modules/src/log.c, cflib
/// cflib/crazyflie/log.py.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "skein/crtp/packet.h"

namespace skein::crtp {

/// Log port channels (log.c TOC_CH, CONTROL_CH, LOG_CH; log.py CHAN_SETTINGS, CHAN_LOGDATA).
inline constexpr std::uint8_t kLogControlChannel = 1;
inline constexpr std::uint8_t kLogDataChannel = 2;
/// Firmware limits: blocks, variables over all blocks, value bytes in one data packet
/// (log.c LOG_MAX_BLOCKS, LOG_MAX_OPS, LOG_MAX_LEN).
inline constexpr std::uint8_t kLogMaxBlocks = 16;
inline constexpr std::uint8_t kLogMaxOps = 128;
inline constexpr std::size_t kLogMaxValueBytes = 26;
/// The id that marks a raw memory variable instead of a TOC id in create/append v2 (log.c).
inline constexpr std::uint16_t kLogMemoryVariableId = 0xFFFF;

/// Log variable types (firmware log.h LOG_UINT8..LOG_FP16; cflib LogTocElement.types).
enum class LogType : std::uint8_t {
  kUint8 = 1,
  kUint16 = 2,
  kUint32 = 3,
  kInt8 = 4,
  kInt16 = 5,
  kInt32 = 6,
  kFloat = 7,
  kFp16 = 8,
};
/// True for the ids 1..8.
bool IsLogType(std::uint8_t id);
/// Bytes of a value: 1, 2, 4, 1, 2, 4, 4, 2 (log.c typeLength). @throws MalformedPacket if unknown.
std::size_t LogTypeSize(LogType type);
/// Appends `value` converted to `type` (integers truncate toward zero and saturate; FP16 is IEEE
/// half precision, as cflib unpacks it with '<e').
void AppendLogValue(LogType type, double value, std::vector<std::uint8_t>* out);
/// Reads one value of `type` at `offset`. @throws MalformedPacket if it does not fit.
double ReadLogValue(LogType type, std::span<const std::uint8_t> bytes, std::size_t offset);

/// Block control commands (log.c CONTROL_*; log.py CMD_*). The v1 create/append (0, 1) are not
/// spoken (cflib uses v2 for protocol version >= 4); they decode as unsupported.
enum class LogCommand : std::uint8_t {
  kCreateBlock = 0,
  kAppendBlock = 1,
  kDeleteBlock = 2,
  kStartBlock = 3,  ///< u8 block id, u8 period in 10 ms units
  kStopBlock = 4,
  kReset = 5,
  kCreateBlockV2 = 6,
  kAppendBlockV2 = 7,
  kStartBlockV2 = 8,  ///< u8 block id, u16 period in ms
};

/// One variable of a create/append v2: `[u8 types][u16 id]` (log.c struct ops_setting_v2).
/// types = fetch type | stored type << 4 (cflib LogVariable.get_storage_and_fetch_byte); the
/// firmware sends the low nibble (the fetch type) and takes the stored type from its TOC.
struct LogBlockVariable {
  std::uint8_t types = 0;
  std::uint16_t toc_id = 0;
  /// For a memory variable (toc_id == kLogMemoryVariableId): its address.
  std::uint32_t address = 0;
  std::uint8_t fetch_type() const { return types & 0x0F; }
  friend bool operator==(const LogBlockVariable&, const LogBlockVariable&) = default;
};

/// A decoded block control command.
struct LogControlRequest {
  LogCommand command = LogCommand::kReset;
  std::uint8_t block_id = 0;
  std::vector<LogBlockVariable> variables;  ///< create/append v2
  std::uint16_t period_ms = 0;              ///< start (10 ms units times 10) and start v2
};

// --- client -> Crazyflie --------------------------------------------------------------------
/// @throws MalformedPacket if the variables do not fit in one packet (at most 9).
Packet EncodeLogCreateBlockV2(std::uint8_t block_id, std::span<const LogBlockVariable> variables);
Packet EncodeLogAppendBlockV2(std::uint8_t block_id, std::span<const LogBlockVariable> variables);
/// Start with the period in 10 ms units, as cflib sends it (LogConfig.period = period_in_ms / 10).
Packet EncodeLogStartBlock(std::uint8_t block_id, std::uint8_t period_10ms);
Packet EncodeLogStartBlockV2(std::uint8_t block_id, std::uint16_t period_ms);
Packet EncodeLogStopBlock(std::uint8_t block_id);
Packet EncodeLogDeleteBlock(std::uint8_t block_id);
Packet EncodeLogReset();
/// @throws MalformedPacket if not on the control channel, empty, an unknown or v1 command,
/// missing its block id or period, or with a trailing partial variable.
LogControlRequest DecodeLogControlRequest(const Packet& packet);

// --- Crazyflie -> client --------------------------------------------------------------------
/// The answer to every control command: `[command][block id][status]`, status 0 or an errno
/// (log.c logControlProcess: ENOENT, EEXIST, ENOMEM, E2BIG, ENOEXEC).
struct LogControlReply {
  std::uint8_t command = 0;
  std::uint8_t block_id = 0;
  std::uint8_t status = 0;
};
Packet EncodeLogControlReply(const LogControlReply& reply);
LogControlReply DecodeLogControlReply(const Packet& packet);

/// Log data: `[u8 block id][u24 timestamp ms, little-endian][values]` (log.c logRunBlock).
struct LogData {
  std::uint8_t block_id = 0;
  std::uint32_t timestamp_ms = 0;  ///< 24 bits on the wire
  std::vector<std::uint8_t> values;
};
/// @throws MalformedPacket if values exceed kLogMaxValueBytes.
Packet EncodeLogData(std::uint8_t block_id, std::uint32_t timestamp_ms,
                     std::span<const std::uint8_t> values);
LogData DecodeLogData(const Packet& packet);

}  // namespace skein::crtp
