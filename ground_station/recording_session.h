#pragma once
/// @file
/// The ground station's recording of a run: every accepted state and link status into the SQLite
/// recording and the live view (rejections counted, the first of each kind kept as events), and the
/// loop that receives them until the mission is over, the timeout passes or a stop is requested.

#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "ground_station/live_view.h"
#include "ground_station/recorder.h"
#include "skein/core/swarm_spec.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/lockstep_watch.h"
#include "skein/dds/reports.h"
#include "skein/dds/state_readers.h"
#include "skeinPubSubTypes.h"

namespace skein::ground {

using StateReader = dds::StateReaders;
using LinkReader = dds::Reader<msg::LinkStatusPubSubType, msg::LinkStatus>;
using ClockReader = dds::Reader<msg::ClockTickPubSubType, msg::ClockTick>;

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
  /// An agent already seen (a resumed recording holds its states): no second agent_seen event.
  void MarkSeen(int agent_id);
  /// The revision of the mission being recorded: from then on a state of another revision (an
  /// agent still flying an earlier mission, or a replay) is counted as stale and not recorded.
  void set_mission_revision(std::uint32_t revision) { revision_ = revision; }
  /// Called with every accepted state (the uplink's setpoint source), on the receiving thread.
  void set_state_observer(std::function<void(const dds::StateReport&)> observer) {
    observer_ = std::move(observer);
  }

 private:
  void LogRejection(core::SampleVerdict v, std::int64_t now_ns, const std::string& what);

  const core::SwarmSpec& spec_;
  core::SampleLimits limits_;  // the scenario's (core::SampleLimitsFor)
  Recorder* rec_;
  LiveView* live_;
  std::vector<bool> seen_;
  std::function<void(const dds::StateReport&)> observer_;
  std::optional<std::uint32_t> revision_;
};

enum class End {
  kFinished,
  kTimeout,
  kInterrupted,
  kAborted,  ///< lockstep: netem is gone or announced an abort (ClockWatch::watch->reason())
};

/// Lockstep: netem's clock, followed to stop recording when netem is gone or aborts the mission
/// (both null in realtime, where the swarm flies on without netem, its links down).
struct ClockWatch {
  ClockReader* clock = nullptr;
  dds::LockstepWatch* watch = nullptr;
};

/// Takes samples from the readers into the session, commits a batch whenever a step closes (and at
/// least every second), prints the status line every second, and returns when the mission is over
/// (after a short wait for the last link statuses), after `timeout_s` (0: none), on a stop, or
/// when `clock` says the lockstep run cannot go on. What was received is committed before it
/// returns.
End Receive(double timeout_s, RecordingSession* session, LiveView* live, Recorder* rec,
            StateReader* states, LinkReader* links, ClockWatch clock = {});

}  // namespace skein::ground
