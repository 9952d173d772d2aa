#pragma once
// Helpers for the in-process DDS tests: settings on a test's own domain, and waiting for a
// condition with a deadline.

#include <chrono>
#include <thread>

#include "skein/config/qos.h"

namespace skein::dds::testing {

/// UDP on `domain` (every test has its own: ctest runs tests in parallel). DDS Security off: these
/// tests check the wiring inside one process, which security does not change, and need no PKI
/// (the real-process tests, tests/dds, run secured).
inline config::DdsSettings TestSettings(int domain) {
  config::DdsSettings s;
  s.domain_id = domain;
  s.transport = config::DdsSettings::Transport::kUdp;
  s.security.enabled = false;
  return s;
}

/// Polls `ready` every 10 ms for at most `timeout`. @returns ready().
template <class F>
bool WaitUntil(F ready, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!ready()) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace skein::dds::testing
