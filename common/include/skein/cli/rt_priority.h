#pragma once
/// @file
/// SCHED_FIFO for one periodic loop thread, so that it preempts the middleware's threads.

#include <string>

namespace skein::cli {

/// Puts the calling thread (only it: threads it creates later inherit the policy, threads that
/// exist keep theirs) under SCHED_FIFO at `priority` (1..99). @returns an empty string, or why it
/// failed (e.g. no CAP_SYS_NICE).
std::string SetThreadRealtimePriority(int priority);

/// SetThreadRealtimePriority for the thread running `loop` (e.g. "control loop"), logged either
/// way (a refusal is a warning: the loop goes on at normal priority); priority 0 does nothing.
/// @returns false if the priority could not be set.
bool UseRealtimePriority(const std::string& loop, int priority);

}  // namespace skein::cli
