#pragma once
/// @file
/// A ground station restarted mid-mission (systemd's Restart=on-failure, with --resume) goes on
/// recording into the same database: this checks that the recording is one it may resume (the same
/// scenario and mode, a mission published and not finished, in realtime not over yet) and reads
/// back what to go on with: the mission it published (revision and start time, to publish the
/// same one again: agents that join later must get the mission being flown, not a new one) and
/// where the recording stopped (for the gap event).

#include <cstdint>
#include <stdexcept>
#include <string>

#include "ground_station/recorder.h"
#include "skein/cli/app.h"

namespace skein::ground {

/// A recording that cannot be resumed; what() says why.
class ResumeRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a resumable recording holds.
struct ResumePoint {
  std::uint32_t revision = 0;
  std::int64_t start_time_ns = 0;
  std::int64_t steps = 0;
  std::int64_t last_step = -1;        ///< the highest step with a recorded state (-1: none)
  std::int64_t last_received_ns = 0;  ///< the newest reception time recorded (0: none)
  int runs = 0;                       ///< ground-station runs that recorded into it so far
};

/// What the restarted ground station is about to fly.
struct ResumeRequest {
  std::string scenario_yaml;  ///< the text of its scenario file
  cli::RunMode mode = cli::RunMode::kLockstep;
  double sigma_s = 0.0;
  int tau_m = 0;
  std::int64_t now_realtime_ns = 0;
};

/// @throws ResumeRefused unless `rec` holds an unfinished mission of the same scenario and mode
/// (realtime: one whose last step is not past).
ResumePoint CheckResumable(const Recorder& rec, const ResumeRequest& q);

/// The detail of the "gap" event: "no recording from <t> (last state: step S) to <t> (the ground
/// station was down)".
std::string DescribeGap(const ResumePoint& p, std::int64_t now_realtime_ns);

}  // namespace skein::ground
