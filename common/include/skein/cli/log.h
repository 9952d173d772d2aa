#pragma once
/// @file
/// Logging for every skein process, on spdlog: one format on stderr
/// ("2026-12-16 08:23:12.345 [agent 3] warning: ..."), the level from --log-level, and a throttle
/// for messages that can repeat at the sample rate (a flood of rejected samples must not fill the
/// disk or starve the loop).

#include <cstdint>
#include <string_view>
#include <utility>

#include <spdlog/spdlog.h>

#include "skein/cli/clock.h"

namespace skein::cli {

using LogLevel = spdlog::level::level_enum;

/// Makes the default logger write to stderr as `process` at `level`. Safe to call again (tests).
void InitLogging(std::string_view process, LogLevel level);

/// Lets through at most `burst` messages per `window_ns` of the caller's clock and counts the
/// rest, so the next message let through can say how many were suppressed. One throttle per kind
/// of message (e.g. per rejection verdict). Pure: the caller passes the time.
class LogThrottle {
 public:
  LogThrottle(int burst = 10, std::int64_t window_ns = 10'000'000'000);
  /// @returns true if a message at `now_ns` may be written; then `*suppressed` is the number of
  /// messages refused since the last one let through (and the count restarts).
  bool Allow(std::int64_t now_ns, std::uint64_t* suppressed);
  std::uint64_t total_suppressed() const { return total_suppressed_; }

 private:
  int burst_;
  std::int64_t window_ns_;
  std::int64_t window_start_ns_ = 0;
  int in_window_ = 0;
  bool started_ = false;
  std::uint64_t suppressed_ = 0;
  std::uint64_t total_suppressed_ = 0;
};

/// Logs through `throttle`: the message if allowed, with "(N similar suppressed)" appended when
/// messages were dropped before it.
template <class... Args>
void LogThrottled(LogThrottle& throttle, LogLevel level, fmt::format_string<Args...> format,
                  Args&&... args) {
  if (!spdlog::should_log(level)) return;
  std::uint64_t suppressed = 0;
  if (!throttle.Allow(NowMonotonicNs(), &suppressed)) return;
  if (suppressed == 0) {
    spdlog::log(level, format, std::forward<Args>(args)...);
  } else {
    spdlog::log(level, "{} ({} similar messages suppressed)",
                fmt::format(format, std::forward<Args>(args)...), suppressed);
  }
}

}  // namespace skein::cli
