#include "skein/crtp/crazyflie_client.h"

#include <fmt/format.h>

#include <algorithm>
#include <utility>
#include <variant>

#include "skein/crtp/link_service.h"
#include "skein/crtp/log_protocol.h"
#include "skein/crtp/memory.h"
#include "skein/crtp/param_protocol.h"

namespace skein::crtp {
namespace {

// The pose block's id and variables, in the order of LoggedPose.
constexpr std::uint8_t kPoseBlockId = 1;
constexpr std::array<const char*, 4> kPoseVariables = {"stateEstimate.x", "stateEstimate.y",
                                                       "stateEstimate.z", "pm.vbat"};

bool On(const Packet& p, Port port, std::uint8_t channel) {
  return p.port() == port && p.channel() == channel;
}

bool FirstByteIs(const Packet& p, std::uint8_t value) {
  return !p.payload().empty() && p.payload()[0] == value;
}

std::map<std::string, TocVariable> IndexToc(const std::vector<TocItem>& toc) {
  std::map<std::string, TocVariable> ids;
  for (std::size_t i = 0; i < toc.size(); ++i) {
    ids[toc[i].group + "." + toc[i].name] = {static_cast<std::uint16_t>(i), toc[i].type};
  }
  return ids;
}

}  // namespace

CrazyflieClient::CrazyflieClient(std::unique_ptr<Link> link, const ClientOptions& options)
    : link_(std::move(link)), options_(options), last_heard_(std::chrono::steady_clock::now()) {
  if (!link_) throw std::invalid_argument("CrazyflieClient needs a link");
  if (options_.attempts < 1) throw std::invalid_argument("CrazyflieClient: attempts must be >= 1");
}

Packet CrazyflieClient::Request(const Packet& request,
                                const std::function<bool(const Packet&)>& is_reply,
                                const std::string& what) {
  ++stats_.requests;
  for (int attempt = 0; attempt < options_.attempts; ++attempt) {
    if (attempt > 0) ++stats_.resends;
    link_->Send(request);
    const auto deadline = std::chrono::steady_clock::now() + options_.reply_timeout;
    while (true) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) break;
      const auto packet =
          link_->Receive(std::chrono::duration_cast<std::chrono::microseconds>(deadline - now));
      if (!packet) break;
      last_heard_ = std::chrono::steady_clock::now();
      if (is_reply(*packet)) return *packet;
      Dispatch(*packet);
    }
  }
  throw LinkError(fmt::format("{}: no reply to {} after {} attempts of {} ms", link_->uri(), what,
                              options_.attempts, options_.reply_timeout.count()));
}

void CrazyflieClient::Connect() {
  const Packet source = Request(
      EncodeLinkSourceRequest(),
      [](const Packet& p) { return On(p, Port::kLinkCtrl, kLinkSourceChannel); }, "link source");
  protocol_version_ = -1;
  if (IsCrazyflieSourceReply(source)) {
    const Packet version = Request(
        EncodeVersionRequest(VersionCommand::kGetProtocol),
        [](const Packet& p) {
          return On(p, Port::kPlatform, kPlatformVersionChannel) &&
                 FirstByteIs(p, static_cast<std::uint8_t>(VersionCommand::kGetProtocol));
        },
        "protocol version");
    protocol_version_ = DecodeProtocolVersionReply(version);
  }
  log_toc_ = FetchToc(Port::kLog, &log_toc_crc_);
  std::uint32_t param_crc = 0;
  param_toc_ = FetchToc(Port::kParam, &param_crc);
  log_ids_ = IndexToc(log_toc_);
  param_ids_ = IndexToc(param_toc_);
}

std::vector<TocItem> CrazyflieClient::FetchToc(Port port, std::uint32_t* crc) {
  const std::string port_name = port == Port::kLog ? "log" : "param";
  const Packet info_packet = Request(
      EncodeTocInfoRequest(port),
      [port](const Packet& p) {
        return On(p, port, kTocChannel) &&
               FirstByteIs(p, static_cast<std::uint8_t>(TocCommand::kInfoV2));
      },
      port_name + " TOC info");
  const TocInfo info = DecodeTocInfoReply(info_packet);
  *crc = info.crc;
  std::vector<TocItem> toc;
  toc.reserve(info.count);
  for (std::uint16_t i = 0; i < info.count; ++i) {
    const Packet item = Request(
        EncodeTocItemRequest(port, i),
        [port, i](const Packet& p) {
          const auto d = p.payload();
          return On(p, port, kTocChannel) && d.size() >= 3 &&
                 d[0] == static_cast<std::uint8_t>(TocCommand::kItemV2) &&
                 (d[1] | (d[2] << 8)) == i;
        },
        fmt::format("{} TOC item {}", port_name, i));
    toc.push_back(DecodeTocItemReply(item).second);
  }
  return toc;
}

TocVariable CrazyflieClient::FindLogVariable(const std::string& full_name) const {
  const auto it = log_ids_.find(full_name);
  if (it == log_ids_.end()) {
    throw std::out_of_range(uri() + ": no log variable '" + full_name + "' in the log TOC");
  }
  return it->second;
}

TocVariable CrazyflieClient::FindParam(const std::string& full_name) const {
  const auto it = param_ids_.find(full_name);
  if (it == param_ids_.end()) {
    throw std::out_of_range(uri() + ": no param '" + full_name + "' in the param TOC");
  }
  return it->second;
}

void CrazyflieClient::SetParam(const std::string& full_name, double value) {
  const TocVariable param = FindParam(full_name);
  const auto type = static_cast<ParamType>(param.type & 0x0F);
  Request(
      EncodeParamWriteRequest(param.id, EncodeParamValue(type, value)),
      [&](const Packet& p) {
        const auto d = p.payload();
        return On(p, Port::kParam, kParamWriteChannel) && d.size() >= 2 &&
               (d[0] | (d[1] << 8)) == param.id;
      },
      "param write " + full_name);
}

void CrazyflieClient::StartPoseLog() {
  std::vector<LogBlockVariable> variables;
  for (std::size_t k = 0; k < kPoseVariables.size(); ++k) {
    const TocVariable v = FindLogVariable(kPoseVariables[k]);
    // Fetched as stored, except that the position comes as float whatever the estimator keeps.
    const std::uint8_t fetch = k < 3 ? static_cast<std::uint8_t>(LogType::kFloat) : v.type;
    pose_fetch_types_[k] = fetch;
    variables.push_back({static_cast<std::uint8_t>(fetch | (v.type << 4)), v.id, 0});
  }
  const auto expect_control = [](LogCommand command) {
    return [command](const Packet& p) {
      return On(p, Port::kLog, kLogControlChannel) && p.payload().size() >= 2 &&
             p.payload()[0] == static_cast<std::uint8_t>(command) && p.payload()[1] == kPoseBlockId;
    };
  };
  // A block left from an earlier session is deleted first (ENOENT if there was none).
  Request(EncodeLogDeleteBlock(kPoseBlockId), expect_control(LogCommand::kDeleteBlock),
          "log delete block");
  const auto check = [&](const Packet& reply, const char* what) {
    const LogControlReply r = DecodeLogControlReply(reply);
    if (r.status != 0) {
      throw LinkError(fmt::format("{}: {} refused with errno {}", uri(), what, r.status));
    }
  };
  check(Request(EncodeLogCreateBlockV2(kPoseBlockId, variables),
                expect_control(LogCommand::kCreateBlockV2), "log create block"),
        "log create block");
  const auto period_10ms =
      static_cast<std::uint8_t>(std::clamp<int>(options_.pose_period_ms / 10, 1, 255));
  check(Request(EncodeLogStartBlock(kPoseBlockId, period_10ms),
                expect_control(LogCommand::kStartBlock), "log start block"),
        "log start block");
  pose_started_ = true;
}

void CrazyflieClient::Poll() {
  while (const auto packet = link_->Receive(std::chrono::microseconds(0))) {
    last_heard_ = std::chrono::steady_clock::now();
    Dispatch(*packet);
  }
}

void CrazyflieClient::Dispatch(const Packet& packet) {
  if (!On(packet, Port::kLog, kLogDataChannel)) {
    ++stats_.unexpected;
    return;
  }
  try {
    const LogData data = DecodeLogData(packet);
    if (!pose_started_ || data.block_id != kPoseBlockId) {
      ++stats_.unexpected;
      return;
    }
    LoggedPose pose;
    std::size_t offset = 0;
    for (std::size_t k = 0; k < kPoseVariables.size(); ++k) {
      const auto type = static_cast<LogType>(pose_fetch_types_[k]);
      const double value = ReadLogValue(type, data.values, offset);
      offset += LogTypeSize(type);
      if (k < 3) {
        pose.p_m[k] = value;
      } else {
        pose.vbat_v = value;
      }
    }
    pose.timestamp_ms = data.timestamp_ms;
    pose.received = std::chrono::steady_clock::now();
    pose_ = pose;
    ++stats_.log_packets;
  } catch (const MalformedPacket&) {
    ++stats_.malformed;
  }
}

void CrazyflieClient::Send(const Packet& packet) { link_->Send(packet); }

std::uint8_t CrazyflieClient::SendHighLevel(const HighLevelCommand& command) {
  const Packet request = EncodeHighLevelCommand(command);
  const std::uint8_t id = request.payload()[0];
  const Packet reply = Request(
      request,
      [id](const Packet& p) {
        return On(p, Port::kSetpointHighLevel, kHighLevelChannel) && p.payload_size() == 4 &&
               p.payload()[0] == id;
      },
      fmt::format("high-level command {}", id));
  return DecodeHighLevelReply(reply).result;
}

std::uint8_t CrazyflieClient::FindTrajectoryMemory() {
  const auto info_reply = [](std::uint8_t command) {
    return [command](const Packet& p) {
      return On(p, Port::kMem, kMemInfoChannel) && FirstByteIs(p, command);
    };
  };
  const MemReply count_reply = DecodeMemReply(
      Request(EncodeMemRequest(MemGetCountRequest{}), info_reply(kMemCmdGetCount), "memory count"));
  const auto count = std::get<MemGetCountReply>(count_reply).count;
  for (std::uint8_t id = 0; id < count; ++id) {
    const MemReply r = DecodeMemReply(Request(
        EncodeMemRequest(MemGetInfoRequest{id}),
        [id](const Packet& p) {
          return On(p, Port::kMem, kMemInfoChannel) && p.payload_size() >= 2 &&
                 p.payload()[0] == kMemCmdGetInfo && p.payload()[1] == id;
        },
        fmt::format("memory info {}", id)));
    if (std::get<MemGetInfoReply>(r).type == kMemTypeTrajectory) return id;
  }
  throw LinkError(uri() + ": the Crazyflie has no trajectory memory (type 0x12) among " +
                  std::to_string(count) + " memories");
}

namespace {

// A read or write reply on `channel` for (mem_id, address): `[mem_id][u32 address]...`.
std::function<bool(const Packet&)> MemReplyTo(std::uint8_t channel, std::uint8_t mem_id,
                                              std::uint32_t address) {
  return [=](const Packet& p) {
    const auto d = p.payload();
    if (!On(p, Port::kMem, channel) || d.size() < 6 || d[0] != mem_id) return false;
    const std::uint32_t a = d[1] | (d[2] << 8) | (d[3] << 16) | (std::uint32_t{d[4]} << 24);
    return a == address;
  };
}

}  // namespace

void CrazyflieClient::WriteMemory(std::uint8_t mem_id, std::uint32_t address,
                                  std::span<const std::uint8_t> data) {
  for (const MemWriteRequest& chunk : SplitMemWrite(mem_id, address, data)) {
    const MemReply reply = DecodeMemReply(
        Request(EncodeMemRequest(chunk), MemReplyTo(kMemWriteChannel, mem_id, chunk.address),
                fmt::format("memory write at {}", chunk.address)));
    const auto status = std::get<MemWriteReply>(reply).status;
    if (status != kMemStatusOk) {
      throw LinkError(fmt::format("{}: memory {} refused the write of {} bytes at {} (status {})",
                                  uri(), mem_id, chunk.data.size(), chunk.address, status));
    }
  }
}

std::vector<std::uint8_t> CrazyflieClient::ReadMemory(std::uint8_t mem_id, std::uint32_t address,
                                                      std::size_t length_bytes) {
  std::vector<std::uint8_t> out;
  out.reserve(length_bytes);
  while (out.size() < length_bytes) {
    const auto n = static_cast<std::uint8_t>(std::min(kMemChunkBytes, length_bytes - out.size()));
    const auto at = static_cast<std::uint32_t>(address + out.size());
    const MemReply reply = DecodeMemReply(Request(EncodeMemRequest(MemReadRequest{mem_id, at, n}),
                                                  MemReplyTo(kMemReadChannel, mem_id, at),
                                                  fmt::format("memory read at {}", at)));
    const auto& r = std::get<MemReadReply>(reply);
    if (r.status != kMemStatusOk || r.data.size() != n) {
      throw LinkError(
          fmt::format("{}: memory {} read of {} bytes at {} failed (status {}, {} bytes)", uri(),
                      mem_id, n, at, r.status, r.data.size()));
    }
    out.insert(out.end(), r.data.begin(), r.data.end());
  }
  return out;
}

}  // namespace skein::crtp
