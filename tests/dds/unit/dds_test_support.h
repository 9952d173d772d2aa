#pragma once
// Helpers for the in-process DDS tests: settings on a test's own domain, waiting for a condition
// with a deadline, and a minimal state sample.

#include <chrono>
#include <cstdint>
#include <thread>

#include "skein/config/qos.h"
#include "skein/dds/convert.h"
#include "skein/dds/reports.h"

namespace skein::dds::testing {

/// UDP on `domain` (every test has its own: ctest runs tests in parallel). DDS Security off: these
/// tests check the wiring inside one process, which security does not change, and need no PKI
/// (tests/dds/test_security.py flies secured swarms).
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

/// Agent `id`'s state of `step`, zero otherwise, as on the wire.
inline msg::AgentState State(int id, std::int64_t step) {
  StateReport r;
  r.agent_id = id;
  r.step = step;
  return ToMsg(r);
}

}  // namespace skein::dds::testing
