#include "skein/cli/process.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iostream>

#include <pthread.h>
#include <sched.h>

namespace skein::cli {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnStopSignal(int) { g_stop.store(true); }

std::int64_t Now(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

const std::int64_t g_start_ns = Now(CLOCK_MONOTONIC);

}  // namespace

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool StopRequested() { return g_stop.load(); }

std::int64_t NowRealtimeNs() { return Now(CLOCK_REALTIME); }
std::int64_t NowMonotonicNs() { return Now(CLOCK_MONOTONIC); }

void SleepUntilMonotonic(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (!StopRequested()) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc != EINTR) return;
  }
}

std::string SetThreadRealtimePriority(int priority) {
  if (priority < 1 || priority > 99) return "priority must be in 1..99";
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc != 0) {
    return std::string("cannot set SCHED_FIFO priority ") + std::to_string(priority) + ": " +
           std::strerror(rc) + (rc == EPERM ? " (needs root or CAP_SYS_NICE)" : "");
  }
  return "";
}

bool UseRealtimePriority(const std::string& process, const std::string& loop, int priority) {
  if (priority == 0) return true;
  const std::string err = SetThreadRealtimePriority(priority);
  if (!err.empty()) {
    Log(process, "--rt-priority: " + err);
    return false;
  }
  Log(process, loop + " under SCHED_FIFO priority " + std::to_string(priority));
  return true;
}

void Log(const std::string& process, const std::string& message) {
  char prefix[64];
  std::snprintf(prefix, sizeof prefix, "%9.3f ",
                static_cast<double>(NowMonotonicNs() - g_start_ns) * 1e-9);
  std::cerr << prefix << process << ": " << message << '\n';
}

Percentiles CalcPercentiles(std::vector<double> values) {
  Percentiles p;
  p.count = values.size();
  if (values.empty()) return p;
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size()))) - 1;
    return values[std::min(k, values.size() - 1)];
  };
  p.p50 = at(0.50);
  p.p99 = at(0.99);
  p.max = values.back();
  return p;
}

}  // namespace skein::cli
