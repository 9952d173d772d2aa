#pragma once
/// @file
/// The ground station's Crazyflie uplink: connects to every Crazyflie of the fleet, takes off and
/// positions them, then either streams position setpoints from the agents' live states
/// (UplinkMode::kStream) or uploads each UAV's planned flight as poly4d pieces and starts them
/// together by broadcast (kUpload), supervising safety until every UAV has landed.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ground_station/setpoint_source.h"
#include "ground_station/uplink_plan.h"
#include "ground_station/uplink_safety.h"
#include "skein/cli/latency_histogram.h"
#include "skein/config/crazyflies.h"
#include "skein/crtp/crazyflie_client.h"
#include "skein/crtp/link.h"
#include "skein/crtp/poly4d.h"

namespace skein::ground {

enum class UplinkMode { kStream, kUpload };

/// The trajectory id the upload defines and starts.
inline constexpr std::uint8_t kUploadedTrajectoryId = 1;

/// One UAV at the end of the run.
struct UavReport {
  int agent_id = 0;
  std::string name;
  std::string uri;
  std::uint64_t setpoints = 0;
  std::uint64_t poses = 0;
  double tracking_rms_m = 0;  ///< |pose - setpoint| over the streamed or uploaded flight
  double tracking_max_m = 0;
  bool lost = false;
  std::optional<crtp::LoggedPose> final_pose;
  std::size_t pieces = 0;  ///< upload: poly4d pieces
  double fit_error_m = 0;  ///< upload: the fit's max error
  double upload_s = 0;     ///< upload: write + read back
};

struct UplinkReport {
  SafetyDecision landing;  ///< why the fleet landed
  std::vector<UavReport> uavs;
  /// Streaming: from an agent's state publication (its source time) to the setpoint sent from it.
  double latency_p50_ms = 0;
  double latency_p99_ms = 0;
  std::uint64_t send_errors = 0;
};

/// Opens a link by URI (crtp::OpenLink, or a test's own).
using LinkOpener = std::function<std::unique_ptr<crtp::Link>(const std::string& uri)>;
using BroadcastOpener =
    std::function<std::unique_ptr<crtp::Broadcaster>(const std::vector<std::string>& uris)>;

/// What the uplink needs from the rest of the ground station while flying.
struct UplinkHooks {
  std::function<bool()> stop_requested;    ///< SIGINT etc.
  std::function<bool()> mission_finished;  ///< every agent finished
  std::function<std::int64_t()> now_realtime_ns;
};

class Uplink {
 public:
  /// @param plan from PlanUplink for this fleet and scenario (checked by the caller).
  Uplink(const config::Fleet& fleet, UplinkPlan plan, LinkOpener open_link = {},
         BroadcastOpener open_broadcast = {}, const crtp::ClientOptions& client_options = {});
  ~Uplink();
  Uplink(const Uplink&) = delete;
  Uplink& operator=(const Uplink&) = delete;

  /// Connects every Crazyflie (TOCs), enables the high-level commander, starts the pose logs.
  /// @throws crtp::LinkError naming the UAV that does not answer.
  void Connect();

  /// Upload mode, before take-off: fits each UAV's mission path with poly4d pieces within
  /// `max_fit_error_m`, writes them (every write acknowledged), reads them back and compares,
  /// and defines trajectory 1. @throws crtp::LinkError / TrajectoryCapacityError naming the UAV.
  void Upload(double max_fit_error_m);

  /// Take-off and go-to the mission's first positions (high-level commander), waiting for both
  /// while watching the fleet. @returns a landing decision if something went wrong meanwhile.
  SafetyDecision TakeOffAndPosition(const UplinkHooks& hooks);

  /// Streams position setpoints at rate_hz until the supervisor decides to land.
  SafetyDecision Stream(const SetpointSource& source, double t_m_s, const UplinkHooks& hooks);

  /// Upload mode: broadcasts start-trajectory (all groups) and watches the flight until it ends
  /// (then kMissionEnd) or the supervisor lands the fleet.
  SafetyDecision FlyUploaded(const UplinkHooks& hooks);

  /// notify-setpoints-stop, then land, to every UAV still answering; waits for the landing.
  void LandAll(const SafetyDecision& decision, const UplinkHooks& hooks);

  UplinkReport Report() const;

 private:
  struct Uav;
  /// One packet to every UAV at once: a radio broadcast, and the link itself for the others.
  void Broadcast(const crtp::Packet& packet);
  void PollAll();
  std::vector<UavHealth> Health(std::int64_t now_ns, const SetpointSource* source);
  void Track(Uav& uav, const core::Vec3& setpoint_R);
  /// Waits `seconds` while polling; returns a landing decision if one arises.
  SafetyDecision Watch(double seconds, const UplinkHooks& hooks,
                       const std::function<std::optional<core::Vec3>(const Uav&, double)>& target);

  config::Fleet fleet_;
  UplinkPlan plan_;
  LinkOpener open_link_;
  BroadcastOpener open_broadcast_;
  crtp::ClientOptions client_options_;
  std::vector<std::unique_ptr<Uav>> uavs_;
  std::unique_ptr<crtp::Broadcaster> broadcaster_;
  cli::LatencyHistogram latency_;
  std::uint64_t send_errors_ = 0;
  SafetyDecision landing_;
};

}  // namespace skein::ground
