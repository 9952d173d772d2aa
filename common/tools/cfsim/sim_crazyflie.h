#pragma once
/// @file
/// SimulatedCrazyflie: one Crazyflie's firmware, as far as a client over CRTP can tell (link
/// service, platform, log, param, memory, high-level and generic commanders, supervisor
/// watchdog, localization), driving a point-mass model. Transport-free: packets in, packets out,
/// time advanced by the caller.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/tools/cfsim/dynamics.h"
#include "common/tools/cfsim/high_level_planner.h"
#include "skein/crtp/high_level_commander.h"
#include "skein/crtp/memory.h"
#include "skein/crtp/packet.h"
#include "skein/crtp/toc.h"

namespace skein::cfsim {

/// Settings of one simulated Crazyflie.
struct CrazyflieConfig {
  Vec3 initial_p_W{};  ///< start position [m] (z is normally 0: on the ground)
  double initial_yaw_rad = 0.0;
  double physics_rate_hz = 500.0;  ///< dynamics and commander rate (>= 100)
  DynamicsParams dynamics;
  double battery_full_v = 4.15;  ///< pm.vbat on the ground at start
  double battery_empty_v = 3.1;  ///< after battery_flight_time_s of motors on
  double battery_flight_time_s = 420.0;
  /// Validates: rate >= 100 Hz and finite positions. @throws std::invalid_argument.
  void Validate() const;
};

/// Counters since construction (written to --stats-json).
struct CrazyflieStats {
  std::uint64_t packets = 0;      ///< datagrams/packets handed in, malformed included
  std::uint64_t malformed = 0;    ///< not a packet, or a command that does not decode
  std::uint64_t unsupported = 0;  ///< well-formed but not simulated (ignored, as is)
  std::uint64_t replies = 0;      ///< packets answered or pushed (log data included)
  std::uint64_t log_data = 0;     ///< log data packets sent
  std::uint64_t setpoints = 0;    ///< streamed setpoints (generic commander, legacy RPYT)
  std::uint64_t hl_commands = 0;  ///< high-level commands decoded
  std::uint64_t param_writes = 0;
  std::uint64_t mem_writes = 0;
  std::uint64_t external_positions = 0;
  std::uint64_t watchdog_level_outs = 0;  ///< entries into level-out (setpoints > 500 ms old)
  std::uint64_t watchdog_shutdowns = 0;   ///< motor cut-offs (setpoints > 2 s old)
};

/// Which commander the applied setpoint came from, and the supervisor's state (firmware
/// commander.c priorities and supervisor.c watchdog, reduced).
enum class CommanderMode {
  kHighLevel,  ///< the high-level commander's setpoints (priority HIGHLEVEL)
  kStreaming,  ///< streamed setpoints (priority CRTP); the planner was stopped
  kLevelOut,   ///< no setpoint for > 500 ms: level out (COMMANDER_WDT_TIMEOUT_STABILIZE)
  kLocked,     ///< no setpoint for > 2 s in flight: motors cut, locked until crash recovery
};
std::string_view CommanderModeName(CommanderMode mode);

/// One simulated Crazyflie.
///
/// Packets (firmware sources named per handler in sim_crazyflie.cc): link echo/source (port 15),
/// protocol and firmware version (13), log TOC v2 and blocks (5), param TOC v2, read, write (2),
/// memory count/info/read/write with one 4096-byte trajectory memory of type 0x12 (4),
/// high-level commander (8), generic setpoints and notifySetpointsStop (7), legacy RPYT setpoint
/// (3, thrust 0 = motors off), external position/pose (6), supervisor arm/recover (9). A null
/// packet (0xFF) is answered with a null packet (cflib's UDP scan). Anything else counts as
/// unsupported; what does not decode counts as malformed. Neither ever throws.
///
/// Commander: a streamed setpoint takes priority and stops the planner; notifySetpointsStop
/// hands back to the (stopped) planner, which then wants motors off until a new high-level
/// command. Watchdog on the age of the last accepted setpoint: > 0.5 s level-out, > 2 s motors
/// off, and locked if that happens in the air (supervisor Locked; a crash-recovery request on
/// port 9 unlocks).
///
/// Time: Advance() integrates at physics_rate_hz with a fixed step; log blocks are sent when
/// their period falls due on that clock, stamped with the simulated milliseconds since start.
/// Not thread-safe: one owner thread.
class SimulatedCrazyflie {
 public:
  explicit SimulatedCrazyflie(const CrazyflieConfig& config = {});
  SimulatedCrazyflie(const SimulatedCrazyflie&) = delete;
  SimulatedCrazyflie& operator=(const SimulatedCrazyflie&) = delete;

  /// One datagram / radio payload `[header][payload]`; replies are appended to `out`.
  void HandleWire(std::span<const std::uint8_t> wire, std::vector<crtp::Packet>* out);
  /// One packet; replies are appended to `out`.
  void HandlePacket(const crtp::Packet& packet, std::vector<crtp::Packet>* out);
  /// Advances the simulation by dt_s (whole physics steps; the rest is carried over). Log data
  /// that falls due is appended to `out`.
  void Advance(double dt_s, std::vector<crtp::Packet>* out);

  double time_s() const { return time_s_; }
  const DroneState& state() const { return state_; }
  const CrazyflieStats& stats() const { return stats_; }
  CommanderMode commander_mode() const { return mode_; }
  HighLevelPlanner::State planner_state() const { return planner_.state(); }
  /// The last external position received (port 6), if any.
  std::optional<Vec3> external_position() const { return external_p_W_; }
  std::span<const std::uint8_t> trajectory_memory() const { return trajectory_memory_; }

  /// The TOCs as a client downloads them (ids are indices).
  const std::vector<crtp::TocItem>& log_toc() const { return log_toc_; }
  const std::vector<crtp::TocItem>& param_toc() const { return param_toc_; }
  /// A param's value by "group.name", or nullopt if unknown.
  std::optional<double> param(std::string_view complete_name) const;
  /// A log variable's current value by "group.name", or nullopt if unknown.
  std::optional<double> log_value(std::string_view complete_name) const;

 private:
  struct LogBlock {
    std::uint8_t id = 0;
    std::vector<std::pair<std::uint16_t, std::uint8_t>> variables;  // TOC id, fetch type
    bool started = false;
    std::uint32_t period_ms = 0;
    double next_due_s = 0.0;
  };
  struct TrajectoryDefinition {
    bool defined = false;
    crtp::DefineTrajectory definition;
  };

  void HandleLinkCtrl(const crtp::Packet& packet, std::vector<crtp::Packet>* out);
  void HandlePlatform(const crtp::Packet& packet, std::vector<crtp::Packet>* out);
  void HandleLog(const crtp::Packet& packet, std::vector<crtp::Packet>* out);
  void HandleParam(const crtp::Packet& packet, std::vector<crtp::Packet>* out);
  void HandleMem(const crtp::Packet& packet, std::vector<crtp::Packet>* out);
  void HandleHighLevel(const crtp::Packet& packet, std::vector<crtp::Packet>* out);
  void HandleGeneric(const crtp::Packet& packet);
  void HandleLegacySetpoint(const crtp::Packet& packet);
  void HandleLocalization(const crtp::Packet& packet);
  void HandleSupervisor(const crtp::Packet& packet, std::vector<crtp::Packet>* out);
  std::uint8_t LogControl(const crtp::Packet& packet);
  int ExecuteHighLevel(const crtp::HighLevelCommand& command);
  std::optional<TrajectoryEvaluator> MakeTrajectory(const crtp::StartTrajectory2& start,
                                                    double* duration_s) const;
  void AcceptStreamedSetpoint(const ControlSetpoint& setpoint);
  void Step(double dt_s, std::vector<crtp::Packet>* out);
  void SendDueLogBlocks(std::vector<crtp::Packet>* out);
  double LogVariable(std::uint16_t id) const;
  void OnParamWritten(std::size_t index);
  std::optional<std::size_t> ParamIndex(std::string_view complete_name) const;
  void Emit(const crtp::Packet& packet, std::vector<crtp::Packet>* out);

  CrazyflieConfig config_;
  double step_s_;
  double time_s_ = 0.0;
  double carry_s_ = 0.0;
  DroneState state_;
  double motors_on_s_ = 0.0;  // for the battery model

  // Commander and supervisor.
  HighLevelPlanner planner_;
  CommanderMode mode_ = CommanderMode::kHighLevel;
  bool streaming_priority_ = false;
  ControlSetpoint streamed_{};
  ControlSetpoint applied_{};
  double last_setpoint_s_ = 0.0;
  bool level_out_counted_ = false;
  std::optional<Vec3> external_p_W_;

  // Log.
  std::vector<crtp::TocItem> log_toc_;
  std::uint32_t log_crc_ = 0;
  std::vector<LogBlock> blocks_;
  std::size_t log_ops_ = 0;

  // Param: the TOC, each value as a double (converted on the wire by type).
  std::vector<crtp::TocItem> param_toc_;
  std::vector<double> param_values_;
  std::uint32_t param_crc_ = 0;

  // Memory and trajectories.
  std::vector<std::uint8_t> trajectory_memory_;
  std::vector<TrajectoryDefinition> trajectories_;

  CrazyflieStats stats_;
};

}  // namespace skein::cfsim
