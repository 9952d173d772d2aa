#pragma once
/// @file
/// A client session with one Crazyflie over any Link, as cflib's Crazyflie class does it: the
/// connect sequence (link source, protocol version, log and param TOCs), params, a pose log
/// block (stateEstimate.x/y/z, pm.vbat), high-level commands with their replies, and memory
/// writes that are each acknowledged and then read back. Single-threaded: one owner calls it.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "skein/crtp/high_level_commander.h"
#include "skein/crtp/link.h"
#include "skein/crtp/packet.h"
#include "skein/crtp/toc.h"

namespace skein::crtp {

using SteadyTime = std::chrono::steady_clock::time_point;

/// The pose the Crazyflie's state estimator reports through the log subsystem.
struct LoggedPose {
  std::array<double, 3> p_m{};  ///< stateEstimate.x/y/z, the Crazyflie's world frame [m]
  double vbat_v = 0.0;          ///< pm.vbat [V]
  std::uint32_t timestamp_ms = 0;
  SteadyTime received{};
};

struct ClientOptions {
  std::chrono::milliseconds reply_timeout{300};  ///< per attempt
  int attempts = 4;                              ///< sends of a request before giving up
  std::uint16_t pose_period_ms = 20;             ///< pose log block period (10 ms units)
};

struct ClientStats {
  std::uint64_t requests = 0;
  std::uint64_t resends = 0;  ///< requests sent again after no reply within reply_timeout
  std::uint64_t log_packets = 0;
  std::uint64_t unexpected = 0;  ///< packets that answered nothing pending (e.g. late replies)
  std::uint64_t malformed = 0;
};

/// A TOC variable found by name.
struct TocVariable {
  std::uint16_t id = 0;
  std::uint8_t type = 0;
};

class CrazyflieClient {
 public:
  explicit CrazyflieClient(std::unique_ptr<Link> link, const ClientOptions& options = {});
  CrazyflieClient(const CrazyflieClient&) = delete;
  CrazyflieClient& operator=(const CrazyflieClient&) = delete;

  /// Link source, then (for a Crazyflie) the protocol version, then the log and param TOCs.
  /// @throws LinkError when the Crazyflie does not answer; MalformedPacket on a bad reply.
  void Connect();

  /// -1 when the link-source reply was not a Crazyflie's (cflib's rule).
  int protocol_version() const { return protocol_version_; }
  const std::vector<TocItem>& log_toc() const { return log_toc_; }
  const std::vector<TocItem>& param_toc() const { return param_toc_; }
  std::uint32_t log_toc_crc() const { return log_toc_crc_; }
  /// "group.name" in a TOC fetched by Connect(). @throws std::out_of_range naming it if absent.
  TocVariable FindLogVariable(const std::string& full_name) const;
  TocVariable FindParam(const std::string& full_name) const;

  /// Writes a param and waits for the Crazyflie's echo. @throws LinkError, std::out_of_range.
  void SetParam(const std::string& full_name, double value);

  /// Creates and starts the pose block (stateEstimate.x/y/z as floats, pm.vbat).
  void StartPoseLog();
  /// Takes every packet already received (no waiting) and dispatches log data.
  void Poll();
  const std::optional<LoggedPose>& pose() const { return pose_; }
  /// The last time anything arrived from the Crazyflie.
  SteadyTime last_heard() const { return last_heard_; }

  /// Sends without waiting (streamed setpoints). @throws LinkError.
  void Send(const Packet& packet);
  /// Sends a high-level command and waits for its reply. @returns the firmware's result code.
  std::uint8_t SendHighLevel(const HighLevelCommand& command);

  /// The id of the trajectory memory (type 0x12), from the memory count and infos.
  /// @throws LinkError if the Crazyflie has none.
  std::uint8_t FindTrajectoryMemory();
  /// Writes `data` at `address`, in cflib's 24-byte packets, each acknowledged with status 0
  /// (a timed-out packet is sent again). @throws LinkError naming the failing address.
  void WriteMemory(std::uint8_t mem_id, std::uint32_t address, std::span<const std::uint8_t> data);
  std::vector<std::uint8_t> ReadMemory(std::uint8_t mem_id, std::uint32_t address,
                                       std::size_t length_bytes);

  std::string uri() const { return link_->uri(); }
  Link& link() { return *link_; }
  const ClientStats& stats() const { return stats_; }

 private:
  /// Sends `request` until a packet for which `is_reply` holds arrives; other packets are
  /// dispatched meanwhile. `what` names the request in the LinkError.
  Packet Request(const Packet& request, const std::function<bool(const Packet&)>& is_reply,
                 const std::string& what);
  void Dispatch(const Packet& packet);
  std::vector<TocItem> FetchToc(Port port, std::uint32_t* crc);

  std::unique_ptr<Link> link_;
  ClientOptions options_;
  ClientStats stats_;
  int protocol_version_ = -1;
  std::vector<TocItem> log_toc_;
  std::vector<TocItem> param_toc_;
  std::uint32_t log_toc_crc_ = 0;
  std::map<std::string, TocVariable> log_ids_;
  std::map<std::string, TocVariable> param_ids_;
  std::optional<LoggedPose> pose_;
  std::array<std::uint8_t, 4> pose_fetch_types_{};  // x, y, z, vbat as fetched
  bool pose_started_ = false;
  SteadyTime last_heard_{};
};

}  // namespace skein::crtp
