#include "skein/cli/clock.h"

#include <algorithm>
#include <cerrno>
#include <ctime>

#include "skein/cli/stop.h"

namespace skein::cli {
namespace {

std::int64_t Now(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

}  // namespace

std::int64_t NowRealtimeNs() { return Now(CLOCK_REALTIME); }
std::int64_t NowMonotonicNs() { return Now(CLOCK_MONOTONIC); }

void SleepUntilMonotonic(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerS);
  while (!StopRequested()) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc != EINTR) return;
  }
}

bool PollUntil(const std::function<bool()>& ready, std::int64_t deadline_ns, double poll_s) {
  while (!ready()) {
    if (StopRequested() || NowMonotonicNs() >= deadline_ns) return ready();
    SleepUntilMonotonic(std::min(deadline_ns, NowMonotonicNs() + SecondsToNs(poll_s)));
  }
  return true;
}

}  // namespace skein::cli
