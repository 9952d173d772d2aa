#pragma once
/// @file
/// The uplink's part of a ground-station run: plan and check before anything is sent, connect,
/// (upload,) take off and position before the mission is published, then fly on a thread of its
/// own beside the recording, and land and report when the mission ends or safety says so.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "ground_station/uplink.h"
#include "skein/core/swarm_spec.h"
#include "skein/dds/reports.h"

namespace skein::ground {

/// The plan breaks a limit; nothing was sent. what() names the UAV(s) and the first time.
class PlanRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class UplinkRun {
 public:
  /// Loads the fleet, plans and checks (PlanRefused), connects (crtp::LinkError) and, in upload
  /// mode, uploads. `open_link`/`open_broadcast` default to the URI-selected links.
  UplinkRun(const std::string& fleet_path, UplinkMode mode, double fit_error_m,
            const core::SwarmSpec& spec, LinkOpener open_link = {},
            BroadcastOpener open_broadcast = {});
  /// Joins the flying thread; a fleet that took off but never flew the mission (the ground station
  /// failed before it started) is landed here.
  ~UplinkRun();
  UplinkRun(const UplinkRun&) = delete;
  UplinkRun& operator=(const UplinkRun&) = delete;

  /// Take-off and go-to the first positions. @returns false (after landing) if safety said so.
  bool TakeOffAndPosition();
  /// Starts flying the mission that starts at `start_time_ns` (CLOCK_REALTIME).
  void Start(std::int64_t start_time_ns);
  /// An accepted agent state, from the receiving thread.
  void OnState(const dds::StateReport& s);
  /// Ends the flight (mission over or stopped), lands, joins, and returns the report.
  UplinkReport Finish();

  static nlohmann::json ReportToJson(const UplinkReport& report);

 private:
  UplinkHooks Hooks();

  core::SwarmSpec spec_;
  UplinkMode mode_;
  std::unique_ptr<Uplink> uplink_;
  std::unique_ptr<SetpointSource> source_;
  std::atomic<bool> mission_over_{false};
  std::thread thread_;
  bool airborne_ = false;  // took off and not yet handed to the flying thread or landed
  bool landed_ = false;
};

}  // namespace skein::ground
