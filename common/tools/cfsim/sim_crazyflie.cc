#include "common/tools/cfsim/sim_crazyflie.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "skein/crtp/generic_commander.h"
#include "skein/crtp/link_service.h"
#include "skein/crtp/localization.h"
#include "skein/crtp/log_protocol.h"
#include "skein/crtp/param_protocol.h"
#include "skein/crtp/poly4d.h"

namespace skein::cfsim {

namespace crtp = skein::crtp;

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// errno values the firmware returns (newlib).
constexpr std::uint8_t kENOENT = 2;
constexpr std::uint8_t kENOEXEC = 8;
constexpr std::uint8_t kENOMEM = 12;
constexpr std::uint8_t kEEXIST = 17;
constexpr std::uint8_t kE2BIG = 7;
// Watchdog (firmware supervisor.c COMMANDER_WDT_TIMEOUT_STABILIZE / _SHUTDOWN).
constexpr double kWatchdogLevelOutS = 0.5;
constexpr double kWatchdogShutdownS = 2.0;
// Supervisor port (firmware crtp_supervisor.h).
constexpr std::uint8_t kSupervisorCommandChannel = 1;
constexpr std::uint8_t kSupervisorArm = 0x01;
constexpr std::uint8_t kSupervisorRecover = 0x02;
// HL command ids the skein codec does not decode (crtp_commander_high_level.c).
constexpr std::uint8_t kHighLevelSetGroupMask = 0;
constexpr char kFirmwareTag[] = "skein-cfsim";

using LT = crtp::LogType;
using PT = crtp::ParamType;

// The log TOC (firmware names and types: estimator.c / stateEstimate, pm_stm32f4.c, kalman,
// stabilizer.c, supervisor.c, locSrv, controller targets). Ids are the indices.
enum LogId : std::uint16_t {
  kStateX,
  kStateY,
  kStateZ,
  kStateVx,
  kStateVy,
  kStateVz,
  kStateAx,
  kStateAy,
  kStateAz,
  kStateRoll,
  kStatePitch,
  kStateYaw,
  kStateQx,
  kStateQy,
  kStateQz,
  kStateQw,
  kStateZx,
  kStateZy,
  kStateZz,
  kKalmanX,
  kKalmanY,
  kKalmanZ,
  kKalmanVarX,
  kKalmanVarY,
  kKalmanVarZ,
  kPmVbat,
  kPmBatteryLevel,
  kPmState,
  kStabRoll,
  kStabPitch,
  kStabYaw,
  kStabThrust,
  kSupervisorInfo,
  kLocSrvX,
  kLocSrvY,
  kLocSrvZ,
  kTargetX,
  kTargetY,
  kTargetZ,
  kLogCount,
};

std::vector<crtp::TocItem> MakeLogToc() {
  const auto f = static_cast<std::uint8_t>(LT::kFloat);
  std::vector<crtp::TocItem> toc = {
      {f, "stateEstimate", "x"},
      {f, "stateEstimate", "y"},
      {f, "stateEstimate", "z"},
      {f, "stateEstimate", "vx"},
      {f, "stateEstimate", "vy"},
      {f, "stateEstimate", "vz"},
      {f, "stateEstimate", "ax"},
      {f, "stateEstimate", "ay"},
      {f, "stateEstimate", "az"},
      {f, "stateEstimate", "roll"},
      {f, "stateEstimate", "pitch"},
      {f, "stateEstimate", "yaw"},
      {f, "stateEstimate", "qx"},
      {f, "stateEstimate", "qy"},
      {f, "stateEstimate", "qz"},
      {f, "stateEstimate", "qw"},
      {static_cast<std::uint8_t>(LT::kInt16), "stateEstimateZ", "x"},
      {static_cast<std::uint8_t>(LT::kInt16), "stateEstimateZ", "y"},
      {static_cast<std::uint8_t>(LT::kInt16), "stateEstimateZ", "z"},
      {f, "kalman", "stateX"},
      {f, "kalman", "stateY"},
      {f, "kalman", "stateZ"},
      {f, "kalman", "varPX"},
      {f, "kalman", "varPY"},
      {f, "kalman", "varPZ"},
      {f, "pm", "vbat"},
      {static_cast<std::uint8_t>(LT::kUint8), "pm", "batteryLevel"},
      {static_cast<std::uint8_t>(LT::kInt8), "pm", "state"},
      {f, "stabilizer", "roll"},
      {f, "stabilizer", "pitch"},
      {f, "stabilizer", "yaw"},
      {f, "stabilizer", "thrust"},
      {static_cast<std::uint8_t>(LT::kUint16), "supervisor", "info"},
      {f, "locSrv", "x"},
      {f, "locSrv", "y"},
      {f, "locSrv", "z"},
      {f, "ctrltarget", "x"},
      {f, "ctrltarget", "y"},
      {f, "ctrltarget", "z"},
  };
  return toc;
}

struct ParamDef {
  crtp::TocItem item;
  double initial;
};

// The param TOC: what cflib and its examples touch (commander.c, estimator.c, controller.c,
// stabilizer.c, kalman_core, crtp_commander_high_level.c, crtp_localization_service.c,
// crtpservice.c, deck_core.c).
std::vector<ParamDef> MakeParams() {
  const auto u8 = static_cast<std::uint8_t>(PT::kUint8);
  const auto fl = static_cast<std::uint8_t>(PT::kFloat);
  const std::uint8_t ro = crtp::kParamReadOnly;
  const std::uint8_t core = crtp::kParamCore;
  return {
      {{static_cast<std::uint8_t>(u8 | core), "commander", "enHighLevel"}, 0},
      {{static_cast<std::uint8_t>(u8 | core), "stabilizer", "estimator"}, 2},
      {{static_cast<std::uint8_t>(u8 | core), "stabilizer", "controller"}, 1},
      {{static_cast<std::uint8_t>(u8 | core), "stabilizer", "stop"}, 0},
      {{static_cast<std::uint8_t>(u8 | core), "kalman", "resetEstimation"}, 0},
      {{static_cast<std::uint8_t>(fl | core), "hlCommander", "vtoff"}, 0.5},
      {{static_cast<std::uint8_t>(fl | core), "hlCommander", "vland"}, 0.2},
      {{static_cast<std::uint8_t>(u8 | core), "hlCommander", "groupmask"}, 0},
      {{static_cast<std::uint8_t>(fl | core), "locSrv", "extPosStdDev"}, 0.01},
      {{static_cast<std::uint8_t>(fl | core), "locSrv", "extQuatStdDev"}, 4.5e-3},
      {{static_cast<std::uint8_t>(PT::kUint16), "crtpsrv", "echoDelay"}, 0},
      {{static_cast<std::uint8_t>(u8 | ro | core), "deck", "bcFlow2"}, 0},
      {{static_cast<std::uint8_t>(u8 | ro | core), "deck", "bcLighthouse4"}, 0},
      {{static_cast<std::uint8_t>(u8 | ro | core), "deck", "bcLoco"}, 0},
      {{static_cast<std::uint8_t>(u8 | ro), "system", "selftestPassed"}, 1},
  };
}

std::optional<std::size_t> FindItem(const std::vector<crtp::TocItem>& toc,
                                    std::string_view complete_name) {
  const auto dot = complete_name.find('.');
  if (dot == std::string_view::npos) return std::nullopt;
  const auto group = complete_name.substr(0, dot);
  const auto name = complete_name.substr(dot + 1);
  for (std::size_t i = 0; i < toc.size(); ++i) {
    if (toc[i].group == group && toc[i].name == name) return i;
  }
  return std::nullopt;
}

double YawFromQuaternion(const crtp::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

}  // namespace

std::string_view CommanderModeName(CommanderMode mode) {
  switch (mode) {
    case CommanderMode::kHighLevel:
      return "high_level";
    case CommanderMode::kStreaming:
      return "streaming";
    case CommanderMode::kLevelOut:
      return "level_out";
    case CommanderMode::kLocked:
      return "locked";
  }
  return "unknown";
}

void CrazyflieConfig::Validate() const {
  if (!(physics_rate_hz >= 100.0) || !std::isfinite(physics_rate_hz)) {
    throw std::invalid_argument("physics rate must be >= 100 Hz, got " +
                                std::to_string(physics_rate_hz));
  }
  for (const double v : initial_p_W) {
    if (!std::isfinite(v)) throw std::invalid_argument("initial position is not finite");
  }
  if (!(battery_flight_time_s > 0.0)) throw std::invalid_argument("battery time must be > 0");
}

SimulatedCrazyflie::SimulatedCrazyflie(const CrazyflieConfig& config)
    : config_(config), step_s_(1.0 / config.physics_rate_hz) {
  config_.Validate();
  state_.p_W = config_.initial_p_W;
  state_.yaw_rad = config_.initial_yaw_rad;
  state_.on_ground = state_.p_W[2] <= 0.0;
  planner_.TellState(state_);
  log_toc_ = MakeLogToc();
  if (log_toc_.size() != kLogCount) throw std::logic_error("log TOC and LogId disagree");
  log_crc_ = crtp::CalcTocCrc(log_toc_);
  for (auto& def : MakeParams()) {
    param_toc_.push_back(def.item);
    param_values_.push_back(def.initial);
  }
  param_crc_ = crtp::CalcTocCrc(param_toc_);
  trajectory_memory_.assign(crtp::kTrajectoryMemoryBytes, 0);
  trajectories_.resize(crtp::kNumTrajectoryDefinitions);
}

void SimulatedCrazyflie::Emit(const crtp::Packet& packet, std::vector<crtp::Packet>* out) {
  out->push_back(packet);
  ++stats_.replies;
}

void SimulatedCrazyflie::HandleWire(std::span<const std::uint8_t> wire,
                                    std::vector<crtp::Packet>* out) {
  crtp::Packet packet;
  try {
    packet = crtp::Packet::FromWire(wire);
  } catch (const crtp::MalformedPacket&) {
    ++stats_.packets;
    ++stats_.malformed;
    return;
  }
  HandlePacket(packet, out);
}

void SimulatedCrazyflie::HandlePacket(const crtp::Packet& packet, std::vector<crtp::Packet>* out) {
  ++stats_.packets;
  try {
    if (packet.is_null()) {
      // cflib's UDP scan probes with 0xFF and wants any answer (udpdriver.py scan_interface).
      if (packet.payload_size() == 0) Emit(crtp::Packet(crtp::Port::kLinkCtrl, 3), out);
      return;
    }
    switch (packet.port()) {
      case crtp::Port::kLinkCtrl:
        return HandleLinkCtrl(packet, out);
      case crtp::Port::kPlatform:
        return HandlePlatform(packet, out);
      case crtp::Port::kLog:
        return HandleLog(packet, out);
      case crtp::Port::kParam:
        return HandleParam(packet, out);
      case crtp::Port::kMem:
        return HandleMem(packet, out);
      case crtp::Port::kSetpointHighLevel:
        return HandleHighLevel(packet, out);
      case crtp::Port::kCommanderGeneric:
        return HandleGeneric(packet);
      case crtp::Port::kCommander:
        return HandleLegacySetpoint(packet);
      case crtp::Port::kLocalization:
        return HandleLocalization(packet);
      case crtp::Port::kSupervisor:
        return HandleSupervisor(packet, out);
      default:
        ++stats_.unsupported;
        return;
    }
  } catch (const crtp::MalformedPacket&) {
    ++stats_.malformed;
  } catch (const std::exception&) {
    // A decoder's std::invalid_argument or similar: the packet is bad, the drone flies on.
    ++stats_.malformed;
  }
}

// Firmware crtpservice.c: echo returns the packet, source answers "Bitcraze Crazyflie", sink
// swallows.
void SimulatedCrazyflie::HandleLinkCtrl(const crtp::Packet& packet,
                                        std::vector<crtp::Packet>* out) {
  switch (packet.channel()) {
    case crtp::kLinkEchoChannel:
      return Emit(packet, out);
    case crtp::kLinkSourceChannel:
      return Emit(crtp::EncodeLinkSourceReply(), out);
    case crtp::kLinkSinkChannel:
      return;
    default:
      ++stats_.unsupported;
  }
}

// Firmware platformservice.c: version channel answers protocol (12), firmware tag, device type;
// platform commands are echoed after processing.
void SimulatedCrazyflie::HandlePlatform(const crtp::Packet& packet,
                                        std::vector<crtp::Packet>* out) {
  if (packet.channel() == crtp::kPlatformCommandChannel) {
    if (packet.payload_size() == 0) throw crtp::MalformedPacket("empty platform command");
    return Emit(packet, out);
  }
  if (packet.channel() != crtp::kPlatformVersionChannel) {
    ++stats_.unsupported;
    return;
  }
  const auto command = crtp::DecodeVersionRequest(packet);
  if (!command) throw crtp::MalformedPacket("bad version request");
  switch (*command) {
    case crtp::VersionCommand::kGetProtocol:
      return Emit(crtp::EncodeProtocolVersionReply(), out);
    case crtp::VersionCommand::kGetFirmware:
      return Emit(crtp::EncodeFirmwareVersionReply(kFirmwareTag), out);
    case crtp::VersionCommand::kGetDeviceTypeName: {
      const std::string name = "Crazyflie 2.1 (skein-cfsim)";
      std::vector<std::uint8_t> data{static_cast<std::uint8_t>(*command)};
      data.insert(data.end(), name.begin(), name.end());
      return Emit(crtp::Packet(crtp::Port::kPlatform, crtp::kPlatformVersionChannel, data), out);
    }
  }
}

// Firmware log.c logTOCProcess / logControlProcess.
void SimulatedCrazyflie::HandleLog(const crtp::Packet& packet, std::vector<crtp::Packet>* out) {
  if (packet.channel() == crtp::kTocChannel) {
    const auto request = crtp::DecodeTocRequest(packet);
    if (request.command == crtp::TocCommand::kInfoV2) {
      const std::uint8_t extra[] = {crtp::kLogMaxBlocks, crtp::kLogMaxOps};
      return Emit(
          crtp::EncodeTocInfoReply(crtp::Port::kLog,
                                   {static_cast<std::uint16_t>(log_toc_.size()), log_crc_}, extra),
          out);
    }
    if (request.index >= log_toc_.size()) {
      return Emit(crtp::EncodeTocItemNotFound(crtp::Port::kLog), out);
    }
    auto item = log_toc_[request.index];
    return Emit(crtp::EncodeTocItemReply(crtp::Port::kLog, request.index, item), out);
  }
  if (packet.channel() == crtp::kLogControlChannel) {
    const std::uint8_t status = LogControl(packet);
    const auto p = packet.payload();
    // The reply keeps the command and block id bytes of the request (log.c: p.data[2] = ret).
    return Emit(crtp::EncodeLogControlReply(
                    {p[0], static_cast<std::uint8_t>(p.size() > 1 ? p[1] : 0), status}),
                out);
  }
  ++stats_.unsupported;
}

std::uint8_t SimulatedCrazyflie::LogControl(const crtp::Packet& packet) {
  const auto request = crtp::DecodeLogControlRequest(packet);
  const auto find = [this](std::uint8_t id) {
    return std::find_if(blocks_.begin(), blocks_.end(),
                        [id](const LogBlock& b) { return b.id == id; });
  };
  const auto append = [this](LogBlock& block,
                             const std::vector<crtp::LogBlockVariable>& vars) -> std::uint8_t {
    for (const auto& v : vars) {
      std::size_t length = 0;
      for (const auto& [id, type] : block.variables) {
        length += crtp::LogTypeSize(static_cast<LT>(type));
      }
      if (!crtp::IsLogType(v.fetch_type())) return kENOENT;
      if (length + crtp::LogTypeSize(static_cast<LT>(v.fetch_type())) > crtp::kLogMaxValueBytes) {
        return kE2BIG;
      }
      if (log_ops_ >= crtp::kLogMaxOps) return kENOMEM;
      // Raw memory variables have no memory to read here.
      if (v.toc_id == crtp::kLogMemoryVariableId || v.toc_id >= log_toc_.size()) return kENOENT;
      block.variables.emplace_back(v.toc_id, v.fetch_type());
      ++log_ops_;
    }
    return 0;
  };
  switch (request.command) {
    case crtp::LogCommand::kCreateBlockV2: {
      if (find(request.block_id) != blocks_.end()) return kEEXIST;
      if (blocks_.size() >= crtp::kLogMaxBlocks) return kENOMEM;
      blocks_.push_back(LogBlock{request.block_id, {}, false, 0, 0.0});
      return append(blocks_.back(), request.variables);
    }
    case crtp::LogCommand::kAppendBlockV2: {
      const auto it = find(request.block_id);
      if (it == blocks_.end()) return kENOENT;
      return append(*it, request.variables);
    }
    case crtp::LogCommand::kDeleteBlock: {
      const auto it = find(request.block_id);
      if (it == blocks_.end()) return kENOENT;
      log_ops_ -= it->variables.size();
      blocks_.erase(it);
      return 0;
    }
    case crtp::LogCommand::kStartBlock:
    case crtp::LogCommand::kStartBlockV2: {
      const auto it = find(request.block_id);
      if (it == blocks_.end()) return kENOENT;
      // logStartBlock: a period of 0 would be a timer of 0 ticks; the firmware sends once per
      // tick then. Here the shortest period is one physics step.
      it->period_ms = std::max<std::uint32_t>(request.period_ms, 1);
      it->started = true;
      it->next_due_s = time_s_ + it->period_ms / 1000.0;
      return 0;
    }
    case crtp::LogCommand::kStopBlock: {
      const auto it = find(request.block_id);
      if (it == blocks_.end()) return kENOENT;
      it->started = false;
      return 0;
    }
    case crtp::LogCommand::kReset:
      blocks_.clear();
      log_ops_ = 0;
      return 0;
    default:
      return kENOEXEC;
  }
}

double SimulatedCrazyflie::LogVariable(std::uint16_t id) const {
  const auto& s = state_;
  const double g = config_.dynamics.gravity_m_s2;
  // Attitude from the thrust direction: a point mass tilts its thrust to accelerate.
  const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
  const double a_fwd = c * s.a_W[0] + sn * s.a_W[1];
  const double a_left = -sn * s.a_W[0] + c * s.a_W[1];
  const double az = s.a_W[2] + g;
  const bool flying = !s.on_ground;
  const double pitch_rad = flying ? std::atan2(a_fwd, az) : 0.0;   // nose down forward
  const double roll_rad = flying ? std::atan2(-a_left, az) : 0.0;  // right side down: right
  const double vbat =
      config_.battery_full_v - (config_.battery_full_v - config_.battery_empty_v) *
                                   std::min(1.0, motors_on_s_ / config_.battery_flight_time_s);
  switch (id) {
    case kStateX:
    case kKalmanX:
      return s.p_W[0];
    case kStateY:
    case kKalmanY:
      return s.p_W[1];
    case kStateZ:
    case kKalmanZ:
      return s.p_W[2];
    case kStateVx:
      return s.v_W[0];
    case kStateVy:
      return s.v_W[1];
    case kStateVz:
      return s.v_W[2];
    case kStateAx:  // firmware stateEstimate.a*: in g, gravity removed
      return s.a_W[0] / g;
    case kStateAy:
      return s.a_W[1] / g;
    case kStateAz:
      return s.a_W[2] / g;
    case kStateRoll:
    case kStabRoll:
      return roll_rad * kRadToDeg;
    case kStatePitch:  // the firmware logs stateEstimate.pitch with the opposite sign (legacy)
    case kStabPitch:
      return -pitch_rad * kRadToDeg;
    case kStateYaw:
    case kStabYaw:
      return s.yaw_rad * kRadToDeg;
    case kStateQx:
    case kStateQy:
    case kStateQz:
    case kStateQw: {  // yaw-only quaternion plus the small tilt (ZYX)
      const double cy = std::cos(s.yaw_rad / 2), sy = std::sin(s.yaw_rad / 2);
      const double cp = std::cos(pitch_rad / 2), sp = std::sin(pitch_rad / 2);
      const double cr = std::cos(roll_rad / 2), sr = std::sin(roll_rad / 2);
      if (id == kStateQx) return sr * cp * cy - cr * sp * sy;
      if (id == kStateQy) return cr * sp * cy + sr * cp * sy;
      if (id == kStateQz) return cr * cp * sy - sr * sp * cy;
      return cr * cp * cy + sr * sp * sy;
    }
    case kStateZx:
      return s.p_W[0] * 1000.0;
    case kStateZy:
      return s.p_W[1] * 1000.0;
    case kStateZz:
      return s.p_W[2] * 1000.0;
    case kKalmanVarX:
    case kKalmanVarY:
    case kKalmanVarZ:
      return 1e-6;  // converged (cflib's wait_for_position_estimator wants < 0.001 spread)
    case kPmVbat:
      return vbat;
    case kPmBatteryLevel:
      return std::clamp(100.0 * (vbat - 3.0) / (4.2 - 3.0), 0.0, 100.0);
    case kPmState:
      return vbat < 3.2 ? 3 : 0;  // 3 = lowPower, 0 = battery (pm.h PMStates)
    case kStabThrust:  // the PWM-like command 0..65535, hover near 60 % as on a Crazyflie 2.1
      return std::min(65535.0, s.thrust_acc_m_s2 / config_.dynamics.max_thrust_acc_m_s2 * 65535.0);
    case kSupervisorInfo: {  // supervisor.c supervisorGetInfoField bits
      const bool locked = mode_ == CommanderMode::kLocked;
      const auto hl = planner_.state();
      unsigned bits = 0x1 | 0x2 | 0x4;  // can be armed, armed, auto-armed
      if (!locked) bits |= 0x8;         // can fly
      if (flying) bits |= 0x10;
      if (locked) bits |= 0x40;
      if (hl == HighLevelPlanner::State::kFlying || hl == HighLevelPlanner::State::kLanding) {
        bits |= 0x100;
      }
      if (hl == HighLevelPlanner::State::kIdle) bits |= 0x200;
      if (hl == HighLevelPlanner::State::kDisabled) bits |= 0x400;
      return bits;
    }
    case kLocSrvX:
    case kLocSrvY:
    case kLocSrvZ:
      return external_p_W_ ? (*external_p_W_)[id - kLocSrvX] : 0.0;
    case kTargetX:
    case kTargetY:
    case kTargetZ:
      return applied_.p_W[id - kTargetX];
    default:
      return 0.0;
  }
}

std::optional<double> SimulatedCrazyflie::log_value(std::string_view complete_name) const {
  const auto index = FindItem(log_toc_, complete_name);
  if (!index) return std::nullopt;
  return LogVariable(static_cast<std::uint16_t>(*index));
}

// Firmware param_logic.c paramTOCProcess / paramReadProcess / paramWriteProcess.
void SimulatedCrazyflie::HandleParam(const crtp::Packet& packet, std::vector<crtp::Packet>* out) {
  const auto value_type = [this](std::size_t index) {
    return static_cast<PT>(param_toc_[index].type & 0x0F);
  };
  switch (packet.channel()) {
    case crtp::kTocChannel: {
      const auto request = crtp::DecodeTocRequest(packet);
      if (request.command == crtp::TocCommand::kInfoV2) {
        return Emit(
            crtp::EncodeTocInfoReply(crtp::Port::kParam,
                                     {static_cast<std::uint16_t>(param_toc_.size()), param_crc_}),
            out);
      }
      if (request.index >= param_toc_.size()) {
        return Emit(crtp::EncodeTocItemNotFound(crtp::Port::kParam), out);
      }
      return Emit(
          crtp::EncodeTocItemReply(crtp::Port::kParam, request.index, param_toc_[request.index]),
          out);
    }
    case crtp::kParamReadChannel: {
      const auto id = crtp::DecodeParamReadRequest(packet);
      if (id >= param_toc_.size()) {
        return Emit(crtp::EncodeParamReadReply({id, kENOENT, {}}), out);
      }
      return Emit(crtp::EncodeParamReadReply(
                      {id, 0, crtp::EncodeParamValue(value_type(id), param_values_[id])}),
                  out);
    }
    case crtp::kParamWriteChannel: {
      const auto request = crtp::DecodeParamWriteRequest(packet);
      if (request.id >= param_toc_.size()) {
        return Emit(crtp::EncodeParamWriteNotFound(request.id), out);
      }
      if (param_toc_[request.id].type & crtp::kParamReadOnly) return;  // no answer (firmware)
      const auto type = value_type(request.id);
      // paramSet copies the type's size from the packet; a short value is malformed here.
      if (request.value.size() < crtp::ParamTypeSize(type)) {
        throw crtp::MalformedPacket("param write: value too short");
      }
      const std::span<const std::uint8_t> bytes(request.value.data(), crtp::ParamTypeSize(type));
      param_values_[request.id] = crtp::DecodeParamValue(type, bytes);
      ++stats_.param_writes;
      Emit(packet, out);  // the request echoed
      OnParamWritten(request.id);
      return;
    }
    default:
      ++stats_.unsupported;  // misc: set by name, extended types, persistence
  }
}

void SimulatedCrazyflie::OnParamWritten(std::size_t index) {
  const auto& item = param_toc_[index];
  if (item.group == "hlCommander" && item.name == "groupmask") {
    planner_.set_group_mask(static_cast<std::uint8_t>(param_values_[index]));
  } else if (item.group == "kalman" && item.name == "resetEstimation") {
    // The estimate is the true state; a reset only clears the flag as the firmware does.
    param_values_[index] = 0;
  }
}

std::optional<std::size_t> SimulatedCrazyflie::ParamIndex(std::string_view complete_name) const {
  return FindItem(param_toc_, complete_name);
}

std::optional<double> SimulatedCrazyflie::param(std::string_view complete_name) const {
  const auto index = ParamIndex(complete_name);
  if (!index) return std::nullopt;
  return param_values_[*index];
}

// Firmware crtp_mem.c and the trajectory memory handler in crtp_commander_high_level.c (one
// memory, id 0, type MEM_TYPE_TRAJ, 4096 bytes; offset + length > 4096 fails with EIO).
void SimulatedCrazyflie::HandleMem(const crtp::Packet& packet, std::vector<crtp::Packet>* out) {
  const auto request = crtp::DecodeMemRequest(packet);
  const auto size = static_cast<std::uint64_t>(trajectory_memory_.size());
  std::visit(
      [&](const auto& r) {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, crtp::MemGetCountRequest>) {
          Emit(crtp::EncodeMemReply(crtp::MemGetCountReply{1}), out);
        } else if constexpr (std::is_same_v<T, crtp::MemGetInfoRequest>) {
          if (r.mem_id != 0) {
            // memGetType/Size of an unknown id: the firmware answers with type 0 and size 0.
            crtp::MemGetInfoReply reply;
            reply.mem_id = r.mem_id;
            Emit(crtp::EncodeMemReply(reply), out);
            return;
          }
          crtp::MemGetInfoReply reply;
          reply.mem_id = 0;
          reply.type = crtp::kMemTypeTrajectory;
          reply.size_bytes = crtp::kTrajectoryMemoryBytes;
          Emit(crtp::EncodeMemReply(reply), out);
        } else if constexpr (std::is_same_v<T, crtp::MemReadRequest>) {
          crtp::MemReadReply reply;
          reply.mem_id = r.mem_id;
          reply.address = r.address;
          if (r.mem_id == 0 && static_cast<std::uint64_t>(r.address) + r.length_bytes <= size) {
            reply.data.assign(trajectory_memory_.begin() + r.address,
                              trajectory_memory_.begin() + r.address + r.length_bytes);
          } else {
            reply.status = crtp::kMemStatusIoError;
          }
          Emit(crtp::EncodeMemReply(reply), out);
        } else if constexpr (std::is_same_v<T, crtp::MemWriteRequest>) {
          crtp::MemWriteReply reply;
          reply.mem_id = r.mem_id;
          reply.address = r.address;
          if (r.mem_id == 0 && static_cast<std::uint64_t>(r.address) + r.data.size() <= size) {
            std::copy(r.data.begin(), r.data.end(), trajectory_memory_.begin() + r.address);
            ++stats_.mem_writes;
          } else {
            reply.status = crtp::kMemStatusIoError;
          }
          Emit(crtp::EncodeMemReply(reply), out);
        }
      },
      request);
}

// Firmware crtp_commander_high_level.c: every packet on the port is answered with its first
// three bytes and the result.
void SimulatedCrazyflie::HandleHighLevel(const crtp::Packet& packet,
                                         std::vector<crtp::Packet>* out) {
  const auto p = packet.payload();
  if (p.empty()) throw crtp::MalformedPacket("empty high-level command");
  if (p[0] == kHighLevelSetGroupMask) {
    // SET_GROUP_MASK `[0][u8 mask]` (struct data_set_group_mask; cflib set_group_mask '<BB'),
    // which skein's high-level codec does not decode.
    if (p.size() != 2) throw crtp::MalformedPacket("SET_GROUP_MASK: wrong size");
    planner_.set_group_mask(p[1]);
    if (const auto index = ParamIndex("hlCommander.groupmask")) param_values_[*index] = p[1];
    ++stats_.hl_commands;
    return Emit(crtp::EncodeHighLevelReply(crtp::MakeHighLevelReply(packet, 0)), out);
  }
  const auto command = crtp::DecodeHighLevelCommand(packet);
  ++stats_.hl_commands;
  const int result = ExecuteHighLevel(command);
  Emit(crtp::EncodeHighLevelReply(
           crtp::MakeHighLevelReply(packet, static_cast<std::uint8_t>(result))),
       out);
}

int SimulatedCrazyflie::ExecuteHighLevel(const crtp::HighLevelCommand& command) {
  const bool blocked = mode_ == CommanderMode::kLocked;  // supervisorIsLocked -> isBlocked
  return std::visit(
      [&](const auto& c) -> int {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, crtp::DefineTrajectory>) {
          if (c.trajectory_id >= crtp::kNumTrajectoryDefinitions) return crtp::kHighLevelENOEXEC;
          trajectories_[c.trajectory_id] = {true, c};
          return 0;
        } else if constexpr (std::is_same_v<T, crtp::Stop>) {
          if (planner_.IsInGroup(c.group_mask)) planner_.Stop();
          return 0;
        } else {
          if (blocked) return crtp::kHighLevelEBUSY;
          if (!planner_.IsInGroup(c.group_mask)) return 0;
          if constexpr (std::is_same_v<T, crtp::Takeoff2>) {
            return planner_.Takeoff(c.height_m, c.yaw_rad, c.use_current_yaw, c.duration_s,
                                    time_s_);
          } else if constexpr (std::is_same_v<T, crtp::Land2>) {
            return planner_.Land(c.height_m, c.yaw_rad, c.use_current_yaw, c.duration_s, time_s_);
          } else if constexpr (std::is_same_v<T, crtp::GoTo2>) {
            return planner_.GoTo(c.relative, c.linear, {c.x_m, c.y_m, c.z_m}, c.yaw_rad,
                                 c.duration_s, time_s_);
          } else if constexpr (std::is_same_v<T, crtp::StartTrajectory2>) {
            if (c.trajectory_id >= crtp::kNumTrajectoryDefinitions) return 0;  // as firmware
            double duration_s = 0.0;
            auto evaluate = MakeTrajectory(c, &duration_s);
            if (!evaluate) return 0;  // undefined / compressed: nothing happens (firmware)
            return planner_.StartTrajectory(std::move(*evaluate), duration_s, c.relative_position,
                                            c.relative_yaw, time_s_);
          }
        }
      },
      command);
}

std::optional<TrajectoryEvaluator> SimulatedCrazyflie::MakeTrajectory(
    const crtp::StartTrajectory2& start, double* duration_s) const {
  const auto& def = trajectories_[start.trajectory_id];
  if (!def.defined || def.definition.location != crtp::TrajectoryLocation::kMemory ||
      def.definition.type != crtp::TrajectoryType::kPoly4d || def.definition.num_pieces == 0) {
    return std::nullopt;
  }
  const std::size_t begin = def.definition.offset_bytes;
  const std::size_t bytes = def.definition.num_pieces * crtp::kPoly4dPieceBytes;
  if (begin + bytes > trajectory_memory_.size()) return std::nullopt;
  auto pieces = crtp::DeserializePoly4d(
      std::span<const std::uint8_t>(trajectory_memory_).subspan(begin, bytes));
  const double scale = start.time_scale > 0.0f ? start.time_scale : 1.0;
  double total = 0.0;
  for (const auto& piece : pieces) total += piece.duration_s;
  *duration_s = total * scale;
  const bool reversed = start.reversed;
  // pptraj.c piecewise_eval / _reversed with poly4d_stretchtime: time runs 1/scale as fast, so
  // velocities scale by 1/scale and accelerations by 1/scale^2; reversed runs from the end.
  return TrajectoryEvaluator([pieces = std::move(pieces), scale, total,
                              reversed](double t_s) -> std::optional<TrajectoryGoal> {
    const double tau = t_s / scale;
    const double at = reversed ? std::max(0.0, total - tau) : tau;
    const auto ev = crtp::EvaluatePiecewise(pieces, static_cast<float>(at));
    TrajectoryGoal goal;
    const double dir = reversed ? -1.0 : 1.0;
    for (int i = 0; i < 3; ++i) {
      goal.p_W[i] = ev.p_m[i];
      goal.v_W[i] = dir * ev.v_m_s[i] / scale;
      goal.a_W[i] = ev.a_m_s2[i] / (scale * scale);
    }
    goal.yaw_rad = ev.yaw_rad;
    for (const double v : goal.p_W) {
      if (!std::isfinite(v)) return std::nullopt;
    }
    return goal;
  });
}

void SimulatedCrazyflie::AcceptStreamedSetpoint(const ControlSetpoint& setpoint) {
  // commanderSetSetpoint(COMMANDER_PRIORITY_CRTP): always accepted, stops the planner.
  ++stats_.setpoints;
  streamed_ = setpoint;
  streaming_priority_ = true;
  last_setpoint_s_ = time_s_;
  planner_.Stop();
}

// Firmware crtp_commander.c / crtp_commander_generic.c.
void SimulatedCrazyflie::HandleGeneric(const crtp::Packet& packet) {
  const auto command = crtp::DecodeGenericCommand(packet);
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        ControlSetpoint sp;
        if constexpr (std::is_same_v<T, crtp::NotifySetpointsStop>) {
          // commanderRelaxPriority: the planner learns the state and takes over.
          streaming_priority_ = false;
          planner_.TellState(state_);
          return;
        } else if constexpr (std::is_same_v<T, crtp::StopSetpoint>) {
          sp.mode = ControlSetpoint::Mode::kMotorsOff;
        } else if constexpr (std::is_same_v<T, crtp::PositionSetpoint>) {
          sp.mode = ControlSetpoint::Mode::kTrack;
          sp.p_W = {c.x_m, c.y_m, c.z_m};
          sp.yaw_rad = c.yaw_deg / kRadToDeg;
        } else if constexpr (std::is_same_v<T, crtp::FullStateSetpoint>) {
          sp.mode = ControlSetpoint::Mode::kTrack;
          for (int i = 0; i < 3; ++i) {
            sp.p_W[i] = c.p_m[i];
            sp.v_W[i] = c.v_m_s[i];
            sp.a_W[i] = c.a_m_s2[i];
          }
          sp.yaw_rad = YawFromQuaternion(c.attitude);
        }
        AcceptStreamedSetpoint(sp);
      },
      command);
}

// Port 3 channel 0: the legacy roll/pitch/yawrate/thrust setpoint, '<fffH' (cflib
// commander.send_setpoint; firmware crtp_commander_rpyt.c). cflib sends (0, 0, 0, 0) when it
// closes the link: thrust 0 means motors off. Attitude control is not simulated; a non-zero
// thrust levels out and hovers.
void SimulatedCrazyflie::HandleLegacySetpoint(const crtp::Packet& packet) {
  if (packet.channel() != 0) {
    ++stats_.unsupported;
    return;
  }
  if (packet.payload_size() != 14) throw crtp::MalformedPacket("RPYT setpoint: wrong size");
  const auto p = packet.payload();
  const auto thrust = static_cast<std::uint16_t>(p[12] | (p[13] << 8));
  ControlSetpoint sp;
  sp.mode = thrust == 0 ? ControlSetpoint::Mode::kMotorsOff : ControlSetpoint::Mode::kLevelOut;
  AcceptStreamedSetpoint(sp);
}

// Firmware crtp_localization_service.c: the estimator takes the position; the simulated
// estimate is the true state, so it is only recorded (locSrv.x/y/z in the log).
void SimulatedCrazyflie::HandleLocalization(const crtp::Packet& packet) {
  const auto message = crtp::DecodeLocalization(packet);
  if (const auto* pos = std::get_if<crtp::ExternalPosition>(&message)) {
    external_p_W_ = Vec3{pos->x_m, pos->y_m, pos->z_m};
  } else if (const auto* pose = std::get_if<crtp::ExternalPose>(&message)) {
    external_p_W_ = Vec3{pose->x_m, pose->y_m, pose->z_m};
  }
  ++stats_.external_positions;
}

// Firmware crtp_supervisor.c: arm (no effect: the simulated drone is always armed) and crash
// recovery (unlocks after a watchdog shutdown), answered `[cmd][success][!crashed]`.
void SimulatedCrazyflie::HandleSupervisor(const crtp::Packet& packet,
                                          std::vector<crtp::Packet>* out) {
  const auto p = packet.payload();
  if (packet.channel() != kSupervisorCommandChannel || p.empty()) {
    ++stats_.unsupported;
    return;
  }
  if (p[0] == kSupervisorRecover) {
    const bool was_locked = mode_ == CommanderMode::kLocked;
    if (was_locked) {
      mode_ = CommanderMode::kHighLevel;
      streaming_priority_ = false;
      last_setpoint_s_ = time_s_;
      planner_.Stop();
    }
    const std::uint8_t reply[] = {p[0], static_cast<std::uint8_t>(was_locked ? 1 : 0), 1};
    return Emit(crtp::Packet(crtp::Port::kSupervisor, kSupervisorCommandChannel, reply), out);
  }
  if (p[0] == kSupervisorArm) {
    const std::uint8_t reply[] = {p[0], 1, 1};
    return Emit(crtp::Packet(crtp::Port::kSupervisor, kSupervisorCommandChannel, reply), out);
  }
  ++stats_.unsupported;
}

void SimulatedCrazyflie::Advance(double dt_s, std::vector<crtp::Packet>* out) {
  if (!(dt_s > 0.0)) return;
  carry_s_ += dt_s;
  while (carry_s_ >= step_s_ - 1e-12) {
    carry_s_ -= step_s_;
    Step(step_s_, out);
  }
}

void SimulatedCrazyflie::Step(double dt_s, std::vector<crtp::Packet>* out) {
  time_s_ += dt_s;
  // Commander (commander.c): the planner offers its setpoint at HIGHLEVEL priority every step;
  // it is taken unless streamed setpoints hold the CRTP priority.
  const auto planner_state = planner_.state();
  if (planner_state == HighLevelPlanner::State::kIdle ||
      planner_state == HighLevelPlanner::State::kDisabled) {
    planner_.TellState(state_);
  }
  const auto goal = planner_.CurrentGoal(time_s_);
  if (!streaming_priority_ && mode_ != CommanderMode::kLocked) {
    if (goal) {
      applied_.mode = ControlSetpoint::Mode::kTrack;
      applied_.p_W = goal->p_W;
      applied_.v_W = goal->v_W;
      applied_.a_W = goal->a_W;
      applied_.yaw_rad = goal->yaw_rad;
      last_setpoint_s_ = time_s_;
    } else if (planner_.state() == HighLevelPlanner::State::kIdle) {
      applied_ = ControlSetpoint{};  // the null setpoint: motors off
      last_setpoint_s_ = time_s_;
    }
    // Disabled: nothing offered; the last setpoint ages.
  } else if (streaming_priority_) {
    applied_ = streamed_;
  }
  if (mode_ != CommanderMode::kLocked) {
    mode_ = streaming_priority_ ? CommanderMode::kStreaming : CommanderMode::kHighLevel;
  }

  // Supervisor watchdog (supervisor.c): level out after 500 ms, cut the motors after 2 s and lock
  // if that happens in the air.
  ControlSetpoint control = applied_;
  const double age_s = time_s_ - last_setpoint_s_;
  const bool motors_wanted = applied_.mode != ControlSetpoint::Mode::kMotorsOff;
  if (mode_ == CommanderMode::kLocked) {
    control = ControlSetpoint{};
  } else if (age_s > kWatchdogShutdownS) {
    control = ControlSetpoint{};
    if (!state_.on_ground || motors_wanted) {
      mode_ = CommanderMode::kLocked;
      ++stats_.watchdog_shutdowns;
    }
  } else if (age_s > kWatchdogLevelOutS && motors_wanted) {
    control.mode = ControlSetpoint::Mode::kLevelOut;
    if (!level_out_counted_) {
      ++stats_.watchdog_level_outs;
      level_out_counted_ = true;
    }
    mode_ = CommanderMode::kLevelOut;
  }
  if (age_s <= kWatchdogLevelOutS) level_out_counted_ = false;
  if (const auto stop = ParamIndex("stabilizer.stop"); stop && param_values_[*stop] != 0) {
    control = ControlSetpoint{};  // stabilizer.stop: motors off
  }

  StepDynamics(config_.dynamics, control, dt_s, &state_);
  if (control.mode != ControlSetpoint::Mode::kMotorsOff) motors_on_s_ += dt_s;
  SendDueLogBlocks(out);
}

void SimulatedCrazyflie::SendDueLogBlocks(std::vector<crtp::Packet>* out) {
  const auto timestamp_ms = static_cast<std::uint32_t>(std::llround(time_s_ * 1000.0));
  for (auto& block : blocks_) {
    if (!block.started || time_s_ + 1e-9 < block.next_due_s) continue;
    std::vector<std::uint8_t> values;
    for (const auto& [id, type] : block.variables) {
      crtp::AppendLogValue(static_cast<LT>(type), LogVariable(id), &values);
    }
    Emit(crtp::EncodeLogData(block.id, timestamp_ms & 0xFFFFFF, values), out);
    ++stats_.log_data;
    block.next_due_s += block.period_ms / 1000.0;
    if (block.next_due_s < time_s_) block.next_due_s = time_s_ + block.period_ms / 1000.0;
  }
}

}  // namespace skein::cfsim
