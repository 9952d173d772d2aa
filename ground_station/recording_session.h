#pragma once
/// @file
/// The ground station's recording of a run: every accepted state and link status into the SQLite
/// recording and the live view (rejections counted, the first of each kind kept as events), and the
/// loop that receives them until the mission is over, the timeout passes or a stop is requested.

#include <cstdint>
#include <functional>
#include <string_view>
#include <utility>
#include <vector>

#include "ground_station/live_view.h"
#include "ground_station/recorder.h"
#include "skein/core/swarm_spec.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/reports.h"
#include "skeinPubSubTypes.h"

namespace skein::ground {

using StateReader = dds::Reader<msg::AgentStatePubSubType, msg::AgentState>;
using LinkReader = dds::Reader<msg::LinkStatusPubSubType, msg::LinkStatus>;

/// Rejected samples recorded individually in the events table, per verdict.
inline constexpr std::uint64_t kMaxRejectionEvents = 100;

class RecordingSession {
 public:
  /// @param spec the scenario with the run's step count. `rec` and `live` outlive the session.
  RecordingSession(const core::SwarmSpec& spec, Recorder* rec, LiveView* live);

  /// A state as received (`received_ns`: its reception time, CLOCK_REALTIME; 0 if unknown).
  void OnState(std::string_view writer, const dds::StateReport& s, std::int64_t received_ns,
               double now_s);
  void OnLinks(std::string_view writer, const dds::LinkStatusReport& r, double now_s);
  /// Called with every accepted state (the uplink's setpoint source), on the receiving thread.
  void set_state_observer(std::function<void(const dds::StateReport&)> observer) {
    observer_ = std::move(observer);
  }

 private:
  void LogRejection(core::SampleVerdict v, std::int64_t now_ns, const std::string& what);

  const core::SwarmSpec& spec_;
  Recorder* rec_;
  LiveView* live_;
  std::vector<bool> seen_;
  std::function<void(const dds::StateReport&)> observer_;
};

enum class End { kFinished, kTimeout, kInterrupted };

/// Takes samples from the readers into the session, commits a batch whenever a step closes (and at
/// least every second), prints the status line every second, and returns when the mission is over
/// (after a short wait for the last link statuses), after `timeout_s` (0: none) or on a stop.
End Receive(double timeout_s, RecordingSession* session, LiveView* live, Recorder* rec,
            StateReader* states, LinkReader* links);

}  // namespace skein::ground
