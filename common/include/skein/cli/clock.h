#pragma once
/// @file
/// Time for the process shells: nanosecond units, the realtime and monotonic clocks, and sleeping
/// until an absolute monotonic deadline (early return once a stop is requested).

#include <cmath>
#include <cstdint>
#include <functional>

namespace skein::cli {

inline constexpr std::int64_t kNsPerS = 1'000'000'000;
inline constexpr std::int64_t kNsPerMs = 1'000'000;

/// s -> ns, rounded to the nearest nanosecond.
inline std::int64_t SecondsToNs(double s) { return std::llround(s * static_cast<double>(kNsPerS)); }
/// ns -> s.
inline double NsToSeconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

/// CLOCK_REALTIME [ns]: shared by the processes of a host; source timestamps and mission times.
std::int64_t NowRealtimeNs();
/// CLOCK_MONOTONIC [ns]: periodic loops and timeouts.
std::int64_t NowMonotonicNs();
/// CLOCK_MONOTONIC [s].
inline double NowMonotonicS() { return NsToSeconds(NowMonotonicNs()); }

/// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns` (absolute; EINTR-safe). Returns early when
/// a stop is requested (StopRequested(), skein/cli/stop.h).
void SleepUntilMonotonic(std::int64_t deadline_ns);
/// Sleeps for `seconds` of CLOCK_MONOTONIC, with SleepUntilMonotonic's early return.
inline void SleepForSeconds(double seconds) {
  SleepUntilMonotonic(NowMonotonicNs() + SecondsToNs(seconds));
}

/// Polls `ready` every `poll_s` until it holds, CLOCK_MONOTONIC reaches `deadline_ns`, or a stop is
/// requested. @returns ready() at the end.
bool PollUntil(const std::function<bool()>& ready, std::int64_t deadline_ns, double poll_s = 0.01);

}  // namespace skein::cli
