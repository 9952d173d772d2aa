#include "skein/dds/lockstep_watch.h"

#include <fmt/format.h>

#include "skein/dds/participant.h"

namespace skein::dds {

double DefaultNetemTimeoutS(double lease_s) { return lease_s + kNetemTimeoutMarginS; }

LockstepWatch::LockstepWatch(std::int64_t timeout_ns, std::int64_t now_ns)
    : timeout_ns_(timeout_ns), last_heard_ns_(now_ns) {}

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
  if (!ticked_ && matched_writers > 0) last_heard_ns_ = now_ns;
}

std::optional<WatchEnd> LockstepWatch::Check(std::int64_t now_ns) {
  if (!end_ && !finished_ && now_ns - last_heard_ns_ > timeout_ns_) {
    end_ = WatchEnd::kNetemLost;
    const double silent_s = static_cast<double>(now_ns - last_heard_ns_) / 1e9;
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
