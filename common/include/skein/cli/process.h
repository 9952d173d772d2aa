#pragma once
/// @file
/// What every skein process shell needs: a stop flag set by SIGINT/SIGTERM, clocks, absolute-
/// deadline sleeping, timestamped log lines, and percentile statistics for loop jitter.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace skein::cli {

/// Installs SIGINT/SIGTERM handlers that only set a flag (no printing in the handler).
void InstallStopHandlers();
/// True once SIGINT or SIGTERM has been received.
bool StopRequested();

/// CLOCK_REALTIME [ns] (shared between processes on a host; used for source timestamps).
std::int64_t NowRealtimeNs();
/// CLOCK_MONOTONIC [ns] (used for periodic loops).
std::int64_t NowMonotonicNs();
/// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns` (absolute; EINTR-safe). Returns early when
/// a stop is requested.
void SleepUntilMonotonic(std::int64_t deadline_ns);

/// Puts the calling thread (only it: threads it creates later inherit the policy, threads that
/// exist keep theirs) under SCHED_FIFO at `priority` (1..99), so a periodic loop preempts the
/// middleware's threads. @returns an empty string, or why it failed (e.g. no CAP_SYS_NICE).
std::string SetThreadRealtimePriority(int priority);
/// SetThreadRealtimePriority for a process's `loop` thread, logged under `process` either way;
/// priority 0 does nothing. @returns false if the priority could not be set.
bool UseRealtimePriority(const std::string& process, const std::string& loop, int priority);

/// One log line on stderr: "<t> <process>: <message>", t in seconds since the process started.
void Log(const std::string& process, const std::string& message);

/// p50 / p99 / max of a set of values (e.g. wake-up lateness in ns).
struct Percentiles {
  std::size_t count = 0;
  double p50 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};
Percentiles CalcPercentiles(std::vector<double> values);

}  // namespace skein::cli
