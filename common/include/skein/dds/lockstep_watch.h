#pragma once
/// @file
/// Lockstep's watch on the clock (netem): when the processes that follow netem's ClockTick must
/// give up. netem is the clock in lockstep, so without it nothing can move; an agent or the ground
/// station that kept waiting would hang forever. Pure (times are passed in), shared by skein-agent
/// and skein-ground.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "skein/dds/reports.h"

namespace skein::dds {

/// The netem timeout when none is given: the DDS lease (how long a dead participant stays
/// matched) plus this margin [s]. netem re-announces its tick every 0.5 s while it waits, so a
/// live netem is never silent for that long.
inline constexpr double kNetemTimeoutMarginS = 5.0;
/// --netem-timeout's default for a lease of `lease_s` seconds.
double DefaultNetemTimeoutS(double lease_s);

/// Why a lockstep process stops following the clock.
enum class WatchEnd {
  kNetemLost,  ///< no sign of netem for longer than the timeout
  kAborted,    ///< netem announced an abort (ClockTick.abort_reason)
};

class LockstepWatch {
 public:
  /// @param timeout_ns how long netem may show no sign of life. @param now_ns monotonic start
  /// (the mission is known): netem counts as heard then. @param first_match_timeout_ns how long
  /// netem may stay unmatched before it is first matched (0: timeout_ns): still start-up, when a
  /// stalled secured discovery between this process and netem takes netem's recovery (10 s of no
  /// progress, then a new participant) longer than the netem timeout.
  LockstepWatch(std::int64_t timeout_ns, std::int64_t now_ns,
                std::int64_t first_match_timeout_ns = 0);

  /// A clock tick as received; ticks from any writer but netem are ignored (@returns false).
  bool OnTick(std::string_view writer, const ClockTickReport& tick, std::int64_t now_ns);
  /// netem's clock writer matched (DDS liveliness): before its first tick, a matched netem is
  /// alive (it waits for the swarm, bounded by its own startup timeout). After the first tick only
  /// ticks count, so that a netem whose participant lives on but whose loop hangs is noticed too.
  void OnMatched(int matched_writers, std::int64_t now_ns);

  /// nullopt while the run may go on; else why not (reason() says it in words).
  std::optional<WatchEnd> Check(std::int64_t now_ns);
  const std::string& reason() const { return reason_; }
  /// The last step announced by netem (-1: none).
  std::int64_t last_step() const { return last_step_; }
  /// netem announced the mission's end (ClockTick.finished); from then on its silence is expected.
  bool finished() const { return finished_; }

 private:
  std::int64_t timeout_ns_;
  std::int64_t first_match_timeout_ns_;
  std::int64_t last_heard_ns_;
  bool matched_once_ = false;
  std::int64_t last_step_ = -1;
  bool ticked_ = false;
  bool finished_ = false;
  std::optional<WatchEnd> end_;
  std::string reason_;
};

}  // namespace skein::dds
