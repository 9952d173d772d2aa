#include "skein/cli/rt_priority.h"

#include <cerrno>
#include <cstring>

#include <pthread.h>
#include <sched.h>

#include "skein/cli/log.h"

namespace skein::cli {

std::string SetThreadRealtimePriority(int priority) {
  if (priority < 1 || priority > 99) return "priority must be in 1..99";
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc != 0) {
    return "cannot set SCHED_FIFO priority " + std::to_string(priority) + ": " + std::strerror(rc) +
           (rc == EPERM ? " (needs root or CAP_SYS_NICE)" : "");
  }
  return "";
}

bool UseRealtimePriority(const std::string& loop, int priority) {
  if (priority == 0) return true;
  const std::string err = SetThreadRealtimePriority(priority);
  if (!err.empty()) {
    // Not fatal: a loop at normal priority still runs, only with more jitter.
    spdlog::warn("--rt-priority {}: {}; the {} runs at normal priority", priority, err, loop);
    return false;
  }
  spdlog::info("{} under SCHED_FIFO priority {}", loop, priority);
  return true;
}

}  // namespace skein::cli
