#include "skein/dds/lockstep_watch.h"

#include <fmt/format.h>

#include "skein/dds/participant.h"

namespace skein::dds {

double DefaultNetemTimeoutS(double lease_s) { return lease_s + kNetemTimeoutMarginS; }

LockstepWatch::LockstepWatch(std::int64_t timeout_ns, std::int64_t now_ns,
                             std::int64_t first_match_timeout_ns)
    : timeout_ns_(timeout_ns),
      first_match_timeout_ns_(first_match_timeout_ns > 0 ? first_match_timeout_ns : timeout_ns),
      last_heard_ns_(now_ns) {}

bool LockstepWatch::OnTick(std::string_view writer, const ClockTickReport& tick,
                           std::int64_t now_ns) {
  if (writer != dds::kNetemParticipantName) return false;
  ticked_ = true;
  last_heard_ns_ = now_ns;
  if (tick.step > last_step_) last_step_ = tick.step;
  if (tick.finished) finished_ = true;
  if (!tick.abort_reason.empty() && !end_) {
    end_ = WatchEnd::kAborted;
    reason_ = fmt::format("netem aborted the mission at step {}: {}", tick.step, tick.abort_reason);
  }
  return true;
}

void LockstepWatch::OnMatched(int matched_writers, std::int64_t now_ns) {
  if (matched_writers > 0) matched_once_ = true;
  if (!ticked_ && matched_writers > 0) last_heard_ns_ = now_ns;
}

std::optional<WatchEnd> LockstepWatch::Check(std::int64_t now_ns) {
  const bool never_matched = !ticked_ && !matched_once_;
  const std::int64_t limit_ns = never_matched ? first_match_timeout_ns_ : timeout_ns_;
  if (!end_ && !finished_ && now_ns - last_heard_ns_ > limit_ns) {
    end_ = WatchEnd::kNetemLost;
    const double silent_s = static_cast<double>(now_ns - last_heard_ns_) / 1e9;
    if (never_matched) {
      reason_ = fmt::format(
          "netem (the lockstep clock) was never matched in {:.1f} s after the mission "
          "(start-up limit {:.1f} s)",
          silent_s, static_cast<double>(limit_ns) / 1e9);
      return end_;
    }
    reason_ = ticked_ ? fmt::format(
                            "netem (the lockstep clock) is gone: no clock tick for {:.1f} s "
                            "after step {} (--netem-timeout {:.1f} s)",
                            silent_s, last_step_, static_cast<double>(timeout_ns_) / 1e9)
                      : fmt::format(
                            "netem (the lockstep clock) is gone: not seen for {:.1f} s and no "
                            "clock tick yet (--netem-timeout {:.1f} s)",
                            silent_s, static_cast<double>(timeout_ns_) / 1e9);
  }
  return end_;
}

}  // namespace skein::dds
